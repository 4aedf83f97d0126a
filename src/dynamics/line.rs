//! The tether as a chain of lumped masses: segment tension (axial elasticity, tension only, with
//! internal damping) and the distributed loads on a segment.
//!
//! A segment of unstretched length l between nodes r_a (above) and r_b (below) has stretched
//! length ℓ = |r_a − r_b|, unit tangent t = (r_a − r_b)/ℓ (up along the tether, as in docs/model.md §4),
//! strain ε = ℓ/l − 1 and strain rate ε̇ = t·(v_a − v_b)/l − (ℓ/l)·l̇/l: the second term is the
//! strain that a segment whose unstretched length grows with the payout (l̇ > 0, the segments
//! below the middle balloon) loses by growing; without it the damping would read the payout as
//! stretching (ζ·√(2·EA·λ)·(1 + ε)·l̇, 255 kgf on one segment paying out 5 m/s). Its tension is
//! T = max(0, EA·ε + BA·ε̇) when ε > 0 and 0 when slack (a cable does not push).
//! BA = ζ·l·√(2·EA·λ) makes the segment's own axial mode (its spring EA/l against half its mass
//! λ·l/2) damped at the ratio ζ; it damps the grid-scale axial ringing and leaves the slow modes of
//! the whole tether nearly undamped (their ratio is of order ζ·l/L).
//!
//! Loads per segment (split half to each end node): the weight λ·l·g and the normal drag of Eq. 7,
//! ½·C_n·ρ·d·|w_n|·w_n·l, with w_n the part normal to t of the wind *relative to the segment*,
//! w(z_mid) − (v_a + v_b)/2, at the segment's midpoint. Both are per unit *unstretched* length, as
//! in the elastic static solve (the diameter thins as the cable stretches, so the drag area per
//! unit of cable changes by less than ε/2, 0.5 % at most here).
//!
//! The tension T is the segment's own, the tension at its midpoint; the cable at its ends carries
//! half the segment's load more or less: T_upper = T·t − f/2 and T_lower = T·t + f/2 with f the
//! segment's load (the static tether's dT/ds = f/l over half a segment). Their magnitudes differ
//! from T by λ·g·l·t_z/2 (the normal drag changes |T| only to second order), so the tether's
//! largest tension, which the static solution has at a node (the top balloon, or just below the
//! middle balloon), is the largest of the end tensions, not of the segment tensions.

use crate::physics::atmosphere::STANDARD_GRAVITY_M_S2;
use crate::physics::tether::Tether;
use nalgebra::{Matrix3, Vector3};

/// The tether's properties in the dynamic model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LineProperties {
    /// The cable: diameter, λ, C_n, EA.
    pub tether: Tether,
    /// Internal damping ratio ζ of a segment's axial mode, dimensionless (default 0.5).
    pub damping_ratio: f64,
}

impl LineProperties {
    /// The cable with the default internal damping ratio 0.5.
    pub fn new(tether: Tether) -> Self {
        Self { tether, damping_ratio: 0.5 }
    }

    /// Axial wave speed √(EA/λ), m/s (7,870 m/s for the 12 mm DM20 estimate).
    pub fn axial_wave_speed_m_s(&self) -> f64 {
        (self.tether.axial_stiffness_n / self.tether.linear_density_kg_m).sqrt()
    }

    /// Internal damping BA, N·s, of a segment of unstretched length `length_m`.
    pub fn internal_damping_n_s(&self, length_m: f64) -> f64 {
        let t = &self.tether;
        self.damping_ratio * length_m * (2.0 * t.axial_stiffness_n * t.linear_density_kg_m).sqrt()
    }
}

/// The state of one segment at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SegmentState {
    /// Tension magnitude, N (0 when slack).
    pub tension_n: f64,
    /// Unit tangent, pointing from the lower node to the upper one.
    pub tangent: Vector3<f64>,
    /// Stretched length ℓ, m.
    pub stretched_length_m: f64,
    /// The segment's weight and normal drag f, N, ENU (zero until the loads are evaluated).
    pub load_n: Vector3<f64>,
}

impl SegmentState {
    /// The tension vector: the force of the tether above on the tether below, N, ENU.
    pub fn tension_vector_n(&self) -> Vector3<f64> {
        self.tangent * self.tension_n
    }

    /// The tension vector at the segment's upper end, T·t − f/2, N, ENU (zero when slack).
    pub fn upper_end_tension_n(&self) -> Vector3<f64> {
        if self.tension_n > 0.0 {
            self.tension_vector_n() - self.load_n * 0.5
        } else {
            Vector3::zeros()
        }
    }

    /// The tension vector at the segment's lower end, T·t + f/2, N, ENU (zero when slack).
    pub fn lower_end_tension_n(&self) -> Vector3<f64> {
        if self.tension_n > 0.0 {
            self.tension_vector_n() + self.load_n * 0.5
        } else {
            Vector3::zeros()
        }
    }

    /// The larger of the two end tensions' magnitudes, N, and whether it is the upper end's.
    #[inline]
    pub fn max_end_tension_n(&self) -> (f64, bool) {
        if self.tension_n <= 0.0 {
            return (0.0, true);
        }
        let (upper, lower) = (self.upper_end_tension_n().norm(), self.lower_end_tension_n().norm());
        if upper >= lower {
            (upper, true)
        } else {
            (lower, false)
        }
    }
}

/// The tension of a segment of unstretched length `length_m`, growing at `length_rate_m_s`
/// (m/s), between `above` and `below` (positions, m) moving at `velocity_above`,
/// `velocity_below` (m/s). `damping_n_s` is BA. The load is left zero.
#[inline]
#[allow(clippy::too_many_arguments)]
pub fn segment_state(
    properties: &LineProperties,
    length_m: f64,
    length_rate_m_s: f64,
    damping_n_s: f64,
    above: &Vector3<f64>,
    below: &Vector3<f64>,
    velocity_above: &Vector3<f64>,
    velocity_below: &Vector3<f64>,
) -> SegmentState {
    let chord = above - below;
    let stretched = chord.norm();
    let tangent = if stretched > 0.0 { chord / stretched } else { Vector3::z() };
    let strain = stretched / length_m - 1.0;
    let tension_n = if strain > 0.0 {
        let strain_rate =
            (tangent.dot(&(velocity_above - velocity_below)) - stretched * length_rate_m_s / length_m) / length_m;
        (properties.tether.axial_stiffness_n * strain + damping_n_s * strain_rate).max(0.0)
    } else {
        0.0
    };
    SegmentState { tension_n, tangent, stretched_length_m: stretched, load_n: Vector3::zeros() }
}

/// Weight and normal drag on a whole segment, N, ENU: λ·l·g downward plus Eq. 7 on the relative
/// wind `relative_wind_m_s` normal to `tangent`, in air of density `density_kg_m3`.
#[inline]
pub fn segment_load_n(
    tether: &Tether,
    length_m: f64,
    tangent: &Vector3<f64>,
    relative_wind_m_s: &Vector3<f64>,
    density_kg_m3: f64,
) -> Vector3<f64> {
    let (normal, k) = normal_wind_and_drag_factor(tether, length_m, tangent, relative_wind_m_s, density_kg_m3);
    let mut load = normal * (k * normal.norm());
    load.z -= tether.linear_density_kg_m * STANDARD_GRAVITY_M_S2 * length_m;
    load
}

/// The part of the relative wind normal to `tangent`, w_n, and k = ½·C_n·ρ·d·l: the drag of a
/// segment is k·|w_n|·w_n.
#[inline]
fn normal_wind_and_drag_factor(
    tether: &Tether,
    length_m: f64,
    tangent: &Vector3<f64>,
    relative_wind_m_s: &Vector3<f64>,
    density_kg_m3: f64,
) -> (Vector3<f64>, f64) {
    let normal = relative_wind_m_s - tangent * tangent.dot(relative_wind_m_s);
    (normal, 0.5 * tether.normal_drag_coefficient * density_kg_m3 * tether.diameter_m * length_m)
}

/// The derivative of [`segment_load_n`]'s drag in the relative wind, N·s/m:
/// k·(|w_n|·(I − t·tᵀ) + w_n·w_nᵀ/|w_n|), k = ½·C_n·ρ·d·l (symmetric; zero in still air).
#[inline]
pub fn segment_drag_derivative_n_s_m(
    tether: &Tether,
    length_m: f64,
    tangent: &Vector3<f64>,
    relative_wind_m_s: &Vector3<f64>,
    density_kg_m3: f64,
) -> Matrix3<f64> {
    let (normal, k) = normal_wind_and_drag_factor(tether, length_m, tangent, relative_wind_m_s, density_kg_m3);
    let speed = normal.norm();
    if speed == 0.0 {
        return Matrix3::zeros();
    }
    let projection = Matrix3::identity() - tangent * tangent.transpose();
    (projection * speed + normal * normal.transpose() / speed) * k
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn props() -> LineProperties {
        LineProperties::new(Tether::from_catalogue(12.0, 1.17).unwrap())
    }

    #[test]
    fn tension_is_ea_strain_and_never_pushes() {
        let p = props();
        let ea = p.tether.axial_stiffness_n;
        let zero = Vector3::zeros();
        let s = segment_state(&p, 100.0, 0.0, 0.0, &Vector3::new(0.0, 0.0, 100.5), &zero, &zero, &zero);
        assert_relative_eq!(s.tension_n, ea * 0.005, max_relative = 1e-9);
        assert_relative_eq!(s.tangent.z, 1.0);
        let slack = segment_state(&p, 100.0, 0.0, 1e6, &Vector3::new(0.0, 0.0, 99.0), &zero, &Vector3::z(), &zero);
        assert_eq!(slack.tension_n, 0.0);
        // Damping adds BA·ε̇ while stretching.
        let ba = p.internal_damping_n_s(100.0);
        let moving = segment_state(&p, 100.0, 0.0, ba, &Vector3::new(0.0, 0.0, 100.5), &zero, &Vector3::z(), &zero);
        assert_relative_eq!(moving.tension_n, ea * 0.005 + ba / 100.0, max_relative = 1e-9);
    }

    #[test]
    fn a_growing_segment_whose_ends_move_apart_at_its_growth_rate_keeps_its_strain() {
        // ε = ℓ/l − 1 with both ℓ and l growing: ℓ̇ = (1 + ε)·l̇ holds ε, so no damping force.
        let p = props();
        let ba = p.internal_damping_n_s(100.0);
        let (l, rate, strain) = (100.0, 5.0, 0.005);
        let top = Vector3::new(0.0, 0.0, l * (1.0 + strain));
        let zero = Vector3::zeros();
        let apart = Vector3::z() * (rate * (1.0 + strain));
        let held = segment_state(&p, l, rate, ba, &top, &zero, &apart, &zero);
        assert_relative_eq!(held.tension_n, p.tether.axial_stiffness_n * strain, max_relative = 1e-12);
        // Ends at rest while the segment grows: the strain falls at (1 + ε)·l̇/l.
        let relaxing = segment_state(&p, l, rate, ba, &top, &zero, &zero, &zero);
        let expected = p.tether.axial_stiffness_n * strain - ba * (1.0 + strain) * rate / l;
        assert_relative_eq!(relaxing.tension_n, expected, max_relative = 1e-12);
    }

    #[test]
    fn end_tensions_differ_from_the_midpoint_by_half_the_load() {
        let p = props();
        let zero = Vector3::zeros();
        let mut s = segment_state(&p, 100.0, 0.0, 0.0, &Vector3::new(0.0, 0.0, 100.5), &zero, &zero, &zero);
        s.load_n = segment_load_n(&p.tether, 100.0, &s.tangent, &zero, 1.0);
        let half_weight = 0.5 * p.tether.linear_density_kg_m * STANDARD_GRAVITY_M_S2 * 100.0;
        assert_relative_eq!(s.upper_end_tension_n().z, s.tension_n + half_weight, max_relative = 1e-12);
        assert_relative_eq!(s.lower_end_tension_n().z, s.tension_n - half_weight, max_relative = 1e-12);
        assert_eq!(s.max_end_tension_n(), (s.tension_n + half_weight, true));
    }

    #[test]
    fn drag_is_normal_to_the_segment_and_uses_the_relative_wind() {
        let p = props();
        let tangent = Vector3::new(0.6, 0.0, 0.8);
        let load = segment_load_n(&p.tether, 10.0, &tangent, &Vector3::new(30.0, 5.0, 0.0), 0.5);
        let weight = p.tether.linear_density_kg_m * STANDARD_GRAVITY_M_S2 * 10.0;
        assert_relative_eq!(load.dot(&tangent), -weight * 0.8, max_relative = 1e-12);
        // The static tether's load per length, times the length, when the segment is at rest.
        let static_load = p.tether.load_per_length_n_m(&tangent, &Vector3::new(30.0, 5.0, 0.0), 0.5) * 10.0;
        assert!((load - static_load).norm() <= 1e-12 * static_load.norm());
        // Its derivative in the relative wind, against a difference quotient.
        let w = Vector3::new(30.0, 5.0, 2.0);
        let exact = segment_drag_derivative_n_s_m(&p.tether, 10.0, &tangent, &w, 0.5);
        for k in 0..3 {
            let h = 1e-5;
            let f = |w: Vector3<f64>| segment_load_n(&p.tether, 10.0, &tangent, &w, 0.5);
            let numeric = (f(w + Vector3::ith(k, h)) - f(w - Vector3::ith(k, h))) / (2.0 * h);
            assert!((numeric - exact.column(k)).norm() <= 1e-7 * exact.norm(), "column {k}");
        }
    }
}
