//! The balloons as point bodies: buoyancy, weight, aerodynamic drag and lift on the relative wind,
//! and the inertia of the displaced air.
//!
//! The force is Eq. 1 of the paper (`Balloon::load`) with the wind replaced by the wind relative
//! to the balloon, w − v, plus the fluid-inertia force of an accelerating wind:
//! (m + m_a)·a = F(w − v) + (1 + C_a)·ρ·V·∂w/∂t, with m = envelope + payload + helium and
//! m_a = C_a·ρ·V the added mass of the displaced air (C_a = 0.5, a sphere's value; the paper's
//! oblate balloon of height 0.6·D moving sideways has a smaller one, moving vertically a larger).
//! The (1 + C_a)·ρ·V·∂w/∂t term is the pressure gradient that accelerates the air (Froude–Krylov)
//! plus the added-mass part: without it a balloon would lag behind a gust that carries the air
//! around it. The gas volume follows the gas state of docs/model.md §3 (slack below its fill altitude),
//! so m_a changes with altitude; its rate of change is neglected (quasi-steady added mass).

use crate::physics::atmosphere::AirState;
use crate::physics::balloon::Balloon;
use nalgebra::{Matrix3, Vector3};

/// Added-mass coefficient of a sphere, dimensionless.
pub const SPHERE_ADDED_MASS_COEFFICIENT: f64 = 0.5;

/// A balloon as a point body.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BalloonBody {
    /// The balloon (volume, masses, helium, C_bd, C_bl).
    pub balloon: Balloon,
    /// Added-mass coefficient C_a, dimensionless (default 0.5).
    pub added_mass_coefficient: f64,
}

impl BalloonBody {
    /// The balloon with the sphere's added-mass coefficient.
    pub fn new(balloon: Balloon) -> Self {
        Self { balloon, added_mass_coefficient: SPHERE_ADDED_MASS_COEFFICIENT }
    }

    /// Mass that the net force accelerates, kg: envelope, payload, helium and C_a·ρ·V.
    pub fn inertial_mass_kg(&self, air: &AirState) -> f64 {
        let b = &self.balloon;
        b.structural_mass_kg()
            + b.helium_mass_kg
            + self.added_mass_coefficient * air.density_kg_m3 * b.gas_volume_m3(air)
    }

    /// Force on the body, N, ENU, in air `air` and wind `wind_m_s` that changes at
    /// `wind_acceleration_m_s2`, for a body moving at `velocity_m_s`.
    pub fn force_n(
        &self,
        air: &AirState,
        wind_m_s: &Vector3<f64>,
        wind_acceleration_m_s2: &Vector3<f64>,
        velocity_m_s: &Vector3<f64>,
    ) -> Vector3<f64> {
        let load = self.balloon.load(air, &(wind_m_s - velocity_m_s));
        let displaced_kg = air.density_kg_m3 * load.gas_volume_m3;
        load.force_n + wind_acceleration_m_s2 * ((1.0 + self.added_mass_coefficient) * displaced_kg)
    }

    /// ∂F/∂v, N·s/m: the derivative of [`BalloonBody::force_n`] in the body's velocity, from the
    /// drag ½·ρ·V^⅔·C_bd·|w_r|·w_r and the lift ½·ρ·V^⅔·C_bl·|w_r|²·k on the relative wind
    /// w_r = w − v (what the implicit step treats implicitly).
    pub fn velocity_derivative_n_s_m(
        &self,
        air: &AirState,
        wind_m_s: &Vector3<f64>,
        velocity_m_s: &Vector3<f64>,
    ) -> Matrix3<f64> {
        let b = &self.balloon;
        let relative = wind_m_s - velocity_m_s;
        let speed = relative.norm();
        if speed == 0.0 {
            return Matrix3::zeros();
        }
        let a = 0.5 * air.density_kg_m3 * b.gas_volume_m3(air).powf(2.0 / 3.0);
        let drag = (Matrix3::identity() * speed + relative * relative.transpose() / speed) * (a * b.drag_coefficient);
        let lift = Vector3::z() * relative.transpose() * (2.0 * a * b.lift_coefficient);
        -(drag + lift)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::physics::atmosphere::standard_air;
    use approx::assert_relative_eq;

    fn top() -> BalloonBody {
        BalloonBody::new(crate::physics::balloon::tests::t1_top())
    }

    #[test]
    fn a_balloon_moving_with_the_wind_feels_only_its_static_lift() {
        let b = top();
        let air = standard_air(30_000.0);
        let wind = Vector3::new(-19.35, 3.0, 0.0);
        let f = b.force_n(&air, &wind, &Vector3::zeros(), &wind);
        let still = b.balloon.load(&air, &Vector3::zeros());
        assert!((f - still.force_n).norm() <= 1e-9 * still.force_n.norm());
        // At rest in the wind: the static force of Eq. 1.
        let at_rest = b.force_n(&air, &wind, &Vector3::zeros(), &Vector3::zeros());
        let expected = b.balloon.load(&air, &wind).force_n;
        assert!((at_rest - expected).norm() <= 1e-9 * expected.norm());
    }

    #[test]
    fn the_velocity_derivative_matches_a_difference_quotient() {
        let b = top();
        let air = standard_air(12_000.0);
        let (wind, v) = (Vector3::new(30.0, -4.0, 0.0), Vector3::new(3.0, 1.0, 5.0));
        let exact = b.velocity_derivative_n_s_m(&air, &wind, &v);
        for k in 0..3 {
            let h = 1e-5;
            let dv = Vector3::ith(k, h);
            let f = |v: Vector3<f64>| b.force_n(&air, &wind, &Vector3::zeros(), &v);
            let numeric = (f(v + dv) - f(v - dv)) / (2.0 * h);
            assert!((numeric - exact.column(k)).norm() <= 1e-6 * exact.norm(), "column {k}");
        }
    }

    #[test]
    fn a_free_balloon_follows_an_accelerating_wind() {
        // In a uniformly accelerating wind, with no net static lift and no relative wind, the body
        // accelerates at (1 + C_a)·ρV/(m + C_a·ρV)·a_w: with m = ρV (neutral) it follows the air.
        let b = top();
        let air = standard_air(30_000.0);
        let a_wind = Vector3::new(0.5, 0.0, 0.0);
        let force = b.force_n(&air, &Vector3::zeros(), &a_wind, &Vector3::zeros());
        let displaced = air.density_kg_m3 * b.balloon.volume_m3;
        assert_relative_eq!(force.x, 1.5 * displaced * 0.5, max_relative = 1e-12);
        assert_relative_eq!(
            b.inertial_mass_kg(&air) - b.balloon.structural_mass_kg() - b.balloon.helium_mass_kg,
            0.5 * displaced,
            max_relative = 1e-12
        );
    }
}
