//! The helium inside a balloon: zero-pressure or superpressure, its volume, overpressure and
//! what it must vent (docs/model.md §2–3 and "Gas state").
//!
//! The helium density at ambient pressure and gas temperature T_gas is docs/model.md §2's law,
//! ρ_he = (M_he/M_air)·ρ_air·T_air/T_gas (p_air/(R_he·T_gas) when the air obeys p = ρ·R_d·T,
//! R_he = R_d·M_air/M_he = 2077.2 J/(kg·K)). The helium that fills the design volume at ambient
//! pressure is the *capacity* m_cap = ρ_he·V_design.
//! - **Superpressure** (the default): a balloon holding m_he < m_cap is slack, at zero
//!   overpressure, V = m_he/ρ_he; once m_he ≥ m_cap it is full, V = V_design, and the gas is
//!   compressed to the ideal-gas overpressure Δp = m_he·R_he·T_gas/V_design − p_air (§3), never
//!   below zero. The forces are those of the model as the paper computed them
//!   (B = (ρ_air·V − m_he)·g, Eq. 1), so docs/model.md §10 stands under it. Δp is compared with the
//!   envelope's rating `max_superpressure_pa`.
//! - **Zero-pressure**: the envelope is open to the air through its ducts; the helium beyond m_cap
//!   leaves, irreversibly, so the balloon holds min(m_he, m_cap) and never any overpressure.
//!
//! Assumption: the volume and capacity follow the paper's fitted density (so that §10 stands),
//! the overpressure the ideal-gas law with the pressure of the atmosphere in use. The fitted
//! density departs from p/(R_d·T) by 0.09 % at 20 km and 1.2 % at 30 km, so a balloon filled just
//! full at its design altitude is, by the ideal-gas law, ≈5 Pa (20 km) or ≈14 Pa (30 km) short of
//! pressurising: Δp stays 0 until the gas makes up that difference. With `density = "profile"`
//! (ρ = p/(R_d·T)) the two laws are one.

use super::atmosphere::{AirState, DRY_AIR_GAS_CONSTANT_J_KG_K, HELIUM_TO_AIR_MOLAR_MASS_RATIO};
use serde::Deserialize;

/// Specific gas constant of helium, J/(kg·K): R_d·M_air/M_he, consistent with the §2 helium law
/// (CODATA gives 8.314462618/0.004002602 = 2077.27, 2.4e-5 apart).
pub const HELIUM_GAS_CONSTANT_J_KG_K: f64 = DRY_AIR_GAS_CONSTANT_J_KG_K / HELIUM_TO_AIR_MOLAR_MASS_RATIO;

/// Default rated overpressure of a superpressure envelope, Pa: the 180 Pa that NASA's 532,200 m³
/// polyethylene-composite superpressure balloon reaches in routine flight (Cathey et al., 2017, as
/// the paper cites it in §2).
pub const DEFAULT_MAX_SUPERPRESSURE_PA: f64 = 180.0;

/// How the envelope holds its gas.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum GasModel {
    /// Open envelope at ambient pressure: helium beyond the design volume's capacity vents.
    ZeroPressure,
    /// Sealed envelope of fixed design volume once full.
    Superpressure {
        /// Rated overpressure, Pa (default [`DEFAULT_MAX_SUPERPRESSURE_PA`]); above it: burst risk.
        max_superpressure_pa: f64,
    },
}

impl Default for GasModel {
    /// Superpressure at the default rating: the paper's polyethylene superpressure envelopes, and
    /// the only one of the two a tethered balloon can hold a month at a fixed altitude with.
    fn default() -> Self {
        Self::Superpressure { max_superpressure_pa: DEFAULT_MAX_SUPERPRESSURE_PA }
    }
}

/// The scenario spelling of the gas model (`gas = "zero-pressure" | "superpressure"`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum GasKind {
    /// `zero-pressure`.
    ZeroPressure,
    /// `superpressure` (default).
    #[default]
    Superpressure,
}

impl GasModel {
    /// `zero-pressure` or `superpressure`.
    pub fn name(&self) -> &'static str {
        match self {
            Self::ZeroPressure => "zero-pressure",
            Self::Superpressure { .. } => "superpressure",
        }
    }
}

/// The gas temperature's excess over the air's, by day and by night: with the sun
/// above the balloon's horizon the envelope absorbs sunlight and the gas runs warmer than the air;
/// at night it radiates to the cold sky and runs cooler.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Superheat {
    /// Gas minus air temperature with the sun up, K (default 0).
    pub day_k: f64,
    /// Gas minus air temperature with the sun down, K (default 0; negative: cooler than the air).
    pub night_k: f64,
}

impl Superheat {
    /// Both zero: the gas at the air's temperature (the paper's model).
    pub fn is_zero(&self) -> bool {
        self.day_k == 0.0 && self.night_k == 0.0
    }

    /// The excess, K, for a balloon at `altitude_m` with the sun at geometric elevation
    /// `sun_elevation_deg`: night + (day − night)·[`super::solar::daylight_fraction`].
    pub fn excess_k(&self, sun_elevation_deg: f64, altitude_m: f64) -> f64 {
        self.night_k + (self.day_k - self.night_k) * super::solar::daylight_fraction(sun_elevation_deg, altitude_m)
    }
}

/// The gas of one balloon at one point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GasState {
    /// Gas temperature, K.
    pub gas_temperature_k: f64,
    /// Air temperature, K.
    pub air_temperature_k: f64,
    /// Helium that fills the design volume at ambient pressure and T_gas, kg.
    pub capacity_kg: f64,
    /// Helium the envelope holds, kg: all of it (superpressure) or at most the capacity
    /// (zero-pressure).
    pub helium_held_kg: f64,
    /// Helium beyond the capacity that a zero-pressure balloon vents here, kg (0 otherwise).
    pub excess_kg: f64,
    /// Gas volume, m³.
    pub volume_m3: f64,
    /// V / V_design, dimensionless (1 when full).
    pub fill_fraction: f64,
    /// Overpressure of the gas over the air, Pa (0 when slack or zero-pressure).
    pub superpressure_pa: f64,
    /// Rated overpressure less the overpressure, Pa (`None` for zero-pressure); negative: burst risk.
    pub superpressure_margin_pa: Option<f64>,
}

impl GasState {
    /// The overpressure exceeds the envelope's rating.
    pub fn is_over_rating(&self) -> bool {
        self.superpressure_margin_pa.is_some_and(|m| m < 0.0)
    }
}

/// Helium density at ambient pressure, kg/m³, for gas at `gas_temperature_k` in air `air`
/// (docs/model.md §2 with Δp = 0).
pub fn ambient_helium_density_kg_m3(air: &AirState, gas_temperature_k: f64) -> f64 {
    HELIUM_TO_AIR_MOLAR_MASS_RATIO * air.density_kg_m3 * air.temperature_k / gas_temperature_k
}

/// Overpressure of `helium_mass_kg` at `gas_temperature_k` sealed in `volume_m3`, Pa, by the ideal-gas
/// law (docs/model.md §3): Δp = m_he·R_he·T_gas/V − p_air, and 0 where that is negative (an envelope
/// cannot hold its gas below the air's pressure).
pub fn ideal_gas_overpressure_pa(helium_mass_kg: f64, gas_temperature_k: f64, volume_m3: f64, air: &AirState) -> f64 {
    (helium_mass_kg * HELIUM_GAS_CONSTANT_J_KG_K * gas_temperature_k / volume_m3 - air.pressure_pa).max(0.0)
}

/// The gas state of `helium_mass_kg` in an envelope of design volume `volume_m3` holding it as
/// `model`, in air `air`, the gas `gas_temperature_excess_k` warmer than the air.
pub fn gas_state(
    model: GasModel,
    volume_m3: f64,
    helium_mass_kg: f64,
    air: &AirState,
    gas_temperature_excess_k: f64,
) -> GasState {
    let gas_temperature_k = air.temperature_k + gas_temperature_excess_k;
    let density = ambient_helium_density_kg_m3(air, gas_temperature_k);
    let capacity_kg = density * volume_m3;
    let full = helium_mass_kg >= capacity_kg;
    let volume = if full { volume_m3 } else { helium_mass_kg / density };
    let (helium_held_kg, excess_kg, superpressure_pa, margin) = match model {
        GasModel::ZeroPressure => (helium_mass_kg.min(capacity_kg), (helium_mass_kg - capacity_kg).max(0.0), 0.0, None),
        GasModel::Superpressure { max_superpressure_pa } => {
            let dp =
                if full { ideal_gas_overpressure_pa(helium_mass_kg, gas_temperature_k, volume_m3, air) } else { 0.0 };
            (helium_mass_kg, 0.0, dp, Some(max_superpressure_pa - dp))
        }
    };
    GasState {
        gas_temperature_k,
        air_temperature_k: air.temperature_k,
        capacity_kg,
        helium_held_kg,
        excess_kg,
        volume_m3: volume,
        fill_fraction: volume / volume_m3,
        superpressure_pa,
        superpressure_margin_pa: margin,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::physics::atmosphere::{standard_air, us1976_pressure_pa, us1976_temperature_k};
    use approx::assert_relative_eq;

    /// Air obeying p = ρ·R_d·T exactly (as with `density = "profile"`).
    fn ideal_air(altitude_m: f64) -> AirState {
        let p = us1976_pressure_pa(altitude_m);
        let t = us1976_temperature_k(altitude_m);
        AirState { density_kg_m3: p / (287.05 * t), temperature_k: t, pressure_pa: p }
    }

    #[test]
    fn helium_gas_constant() {
        // R*/M_he with CODATA R* and M_he = 4.002602 g/mol.
        assert_relative_eq!(HELIUM_GAS_CONSTANT_J_KG_K, 8.314_462_618 / 0.004_002_602, max_relative = 3e-5);
    }

    #[test]
    fn slack_volume_is_the_ideal_gas_volume() {
        // V = m·R_he·T/p, written out by hand: 500 kg of helium at 25 km, 10 K warmer than the air.
        let air = ideal_air(25_000.0);
        let s = gas_state(GasModel::default(), 452_062.0, 500.0, &air, 10.0);
        let by_hand = 500.0 * 2077.2 * (air.temperature_k + 10.0) / air.pressure_pa;
        assert_relative_eq!(s.volume_m3, by_hand, max_relative = 1e-4);
        assert!(s.fill_fraction < 1.0);
        assert_eq!(s.superpressure_pa, 0.0);
        assert_eq!(s.superpressure_margin_pa, Some(180.0));
    }

    #[test]
    fn superpressure_is_the_ideal_gas_overpressure() {
        // A balloon filled just full at 20 km, raised to 21 km and warmed by 15 K: Δp = m·R_he·T/V − p.
        let v = 14_147.0;
        let m = gas_state(GasModel::ZeroPressure, v, 0.0, &ideal_air(20_000.0), 0.0).capacity_kg;
        let air = ideal_air(21_000.0);
        let s = gas_state(GasModel::Superpressure { max_superpressure_pa: 180.0 }, v, m, &air, 15.0);
        let dp = m * 2077.2 * (air.temperature_k + 15.0) / v - air.pressure_pa;
        assert_relative_eq!(s.superpressure_pa, dp, max_relative = 1e-4);
        assert!(dp > 400.0, "{dp}");
        assert_eq!(s.fill_fraction, 1.0);
        assert_eq!(s.helium_held_kg, m);
        assert_relative_eq!(s.superpressure_margin_pa.unwrap(), 180.0 - dp, max_relative = 1e-3);
        assert!(s.is_over_rating());
    }

    #[test]
    fn zero_pressure_vents_the_helium_that_does_not_fit() {
        // Filled at 20 km, at 20.5 km the design volume holds ρ_he(20.5 km)·V: the rest vents.
        let v = 14_147.0;
        let fill = standard_air(20_000.0);
        let m = 0.138_190 * fill.density_kg_m3 * v;
        let air = standard_air(20_500.0);
        let s = gas_state(GasModel::ZeroPressure, v, m, &air, 0.0);
        let capacity = 0.138_190 * air.density_kg_m3 * v;
        assert_relative_eq!(s.excess_kg, m - capacity, max_relative = 1e-4);
        assert_relative_eq!(s.helium_held_kg, capacity, max_relative = 1e-4);
        assert!(s.excess_kg > 0.01 * m);
        assert_eq!(s.superpressure_pa, 0.0);
        assert_eq!(s.superpressure_margin_pa, None);
        assert!(!s.is_over_rating());
        // Below the fill altitude nothing vents.
        assert_eq!(gas_state(GasModel::ZeroPressure, v, m, &standard_air(19_000.0), 0.0).excess_kg, 0.0);
    }

    #[test]
    fn superheat_blends_day_and_night() {
        let s = Superheat { day_k: 15.0, night_k: -4.5 };
        assert_eq!(s.excess_k(30.0, 30_000.0), 15.0);
        assert_eq!(s.excess_k(-30.0, 30_000.0), -4.5);
        assert_relative_eq!(s.excess_k(-crate::physics::solar::horizon_dip_deg(30_000.0), 30_000.0), 5.25);
        assert!(Superheat::default().is_zero());
    }

    #[test]
    fn just_full_at_the_fill_altitude_is_zero_overpressure() {
        // Filled just full at 30 km in the paper's air, the ideal-gas law puts the gas 14 Pa short
        // of the air's pressure: full, but not yet pressurised.
        let air = standard_air(30_000.0);
        let m = gas_state(GasModel::ZeroPressure, 452_062.0, 0.0, &air, 0.0).capacity_kg;
        let s = gas_state(GasModel::default(), 452_062.0, m, &air, 0.0);
        assert_eq!(s.fill_fraction, 1.0);
        assert_eq!(s.superpressure_pa, 0.0);
        let short_pa = air.pressure_pa - m * HELIUM_GAS_CONSTANT_J_KG_K * air.temperature_k / 452_062.0;
        assert!((10.0..20.0).contains(&short_pa), "{short_pa}");
    }

    #[test]
    fn overpressure_in_the_paper_air_is_the_ideal_gas_law() {
        // Filled at 30 km, warmed 15 K by the sun: Δp = m·R_he·T_gas/V − p with the US-1976 pressure,
        // written out with CODATA's R_he (2.4e-5 from ours: 0.03 Pa on the 1,270 Pa of gas).
        let air = standard_air(30_000.0);
        let v = 452_062.0;
        let m = gas_state(GasModel::ZeroPressure, v, 0.0, &air, 0.0).capacity_kg;
        let s = gas_state(GasModel::default(), v, m, &air, 15.0);
        let by_hand = m * (8.314_462_618 / 0.004_002_602) * (us1976_temperature_k(30_000.0) + 15.0) / v
            - us1976_pressure_pa(30_000.0);
        assert!((s.superpressure_pa - by_hand).abs() < 0.05, "{} vs {by_hand}", s.superpressure_pa);
        assert!((55.0..75.0).contains(&s.superpressure_pa), "{}", s.superpressure_pa);
    }
}
