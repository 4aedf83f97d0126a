//! The wind and air in time, as the dynamic model sees them: a steady profile, or a change from
//! one profile to another.
//!
//! The wind still depends on altitude only at each instant (docs/model.md §1: u and v interpolated
//! linearly in altitude); the air's density, temperature and pressure come from the first profile's
//! [`Environment`] (a change of profile changes the wind, not the atmosphere). The wind's time
//! derivative ∂w/∂t, which the balloons' fluid inertia needs, is a central difference over
//! ±[`WIND_DERIVATIVE_STEP_S`] unless a field knows it exactly. [`UniformFlow`] is one fluid of
//! uniform density in a uniform current that steps or ramps: the configuration of the MoorDyn
//! cross-check (tools/moordyn_crosscheck.py), which a profile of the atmosphere cannot be.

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
