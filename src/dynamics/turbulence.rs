//! Atmospheric turbulence for the dynamic lift-off: a seeded, reproducible field of horizontal
//! gusts of the Dryden form, with the intensity of MIL-F-8785C by height and severity, added to
//! the wind the tether and the balloons fly through.
//!
//! **Spectrum** (MIL-F-8785C, "Flying Qualities of Piloted Airplanes", 1980, §3.7.2, and its
//! successor MIL-HDBK-1797): the Dryden model, whose longitudinal gust has the spectrum
//! Φ(Ω) = σ²·(2L/π)/(1 + (L·Ω)²) in spatial frequency Ω, that is the correlation exp(−r/L) at a
//! separation r. The lateral gust is taken in the first-order form MIL-HDBK-1797 uses for
//! simulation (Yeager, "Implementation and Testing of Turbulence Models for the F18-HARV
//! Simulation", NASA CR-206937, 1998, eq. 31): the same correlation with L/2. Above 2,000 ft the
//! scales are L_u = 2·L_v = 1,750 ft (533.4 m); below, the specification's scales shorten toward
//! the ground (L_u = h/(0.177 + 0.000823·h)^1.2 ft), which this field does not: its scales are the
//! high-altitude ones everywhere (the tether's lowest 600 m are a small part of its load).
//!
//! **Intensity** σ (the same for both horizontal components, the specification's σ_u = σ_v), by
//! height above the winch h: above 2,000 ft the curve of MIL-F-8785C Fig. 7 for the chosen
//! probability of exceedance (10⁻² "light", 10⁻³ "moderate", 10⁻⁵ "severe"; linear between its
//! altitudes, held above 80,000 ft: T1's top at 30 km sees the 80,000 ft value); below 1,000 ft the
//! low-altitude form σ = 0.1·W₂₀/(0.177 + 0.000823·h)^0.4 (h in ft) with W₂₀ the wind at 20 ft,
//! taken as the launch profile's wind at the winch (the specification's nominal W₂₀ is 15, 30 or
//! 45 kt by severity; the day's own surface wind is the better guess for a given launch); linear
//! in between. `intensity_scale` multiplies σ everywhere (0: no turbulence).
//!
//! **Field**: the gusts are frozen turbulence carried past the tether's column by the mean wind
//! (Taylor's hypothesis). On a grid of heights every [`GRID_DZ_M`] and times every [`GRID_DT_S`]
//! each component is a unit Gaussian process, exp(−|Δz|/L)-correlated in height and
//! exp(−U(z)·|Δt|/L)-correlated in time at each height (U the launch profile's mean wind speed
//! there, at least 1 m/s): an AR(1) recursion in time whose innovations are AR(1) in height,
//! started in its stationary state, so every grid value has unit variance and the correlations
//! above. The first component blows along the mean wind of the launch profile at that height, the
//! second across it; each is scaled by σ(h) and the gust between grid points interpolated
//! bilinearly, which lowers the variance between grid points: midway between two values of
//! correlation ρ it is (1 + ρ)/2 of theirs, so 8.5 % less for the longitudinal component and 16 %
//! less for the lateral one midway between two heights, 2–10 % less midway between two times at
//! 20–60 m/s of wind. The tether's horizontal offsets from the column (a few correlation lengths)
//! are not used: nodes at one height see one gust.
//!
//! Left out: the vertical gust, and the fluid-inertia force of the gust's changes on the balloons
//! (a Dryden process is not differentiable in time: the field reports ∂w/∂t of its base wind only).
//! The gust acts on the balloons and on every segment through their drag on the relative wind.

use super::field::WindField;
use crate::physics::atmosphere::AirState;
use crate::physics::environment::Environment;
use nalgebra::Vector3;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;

/// Height step of the turbulence grid, m.
pub const GRID_DZ_M: f64 = 100.0;
/// Time step of the turbulence grid, s.
pub const GRID_DT_S: f64 = 1.0;
/// How far above the highest a lift-off's top can be at a time the field is drawn, m.
pub const CEILING_MARGIN_M: f64 = 1_000.0;
/// The longitudinal scale L_u above 2,000 ft, m (1,750 ft); the lateral one is half of it.
pub const LONGITUDINAL_SCALE_M: f64 = 533.4;
/// The probabilities of exceedance of MIL-F-8785C Fig. 7's curves, from the mildest.
pub const EXCEEDANCE_PROBABILITIES: [f64; 7] = [2e-1, 1e-1, 1e-2, 1e-3, 1e-4, 1e-5, 1e-6];

const FT_M: f64 = 0.3048;
/// MIL-F-8785C Fig. 7: the altitudes of the curves, ft.
const TABLE_ALTITUDES_FT: [f64; 12] =
    [500.0, 1750.0, 3750.0, 7500.0, 15000.0, 25000.0, 35000.0, 45000.0, 55000.0, 65000.0, 75000.0, 80000.0];
/// MIL-F-8785C Fig. 7: σ, ft/s, one row per probability of exceedance.
const TABLE_SIGMA_FT_S: [[f64; 12]; 7] = [
    [3.2, 2.2, 1.5, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [4.2, 3.6, 3.3, 1.6, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [6.6, 6.9, 7.4, 6.7, 4.6, 2.7, 0.4, 0.0, 0.0, 0.0, 0.0, 0.0],
    [8.6, 9.6, 10.6, 10.1, 8.0, 6.6, 5.0, 4.2, 2.7, 0.0, 0.0, 0.0],
    [11.8, 13.0, 16.0, 15.1, 11.6, 9.7, 8.1, 8.2, 7.9, 4.9, 3.2, 2.1],
    [15.6, 17.6, 23.0, 23.6, 22.1, 20.0, 16.0, 15.1, 12.1, 7.9, 6.2, 5.1],
    [18.7, 21.5, 28.4, 30.2, 30.7, 31.0, 25.2, 23.1, 17.5, 10.7, 8.4, 7.2],
];

/// How the turbulent lift-offs are made and classed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TurbulenceSettings {
    /// Probability of exceedance of the intensity, one of [`EXCEEDANCE_PROBABILITIES`]
    /// (default 10⁻³, "moderate").
    pub probability_of_exceedance: f64,
    /// Factor on the intensity, dimensionless, in [0, 10] (default 1; 0: laminar).
    pub intensity_scale: f64,
    /// Seeds flown, in 1..=1000 (default 20).
    pub seeds: usize,
    /// The first seed; the others follow it (default 1).
    pub first_seed: u64,
    /// The percentile of the seeds' peaks that decides the class, in (0, 100] (default 95).
    pub percentile: f64,
}

impl Default for TurbulenceSettings {
    fn default() -> Self {
        Self { probability_of_exceedance: 1e-3, intensity_scale: 1.0, seeds: 20, first_seed: 1, percentile: 95.0 }
    }
}

/// Why turbulence settings are refused.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum TurbulenceError {
    /// A setting out of its range.
    #[error("turbulence `{name}` = {value} is not valid ({expected})")]
    Invalid {
        /// The setting.
        name: &'static str,
        /// Its value.
        value: f64,
        /// Its range.
        expected: &'static str,
    },
}

impl TurbulenceSettings {
    /// The settings of a named severity of MIL-F-8785C: `light` (10⁻²), `moderate` (10⁻³) or
    /// `severe` (10⁻⁵); `None` for another name.
    pub fn severity(name: &str) -> Option<Self> {
        let p = match name {
            "light" => 1e-2,
            "moderate" => 1e-3,
            "severe" => 1e-5,
            _ => return None,
        };
        Some(Self { probability_of_exceedance: p, ..Self::default() })
    }

    /// Checks every setting, naming the bad one.
    pub fn validate(&self) -> Result<(), TurbulenceError> {
        let bad = |name, value, expected| Err(TurbulenceError::Invalid { name, value, expected });
        if self.row().is_none() {
            return bad("probability_of_exceedance", self.probability_of_exceedance, "0.2, 0.1, 1e-2 … 1e-6");
        }
        let s = self.intensity_scale;
        if !(s.is_finite() && (0.0..=10.0).contains(&s)) {
            return bad("intensity_scale", s, "in [0, 10]");
        }
        if !(1..=1000).contains(&self.seeds) {
            return bad("seeds", self.seeds as f64, "in 1..=1000");
        }
        let p = self.percentile;
        if !(p.is_finite() && p > 0.0 && p <= 100.0) {
            return bad("percentile", p, "in (0, 100]");
        }
        Ok(())
    }

    fn row(&self) -> Option<usize> {
        let p = self.probability_of_exceedance;
        EXCEEDANCE_PROBABILITIES.iter().position(|&q| (p / q - 1.0).abs() < 1e-9)
    }

    /// The gust intensity σ (each horizontal component), m/s, at `height_m` above the winch,
    /// with `surface_wind_m_s` the wind at the winch (see the module notes).
    pub fn intensity_m_s(&self, height_m: f64, surface_wind_m_s: f64) -> f64 {
        let Some(row) = self.row() else { return 0.0 };
        let h_ft = (height_m / FT_M).max(10.0);
        let table = |h_ft: f64| {
            let a = &TABLE_ALTITUDES_FT;
            let s = &TABLE_SIGMA_FT_S[row];
            let k = a.partition_point(|&x| x <= h_ft);
            let ft_s = match k {
                0 => s[0],
                k if k >= a.len() => s[a.len() - 1],
                k => s[k - 1] + (s[k] - s[k - 1]) * (h_ft - a[k - 1]) / (a[k] - a[k - 1]),
            };
            ft_s * FT_M
        };
        let low = 0.1 * surface_wind_m_s.abs();
        let sigma = if h_ft <= 1000.0 {
            low / (0.177 + 0.000823 * h_ft).powf(0.4)
        } else if h_ft <= 2000.0 {
            low + (h_ft - 1000.0) / 1000.0 * (table(h_ft) - low)
        } else {
            table(h_ft)
        };
        sigma * self.intensity_scale
    }
}

/// One seed's gust field over a lift-off's column and duration.
#[derive(Debug, Clone)]
pub struct TurbulenceField {
    bottom_m: f64,
    levels: usize,
    times: usize,
    /// East and north gust at each (time, level), m/s, time-major.
    gust: Vec<[f32; 2]>,
}

impl TurbulenceField {
    /// The field of `seed` for a winch at `ground_m`, heights up to `top_m` and times up to
    /// `duration_s` (held beyond), with the mean wind of `launch` and intensities of `settings`.
    /// At time t only the heights up to [`CEILING_MARGIN_M`] above `start_top_m` +
    /// `max_climb_m_s`·t are drawn (a lift-off's top climbs no faster than the winch pays out; a
    /// height is started in its stationary state when it is first drawn, which its statistics do
    /// not tell from a longer history); above, the gust is zero. Infinite `max_climb_m_s`: the whole
    /// column at all times.
    #[allow(clippy::too_many_arguments)]
    pub fn generate(
        settings: &TurbulenceSettings,
        seed: u64,
        launch: &Environment<'_>,
        ground_m: f64,
        top_m: f64,
        duration_s: f64,
        start_top_m: f64,
        max_climb_m_s: f64,
    ) -> Self {
        let levels = (((top_m - ground_m) / GRID_DZ_M).ceil().max(1.0) as usize) + 1;
        let times = ((duration_s / GRID_DT_S).ceil().max(1.0) as usize) + 1;
        let surface = launch.wind_m_s(ground_m).norm();
        // Per level: σ, the along- and across-wind unit vectors, the mean speed.
        let mut sigma = Vec::with_capacity(levels);
        let mut along = Vec::with_capacity(levels);
        let mut speed = Vec::with_capacity(levels);
        for i in 0..levels {
            let z = ground_m + i as f64 * GRID_DZ_M;
            let w = launch.wind_m_s(z);
            let s = w.norm();
            sigma.push(settings.intensity_m_s(z - ground_m, surface));
            along.push(if s > 1e-3 { w / s } else { Vector3::x() });
            speed.push(s.max(1.0));
        }
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let scales = [LONGITUDINAL_SCALE_M, 0.5 * LONGITUDINAL_SCALE_M];
        // Per component: the height correlation of the innovations, and per level the time
        // correlation φ and the innovation's weight √(1 − φ²).
        let rho: [f64; 2] = std::array::from_fn(|c| (-GRID_DZ_M / scales[c]).exp());
        let phis: [Vec<(f64, f64)>; 2] = std::array::from_fn(|c| {
            speed
                .iter()
                .map(|u| {
                    let phi = (-u * GRID_DT_S / scales[c]).exp();
                    (phi, (1.0 - phi * phi).sqrt())
                })
                .collect()
        });
        // East and north of the along- and across-wind unit vectors, times σ.
        let axes: Vec<[f64; 4]> = (0..levels)
            .map(|i| {
                let (a, s) = (along[i], sigma[i]);
                [a.x * s, a.y * s, -a.y * s, a.x * s]
            })
            .collect();
        let mut state = [vec![0.0f64; levels], vec![0.0f64; levels]];
        let mut gust = vec![[0.0f32; 2]; levels * times];
        let mut drawn = 0;
        for k in 0..times {
            let ceiling_m = start_top_m + max_climb_m_s * (k as f64 * GRID_DT_S) + CEILING_MARGIN_M;
            let rows = ((ceiling_m - ground_m) / GRID_DZ_M).ceil() + 1.0;
            // An infinite climb (or a NaN from it at t = 0) draws the whole column.
            let active = if rows.is_finite() && max_climb_m_s.is_finite() {
                (rows.max(2.0) as usize).min(levels)
            } else {
                levels
            };
            for c in 0..2 {
                let fresh = (1.0 - rho[c] * rho[c]).sqrt();
                let mut innovation: f64 = rng.sample(StandardNormal);
                let rows = state[c].iter_mut().zip(&phis[c]).take(active);
                for (i, (x, &(phi, weight))) in rows.enumerate() {
                    if i > 0 {
                        let e: f64 = rng.sample(StandardNormal);
                        innovation = rho[c] * innovation + fresh * e;
                    }
                    // A height drawn for the first time starts in its stationary state.
                    *x = if i >= drawn { innovation } else { phi * *x + weight * innovation };
                }
            }
            drawn = active;
            let row = &mut gust[k * levels..k * levels + active];
            for (i, (g, axis)) in row.iter_mut().zip(&axes).enumerate() {
                let (u, v) = (state[0][i], state[1][i]);
                *g = [(axis[0] * u + axis[2] * v) as f32, (axis[1] * u + axis[3] * v) as f32];
            }
        }
        Self { bottom_m: ground_m, levels, times, gust }
    }

    /// The gust at `altitude_m` and `time_s`, m/s, ENU (bilinear between grid points, the ends
    /// held).
    #[inline]
    pub fn gust_m_s(&self, altitude_m: f64, time_s: f64) -> Vector3<f64> {
        let fz = ((altitude_m - self.bottom_m) / GRID_DZ_M).clamp(0.0, (self.levels - 1) as f64);
        let ft = (time_s / GRID_DT_S).clamp(0.0, (self.times - 1) as f64);
        if !(fz.is_finite() && ft.is_finite()) {
            return Vector3::zeros();
        }
        let (i, k) =
            ((fz as usize).min(self.levels.saturating_sub(2)), (ft as usize).min(self.times.saturating_sub(2)));
        let (a, b) = (fz - i as f64, ft - k as f64);
        let at = |k: usize, i: usize| {
            let g = self.gust[(k * self.levels + i).min(self.gust.len() - 1)];
            Vector3::new(f64::from(g[0]), f64::from(g[1]), 0.0)
        };
        let (i1, k1) = ((i + 1).min(self.levels - 1), (k + 1).min(self.times - 1));
        let low = at(k, i) * (1.0 - a) + at(k, i1) * a;
        let high = at(k1, i) * (1.0 - a) + at(k1, i1) * a;
        low * (1.0 - b) + high * b
    }

    /// The gust at every grid point, m/s: (time index, height index, [east, north]).
    pub fn grid_m_s(&self) -> impl Iterator<Item = (usize, usize, [f64; 2])> + '_ {
        self.gust.iter().enumerate().map(move |(n, g)| (n / self.levels, n % self.levels, [g[0].into(), g[1].into()]))
    }

    /// Number of heights and of times of the grid.
    pub fn shape(&self) -> (usize, usize) {
        (self.levels, self.times)
    }
}

/// A wind field with a turbulence field added.
#[derive(Debug, Clone, Copy)]
pub struct Turbulent<'a, W> {
    /// The wind without the gusts.
    pub base: &'a W,
    /// The gusts.
    pub field: &'a TurbulenceField,
}

impl<W: WindField> WindField for Turbulent<'_, W> {
    #[inline]
    fn wind_m_s(&self, altitude_m: f64, time_s: f64) -> Vector3<f64> {
        self.base.wind_m_s(altitude_m, time_s) + self.field.gust_m_s(altitude_m, time_s)
    }
    fn air(&self, altitude_m: f64) -> AirState {
        self.base.air(altitude_m)
    }
    fn air_density_kg_m3(&self, altitude_m: f64) -> f64 {
        self.base.air_density_kg_m3(altitude_m)
    }
    /// The base wind's only (see the module notes).
    fn wind_acceleration_m_s2(&self, altitude_m: f64, time_s: f64) -> Vector3<f64> {
        self.base.wind_acceleration_m_s2(altitude_m, time_s)
    }
    fn air_at(&self, altitude_m: f64, time_s: f64) -> AirState {
        self.base.air_at(altitude_m, time_s)
    }
    fn air_density_at_kg_m3(&self, altitude_m: f64, time_s: f64) -> f64 {
        self.base.air_density_at_kg_m3(altitude_m, time_s)
    }
}

/// The value at percentile `p` (0–100] of `sorted` (ascending), linear between order statistics
/// (Hyndman and Fan's type 7, as numpy's default).
pub fn percentile(sorted: &[f64], p: f64) -> f64 {
    match sorted.len() {
        0 => f64::NAN,
        1 => sorted[0],
        n => {
            let x = (p / 100.0).clamp(0.0, 1.0) * (n - 1) as f64;
            let k = (x.floor() as usize).min(n - 2);
            let f = x - k as f64;
            if f == 0.0 {
                sorted[k]
            } else {
                sorted[k] + (sorted[k + 1] - sorted[k]) * f
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::physics::wind::WindProfile;

    #[test]
    fn intensity_follows_mil_f_8785c() {
        let moderate = TurbulenceSettings::default();
        // 15,000 ft, moderate: 8.0 ft/s; 80,000 ft and above: 0.
        assert!((moderate.intensity_m_s(15_000.0 * FT_M, 5.0) - 8.0 * FT_M).abs() < 1e-9);
        assert_eq!(moderate.intensity_m_s(30_000.0, 5.0), 0.0);
        let severe = TurbulenceSettings::severity("severe").unwrap();
        assert!((severe.intensity_m_s(30_000.0, 5.0) - 5.1 * FT_M).abs() < 1e-9);
        // 10,000 ft light: between 7,500 (6.7) and 15,000 (4.6) ft/s.
        let light = TurbulenceSettings::severity("light").unwrap();
        let expected = (6.7 + (4.6 - 6.7) * 2_500.0 / 7_500.0) * FT_M;
        assert!((light.intensity_m_s(10_000.0 * FT_M, 5.0) - expected).abs() < 1e-9);
        // Low altitude: 0.1·W20 at 1,000 ft, more below.
        assert!((moderate.intensity_m_s(1_000.0 * FT_M, 8.0) - 0.8).abs() < 1e-9);
        assert!(moderate.intensity_m_s(50.0, 8.0) > 0.8);
        assert_eq!(TurbulenceSettings { intensity_scale: 0.0, ..moderate }.intensity_m_s(5_000.0, 8.0), 0.0);
        assert!(TurbulenceSettings { probability_of_exceedance: 0.5, ..moderate }.validate().is_err());
        assert!(TurbulenceSettings { seeds: 0, ..moderate }.validate().is_err());
        assert!(TurbulenceSettings { percentile: 0.0, ..moderate }.validate().is_err());
        assert!(TurbulenceSettings::severity("calm").is_none());
    }

    #[test]
    fn percentiles_interpolate_between_order_statistics() {
        let v = [1.0, 2.0, 3.0, 4.0, 5.0];
        assert_eq!(percentile(&v, 50.0), 3.0);
        assert_eq!(percentile(&v, 100.0), 5.0);
        assert!((percentile(&v, 95.0) - 4.8).abs() < 1e-12);
        assert_eq!(percentile(&[7.0], 95.0), 7.0);
    }

    #[test]
    fn the_field_is_reproducible_and_has_the_spectrum_s_variance_and_correlations() {
        // A uniform 20 m/s west wind: U·Δt/L gives the time correlation at each height.
        let profile = WindProfile::new(vec![0.0, 40_000.0], vec![20.0; 2], vec![0.0; 2]).unwrap();
        let env = Environment::standard(&profile);
        let settings = TurbulenceSettings { probability_of_exceedance: 1e-6, ..TurbulenceSettings::default() };
        let field = |seed| TurbulenceField::generate(&settings, seed, &env, 0.0, 8_000.0, 3_000.0, 0.0, f64::INFINITY);
        let (a, b) = (field(7), field(7));
        assert_eq!(a.gust, b.gust, "a seed gives one field");
        assert_ne!(field(8).gust, a.gust);
        // Over 10 seeds at 4,000–6,000 ft ... use heights 1,500–2,400 m, where σ is 28.4–30.2 ft/s.
        let (mut sum_u, mut sum_v, mut n) = (0.0, 0.0, 0.0);
        let (mut lag_t, mut lag_z) = (0.0, 0.0);
        for seed in 0..10 {
            let f = field(seed);
            let (levels, times) = f.shape();
            let at = |k: usize, i: usize| f.gust[k * levels + i];
            for i in 16..24 {
                let sigma = settings.intensity_m_s(i as f64 * GRID_DZ_M, 20.0);
                for k in 0..times - 1 {
                    let g = at(k, i);
                    let (u, v) = (f64::from(g[0]) / sigma, f64::from(g[1]) / sigma);
                    sum_u += u * u;
                    sum_v += v * v;
                    n += 1.0;
                    lag_t += u * f64::from(at(k + 1, i)[0]) / settings.intensity_m_s(i as f64 * GRID_DZ_M, 20.0);
                    lag_z += u * f64::from(at(k, i + 1)[0]) / settings.intensity_m_s((i + 1) as f64 * GRID_DZ_M, 20.0);
                }
            }
        }
        let (var_u, var_v) = (sum_u / n, sum_v / n);
        assert!((var_u - 1.0).abs() < 0.05 && (var_v - 1.0).abs() < 0.05, "variances {var_u}, {var_v}");
        let expected_t = (-20.0 * GRID_DT_S / LONGITUDINAL_SCALE_M).exp();
        let expected_z = (-GRID_DZ_M / LONGITUDINAL_SCALE_M).exp();
        assert!((lag_t / n - expected_t).abs() < 0.03, "time correlation {} against {expected_t}", lag_t / n);
        assert!((lag_z / n - expected_z).abs() < 0.05, "height correlation {} against {expected_z}", lag_z / n);
        // The along-wind component is east for a west wind; zero intensity gives no gust.
        let calm = TurbulenceSettings { intensity_scale: 0.0, ..settings };
        let none = TurbulenceField::generate(&calm, 7, &env, 0.0, 8_000.0, 100.0, 0.0, f64::INFINITY);
        // Drawn only up to the ceiling: 1 km above 200 m at the start, climbing at 5 m/s.
        let rising = TurbulenceField::generate(&settings, 7, &env, 0.0, 8_000.0, 1_000.0, 200.0, 5.0);
        assert_ne!(rising.gust_m_s(1_100.0, 0.0), Vector3::zeros());
        assert_eq!(rising.gust_m_s(1_300.0, 0.0), Vector3::zeros());
        assert_ne!(rising.gust_m_s(6_000.0, 1_000.0), Vector3::zeros());
        assert!(none.grid_m_s().all(|(_, _, g)| g == [0.0, 0.0]));
        assert_eq!(none.gust_m_s(3_000.0, 50.5), Vector3::zeros());
    }
}
