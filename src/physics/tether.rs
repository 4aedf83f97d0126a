//! The tether: its catalogue of cables and the load per unit length on it.
//!
//! Eqs. 6–7 of the paper: an element of length ds carries its weight λ·g·ds and the normal
//! aerodynamic force ½·C_n·ρ_air·d·|w_n|·w_n·ds, where w_n = w − (w·t)·t is the wind normal to the
//! tether's tangent t (the tangential part is neglected). With T(s) the force the part above s
//! exerts on the part below, dT/ds = ½·C_n·ρ·d·|w_n|·w_n − λ·g·k (docs/model.md §4). Table 1 gives the
//! UHMWPE DM20 cables.
//!
//! Axial elasticity (the elastic solve and the dynamics): the cable stretches by |T|/EA per unit unstretched length. The
//! paper's tether is inextensible; EA matters to the elastic option of the static solve and to the
//! dynamic model (`crate::dynamics`). Its default for the DM20 braid is
//! [`DM20_EFFECTIVE_MODULUS_PA`] over the fibre cross-section λ/ρ_fibre (see there for the source).

use super::atmosphere::STANDARD_GRAVITY_M_S2;
use nalgebra::Vector3;
use thiserror::Error;

/// Default normal drag coefficient of the tether, C_n, dimensionless (paper: 1.17).
pub const DEFAULT_NORMAL_DRAG_COEFFICIENT: f64 = 1.17;

/// Table 1 of the paper, UHMWPE DM20 cables: (diameter mm, linear density g/m, breaking force kgf).
pub const DM20_CATALOGUE: [(f64, f64, f64); 5] =
    [(6.0, 22.3, 4107.0), (8.0, 44.5, 8030.0), (10.0, 63.0, 11_309.0), (12.0, 90.0, 16_157.0), (15.0, 134.0, 23_736.0)];

/// Tensile modulus of Dyneema SK75/SK78 fibre, Pa: DSM's fact sheets give 109–132 GPa (and 3–4 %
/// elongation at break); this is the middle of that range.
pub const DYNEEMA_FIBRE_MODULUS_PA: f64 = 120e9;
/// Density of UHMWPE (Dyneema) fibre, kg/m³ (DSM: 0.97–0.98 g/cm³).
pub const DYNEEMA_FIBRE_DENSITY_KG_M3: f64 = 970.0;
/// Effective modulus of a braided Dyneema cable over its fibre cross-section, Pa: half the fibre's
/// [`DYNEEMA_FIBRE_MODULUS_PA`]. A braid is softer than its fibre: the strands lie at a helix angle
/// and bed in under load. Half is the same efficiency as the DM20 strengths show (the 12 mm
/// cable's 16,157 kgf is 0.49 of 90 g/m of fibre at 3.5 GPa), and it gives the cable 2.8 %
/// elongation at its breaking force, within the 3–4 % of the fibre, as braided Dyneema ropes are
/// rated. An estimate, not a measurement: give `[tether] axial_stiffness_n` for a real cable.
pub const DM20_EFFECTIVE_MODULUS_PA: f64 = 0.5 * DYNEEMA_FIBRE_MODULUS_PA;

/// Axial stiffness EA, N, of a DM20 braid of linear density `linear_density_kg_m`:
/// [`DM20_EFFECTIVE_MODULUS_PA`] · λ / [`DYNEEMA_FIBRE_DENSITY_KG_M3`] (5.57 MN for the 12 mm cable).
pub fn dm20_axial_stiffness_n(linear_density_kg_m: f64) -> f64 {
    DM20_EFFECTIVE_MODULUS_PA * linear_density_kg_m / DYNEEMA_FIBRE_DENSITY_KG_M3
}

/// A tether diameter that is not in the catalogue.
#[derive(Debug, Clone, PartialEq, Error)]
#[error("no DM20 cable of diameter {diameter_mm} mm in Table 1 (available: 6, 8, 10, 12, 15 mm)")]
pub struct UnknownCable {
    /// The diameter asked for, mm.
    pub diameter_mm: f64,
}

/// A tether cable.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tether {
    /// Diameter, m.
    pub diameter_m: f64,
    /// Linear density λ, kg/m.
    pub linear_density_kg_m: f64,
    /// Minimum breaking force, N.
    pub breaking_force_n: f64,
    /// Normal drag coefficient C_n, dimensionless (default 1.17).
    pub normal_drag_coefficient: f64,
    /// Axial stiffness EA, N: |T|/EA is the strain (default [`dm20_axial_stiffness_n`]). The
    /// static solve uses it only with `SolverSettings::elastic_tether`.
    pub axial_stiffness_n: f64,
}

impl Tether {
    /// The Table 1 cable of diameter `diameter_mm` with drag coefficient `normal_drag_coefficient`.
    pub fn from_catalogue(diameter_mm: f64, normal_drag_coefficient: f64) -> Result<Self, UnknownCable> {
        DM20_CATALOGUE
            .iter()
            .find(|(d, _, _)| (d - diameter_mm).abs() < 1e-9)
            .map(|&(d_mm, g_per_m, kgf)| Self {
                diameter_m: d_mm * 1e-3,
                linear_density_kg_m: g_per_m * 1e-3,
                breaking_force_n: kgf * STANDARD_GRAVITY_M_S2,
                normal_drag_coefficient,
                axial_stiffness_n: dm20_axial_stiffness_n(g_per_m * 1e-3),
            })
            .ok_or(UnknownCable { diameter_mm })
    }

    /// Weight per unit length λ·g, N/m.
    pub fn weight_per_length_n_m(&self) -> f64 {
        self.linear_density_kg_m * STANDARD_GRAVITY_M_S2
    }

    /// dT/ds, N/m: the load per unit length on the tether (Eqs. 6–7) at tangent `tangent` (unit,
    /// pointing up along the tether), in wind `wind_m_s` and air density `density_kg_m3`.
    #[inline]
    pub fn load_per_length_n_m(
        &self,
        tangent: &Vector3<f64>,
        wind_m_s: &Vector3<f64>,
        density_kg_m3: f64,
    ) -> Vector3<f64> {
        let normal_wind = wind_m_s - tangent * tangent.dot(wind_m_s);
        let k = 0.5 * self.normal_drag_coefficient * density_kg_m3 * self.diameter_m * normal_wind.norm();
        let mut load = normal_wind * k;
        load.z -= self.weight_per_length_n_m();
        load
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn catalogue_breaking_lengths_match_table_1() {
        // Table 1's breaking length, km = breaking force / (linear density · g) (within rounding).
        let expected_km = [184.2, 180.4, 179.5, 179.5, 177.1];
        for ((d, _, _), km) in DM20_CATALOGUE.iter().zip(expected_km) {
            let t = Tether::from_catalogue(*d, 1.17).unwrap();
            let length_km = t.breaking_force_n / t.weight_per_length_n_m() / 1000.0;
            assert_relative_eq!(length_km, km, max_relative = 2e-3);
        }
        assert_eq!(Tether::from_catalogue(11.0, 1.17), Err(UnknownCable { diameter_mm: 11.0 }));
    }

    #[test]
    fn dm20_stiffness_estimate() {
        let t = Tether::from_catalogue(12.0, 1.17).unwrap();
        // 60 GPa over 0.090/970 m² of fibre.
        assert_relative_eq!(t.axial_stiffness_n, 5.567e6, max_relative = 1e-3);
        // Elongation at the breaking force: 2.8 %, below the fibre's 3–4 %.
        assert_relative_eq!(t.breaking_force_n / t.axial_stiffness_n, 0.0285, max_relative = 0.01);
    }

    #[test]
    fn drag_is_normal_to_the_tether() {
        let t = Tether::from_catalogue(12.0, 1.17).unwrap();
        let tangent = Vector3::new(0.6, 0.0, 0.8);
        let wind = Vector3::new(30.0, 10.0, 0.0);
        let load = t.load_per_length_n_m(&tangent, &wind, 0.4);
        // Only the weight has a tangential part.
        assert_relative_eq!(load.dot(&tangent), -t.weight_per_length_n_m() * 0.8, max_relative = 1e-12);
        // Wind along a vertical tether: full drag ½·C_n·ρ·d·|w|·w.
        let vertical = t.load_per_length_n_m(&Vector3::z(), &Vector3::new(10.0, 0.0, 0.0), 1.0);
        assert_relative_eq!(vertical.x, 0.5 * 1.17 * 0.012 * 100.0, max_relative = 1e-12);
    }
}
