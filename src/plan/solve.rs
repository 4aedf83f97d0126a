//! The solve plan: one static equilibrium (Eqs. 12–17) of the system a scenario flies — its flight
//! system, or else its `[design]` designed at the envelope's maximum wind — under one level of
//! its wind envelope, with the top balloon held at the target altitude.
//!
//! Checked before the solve: the envelope and the level ([`super::envelope`]), the system, and
//! that the envelope reaches the top balloon. A system that cannot hold is a result (the report's
//! `status` is `failed`), not an error.
//!
//! # Example
//! ```
//! use stratotether::plan::solve::{SolveOverrides, SolvePlan};
//! use stratotether::scenario::load::Scenario;
//!
//! let scenario = Scenario::load("scenarios/t1.toml".as_ref())?;
//! let overrides = SolveOverrides { level: "p90".into(), ..SolveOverrides::default() };
//! let report = SolvePlan::new(&scenario, overrides)?.run()?.report();
//! assert_eq!((report.status, report.envelope_scale), ("ok", Some(0.745)));
//! assert!(report.ksf.unwrap() > 3.0);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use super::envelope::EnvelopeScenario;
use super::PlanError;
use crate::numerics::text::grouped;
use crate::physics::atmosphere::STANDARD_GRAVITY_M_S2 as G;
use crate::physics::environment::Environment;
use crate::physics::equilibrium::{
    solve_equilibrium, start_load, Failure, FailureReason, Solution, SolveOutcome, SolverSettings, TetherSystem,
};
use crate::scenario::load::Scenario;
use crate::studies::solve::middle_off_tether;
use serde::Serialize;
use std::path::PathBuf;

/// A wind profile to solve in instead of an envelope level (a Python caller's Dataset at one
/// time, a profile of a series), with the name the report gives it.
#[derive(Debug, Clone, PartialEq)]
pub struct NamedProfile {
    /// What the report calls it (`envelope_level`).
    pub name: String,
    /// The profile.
    pub profile: crate::physics::wind::WindProfile,
}

/// What a solve takes besides the scenario.
#[derive(Debug, Clone, PartialEq)]
pub struct SolveOverrides {
    /// An envelope file instead of the scenario's `[wind] envelope` (`--wind-envelope FILE`;
    /// default none).
    pub envelope_file: Option<PathBuf>,
    /// The envelope level: `max`, a quantile of the file (`p90`) or a scale on the maximum curve
    /// (`0.85`) (`--envelope LEVEL`; default `max`).
    pub level: String,
    /// Stretch the tether by |T|/EA even if the scenario's `[tether] elastic` is off (`--elastic`;
    /// default false).
    pub elastic: bool,
    /// A profile to solve in instead of the envelope level (default none). The envelope is then
    /// read only if the scenario names one or needs it to design its system.
    pub profile: Option<NamedProfile>,
}

impl Default for SolveOverrides {
    fn default() -> Self {
        Self { envelope_file: None, level: "max".into(), elastic: false, profile: None }
    }
}

/// The wind a solve is made in: an envelope level or a profile given.
#[derive(Debug, Clone, PartialEq)]
pub struct SolveWind {
    /// The envelope level (`max`, `p90`, `0.85`) or the profile's name.
    pub label: String,
    /// The level's scale on the envelope's maximum curve (none for a profile given).
    pub scale: Option<f64>,
    /// The profile.
    pub profile: crate::physics::wind::WindProfile,
}

/// A solve ready to run.
#[derive(Debug, Clone)]
pub struct SolvePlan {
    scenario: Scenario,
    envelope: Option<EnvelopeScenario>,
    wind: SolveWind,
    system: TetherSystem,
    top_altitude_m: f64,
    settings: SolverSettings,
}

impl SolvePlan {
    /// Reads the envelope, resolves the level and the system flown, and checks that the wind
    /// reaches the top balloon.
    pub fn new(scenario: &Scenario, overrides: SolveOverrides) -> Result<Self, PlanError> {
        let needs_envelope = overrides.profile.is_none()
            || overrides.envelope_file.is_some()
            || scenario.envelope_path.is_some()
            || scenario.flight.is_none();
        let envelope =
            needs_envelope.then(|| EnvelopeScenario::load(scenario, overrides.envelope_file.as_deref())).transpose()?;
        let (wind, (system, top_altitude_m)) = match (overrides.profile, &envelope) {
            (Some(p), envelope) => {
                let flown = match envelope {
                    Some(e) => e.flown_system()?,
                    None => {
                        let flight = scenario.require_flight()?;
                        (flight.system, flight.target_altitude_m)
                    }
                };
                (SolveWind { label: p.name, scale: None, profile: p.profile }, flown)
            }
            (None, Some(e)) => {
                let level = e.level(&overrides.level)?;
                (
                    SolveWind { label: level.level.to_string(), scale: Some(level.scale), profile: level.profile },
                    e.flown_system()?,
                )
            }
            (None, None) => unreachable!("an envelope level needs the envelope"),
        };
        let environment = Environment::new(&wind.profile, scenario.density)?;
        // The solver's own rule for a profile that ends below the top (its first step).
        if let Err(Failure { reason: FailureReason::ProfileTooLow { profile_top_m }, .. }) =
            start_load(&system.top, &environment, top_altitude_m)
        {
            let envelope = match (&envelope, wind.scale) {
                (Some(e), Some(_)) => e.envelope_path.clone(),
                _ => PathBuf::from(&wind.label),
            };
            return Err(PlanError::EnvelopeTooLow { envelope, profile_top_m, top_altitude_m });
        }
        let settings =
            SolverSettings { elastic_tether: scenario.solver.elastic_tether || overrides.elastic, ..scenario.solver };
        Ok(Self { scenario: scenario.clone(), envelope, wind, system, top_altitude_m, settings })
    }

    /// The scenario's envelope (none when a profile was given and the scenario needs none).
    pub fn envelope(&self) -> Option<&EnvelopeScenario> {
        self.envelope.as_ref()
    }

    /// Solves the equilibrium.
    pub fn run(self) -> Result<SolveDone, PlanError> {
        let Self { scenario, envelope, wind, system, top_altitude_m, settings } = self;
        let environment = Environment::new(&wind.profile, scenario.density)?;
        let ground_m = scenario.site.ground_altitude_m;
        let outcome = solve_equilibrium(&system, &environment, top_altitude_m, ground_m, &settings)
            .map_err(|source| PlanError::Solve { context: scenario.path.display().to_string(), source })?;
        let elastic_tether = settings.elastic_tether;
        Ok(SolveDone { scenario, envelope, wind, system, top_altitude_m, elastic_tether, outcome })
    }
}

/// A finished solve.
#[derive(Debug, Clone)]
pub struct SolveDone {
    /// The scenario.
    pub scenario: Scenario,
    /// Its envelope, if read.
    pub envelope: Option<EnvelopeScenario>,
    /// The wind solved in.
    pub wind: SolveWind,
    /// The system solved.
    pub system: TetherSystem,
    /// The top balloon's altitude, m.
    pub top_altitude_m: f64,
    /// Whether the tether was stretched by |T|/EA.
    pub elastic_tether: bool,
    /// The equilibrium, or why the system cannot hold.
    pub outcome: SolveOutcome,
}

/// Why a solve cannot hold, in the report.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FailureReport {
    /// The failure's code (`tension_vanishes`, `tether_breaks`, …).
    pub reason: &'static str,
    /// The failure in words, with its numbers.
    pub message: String,
    /// Altitude where it happened, m.
    pub altitude_m: f64,
    /// Tether length below the top balloon where it happened, m.
    pub arc_length_m: f64,
}

impl From<&Failure> for FailureReport {
    fn from(f: &Failure) -> Self {
        Self {
            reason: f.reason.code(),
            message: f.reason.to_string(),
            altitude_m: f.altitude_m,
            arc_length_m: f.arc_length_m,
        }
    }
}

/// One equilibrium in the units a user reads (`solve --format json`; `None` where it failed).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SolveReport {
    /// Scenario name.
    pub scenario: String,
    /// The envelope level (`max`, `p90`, `0.85`), or the name of the profile given.
    pub envelope_level: String,
    /// Its scale on the maximum curve (none for a profile given).
    pub envelope_scale: Option<f64>,
    /// The top balloon's altitude, m.
    pub top_altitude_m: f64,
    /// `ok` or `failed`.
    pub status: &'static str,
    /// Why it cannot hold.
    pub failure: Option<FailureReport>,
    /// Tether length paid out, m.
    pub tether_length_m: Option<f64>,
    /// Whether the tether was stretched by |T|/EA.
    pub elastic_tether: bool,
    /// Tether length under tension, m.
    pub stretched_tether_length_m: Option<f64>,
    /// Largest tension, kgf.
    pub max_tension_kgf: Option<f64>,
    /// Largest tension, N.
    pub max_tension_n: Option<f64>,
    /// Where it is, m.
    pub max_tension_altitude_m: Option<f64>,
    /// Safety factor F_break / max tension.
    pub ksf: Option<f64>,
    /// θ(h_gnd), degrees.
    pub theta_ground_deg: Option<f64>,
    /// Middle balloon altitude, m.
    pub middle_altitude_m: Option<f64>,
    /// Tension at the winch, east, north, up, N.
    pub ground_tension_n: Option<[f64; 3]>,
    /// Top balloon east and north of the winch, m.
    pub top_offset_m: Option<[f64; 2]>,
    /// Middle balloon east and north of the winch, m.
    pub middle_offset_m: Option<[f64; 2]>,
    /// Notices (reconstructed envelope, middle balloon off the tether).
    pub notices: Vec<String>,
}

impl SolveReport {
    /// The tension at the winch, east, north, up, kgf.
    pub fn ground_tension_kgf(&self) -> Option<[f64; 3]> {
        self.ground_tension_n.map(|t| t.map(|c| c / G))
    }
}

impl SolveDone {
    /// The solution, if the system held.
    pub fn solution(&self) -> Option<&Solution> {
        self.outcome.solution()
    }

    /// Why the system cannot hold, if it cannot.
    pub fn failure(&self) -> Option<&Failure> {
        self.outcome.failure()
    }

    /// The report.
    pub fn report(&self) -> SolveReport {
        let solution = self.solution();
        let mut notices = self.envelope.as_ref().map_or_else(Vec::new, |e| e.notices().to_vec());
        if let Some((l12, paid_out)) = solution.and_then(|s| middle_off_tether(&self.system, s)) {
            notices.push(format!(
                "the middle balloon is not on the tether: L₁₂ = {} m is longer than the {} m paid out",
                grouped(l12, 0),
                grouped(paid_out, 0)
            ));
        }
        SolveReport {
            scenario: self.scenario.name.clone(),
            envelope_level: self.wind.label.clone(),
            envelope_scale: self.wind.scale,
            top_altitude_m: self.top_altitude_m,
            status: if solution.is_some() { "ok" } else { "failed" },
            failure: self.failure().map(FailureReport::from),
            tether_length_m: solution.map(|s| s.tether_length_m),
            elastic_tether: self.elastic_tether,
            stretched_tether_length_m: solution.map(|s| s.stretched_tether_length_m),
            max_tension_kgf: solution.map(|s| s.max_tension_n / G),
            max_tension_n: solution.map(|s| s.max_tension_n),
            max_tension_altitude_m: solution.map(|s| s.max_tension_altitude_m),
            ksf: solution.map(Solution::safety_factor),
            theta_ground_deg: solution.map(Solution::ground_angle_deg),
            middle_altitude_m: solution.and_then(|s| s.middle.map(|m| m.altitude_m)),
            ground_tension_n: solution.map(|s| s.ground_tension_n.into()),
            top_offset_m: solution.map(|s| s.top_offset_m.into()),
            middle_offset_m: solution.and_then(|s| s.middle.map(|m| m.offset_m.into())),
            notices,
        }
    }
}
