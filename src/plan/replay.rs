//! The replay plan: a scenario's fixed system flown through a wind series
//! ([`crate::mission::replay`]), or through every member of an ensemble
//! ([`crate::mission::ensemble`]), with the options checked and the wind read once.
//!
//! # Example
//! ```
//! use std::sync::atomic::AtomicBool;
//! use stratotether::plan::replay::{ReplayOverrides, ReplayPlan};
//! use stratotether::scenario::load::Scenario;
//!
//! let scenario = Scenario::load("scenarios/t1.toml".as_ref())?;
//! let mut overrides = ReplayOverrides::default();
//! overrides.flight.range.to = Some("2019-07-02T18:00:00Z".parse()?);
//! let plan = ReplayPlan::new(&scenario, overrides)?;
//! let done = plan.run(&mut (), &AtomicBool::new(false))?;
//! let report = done.report(None);
//! assert_eq!((report.instants, report.held), (8, 8));
//! assert!(report.ksf.unwrap().min > 3.1);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use super::flight::{Flight, FlightOverrides, FlownWind};
use super::PlanError;
#[cfg(feature = "mcap")]
use crate::log::{ensemble::EnsembleFile, replay::McapInfo, replay_files::ReplayFiles};
use crate::mission::ensemble::{replay_ensemble, Ensemble, EnsembleReplay, InstantSpread};
use crate::mission::events::EventThresholds;
use crate::mission::replay::{replay, replay_stream, Range, Replay, ReplaySettings, ReplaySummary};
use crate::observe::Observer;
#[cfg(feature = "mcap")]
use crate::output::OutputError;
use crate::physics::atmosphere::STANDARD_GRAVITY_M_S2;
use crate::weather::series::WindSeries;
use crate::weather::time::{utc_rfc3339, utc_text};
use serde::Serialize;
#[cfg(feature = "mcap")]
use std::path::Path;
use std::sync::atomic::AtomicBool;

/// What a replay takes besides the scenario.
#[derive(Debug, Clone)]
pub struct ReplayOverrides {
    /// The wind and the stretch of it.
    pub flight: FlightOverrides,
    /// Apply the helium leak (default true; `--no-leak` is false).
    pub leak: bool,
    /// θ(h_gnd) warning of the events, degrees (`--theta-warning-deg`; default the scenario's
    /// `events.theta_warning_deg`).
    pub theta_warning_deg: Option<f64>,
    /// Log the tether and wind profiles only every N-th instant and at every instant that cannot
    /// hold (`--profile-every`, default 1: every instant).
    pub profile_every: usize,
}

impl Default for ReplayOverrides {
    fn default() -> Self {
        Self { flight: FlightOverrides::default(), leak: true, theta_warning_deg: None, profile_every: 1 }
    }
}

/// A replay ready to run: the flight with its wind checked, the settings and the event thresholds.
#[derive(Debug)]
pub struct ReplayPlan {
    flight: Flight<FlownWind>,
    settings: ReplaySettings,
    events: EventThresholds,
    profile_every: usize,
}

/// The replay's settings: leakage unless switched off, the scenario's density source and solver.
fn settings(scenario: &crate::scenario::load::Scenario, leak: bool) -> ReplaySettings {
    ReplaySettings { leakage: leak, density: scenario.density, solver: scenario.solver, ..ReplaySettings::default() }
}

/// The event thresholds: the scenario's, with the θ(h_gnd) warning overridden, checked.
fn events(scenario: &crate::scenario::load::Scenario, theta: Option<f64>) -> Result<EventThresholds, PlanError> {
    let mut events = scenario.events;
    if let Some(theta) = theta {
        if !(theta.is_finite() && (0.0..=90.0).contains(&theta)) {
            return Err(PlanError::Invalid {
                option: "--theta-warning-deg",
                value: theta.to_string(),
                rule: "must be an angle from 0 to 90°".into(),
            });
        }
        events.theta_warning_deg = theta;
    }
    Ok(events)
}

fn check_profile_every(n: usize) -> Result<(), PlanError> {
    if n == 0 {
        return Err(PlanError::Invalid {
            option: "--profile-every",
            value: "0".into(),
            rule: "must be a whole number of instants ≥ 1".into(),
        });
    }
    Ok(())
}

impl ReplayPlan {
    /// Checks the options, reads (or surveys) the wind once and checks that it can be flown.
    pub fn new(scenario: &crate::scenario::load::Scenario, overrides: ReplayOverrides) -> Result<Self, PlanError> {
        let events = events(scenario, overrides.theta_warning_deg)?;
        check_profile_every(overrides.profile_every)?;
        let flight = Flight::survey(scenario, &overrides.flight)?;
        Ok(Self {
            settings: settings(&flight.scenario, overrides.leak),
            flight,
            events,
            profile_every: overrides.profile_every,
        })
    }

    /// The flight (scenario, mission, wind file, provenance, notices).
    pub fn flight(&self) -> &Flight<FlownWind> {
        &self.flight
    }

    /// The event thresholds.
    pub fn events(&self) -> EventThresholds {
        self.events
    }

    /// Every how many instants the profiles are logged.
    pub fn profile_every(&self) -> usize {
        self.profile_every
    }

    /// The replay's MCAP log at `mcap` and CSV rows at `csv` (either or both), opened as
    /// temporaries with the flight's provenance, system and event thresholds, to be fed as the
    /// run's observers and committed after it ([`ReplayFiles`]; feature `mcap`).
    #[cfg(feature = "mcap")]
    pub fn files(&self, mcap: Option<&Path>, csv: Option<&Path>) -> Result<ReplayFiles, OutputError> {
        let flight = &self.flight;
        let info = McapInfo {
            provenance: flight.provenance(),
            system: flight.mission.system,
            ground_altitude_m: flight.mission.ground_altitude_m,
            design_safety_factor: flight.design_safety_factor,
            events: self.events,
        };
        ReplayFiles::create(info, self.profile_every, mcap, csv)
    }

    /// The settings the replay runs with.
    pub fn settings(&self) -> &ReplaySettings {
        &self.settings
    }

    /// The number of instants the replay will fly.
    pub fn instants(&self) -> usize {
        self.flight.wind.len()
    }

    /// Replays the flight, each record to `observer` in time order; `stop` ends the run after the
    /// current batch with every finished record delivered.
    pub fn run(self, observer: &mut dyn Observer<Replay>, stop: &AtomicBool) -> Result<ReplayDone, PlanError> {
        let Self { flight, settings, .. } = self;
        let span = flight.wind.span();
        let (flight, wind) = flight.into_parts();
        let summary = match wind {
            FlownWind::Held(series) => replay(&flight.mission, &series, &settings, observer, stop)?,
            FlownWind::Surveyed(surveyed) => {
                let selected = surveyed.survey.selected;
                let mut instants = surveyed.instants().map_err(|source| PlanError::Wind {
                    context: flight.wind_path.display().to_string(),
                    source: Box::new(source),
                })?;
                replay_stream(&flight.mission, &mut *instants, selected, &settings, observer, stop)?
            }
        };
        Ok(ReplayDone { flight, summary, span })
    }
}

/// A finished (or stopped) replay: its flight and summary.
#[derive(Debug, Clone)]
pub struct ReplayDone {
    /// The flight without its wind.
    pub flight: Flight<()>,
    /// What the replay found.
    pub summary: ReplaySummary,
    /// The first and last valid time of the series flown.
    pub span: Option<(chrono::DateTime<chrono::Utc>, chrono::DateTime<chrono::Utc>)>,
}

/// A failed instant in the report.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FailedInstant {
    /// Valid time, RFC 3339 UTC.
    pub time: String,
    /// The failure's code (`tension_vanishes`, `tether_breaks`, …).
    pub reason: &'static str,
    /// The failure in words, with its numbers.
    pub message: String,
    /// Altitude where it happened, m.
    pub altitude_m: f64,
}

/// An instant over a balloon's overpressure rating (burst risk).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct OverRatingInstant {
    /// Valid time, RFC 3339 UTC.
    pub time: String,
    /// `top` or `middle`.
    pub balloon: &'static str,
    /// Its overpressure, Pa.
    pub superpressure_pa: f64,
}

/// What a replay found, in the units a user reads (the `summary` of `replay --format json`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ReplayReport {
    /// Scenario name.
    pub scenario: String,
    /// The wind file.
    pub wind: String,
    /// Its SHA-256, hex.
    pub wind_sha256: String,
    /// Notices (synthetic data, profiles above the ground).
    pub notices: Vec<String>,
    /// Instants in the series flown.
    pub instants: usize,
    /// Instants delivered (fewer when stopped).
    pub delivered: usize,
    /// Instants held.
    pub held: usize,
    /// Whether a stop ended the replay early.
    pub interrupted: bool,
    /// Instants that cannot hold.
    pub failed: usize,
    /// The first of them (all, unless the report was asked for fewer).
    pub failed_instants: Vec<FailedInstant>,
    /// Max tension over the held instants, kgf.
    pub max_tension_kgf: Option<Range>,
    /// K_SF.
    pub ksf: Option<Range>,
    /// θ(h_gnd), degrees.
    pub theta_ground_deg: Option<Range>,
    /// Tether length paid out, m.
    pub tether_length_m: Option<Range>,
    /// Tether length under tension, m.
    pub stretched_tether_length_m: Option<Range>,
    /// Middle balloon altitude, m.
    pub middle_altitude_m: Option<Range>,
    /// Fastest winch, m/h.
    pub max_payout_rate_m_per_h: Option<f64>,
    /// Helium the top balloon lost, kg.
    pub top_helium_lost_kg: f64,
    /// Helium the middle balloon lost, kg.
    pub middle_helium_lost_kg: f64,
    /// Top balloon net lift at the target, first instant, kgf.
    pub top_net_lift_first_kgf: f64,
    /// The same at the last instant, kgf.
    pub top_net_lift_last_kgf: f64,
    /// Gas model of the top balloon.
    pub top_gas: &'static str,
    /// Gas model of the middle balloon.
    pub middle_gas: Option<&'static str>,
    /// Helium the top balloon vented, kg.
    pub top_helium_vented_kg: f64,
    /// Helium the middle balloon vented, kg.
    pub middle_helium_vented_kg: f64,
    /// Top balloon overpressure, Pa.
    pub top_superpressure_pa: Option<Range>,
    /// Middle balloon overpressure, Pa.
    pub middle_superpressure_pa: Option<Range>,
    /// Instants over a rating.
    pub over_rating_instants: Vec<OverRatingInstant>,
    /// Equilibrium solves done.
    pub solves: usize,
}

impl ReplayDone {
    /// The report, naming at most `failed_shown` failed instants (`None`: all; a decade can fail
    /// at tens of thousands of instants, and a table shows five).
    pub fn report(&self, failed_shown: Option<usize>) -> ReplayReport {
        let (summary, flight) = (&self.summary, &self.flight);
        let mission = &flight.mission;
        ReplayReport {
            scenario: flight.scenario.name.clone(),
            wind: flight.wind_path.display().to_string(),
            wind_sha256: flight.wind_sha256.clone(),
            notices: flight.notices.clone(),
            instants: summary.instants,
            delivered: summary.delivered,
            held: summary.delivered - summary.failed.len(),
            interrupted: summary.interrupted,
            failed: summary.failed.len(),
            failed_instants: summary
                .failed
                .iter()
                .take(failed_shown.unwrap_or(usize::MAX))
                .map(|(t, f)| FailedInstant {
                    time: utc_text(*t),
                    reason: f.reason.code(),
                    message: f.to_string(),
                    altitude_m: f.altitude_m,
                })
                .collect(),
            max_tension_kgf: summary.max_tension_kgf.get(),
            ksf: summary.ksf.get(),
            theta_ground_deg: summary.theta_ground_deg.get(),
            tether_length_m: summary.tether_length_m.get(),
            stretched_tether_length_m: summary.stretched_tether_length_m.get(),
            middle_altitude_m: summary.middle_altitude_m.get(),
            max_payout_rate_m_per_h: summary.max_payout_rate_m_per_h,
            top_helium_lost_kg: summary.helium_lost_kg.0,
            middle_helium_lost_kg: summary.helium_lost_kg.1,
            top_net_lift_first_kgf: summary.top_net_lift_n.0 / STANDARD_GRAVITY_M_S2,
            top_net_lift_last_kgf: summary.top_net_lift_n.1 / STANDARD_GRAVITY_M_S2,
            top_gas: mission.system.top.gas.name(),
            middle_gas: mission.system.middle.map(|m| m.balloon.gas.name()),
            top_helium_vented_kg: summary.helium_vented_kg.0,
            middle_helium_vented_kg: summary.helium_vented_kg.1,
            top_superpressure_pa: summary.top_superpressure_pa.get(),
            middle_superpressure_pa: summary.middle_superpressure_pa.get(),
            over_rating_instants: summary
                .over_rating
                .iter()
                .map(|(t, balloon, dp)| OverRatingInstant { time: utc_rfc3339(*t), balloon, superpressure_pa: *dp })
                .collect(),
            solves: summary.solves,
        }
    }
}

/// Every member of an ensemble replayed, ready to run.
#[derive(Debug)]
pub struct EnsembleReplayPlan {
    flight: Flight<()>,
    members: Vec<(i64, WindSeries)>,
    settings: ReplaySettings,
}

impl EnsembleReplayPlan {
    /// The same checks as [`ReplayPlan::new`], for every member of the wind file, read once.
    pub fn new(scenario: &crate::scenario::load::Scenario, overrides: ReplayOverrides) -> Result<Self, PlanError> {
        events(scenario, overrides.theta_warning_deg)?;
        check_profile_every(overrides.profile_every)?;
        let (flight, members) = Flight::load_members(scenario, &overrides.flight)?;
        let settings = settings(&flight.scenario, overrides.leak);
        Ok(Self { flight: flight.into_parts().0, members, settings })
    }

    /// The flight of the first member (scenario, mission, provenance, notices).
    pub fn flight(&self) -> &Flight<()> {
        &self.flight
    }

    /// The members.
    pub fn members(&self) -> Vec<i64> {
        self.members.iter().map(|(m, _)| *m).collect()
    }

    /// The ensemble's MCAP log at `mcap`, opened as a temporary with the flight's provenance and
    /// the members, to be fed as the run's observer and committed after it (feature `mcap`).
    #[cfg(feature = "mcap")]
    pub fn log(&self, mcap: &Path) -> Result<EnsembleFile, OutputError> {
        let mut metadata = self.flight.provenance().metadata();
        metadata.insert("members".into(), self.members().iter().map(i64::to_string).collect::<Vec<_>>().join(","));
        EnsembleFile::create(mcap, metadata)
    }

    /// Replays every member, then delivers each instant's spread to `observer` in time order;
    /// `stop` ends the run early (the spread covers the instants every member reached).
    pub fn run(self, observer: &mut dyn Observer<Ensemble>, stop: &AtomicBool) -> Result<EnsembleDone, PlanError> {
        let ensemble = replay_ensemble(&self.flight.mission, &self.members, &self.settings, observer, stop)?;
        Ok(EnsembleDone { flight: self.flight, ensemble })
    }
}

/// A finished ensemble replay.
#[derive(Debug, Clone)]
pub struct EnsembleDone {
    /// The flight of the first member.
    pub flight: Flight<()>,
    /// Every member's replay and the spread.
    pub ensemble: EnsembleReplay,
}

/// One member's count in the ensemble report.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MemberCount {
    /// The member.
    pub member: i64,
    /// Instants delivered.
    pub delivered: usize,
    /// Instants held.
    pub held: usize,
}

/// The ensemble part of the report.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EnsembleSection {
    /// The members.
    pub members: Vec<i64>,
    /// Each member's count.
    pub per_member: Vec<MemberCount>,
    /// Whether a stop ended a member's replay early.
    pub interrupted: bool,
    /// The spread at each instant.
    pub spread: Vec<InstantSpread>,
}

/// What an ensemble replay found (`replay --members all --format json` without the files).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EnsembleReport {
    /// Scenario name.
    pub scenario: String,
    /// The wind file.
    pub wind: String,
    /// Notices.
    pub notices: Vec<String>,
    /// The members and the spread.
    pub ensemble: EnsembleSection,
}

impl EnsembleDone {
    /// The report.
    pub fn report(&self) -> EnsembleReport {
        let e = &self.ensemble;
        EnsembleReport {
            scenario: self.flight.scenario.name.clone(),
            wind: self.flight.wind_path.display().to_string(),
            notices: self.flight.notices.clone(),
            ensemble: EnsembleSection {
                members: e.members.clone(),
                per_member: e
                    .members
                    .iter()
                    .zip(&e.summaries)
                    .map(|(&member, s)| MemberCount {
                        member,
                        delivered: s.delivered,
                        held: s.delivered - s.failed.len(),
                    })
                    .collect(),
                interrupted: e.interrupted,
                spread: e.spread.clone(),
            },
        }
    }

    /// Whether any member held at any instant.
    pub fn held_any(&self) -> bool {
        self.ensemble.spread.iter().any(|s| s.held > 0)
    }
}
