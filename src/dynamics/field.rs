//! The wind and air in time, as the dynamic model sees them: a steady profile, a change from
//! one profile to another, or a series of profiles interpolated in time.
//!
//! The wind still depends on altitude only at each instant (docs/model.md §1: u and v interpolated
//! linearly in altitude). For [`ProfileChange`] the air's density, temperature and pressure come
//! from the first profile's [`Environment`] (a change of profile changes the wind, not the
//! atmosphere). [`SeriesWind`] is the wind a lift-off that starts at a profile's valid time meets
//! as the hours pass: u, v, T and p linear in time between consecutive profiles of a series (the
//! density from the interpolated T and p, ρ = p/(R_d·T), when the air is the profiles'; the
//! standard atmosphere's otherwise), the last profile held after its valid time. The wind's time
//! derivative ∂w/∂t, which the balloons' fluid inertia needs, is a central difference over
//! ±[`WIND_DERIVATIVE_STEP_S`] unless a field knows it exactly. [`UniformFlow`] is one fluid of
//! uniform density in a uniform current that steps or ramps: the configuration of the MoorDyn
//! cross-check (tools/moordyn_crosscheck.py), which a profile of the atmosphere cannot be.

use crate::physics::atmosphere::{AirState, LayerDensity};
use crate::physics::environment::{DensitySource, Environment};
use nalgebra::Vector3;

/// Half-width of the central difference for ∂w/∂t, s.
pub const WIND_DERIVATIVE_STEP_S: f64 = 0.05;

/// Wind and air as functions of altitude and time.
pub trait WindField {
    /// Wind at `altitude_m` and `time_s`, m/s, ENU (horizontal).
    fn wind_m_s(&self, altitude_m: f64, time_s: f64) -> Vector3<f64>;
    /// The air at `altitude_m`.
    fn air(&self, altitude_m: f64) -> AirState;
    /// Air density at `altitude_m`, kg/m³.
    fn air_density_kg_m3(&self, altitude_m: f64) -> f64 {
        self.air(altitude_m).density_kg_m3
    }
    /// ∂w/∂t at `altitude_m` and `time_s`, m/s².
    fn wind_acceleration_m_s2(&self, altitude_m: f64, time_s: f64) -> Vector3<f64> {
        let h = WIND_DERIVATIVE_STEP_S;
        (self.wind_m_s(altitude_m, time_s + h) - self.wind_m_s(altitude_m, time_s - h)) / (2.0 * h)
    }
    /// The air at `altitude_m` and `time_s` (default: [`WindField::air`], an atmosphere that does
    /// not change in time).
    fn air_at(&self, altitude_m: f64, time_s: f64) -> AirState {
        let _ = time_s;
        self.air(altitude_m)
    }
    /// Air density at `altitude_m` and `time_s`, kg/m³ (default: [`WindField::air_density_kg_m3`]).
    fn air_density_at_kg_m3(&self, altitude_m: f64, time_s: f64) -> f64 {
        let _ = time_s;
        self.air_density_kg_m3(altitude_m)
    }
}

impl<W: WindField + ?Sized> WindField for &W {
    fn wind_m_s(&self, altitude_m: f64, time_s: f64) -> Vector3<f64> {
        (**self).wind_m_s(altitude_m, time_s)
    }
    fn air(&self, altitude_m: f64) -> AirState {
        (**self).air(altitude_m)
    }
    fn air_density_kg_m3(&self, altitude_m: f64) -> f64 {
        (**self).air_density_kg_m3(altitude_m)
    }
    fn wind_acceleration_m_s2(&self, altitude_m: f64, time_s: f64) -> Vector3<f64> {
        (**self).wind_acceleration_m_s2(altitude_m, time_s)
    }
    fn air_at(&self, altitude_m: f64, time_s: f64) -> AirState {
        (**self).air_at(altitude_m, time_s)
    }
    fn air_density_at_kg_m3(&self, altitude_m: f64, time_s: f64) -> f64 {
        (**self).air_density_at_kg_m3(altitude_m, time_s)
    }
}

/// One profile, unchanging.
#[derive(Debug, Clone, Copy)]
pub struct SteadyWind<'a> {
    /// The profile and its atmosphere.
    pub environment: &'a Environment<'a>,
}

impl WindField for SteadyWind<'_> {
    fn wind_m_s(&self, altitude_m: f64, _time_s: f64) -> Vector3<f64> {
        self.environment.wind_m_s(altitude_m)
    }
    fn air(&self, altitude_m: f64) -> AirState {
        self.environment.air(altitude_m)
    }
    fn air_density_kg_m3(&self, altitude_m: f64) -> f64 {
        self.environment.air_density_kg_m3(altitude_m)
    }
    fn wind_acceleration_m_s2(&self, _altitude_m: f64, _time_s: f64) -> Vector3<f64> {
        Vector3::zeros()
    }
}

/// One profile, unchanging, as [`SteadyWind`], with its lookups precomputed for the many
/// evaluations of a dynamic run: the wind's sample interval found from a table of 50 m bins
/// instead of a binary search (the same interval and fraction, so the same wind to the bit), and
/// the paper's density (the standard atmosphere) from each layer's polynomials over spans of at
/// most 4 km ([`LayerDensity`], equal to the formula to ≤ 6e-15 relative) instead of `powf`.
#[derive(Debug, Clone)]
pub struct ProfileWind<'a> {
    environment: &'a Environment<'a>,
    /// The interval index at the bottom of each bin above the lowest sample.
    bins: Vec<u32>,
    /// Per density layer 0–2 of the standard atmosphere: its bottom and the span of its
    /// polynomials, m, and the polynomials (each falls back on the formula outside its range).
    layers: Vec<(f64, f64, Vec<LayerDensity>)>,
}

/// Width of the bins of [`ProfileWind`]'s wind lookup, m.
const BIN_M: f64 = 50.0;
/// Widest span of one of [`ProfileWind`]'s density polynomials, m.
const DENSITY_SPAN_M: f64 = 4_000.0;

impl<'a> ProfileWind<'a> {
    /// The profile of `environment`, its lookups built (O(profile height / 50 m)).
    pub fn new(environment: &'a Environment<'a>) -> Self {
        let h = environment.wind().altitudes_m();
        let (bottom, top) = (h[0], h[h.len() - 1]);
        let count = ((top - bottom) / BIN_M).ceil().max(1.0) as usize;
        let mut bins = Vec::with_capacity(count);
        let mut i = 0usize;
        for b in 0..count {
            let z = bottom + b as f64 * BIN_M;
            while i + 2 < h.len() && h[i + 1] <= z {
                i += 1;
            }
            bins.push(i as u32);
        }
        let layers = match environment.density_source() {
            DensitySource::Profile => Vec::new(),
            DensitySource::Standard => {
                let seams = crate::physics::atmosphere::DENSITY_BREAKPOINTS_M;
                // Layer 0 from 1 km below sea level.
                let bounds = [(-1_000.0, seams[0]), (seams[0], seams[1]), (seams[1], seams[2])];
                bounds
                    .iter()
                    .enumerate()
                    .map(|(layer, &(low, high))| {
                        let pieces = ((high - low) / DENSITY_SPAN_M).ceil() as usize;
                        let span = (high - low) / pieces as f64;
                        let polys = (0..pieces)
                            .map(|k| LayerDensity::over(layer, low + k as f64 * span, low + (k + 1) as f64 * span))
                            .collect();
                        (low, span, polys)
                    })
                    .collect()
            }
        };
        Self { environment, bins, layers }
    }

    /// The profile and its atmosphere.
    pub fn environment(&self) -> &'a Environment<'a> {
        self.environment
    }
}

impl WindField for ProfileWind<'_> {
    #[inline]
    fn wind_m_s(&self, altitude_m: f64, _time_s: f64) -> Vector3<f64> {
        let profile = self.environment.wind();
        let h = profile.altitudes_m();
        let last = h.len() - 1;
        // Outside the samples, and for a NaN, the profile's own lookup (it holds the end values).
        if !(altitude_m > h[0] && altitude_m < h[last]) {
            return profile.wind_m_s(altitude_m);
        }
        let bin = (((altitude_m - h[0]) / BIN_M) as usize).min(self.bins.len() - 1);
        let mut i = self.bins[bin] as usize;
        while h[i + 1] <= altitude_m {
            i += 1;
        }
        profile.wind_at((i, (altitude_m - h[i]) / (h[i + 1] - h[i])))
    }
    fn air(&self, altitude_m: f64) -> AirState {
        self.environment.air(altitude_m)
    }
    #[inline]
    fn air_density_kg_m3(&self, altitude_m: f64) -> f64 {
        let layer = crate::physics::atmosphere::paper_density_layer(altitude_m);
        match self.layers.get(layer) {
            Some((bottom, span, polys)) => {
                // The polynomial's own range decides; outside it, the layer's formula.
                let k = (((altitude_m - bottom) / span).max(0.0) as usize).min(polys.len() - 1);
                polys[k].density_kg_m3(altitude_m)
            }
            None => self.environment.air_density_kg_m3(altitude_m),
        }
    }
    fn wind_acceleration_m_s2(&self, _altitude_m: f64, _time_s: f64) -> Vector3<f64> {
        Vector3::zeros()
    }
}

/// Profiles at valid times, interpolated linearly in time (u, v, T, p), the last one held after
/// its time and the first before it; time 0 is the first profile's valid time.
#[derive(Debug, Clone)]
pub struct SeriesWind<'a> {
    environments: &'a [Environment<'a>],
    profiles: Vec<ProfileWind<'a>>,
    times_s: Vec<f64>,
}

/// Why profiles do not make a [`SeriesWind`].
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum SeriesWindError {
    /// No profile.
    #[error("a wind in time needs at least one profile")]
    Empty,
    /// Times and profiles differ in number.
    #[error("{times} valid times for {profiles} profiles")]
    Mismatch {
        /// Times given.
        times: usize,
        /// Profiles given.
        profiles: usize,
    },
    /// Times not strictly increasing from 0.
    #[error("valid time {time_s} s (profile {index}) does not follow {previous_s} s")]
    NotIncreasing {
        /// Its index.
        index: usize,
        /// Its time, s.
        time_s: f64,
        /// The time before it, s (0 for the first, which must be 0).
        previous_s: f64,
    },
    /// The profiles do not share a density source.
    #[error("profile {index} takes its air density from another source than the first")]
    MixedDensity {
        /// Its index.
        index: usize,
    },
}

impl<'a> SeriesWind<'a> {
    /// The profiles `environments` at `times_s` after the first (the first time must be 0,
    /// the others strictly increasing; one density source for all), each looked up as a
    /// [`ProfileWind`].
    pub fn new(environments: &'a [Environment<'a>], times_s: Vec<f64>) -> Result<Self, SeriesWindError> {
        if environments.is_empty() {
            return Err(SeriesWindError::Empty);
        }
        if times_s.len() != environments.len() {
            return Err(SeriesWindError::Mismatch { times: times_s.len(), profiles: environments.len() });
        }
        let mut previous_s = 0.0;
        for (index, &time_s) in times_s.iter().enumerate() {
            let ok = if index == 0 { time_s == 0.0 } else { time_s.is_finite() && time_s > previous_s };
            if !ok {
                return Err(SeriesWindError::NotIncreasing { index, time_s, previous_s });
            }
            previous_s = time_s;
        }
        let source = environments[0].density_source();
        if let Some(index) = environments.iter().position(|e| e.density_source() != source) {
            return Err(SeriesWindError::MixedDensity { index });
        }
        let profiles = environments.iter().map(ProfileWind::new).collect();
        Ok(Self { environments, profiles, times_s })
    }

    /// The profile of the start.
    pub fn first(&self) -> &'a Environment<'a> {
        &self.environments[0]
    }

    /// Number of profiles.
    pub fn len(&self) -> usize {
        self.environments.len()
    }

    /// Whether it holds no profile (never: [`SeriesWind::new`] refuses that).
    pub fn is_empty(&self) -> bool {
        self.environments.is_empty()
    }

    /// The profile at or before `time_s` and the fraction of the way to the next one (0 when held).
    fn bracket(&self, time_s: f64) -> (usize, f64) {
        let k = self.times_s.partition_point(|&t| t <= time_s).saturating_sub(1);
        if k + 1 >= self.times_s.len() || time_s <= 0.0 {
            return (k, 0.0);
        }
        (k, (time_s - self.times_s[k]) / (self.times_s[k + 1] - self.times_s[k]))
    }

    fn lerp(a: f64, b: f64, f: f64) -> f64 {
        a + (b - a) * f
    }
}

impl WindField for SeriesWind<'_> {
    fn wind_m_s(&self, altitude_m: f64, time_s: f64) -> Vector3<f64> {
        let (k, f) = self.bracket(time_s);
        let a = self.profiles[k].wind_m_s(altitude_m, 0.0);
        match self.profiles.get(k + 1) {
            Some(next) if f > 0.0 => a + (next.wind_m_s(altitude_m, 0.0) - a) * f,
            _ => a,
        }
    }
    /// The air at the first profile's valid time.
    fn air(&self, altitude_m: f64) -> AirState {
        self.environments[0].air(altitude_m)
    }
    fn air_density_kg_m3(&self, altitude_m: f64) -> f64 {
        self.profiles[0].air_density_kg_m3(altitude_m)
    }
    /// ∂w/∂t: the change between the two profiles over their interval (0 when held).
    fn wind_acceleration_m_s2(&self, altitude_m: f64, time_s: f64) -> Vector3<f64> {
        let k = self.times_s.partition_point(|&t| t <= time_s).saturating_sub(1);
        match self.profiles.get(k + 1) {
            Some(next) if time_s >= 0.0 => {
                let span = self.times_s[k + 1] - self.times_s[k];
                (next.wind_m_s(altitude_m, 0.0) - self.profiles[k].wind_m_s(altitude_m, 0.0)) / span
            }
            _ => Vector3::zeros(),
        }
    }
    fn air_at(&self, altitude_m: f64, time_s: f64) -> AirState {
        let (k, f) = self.bracket(time_s);
        let a = self.environments[k].air(altitude_m);
        let Some(next) = self.environments.get(k + 1).filter(|_| f > 0.0) else { return a };
        if self.environments[k].density_source() == DensitySource::Standard {
            // The standard atmosphere does not change with the profiles.
            return a;
        }
        let b = next.air(altitude_m);
        let temperature_k = Self::lerp(a.temperature_k, b.temperature_k, f);
        let pressure_pa = Self::lerp(a.pressure_pa, b.pressure_pa, f);
        AirState {
            density_kg_m3: pressure_pa / (crate::physics::atmosphere::DRY_AIR_GAS_CONSTANT_J_KG_K * temperature_k),
            temperature_k,
            pressure_pa,
        }
    }
    fn air_density_at_kg_m3(&self, altitude_m: f64, time_s: f64) -> f64 {
        let (k, f) = self.bracket(time_s);
        match self.environments[k].density_source() {
            DensitySource::Standard => self.profiles[k].air_density_kg_m3(altitude_m),
            DensitySource::Profile if f == 0.0 => self.environments[k].air_density_kg_m3(altitude_m),
            DensitySource::Profile => self.air_at(altitude_m, time_s).density_kg_m3,
        }
    }
}

/// The wind of `before` until `start_s`, then a smooth change (½·(1 − cos(π·τ/ramp))) to the wind
/// of `after` over `ramp_s` (a step when `ramp_s` is 0).
#[derive(Debug, Clone, Copy)]
pub struct ProfileChange<'a> {
    /// The first profile (and the atmosphere throughout).
    pub before: &'a Environment<'a>,
    /// The profile after the change.
    pub after: &'a Environment<'a>,
    /// When the change begins, s.
    pub start_s: f64,
    /// How long it takes, s.
    pub ramp_s: f64,
}

impl ProfileChange<'_> {
    /// Fraction of the change done at `time_s`, 0 to 1.
    pub fn fraction(&self, time_s: f64) -> f64 {
        let tau = time_s - self.start_s;
        if tau <= 0.0 {
            0.0
        } else if tau >= self.ramp_s {
            1.0
        } else {
            0.5 * (1.0 - (std::f64::consts::PI * tau / self.ramp_s).cos())
        }
    }
}

impl WindField for ProfileChange<'_> {
    fn wind_m_s(&self, altitude_m: f64, time_s: f64) -> Vector3<f64> {
        let f = self.fraction(time_s);
        let before = self.before.wind_m_s(altitude_m);
        if f == 0.0 {
            return before;
        }
        before + (self.after.wind_m_s(altitude_m) - before) * f
    }
    fn air(&self, altitude_m: f64) -> AirState {
        self.before.air(altitude_m)
    }
    fn air_density_kg_m3(&self, altitude_m: f64) -> f64 {
        self.before.air_density_kg_m3(altitude_m)
    }
}

/// One fluid of uniform density, temperature and pressure at every altitude, in a uniform
/// horizontal current that changes from `before_m_s` to `after_m_s` at `start_s` over `ramp_s`
/// (the half-cosine of [`ProfileChange`]; a step when `ramp_s` is 0). With `fluid_inertia` off,
/// ∂w/∂t is reported as zero: the balloons then feel no Froude–Krylov force from the change, as
/// MoorDyn's point bodies do not (the cross-check's configuration).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct UniformFlow {
    /// The fluid everywhere.
    pub air: AirState,
    /// Current before the change, m/s, ENU.
    pub before_m_s: Vector3<f64>,
    /// Current after the change, m/s, ENU.
    pub after_m_s: Vector3<f64>,
    /// When the change begins, s.
    pub start_s: f64,
    /// How long it takes, s.
    pub ramp_s: f64,
    /// Whether ∂w/∂t is reported (central difference) or zero.
    pub fluid_inertia: bool,
}

impl UniformFlow {
    fn fraction(&self, time_s: f64) -> f64 {
        let tau = time_s - self.start_s;
        if tau < 0.0 {
            0.0
        } else if tau >= self.ramp_s {
            1.0
        } else {
            0.5 * (1.0 - (std::f64::consts::PI * tau / self.ramp_s).cos())
        }
    }
}

impl WindField for UniformFlow {
    fn wind_m_s(&self, _altitude_m: f64, time_s: f64) -> Vector3<f64> {
        self.before_m_s + (self.after_m_s - self.before_m_s) * self.fraction(time_s)
    }
    fn air(&self, _altitude_m: f64) -> AirState {
        self.air
    }
    fn air_density_kg_m3(&self, _altitude_m: f64) -> f64 {
        self.air.density_kg_m3
    }
    fn wind_acceleration_m_s2(&self, altitude_m: f64, time_s: f64) -> Vector3<f64> {
        if !self.fluid_inertia {
            return Vector3::zeros();
        }
        let h = WIND_DERIVATIVE_STEP_S;
        (self.wind_m_s(altitude_m, time_s + h) - self.wind_m_s(altitude_m, time_s - h)) / (2.0 * h)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::physics::wind::WindProfile;
    use approx::assert_relative_eq;

    #[test]
    fn a_change_blends_the_two_profiles_smoothly() {
        let a = WindProfile::new(vec![0.0, 31_000.0], vec![10.0; 2], vec![0.0; 2]).unwrap();
        let b = WindProfile::new(vec![0.0, 31_000.0], vec![20.0; 2], vec![0.0; 2]).unwrap();
        let (ea, eb) = (Environment::standard(&a), Environment::standard(&b));
        let change = ProfileChange { before: &ea, after: &eb, start_s: 10.0, ramp_s: 20.0 };
        assert_eq!(change.wind_m_s(5_000.0, 0.0).x, 10.0);
        assert_relative_eq!(change.wind_m_s(5_000.0, 20.0).x, 15.0, max_relative = 1e-12);
        assert_eq!(change.wind_m_s(5_000.0, 40.0).x, 20.0);
        // Peak ∂w/∂t of the cosine ramp: Δw·π/(2·ramp).
        let peak = change.wind_acceleration_m_s2(5_000.0, 20.0).x;
        assert_relative_eq!(peak, 10.0 * std::f64::consts::PI / 40.0, max_relative = 1e-4);
    }

    #[test]
    fn a_profile_wind_gives_the_profile_and_its_density() {
        // Every 7 m from below the lowest sample to above the highest: the wind to the bit, the
        // density to 1e-14 relative (the layers' polynomials against their formulas).
        let altitudes = vec![1_440.0, 1_500.0, 3_000.0, 10_999.0, 11_000.0, 12_000.0, 19_999.5, 20_000.0, 31_000.0];
        let u = vec![3.0, 5.0, 17.0, 49.0, 49.5, 55.0, 7.0, -5.0, -19.0];
        let v = vec![0.0, 1.0, -2.0, 0.5, 0.0, 3.0, -1.0, 2.0, 0.0];
        let profile = WindProfile::new(altitudes, u, v).unwrap();
        let environment = Environment::standard(&profile);
        let steady = SteadyWind { environment: &environment };
        let fast = ProfileWind::new(&environment);
        let mut z = 1_000.0;
        while z < 32_500.0 {
            assert_eq!(fast.wind_m_s(z, 0.0), steady.wind_m_s(z, 0.0), "{z} m");
            assert_relative_eq!(fast.air_density_kg_m3(z), steady.air_density_kg_m3(z), max_relative = 1e-14);
            z += 7.0;
        }
        for z in [11_000.0, 20_000.0, 1_440.0, 31_000.0] {
            assert_eq!(fast.wind_m_s(z, 0.0), steady.wind_m_s(z, 0.0), "{z} m");
            assert_relative_eq!(fast.air_density_kg_m3(z), steady.air_density_kg_m3(z), max_relative = 1e-14);
        }
    }

    #[test]
    fn a_series_interpolates_in_time_and_holds_its_last_profile() {
        let a = WindProfile::new(vec![0.0, 31_000.0], vec![10.0; 2], vec![0.0; 2]).unwrap();
        let b = WindProfile::new(vec![0.0, 31_000.0], vec![20.0; 2], vec![-6.0; 2]).unwrap();
        let envs = [Environment::standard(&a), Environment::standard(&b)];
        let series = SeriesWind::new(&envs, vec![0.0, 21_600.0]).unwrap();
        assert_eq!(series.wind_m_s(5_000.0, 0.0).x, 10.0);
        assert_relative_eq!(series.wind_m_s(5_000.0, 5_400.0).x, 12.5, max_relative = 1e-12);
        assert_relative_eq!(series.wind_m_s(5_000.0, 5_400.0).y, -1.5, max_relative = 1e-12);
        assert_eq!(series.wind_m_s(5_000.0, 30_000.0).x, 20.0);
        assert_relative_eq!(series.wind_acceleration_m_s2(100.0, 100.0).x, 10.0 / 21_600.0, max_relative = 1e-12);
        assert_eq!(series.wind_acceleration_m_s2(100.0, 30_000.0), Vector3::zeros());
        // The standard atmosphere stays the standard atmosphere.
        assert_eq!(series.air_at(9_000.0, 5_000.0), Environment::standard(&a).air(9_000.0));
        let fast = ProfileWind::new(&envs[0]);
        assert_eq!(series.air_density_at_kg_m3(9_000.0, 5_000.0), fast.air_density_kg_m3(9_000.0));
        // Profiles that carry T and p: both linear in time, the density from them.
        let warm = a.clone().with_thermo(vec![300.0, 220.0], vec![100_000.0, 1_000.0]).unwrap();
        let cold = b.clone().with_thermo(vec![280.0, 200.0], vec![90_000.0, 900.0]).unwrap();
        let source = crate::physics::environment::DensitySource::Profile;
        let envs = [Environment::new(&warm, source).unwrap(), Environment::new(&cold, source).unwrap()];
        let series = SeriesWind::new(&envs, vec![0.0, 3_600.0]).unwrap();
        let (start, half, end) = (series.air_at(0.0, 0.0), series.air_at(0.0, 1_800.0), series.air_at(0.0, 9e9));
        assert_eq!((start.temperature_k, end.temperature_k), (300.0, 280.0));
        assert_relative_eq!(half.temperature_k, 290.0, max_relative = 1e-12);
        assert_relative_eq!(half.pressure_pa, 95_000.0, max_relative = 1e-12);
        assert_relative_eq!(half.density_kg_m3, 95_000.0 / (287.05 * 290.0), max_relative = 1e-12);
        assert_eq!(series.air_density_at_kg_m3(0.0, 1_800.0), half.density_kg_m3);
        let one = [Environment::standard(&a)];
        assert!(SeriesWind::new(&one, vec![5.0]).is_err());
    }

    #[test]
    fn a_uniform_flow_steps_everywhere_at_once_and_can_hide_its_acceleration() {
        let air = AirState { density_kg_m3: 1.225, temperature_k: 288.15, pressure_pa: 101_325.0 };
        let step = UniformFlow {
            air,
            before_m_s: Vector3::zeros(),
            after_m_s: Vector3::new(10.0, 0.0, 0.0),
            start_s: 0.0,
            ramp_s: 0.0,
            fluid_inertia: false,
        };
        assert_eq!(step.wind_m_s(0.0, -0.01).x, 0.0);
        assert_eq!(step.wind_m_s(5_000.0, 0.0).x, 10.0);
        assert_eq!(step.air_density_kg_m3(30_000.0), 1.225);
        assert_eq!(step.wind_acceleration_m_s2(100.0, 0.0), Vector3::zeros());
        let ramp = UniformFlow { ramp_s: 20.0, fluid_inertia: true, ..step };
        assert_relative_eq!(ramp.wind_m_s(0.0, 10.0).x, 5.0, max_relative = 1e-12);
        let peak = ramp.wind_acceleration_m_s2(0.0, 10.0).x;
        assert_relative_eq!(peak, 10.0 * std::f64::consts::PI / 40.0, max_relative = 1e-4);
    }
}
