//! The air the system flies in: one wind profile plus the source of air density.
//!
//! docs/model.md §2: density comes from the paper's standard-atmosphere form unless the user asks for
//! the profile's own temperature and pressure (ρ = p/(R_d·T)); that choice is explicit, never
//! silent. Between a profile's samples temperature is interpolated linearly and pressure
//! log-linearly (exact for an isothermal layer); below the lowest sample the temperature is held
//! and the pressure continues the lowest layer's exponential.

use super::atmosphere::{self, AirState, LayerDensity, DRY_AIR_GAS_CONSTANT_J_KG_K};
use super::wind::WindProfile;
use crate::numerics::mul_add;
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};
use thiserror::Error;

/// Where the air density, temperature and pressure come from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DensitySource {
    /// The paper's density form with US-1976 temperature and pressure (default).
    #[default]
    Standard,
    /// The wind profile's own temperature and pressure: ρ = p/(R_d·T).
    Profile,
}

/// Why an environment cannot be built.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum EnvironmentError {
    /// Profile density was asked for but the profile has no temperature and pressure.
    #[error("density from the profile was requested, but the wind profile carries no temperature and pressure")]
    NoProfileThermo,
}

/// An altitude range over which wind and density are smooth (no sample or seam inside): the
/// wind profile's piece and the density layer. Integrator steps evaluate one piece's formulas,
/// extended beyond its ends, and land on its ends.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Piece {
    /// Piece of the wind profile: the number of samples at or below the altitude.
    pub wind: usize,
    /// Layer of the paper's density form (0 when density comes from the profile).
    pub density_layer: usize,
}

/// The formulas of one [`Piece`] with their coefficients worked out once, for the right-hand
/// side of the tether integration: wind u, v = u_b + (h − h_b)·du/dh, and density from a
/// [`LayerDensity`] polynomial over the piece (standard air) or ρ = p/(R_d·T) with
/// p = p_i·exp(f·ln(p_{i+1}/p_i)) (profile air, one `exp` instead of a `powf`). Same values as
/// [`Environment::wind_and_density_in`] to within rounding.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PieceLaw {
    piece: Piece,
    wind_base_m: f64,
    wind_base_m_s: [f64; 2],
    wind_slope_per_s: [f64; 2],
    density: DensityLaw,
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum DensityLaw {
    Standard(LayerDensity),
    Profile(ProfileDensity),
}

/// ρ = p/(R_d·T) over one interval of a profile's temperature and pressure.
#[derive(Debug, Clone, Copy, PartialEq)]
struct ProfileDensity {
    base_m: f64,
    per_m: f64,
    /// Below/above these the temperature is held (the profile's ends).
    first_m: f64,
    last_m: f64,
    temperature_k: [f64; 2],
    held_k: [f64; 2],
    base_pa: f64,
    log_ratio: f64,
}

impl ProfileDensity {
    /// Out of line: its `exp` dwarfs a call, and every stage of a step inlines the right-hand
    /// side, whose code stays small without it.
    #[inline(never)]
    fn density_kg_m3(&self, altitude_m: f64) -> f64 {
        let fraction = (altitude_m - self.base_m) * self.per_m;
        let t = if altitude_m <= self.first_m {
            self.held_k[0]
        } else if altitude_m >= self.last_m {
            self.held_k[1]
        } else {
            self.temperature_k[0] + fraction * (self.temperature_k[1] - self.temperature_k[0])
        };
        self.base_pa * (fraction * self.log_ratio).exp() / (DRY_AIR_GAS_CONSTANT_J_KG_K * t)
    }
}

impl PieceLaw {
    /// The piece these formulas belong to.
    pub fn piece(&self) -> Piece {
        self.piece
    }

    /// Wind velocity (ENU, m/s) at `altitude_m` and its derivative in altitude (1/s), extended
    /// beyond the piece.
    pub fn wind_and_slope(&self, altitude_m: f64) -> (Vector3<f64>, Vector3<f64>) {
        let dh = altitude_m - self.wind_base_m;
        let [u, v] = self.wind_base_m_s;
        let [du, dv] = self.wind_slope_per_s;
        (Vector3::new(u + dh * du, v + dh * dv, 0.0), Vector3::new(du, dv, 0.0))
    }

    /// Wind velocity (ENU, m/s) and air density (kg/m³) at `altitude_m`, extended beyond the piece.
    #[inline(always)]
    pub fn wind_and_density(&self, altitude_m: f64) -> (Vector3<f64>, f64) {
        self.wind_and_density_with::<false>(altitude_m)
    }

    /// [`wind_and_density`](Self::wind_and_density); `FUSED`: with fused multiply-adds (only in
    /// code compiled for a CPU with FMA, [`mul_add`]).
    #[inline(always)]
    pub(crate) fn wind_and_density_with<const FUSED: bool>(&self, altitude_m: f64) -> (Vector3<f64>, f64) {
        let dh = altitude_m - self.wind_base_m;
        let wind = Vector3::new(
            mul_add::<FUSED>(dh, self.wind_slope_per_s[0], self.wind_base_m_s[0]),
            mul_add::<FUSED>(dh, self.wind_slope_per_s[1], self.wind_base_m_s[1]),
            0.0,
        );
        let density = match &self.density {
            DensityLaw::Standard(layer) => layer.density_with::<FUSED>(altitude_m),
            DensityLaw::Profile(profile) => profile.density_kg_m3(altitude_m),
        };
        (wind, density)
    }
}

/// Wind and air at every altitude.
#[derive(Debug, Clone, Copy)]
pub struct Environment<'a> {
    wind: &'a WindProfile,
    density: DensitySource,
}

impl<'a> Environment<'a> {
    /// The wind profile in the standard atmosphere.
    pub fn standard(wind: &'a WindProfile) -> Self {
        Self { wind, density: DensitySource::Standard }
    }

    /// The wind profile with density from `source`.
    pub fn new(wind: &'a WindProfile, source: DensitySource) -> Result<Self, EnvironmentError> {
        if source == DensitySource::Profile && wind.thermo().is_none() {
            return Err(EnvironmentError::NoProfileThermo);
        }
        Ok(Self { wind, density: source })
    }

    /// The wind profile.
    pub fn wind(&self) -> &'a WindProfile {
        self.wind
    }

    /// The density source in use.
    pub fn density_source(&self) -> DensitySource {
        self.density
    }

    /// Wind velocity in ENU, m/s.
    #[inline]
    pub fn wind_m_s(&self, altitude_m: f64) -> Vector3<f64> {
        self.wind.wind_m_s(altitude_m)
    }

    /// Air density, kg/m³.
    #[inline]
    pub fn air_density_kg_m3(&self, altitude_m: f64) -> f64 {
        match self.density {
            DensitySource::Standard => atmosphere::paper_density_kg_m3(altitude_m),
            DensitySource::Profile => self.profile_air(altitude_m).density_kg_m3,
        }
    }

    /// Air density, temperature and pressure.
    pub fn air(&self, altitude_m: f64) -> AirState {
        match self.density {
            DensitySource::Standard => atmosphere::standard_air(altitude_m),
            DensitySource::Profile => self.profile_air(altitude_m),
        }
    }

    /// The smooth piece of wind and density holding `altitude_m` (see [`Piece`]).
    pub fn piece_at(&self, altitude_m: f64) -> Piece {
        let density_layer = match self.density {
            DensitySource::Standard => atmosphere::paper_density_layer(altitude_m),
            DensitySource::Profile => 0,
        };
        Piece { wind: self.wind.piece_at(altitude_m), density_layer }
    }

    /// Wind velocity (ENU, m/s) and air density (kg/m³) of `piece` at `altitude_m`, extended
    /// smoothly beyond the piece: the right-hand side of one integrator step.
    #[inline]
    pub fn wind_and_density_in(&self, piece: Piece, altitude_m: f64) -> (Vector3<f64>, f64) {
        let density = match self.density {
            DensitySource::Standard => atmosphere::paper_density_in_layer_kg_m3(piece.density_layer, altitude_m),
            DensitySource::Profile => {
                let n = self.wind.altitudes_m().len();
                self.profile_air_at(altitude_m, piece.wind.clamp(1, n - 1) - 1).density_kg_m3
            }
        };
        (self.wind.wind_in_piece(piece.wind, altitude_m), density)
    }

    /// The formulas of `piece` with their coefficients, the density polynomial built over the
    /// altitudes a downward integration entering the piece at `reference_m` evaluates
    /// (from there to a little below the piece's bottom, expanded about the middle).
    pub fn piece_law(&self, piece: Piece, reference_m: f64) -> PieceLaw {
        let h = self.wind.altitudes_m();
        let (u, v) = (self.wind.u_m_s(), self.wind.v_m_s());
        let n = h.len();
        let (wind_base_m, wind_base_m_s, wind_slope_per_s) = match piece.wind {
            0 => (h[0], [u[0], v[0]], [0.0, 0.0]),
            p if p >= n => (h[n - 1], [u[n - 1], v[n - 1]], [0.0, 0.0]),
            p => {
                let i = p - 1;
                let dh = h[i + 1] - h[i];
                (h[i], [u[i], v[i]], [(u[i + 1] - u[i]) / dh, (v[i + 1] - v[i]) / dh])
            }
        };
        let density = match (self.density, self.wind.thermo()) {
            (DensitySource::Profile, Some(thermo)) => {
                let i = piece.wind.clamp(1, n - 1) - 1;
                let (t, p) = (&thermo.temperature_k, &thermo.pressure_pa);
                DensityLaw::Profile(ProfileDensity {
                    base_m: h[i],
                    per_m: 1.0 / (h[i + 1] - h[i]),
                    first_m: h[0],
                    last_m: h[n - 1],
                    temperature_k: [t[i], t[i + 1]],
                    held_k: [t[0], t[n - 1]],
                    base_pa: p[i],
                    log_ratio: (p[i + 1] / p[i]).ln(),
                })
            }
            _ => {
                let (low_m, high_m) = self.density_range_m(piece, reference_m);
                DensityLaw::Standard(LayerDensity::over(piece.density_layer, low_m, high_m))
            }
        };
        PieceLaw { piece, wind_base_m, wind_base_m_s, wind_slope_per_s, density }
    }

    /// The altitudes the steps of `piece` entered at `reference_m` evaluate, m: from its bottom
    /// (the wind sample or density seam below; unbounded below the lowest sample), less a
    /// margin of a tenth of its depth and 10 m for the step that overshoots it (KINK_AIM_FACTOR
    /// of the march: 2 % of the last step), up to 1 m above `reference_m`.
    fn density_range_m(&self, piece: Piece, reference_m: f64) -> (f64, f64) {
        let h = self.wind.altitudes_m();
        let wind_bottom_m = if piece.wind >= 1 { h[(piece.wind - 1).min(h.len() - 1)] } else { f64::NEG_INFINITY };
        let layer_bottom_m = match piece.density_layer {
            0 => f64::NEG_INFINITY,
            layer => atmosphere::DENSITY_BREAKPOINTS_M[(layer - 1).min(atmosphere::DENSITY_BREAKPOINTS_M.len() - 1)],
        };
        let bottom_m = wind_bottom_m.max(layer_bottom_m);
        let depth_m = (reference_m - bottom_m).max(0.0);
        (bottom_m - (0.1 * depth_m + 10.0), reference_m + 1.0)
    }

    fn profile_air(&self, altitude_m: f64) -> AirState {
        self.profile_air_at(altitude_m, self.wind.locate(altitude_m).0)
    }

    fn profile_air_at(&self, altitude_m: f64, i: usize) -> AirState {
        let Some(thermo) = self.wind.thermo() else {
            // Unreachable by construction; fall back to the standard atmosphere, never panic.
            return atmosphere::standard_air(altitude_m);
        };
        let h = self.wind.altitudes_m();
        let (t, p) = (&thermo.temperature_k, &thermo.pressure_pa);
        let layer_fraction = (altitude_m - h[i]) / (h[i + 1] - h[i]);
        let temperature_k = if altitude_m <= h[0] {
            t[0]
        } else if altitude_m >= h[h.len() - 1] {
            t[t.len() - 1]
        } else {
            t[i] + layer_fraction * (t[i + 1] - t[i])
        };
        let pressure_pa = p[i] * (p[i + 1] / p[i]).powf(layer_fraction);
        AirState {
            density_kg_m3: pressure_pa / (DRY_AIR_GAS_CONSTANT_J_KG_K * temperature_k),
            temperature_k,
            pressure_pa,
        }
    }

    /// The altitudes of [`breakpoints_m`](Self::breakpoints_m) as two ascending slices, the wind
    /// samples and the density seams (empty for a profile's density), borrowed: what the tether
    /// march searches, without building the merged list on every solve.
    pub fn breakpoint_sets_m(&self) -> [&'a [f64]; 2] {
        let seams: &'static [f64] =
            if self.density == DensitySource::Standard { &atmosphere::DENSITY_BREAKPOINTS_M } else { &[] };
        [self.wind.altitudes_m(), seams]
    }

    /// Altitudes where wind or density change slope or jump, m, descending. The tether
    /// integration lands a step on each so that no step straddles a kink.
    pub fn breakpoints_m(&self) -> Vec<f64> {
        let mut points: Vec<f64> = self.wind.altitudes_m().to_vec();
        if self.density == DensitySource::Standard {
            points.extend_from_slice(&atmosphere::DENSITY_BREAKPOINTS_M);
        }
        points.sort_by(|a, b| b.total_cmp(a));
        points.dedup();
        points
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn profile_density_is_ideal_gas_and_log_linear() {
        let p = WindProfile::new(vec![1000.0, 2000.0], vec![0.0; 2], vec![0.0; 2])
            .unwrap()
            .with_thermo(vec![280.0, 280.0], vec![90_000.0, 80_000.0])
            .unwrap();
        let env = Environment::new(&p, DensitySource::Profile).unwrap();
        let mid = env.air(1500.0);
        assert_relative_eq!(mid.pressure_pa, (90_000.0f64 * 80_000.0).sqrt(), max_relative = 1e-12);
        assert_relative_eq!(mid.density_kg_m3, mid.pressure_pa / (287.05 * 280.0), max_relative = 1e-12);
        // Below the profile the lowest layer's exponential continues.
        assert_relative_eq!(env.air(0.0).pressure_pa, 90_000.0 * (9.0f64 / 8.0), max_relative = 1e-12);
    }

    #[test]
    fn piece_laws_equal_the_piecewise_formulas() {
        let p = WindProfile::new(
            vec![500.0, 9_000.0, 15_000.0, 26_000.0],
            vec![3.0, 40.0, -5.0, 12.0],
            vec![-1.0, 20.0, 7.0, -9.0],
        )
        .unwrap()
        .with_thermo(vec![290.0, 230.0, 215.0, 225.0], vec![95_000.0, 31_000.0, 12_000.0, 2_100.0])
        .unwrap();
        for source in [DensitySource::Standard, DensitySource::Profile] {
            let env = Environment::new(&p, source).unwrap();
            for top in [30_000.0, 26_000.0, 21_000.0, 15_000.0, 10_500.0, 9_000.0, 4_000.0, 500.0, 100.0] {
                let piece = env.piece_at(top);
                let law = env.piece_law(piece, top);
                assert_eq!(law.piece(), piece);
                // Inside the piece and a little beyond its ends, as an overshooting step sees it.
                for dh in [0.0, -1.0, -350.0, -3_000.0, 200.0] {
                    let h = top + dh;
                    let (wind, rho) = law.wind_and_density(h);
                    let (wind0, rho0) = env.wind_and_density_in(piece, h);
                    assert!((wind - wind0).norm() <= 1e-12 * (1.0 + wind0.norm()), "{source:?} {h} m");
                    assert_relative_eq!(rho, rho0, max_relative = 1e-14);
                }
            }
        }
    }

    #[test]
    fn density_polynomial_covers_each_piece_with_its_overshoot() {
        // The altitudes of the envelope of docs/model.md §9: every piece entered at its top gets
        // a polynomial from 1 m above it to 10 % + 10 m below its bottom (the march overshoots a
        // bottom by ≲ 2.5 % of the piece), so no step of T1 evaluates the formula itself.
        let h = vec![
            1440.0, 3000.0, 5000.0, 8000.0, 10_000.0, 12_000.0, 13_000.0, 15_000.0, 17_000.0, 18_000.0, 19_000.0,
            19_500.0, 20_000.0, 21_000.0, 23_000.0, 26_000.0, 30_000.0, 32_000.0,
        ];
        let n = h.len();
        let p = WindProfile::new(h.clone(), vec![5.0; n], vec![0.0; n]).unwrap();
        let env = Environment::standard(&p);
        let mut tops: Vec<f64> = h[1..].to_vec();
        tops.extend_from_slice(&atmosphere::DENSITY_BREAKPOINTS_M);
        for top in tops {
            let top_m = top - 1e-6;
            let piece = env.piece_at(top_m);
            let bottom_m = h.iter().chain(&atmosphere::DENSITY_BREAKPOINTS_M).fold(f64::NEG_INFINITY, |b, &x| {
                if x < top_m {
                    b.max(x)
                } else {
                    b
                }
            });
            let DensityLaw::Standard(local) = env.piece_law(piece, top_m).density else {
                panic!("standard air");
            };
            let (low_m, high_m) = local.range_m().expect("a polynomial");
            assert_relative_eq!(high_m, top_m + 1.0, max_relative = 1e-12);
            assert_relative_eq!(low_m, bottom_m - (0.1 * (top_m - bottom_m) + 10.0), max_relative = 1e-12);
        }
    }

    #[test]
    fn profile_density_requires_thermo() {
        let p = WindProfile::new(vec![0.0, 1.0], vec![0.0; 2], vec![0.0; 2]).unwrap();
        assert_eq!(Environment::new(&p, DensitySource::Profile).unwrap_err(), EnvironmentError::NoProfileThermo);
    }

    #[test]
    fn breakpoints_descend_and_include_density_steps() {
        let p = WindProfile::new(vec![0.0, 20_000.0, 40_000.0], vec![0.0; 3], vec![0.0; 3]).unwrap();
        let points = Environment::standard(&p).breakpoints_m();
        assert_eq!(points, vec![40_000.0, 32_000.0, 20_000.0, 11_000.0, 0.0]);
    }
}
