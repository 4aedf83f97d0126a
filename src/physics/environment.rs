//! The air the system flies in: one wind profile plus the source of air density.
//!
//! MODEL.md §2: density comes from the paper's standard-atmosphere form unless the user asks for
//! the profile's own temperature and pressure (ρ = p/(R_d·T)); that choice is explicit, never
//! silent. Between a profile's samples temperature is interpolated linearly and pressure
//! log-linearly (exact for an isothermal layer); below the lowest sample the temperature is held
//! and the pressure continues the lowest layer's exponential.

use super::atmosphere::{self, AirState, DRY_AIR_GAS_CONSTANT_J_KG_K};
use super::wind::WindProfile;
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
