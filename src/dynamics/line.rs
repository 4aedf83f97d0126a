//! The tether as a chain of lumped masses: segment tension (axial elasticity, tension only, with
//! internal damping) and the distributed loads on a segment.
//!
//! A segment of unstretched length l between nodes r_a (above) and r_b (below) has stretched
//! length ℓ = |r_a − r_b|, unit tangent t = (r_a − r_b)/ℓ (up along the tether, as in docs/model.md §4),
//! strain ε = ℓ/l − 1 and strain rate ε̇ = t·(v_a − v_b)/l. Its tension is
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

use crate::physics::atmosphere::STANDARD_GRAVITY_M_S2;
use crate::physics::tether::Tether;
use nalgebra::Vector3;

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
}

impl SegmentState {
    /// The tension vector: the force of the tether above on the tether below, N, ENU.
    pub fn tension_vector_n(&self) -> Vector3<f64> {
        self.tangent * self.tension_n
    }
}

/// The tension of a segment of unstretched length `length_m` between `above` and `below`
/// (positions, m) moving at `velocity_above`, `velocity_below` (m/s). `damping_n_s` is BA.
#[inline]
pub fn segment_state(
    properties: &LineProperties,
    length_m: f64,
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
        let strain_rate = tangent.dot(&(velocity_above - velocity_below)) / length_m;
        (properties.tether.axial_stiffness_n * strain + damping_n_s * strain_rate).max(0.0)
    } else {
        0.0
    };
    SegmentState { tension_n, tangent, stretched_length_m: stretched }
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
    let normal = relative_wind_m_s - tangent * tangent.dot(relative_wind_m_s);
    let k = 0.5 * tether.normal_drag_coefficient * density_kg_m3 * tether.diameter_m * normal.norm() * length_m;
    let mut load = normal * k;
    load.z -= tether.linear_density_kg_m * STANDARD_GRAVITY_M_S2 * length_m;
    load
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
        let s = segment_state(&p, 100.0, 0.0, &Vector3::new(0.0, 0.0, 100.5), &zero, &zero, &zero);
        assert_relative_eq!(s.tension_n, ea * 0.005, max_relative = 1e-9);
        assert_relative_eq!(s.tangent.z, 1.0);
        let slack = segment_state(&p, 100.0, 1e6, &Vector3::new(0.0, 0.0, 99.0), &zero, &Vector3::z(), &zero);
        assert_eq!(slack.tension_n, 0.0);
        // Damping adds BA·ε̇ while stretching.
        let ba = p.internal_damping_n_s(100.0);
        let moving = segment_state(&p, 100.0, ba, &Vector3::new(0.0, 0.0, 100.5), &zero, &Vector3::z(), &zero);
        assert_relative_eq!(moving.tension_n, ea * 0.005 + ba / 100.0, max_relative = 1e-9);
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
    }
}
