//! The mission: a fixed tandem system, the altitude its winch holds the top balloon at, and what
//! acts on its gas over time — the helium leak rates (§5.3) and the day/night superheat
//! ([`crate::physics::gas`]). The replay (`mission::replay`), its ensemble, and the lift-off
//! screen (`launch`) all fly one; a scenario's flight section becomes one
//! (`Scenario::mission`). Pure data, no behaviour beyond the types it holds.

use crate::physics::equilibrium::TetherSystem;
use crate::physics::gas::Superheat;
use crate::physics::solar::GeoPosition;

/// The fixed system flown and how it is held.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Mission {
    /// The system, with the helium it starts with.
    pub system: TetherSystem,
    /// Altitude the winch holds the top balloon at, m.
    pub target_altitude_m: f64,
    /// Winch altitude, m.
    pub ground_altitude_m: f64,
    /// Top balloon helium leak, kg/day.
    pub top_leak_kg_per_day: f64,
    /// Middle balloon helium leak, kg/day.
    pub middle_leak_kg_per_day: f64,
    /// Top balloon gas superheat by day and night (default none).
    pub top_superheat: Superheat,
    /// Middle balloon gas superheat by day and night (default none).
    pub middle_superheat: Superheat,
    /// Where the sun is reckoned from (needed only with a superheat).
    pub site: Option<GeoPosition>,
}
