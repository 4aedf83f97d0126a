//! The wind and air in time, as the dynamic model sees them: a steady profile, or a change from
//! one profile to another.
//!
//! The wind still depends on altitude only at each instant (docs/model.md §1: u and v interpolated
//! linearly in altitude); the air's density, temperature and pressure come from the first profile's
//! [`Environment`] (a change of profile changes the wind, not the atmosphere). The wind's time
//! derivative ∂w/∂t, which the balloons' fluid inertia needs, is a central difference over
//! ±[`WIND_DERIVATIVE_STEP_S`] unless a field knows it exactly.

use crate::physics::atmosphere::AirState;
use crate::physics::environment::Environment;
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
}
