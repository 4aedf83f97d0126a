//! A tethered balloon: its shape law, its helium, and the force it puts on the tether.
//!
//! Eq. 1 of the paper: F = B + D_bl + D_bd − W_b at the attachment point, with buoyancy
//! B = (ρ_air·V − m_he)·g·k, dynamic pressure q = ½·ρ_air·|w|² (Eq. 5), reference area
//! s_b = V^(2/3), aerodynamic lift D_bl = q·s_b·C_bl·k, drag D_bd = q·s_b·C_bd·ŵ along the wind
//! and weight W_b = (m_env + payload)·g·k. docs/model.md §3 fixes the shape law fitted to Table 2
//! (V = 0.354·D³, height 0.6·D, m_env = 0.14356·D² + 5 kg) and the gas state: a balloon holds a
//! helium mass, is slack (zero pressure, V = m_he/ρ_he) below the altitude where it fills and full
//! (V = V_design) at and above it. Helium leaks at a constant mass rate (§5.3). Above the fill
//! altitude the gas model decides (revised §3, [`super::gas`]): a superpressure balloon keeps all
//! its helium at an overpressure, a zero-pressure one holds only what fills V_design at ambient
//! pressure, so B = (ρ_air·V − m_held)·g and its lift never rises as helium is lost.

use super::atmosphere::{helium_density_kg_m3, AirState, STANDARD_GRAVITY_M_S2};
use super::gas::{gas_state, GasModel, GasState};
use nalgebra::Vector3;

/// Shape-law constant: V = 0.354·D³.
pub const VOLUME_PER_DIAMETER_CUBED: f64 = 0.354;
/// Shape law: height = 0.6·D.
pub const HEIGHT_PER_DIAMETER: f64 = 0.6;
/// Shape law: envelope mass = 0.14356·D² + 5 kg.
pub const ENVELOPE_MASS_PER_DIAMETER_SQUARED_KG_M2: f64 = 0.14356;
/// Shape law: fixed mass of fittings, kg.
pub const ENVELOPE_FIXED_MASS_KG: f64 = 5.0;
/// Envelope area of the oblate spheroid of height 0.6·D: 2.3474·D².
pub const AREA_PER_DIAMETER_SQUARED: f64 = 2.3474;

/// Maximum diameter, m, of a balloon of design volume `volume_m3`.
pub fn diameter_m(volume_m3: f64) -> f64 {
    (volume_m3 / VOLUME_PER_DIAMETER_CUBED).cbrt()
}

/// Height, m, of a balloon of design volume `volume_m3`.
pub fn height_m(volume_m3: f64) -> f64 {
    HEIGHT_PER_DIAMETER * diameter_m(volume_m3)
}

/// Envelope mass with fittings, without payload, kg, of a balloon of design volume `volume_m3`.
pub fn envelope_mass_kg(volume_m3: f64) -> f64 {
    let d = diameter_m(volume_m3);
    ENVELOPE_MASS_PER_DIAMETER_SQUARED_KG_M2 * d * d + ENVELOPE_FIXED_MASS_KG
}

/// Envelope surface area, m², of a balloon of design volume `volume_m3`.
pub fn envelope_area_m2(volume_m3: f64) -> f64 {
    let d = diameter_m(volume_m3);
    AREA_PER_DIAMETER_SQUARED * d * d
}

/// Mass leak rate, kg/day, of a volumetric leak `litres_per_m2_day` (L/(m²·day)) through the
/// envelope of a balloon of design volume `volume_m3`, for helium of density
/// `helium_density_kg_m3` (docs/model.md §3).
pub fn leak_rate_kg_per_day(litres_per_m2_day: f64, volume_m3: f64, helium_density_kg_m3: f64) -> f64 {
    litres_per_m2_day * 1e-3 * envelope_area_m2(volume_m3) * helium_density_kg_m3
}

/// A balloon of fixed design and a given helium charge.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Balloon {
    /// Design (fully inflated) volume, m³.
    pub volume_m3: f64,
    /// Envelope mass with fittings, kg (the shape law gives [`envelope_mass_kg`]).
    pub envelope_mass_kg: f64,
    /// Payload hanging from the balloon, kg (500 kg on the paper's top balloons, 0 on the middle).
    pub payload_mass_kg: f64,
    /// Helium inside, kg.
    pub helium_mass_kg: f64,
    /// Aerodynamic drag coefficient C_bd, dimensionless (paper: 0.53).
    pub drag_coefficient: f64,
    /// Aerodynamic lift coefficient C_bl, dimensionless (paper: 0.10).
    pub lift_coefficient: f64,
    /// Gas temperature minus air temperature, K (default 0: the gas at ambient temperature).
    pub gas_temperature_excess_k: f64,
    /// How the envelope holds its gas (default: superpressure at 180 Pa rating).
    pub gas: GasModel,
}

/// The balloon's state at one point: its gas volume and its pull on the tether.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BalloonLoad {
    /// Gas volume, m³ (below the design volume when slack).
    pub gas_volume_m3: f64,
    /// Force on the tether at the attachment point, N, ENU (Eq. 1).
    pub force_n: Vector3<f64>,
    /// Net static lift B − W_b, N (buoyancy less the weight of envelope and payload).
    pub net_lift_n: f64,
}

impl Balloon {
    /// A balloon of design volume `volume_m3` with `envelope_mass_kg` and `payload_mass_kg`,
    /// filled just full (no superpressure, the gas at ambient temperature) in `air_at_fill`, with
    /// the default gas model; the scenario and the design method both build their balloons so.
    pub fn filled(
        volume_m3: f64,
        envelope_mass_kg: f64,
        payload_mass_kg: f64,
        air_at_fill: &AirState,
        drag_coefficient: f64,
        lift_coefficient: f64,
    ) -> Self {
        Self {
            volume_m3,
            envelope_mass_kg,
            payload_mass_kg,
            helium_mass_kg: Self::fill_mass_kg(volume_m3, air_at_fill, 0.0, 0.0),
            drag_coefficient,
            lift_coefficient,
            gas_temperature_excess_k: 0.0,
            gas: GasModel::default(),
        }
    }

    /// Helium mass, kg, that fills a balloon of `volume_m3` just full in air `air_at_fill` with a
    /// superpressure `superpressure_pa` (0 by default) and the gas `gas_temperature_excess_k`
    /// warmer than the air.
    pub fn fill_mass_kg(
        volume_m3: f64,
        air_at_fill: &AirState,
        superpressure_pa: f64,
        gas_temperature_excess_k: f64,
    ) -> f64 {
        volume_m3
            * helium_density_kg_m3(air_at_fill, superpressure_pa, air_at_fill.temperature_k + gas_temperature_excess_k)
    }

    /// Total hanging mass (envelope and payload, not the helium), kg.
    pub fn structural_mass_kg(&self) -> f64 {
        self.envelope_mass_kg + self.payload_mass_kg
    }

    /// Gas volume, m³, in air `air`: the zero-pressure volume of the helium, capped by the design
    /// volume (docs/model.md §3 gas state).
    pub fn gas_volume_m3(&self, air: &AirState) -> f64 {
        self.gas_state(air).volume_m3
    }

    /// The state of the gas in air `air` (volume, overpressure, what a zero-pressure envelope
    /// vents): [`super::gas::gas_state`].
    pub fn gas_state(&self, air: &AirState) -> GasState {
        gas_state(self.gas, self.volume_m3, self.helium_mass_kg, air, self.gas_temperature_excess_k)
    }

    /// The same balloon after a zero-pressure envelope vented, in air `air`, the helium that does
    /// not fit (unchanged for superpressure or below the capacity), and the mass vented, kg.
    pub fn vented(&self, air: &AirState) -> (Self, f64) {
        let s = self.gas_state(air);
        (Self { helium_mass_kg: self.helium_mass_kg - s.excess_kg, ..*self }, s.excess_kg)
    }

    /// The balloon's pull on the tether in air `air` and wind `wind_m_s` (ENU, m/s), Eq. 1.
    pub fn load(&self, air: &AirState, wind_m_s: &Vector3<f64>) -> BalloonLoad {
        let g = STANDARD_GRAVITY_M_S2;
        let gas = self.gas_state(air);
        let volume = gas.volume_m3;
        let buoyancy_n = (air.density_kg_m3 * volume - gas.helium_held_kg) * g;
        let weight_n = self.structural_mass_kg() * g;
        let speed = wind_m_s.norm();
        let q_area = 0.5 * air.density_kg_m3 * speed * speed * volume.powf(2.0 / 3.0);
        let mut force_n = Vector3::new(0.0, 0.0, buoyancy_n - weight_n + q_area * self.lift_coefficient);
        if speed > 0.0 {
            force_n += wind_m_s * (q_area * self.drag_coefficient / speed);
        }
        BalloonLoad { gas_volume_m3: volume, force_n, net_lift_n: buoyancy_n - weight_n }
    }

    /// The same balloon after leaking at `rate_kg_per_day` for `elapsed_days` (never below zero).
    pub fn leaked(&self, rate_kg_per_day: f64, elapsed_days: f64) -> Self {
        Self { helium_mass_kg: (self.helium_mass_kg - rate_kg_per_day * elapsed_days).max(0.0), ..*self }
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::physics::atmosphere::standard_air;
    use approx::assert_relative_eq;

    /// Table 2 of the paper: (volume m³, diameter m, height m, envelope mass kg).
    const TABLE_2: [(f64, f64, f64, f64); 6] = [
        (57_612.0, 54.6, 32.8, 433.0),
        (452_062.0, 108.5, 65.1, 1695.0),
        (407_589.0, 104.8, 62.9, 1582.0),
        (14_147.0, 34.18, 20.51, 172.9),
        (14_209.0, 34.23, 20.54, 173.4),
        (14_147.0, 34.18, 20.51, 172.9),
    ];

    #[test]
    fn shape_law_reproduces_table_2() {
        for (v, d, h, m) in TABLE_2 {
            assert_relative_eq!(diameter_m(v), d, max_relative = 2e-3);
            assert_relative_eq!(height_m(v), h, max_relative = 2e-3);
            assert_relative_eq!(envelope_mass_kg(v), m, max_relative = 2e-3);
        }
    }

    #[test]
    fn leak_rate_of_the_paper() {
        // The paper's 5 L/(m²·day) gives its 0.459 kg/day (top) and 0.046 kg/day (middle) with
        // one and the same helium density, 3.33 g/m³: the conversion is consistent.
        let helium_kg_m3 = 0.003_33;
        assert_relative_eq!(leak_rate_kg_per_day(5.0, 452_062.0, helium_kg_m3), 0.459, max_relative = 0.01);
        assert_relative_eq!(leak_rate_kg_per_day(5.0, 14_147.0, helium_kg_m3), 0.046, max_relative = 0.01);
    }

    /// The paper's T1 top balloon, just full at 30 km (also the dynamics tests' fixture).
    pub(crate) fn t1_top() -> Balloon {
        let air = standard_air(30_000.0);
        Balloon {
            volume_m3: 452_062.0,
            envelope_mass_kg: 1695.0,
            payload_mass_kg: 500.0,
            helium_mass_kg: Balloon::fill_mass_kg(452_062.0, &air, 0.0, 0.0),
            drag_coefficient: 0.53,
            lift_coefficient: 0.10,
            gas_temperature_excess_k: 0.0,
            gas: GasModel::default(),
        }
    }

    #[test]
    fn force_by_hand_at_30_km() {
        let b = t1_top();
        let air = standard_air(30_000.0);
        let rho = 0.018_189_107_689_557_577;
        let wind = Vector3::new(-19.35, 0.0, 0.0);
        let load = b.load(&air, &wind);
        let g = 9.80665;
        let q_area = 0.5 * rho * 19.35f64.powi(2) * 452_062.0f64.powf(2.0 / 3.0);
        let lift = (rho * (1.0 - 4.002602 / 28.9644) * 452_062.0 - 2195.0) * g;
        assert_relative_eq!(load.gas_volume_m3, 452_062.0, max_relative = 1e-12);
        assert_relative_eq!(load.net_lift_n, lift, max_relative = 1e-9);
        assert_relative_eq!(load.force_n.z, lift + 0.10 * q_area, max_relative = 1e-9);
        assert_relative_eq!(load.force_n.x, -0.53 * q_area, max_relative = 1e-9);
        assert_eq!(load.force_n.y, 0.0);
        // Roughly the paper's design tension: 16,157 kgf / 3.1.
        assert_relative_eq!(load.force_n.norm() / g, 16_157.0 / 3.1, max_relative = 1e-3);
    }

    #[test]
    fn slack_below_fill_altitude_keeps_the_same_static_lift() {
        // A zero-pressure balloon's buoyancy (ρ_air/ρ_he − 1)·m_he·g does not depend on altitude
        // while it is slack.
        let b = t1_top();
        let low = b.load(&standard_air(5_000.0), &Vector3::zeros());
        let high = b.load(&standard_air(25_000.0), &Vector3::zeros());
        assert!(low.gas_volume_m3 < high.gas_volume_m3);
        assert!(high.gas_volume_m3 < b.volume_m3);
        assert_relative_eq!(low.net_lift_n, high.net_lift_n, max_relative = 1e-9);
    }

    #[test]
    fn leakage_lowers_helium_and_lift() {
        let b = t1_top();
        let air = standard_air(30_000.0);
        let leaked = b.leaked(0.459, 31.0);
        assert_relative_eq!(b.helium_mass_kg - leaked.helium_mass_kg, 0.459 * 31.0, max_relative = 1e-12);
        assert!(leaked.load(&air, &Vector3::zeros()).net_lift_n < b.load(&air, &Vector3::zeros()).net_lift_n);
        assert_eq!(b.leaked(1e9, 1.0).helium_mass_kg, 0.0);
    }
}
