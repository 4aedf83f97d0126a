//! One profile evaluated: its launch class with the criterion that decided it (the launch
//! screen's [`screen_instant`], quasi-static or dynamic) and the hold check at the target for a
//! fresh fill (the replay's first instant without leak: the static solve of docs/model.md §5 with
//! the gas and superheat the replay gives it). A unit's profiles are evaluated in parallel
//! batches; the result's rows are in time order and do not depend on the thread count or the
//! batches. This is the entry a distributed worker calls on profiles it holds in memory.

use super::plan::{ClimatologyError, ClimatologyPlan};
use super::units::Site;
use crate::launch::screen::{screen_instant, ClassReason, LaunchClass};
use crate::mission::flight::Mission;
use crate::mission::replay::{replay, Replay, ReplayInstant};
use crate::numerics::parallel::*;
use crate::observe::{Observer, ObserverError};
use crate::physics::environment::Environment;
use crate::physics::equilibrium::SolveOutcome;
use crate::weather::series::{WindInstant, WindSeries};
use crate::weather::time::utc_text;
use chrono::{DateTime, Utc};
use std::sync::atomic::AtomicBool;

/// Profiles evaluated in parallel at a time (each is a lift-off and a solve; the batch bounds
/// what a stream holds).
pub const BATCH_PROFILES: usize = 512;

/// One profile's result.
#[derive(Debug, Clone, PartialEq)]
pub struct ProfileRow {
    /// Valid time, UTC.
    pub time: DateTime<Utc>,
    /// The launch class (by the dynamic peak with `dynamic`).
    pub class: LaunchClass,
    /// The criterion that decided it: `tension`, `ascent_fails`, `surface_wind`, `low_level_wind`
    /// ([`ClassReason::code`]).
    pub reason: &'static str,
    /// The peak tension that decides the class over the allowable tension (`None`: no peak held).
    pub ratio_to_allowable: Option<f64>,
    /// The deciding peak tension, N.
    pub max_tension_n: Option<f64>,
    /// The class by the quasi-static ascent (equal to `class` unless dynamic).
    pub quasi_static_class: LaunchClass,
    /// Wind speed at the winch, m/s.
    pub surface_wind_m_s: f64,
    /// Largest wind speed in the low-level band, m/s.
    pub low_level_wind_m_s: f64,
    /// The hold check: held at the target with a fresh fill.
    pub held: bool,
    /// Why it cannot hold ([`crate::physics::equilibrium::FailureReason::code`]), if not held.
    pub hold_failure: Option<String>,
    /// K_SF of the held equilibrium.
    pub ksf: Option<f64>,
    /// θ(h_gnd) of the held equilibrium, degrees.
    pub theta_ground_deg: Option<f64>,
    /// Middle balloon altitude of the held equilibrium, m.
    pub middle_altitude_m: Option<f64>,
}

/// A site's evaluated profiles (a unit, or any chunk of its profiles).
#[derive(Debug, Clone, PartialEq)]
pub struct UnitResult {
    /// The site.
    pub site: Site,
    /// One row per profile, in time order.
    pub rows: Vec<ProfileRow>,
}

/// The reason codes a launch class can carry, as [`ClassReason::code`] names them.
pub fn reason_codes() -> [&'static str; 5] {
    [
        ClassReason::Tension { ratio_to_allowable: 0.0 }.code(),
        ClassReason::AscentFails.code(),
        ClassReason::TetherBreaks { tension_n: 0.0, breaking_force_n: 0.0, top_altitude_m: 0.0 }.code(),
        ClassReason::SurfaceWind { wind_m_s: 0.0, limit_m_s: 0.0 }.code(),
        ClassReason::LowLevelWind { wind_m_s: 0.0, limit_m_s: 0.0, height_m: 0.0 }.code(),
    ]
}

/// The class named `name` (`safe`, `marginal`, `dangerous`).
pub fn class_named(name: &str) -> Option<LaunchClass> {
    [LaunchClass::Safe, LaunchClass::Marginal, LaunchClass::Dangerous].into_iter().find(|c| c.name() == name)
}

/// Takes the one record of a one-instant replay.
struct Take(Option<SolveOutcome>);

impl Observer<Replay> for Take {
    fn record(&mut self, ReplayInstant { record, .. }: &ReplayInstant<'_>) -> Result<(), ObserverError> {
        self.0 = Some(record.outcome.clone());
        Ok(())
    }
}

/// Evaluates one profile at `site` (whose mission is `mission`, [`ClimatologyPlan::mission_at`]).
pub fn evaluate_profile(
    plan: &ClimatologyPlan,
    site: &Site,
    mission: &Mission,
    instant: &WindInstant,
) -> Result<ProfileRow, ClimatologyError> {
    let at = || (site.name.clone(), utc_text(instant.time));
    let screen_error = |source| {
        let (site, time) = at();
        ClimatologyError::Screen { site, time, source: Box::new(source) }
    };
    let environment = Environment::new(&instant.profile, plan.hold.density).map_err(|e| screen_error(e.into()))?;
    let launch =
        screen_instant(mission, instant.time, &environment, &plan.screen, &plan.thresholds).map_err(screen_error)?;
    // The hold check is the replay's first instant (fresh fill, no leak yet), so that it equals
    // `replay` on the same profile, superheat and all.
    let hold_error = |source| {
        let (site, time) = at();
        ClimatologyError::Hold { site, time, source }
    };
    let one = WindSeries::new(vec![instant.clone()])
        .map_err(|source| ClimatologyError::Series { site: site.name.clone(), source })?;
    let mut take = Take(None);
    replay(mission, &one, &plan.hold, &mut take, &AtomicBool::new(false)).map_err(hold_error)?;
    let outcome = take.0.ok_or_else(|| ClimatologyError::Input(format!("site {}: no hold record", site.name)))?;
    let peak_n = launch.max_tension_n();
    let solution = outcome.solution();
    Ok(ProfileRow {
        time: instant.time,
        class: launch.class,
        reason: launch.reason.code(),
        ratio_to_allowable: peak_n.map(|t| t / plan.thresholds.allowable_tension_n),
        max_tension_n: peak_n,
        quasi_static_class: launch.quasi_static_class,
        surface_wind_m_s: launch.winds.surface_m_s,
        low_level_wind_m_s: launch.winds.low_level_m_s,
        held: solution.is_some(),
        hold_failure: match &outcome {
            SolveOutcome::CannotHold(f) => Some(f.reason.code().to_string()),
            SolveOutcome::Held(_) => None,
        },
        ksf: solution.map(|s| s.safety_factor()),
        theta_ground_deg: solution.map(|s| s.ground_angle_deg()),
        middle_altitude_m: solution.and_then(|s| s.middle).map(|m| m.altitude_m),
    })
}

/// Evaluates `profiles` (in time order) at `site`, in parallel batches of [`BATCH_PROFILES`].
/// Deterministic: the rows do not depend on the thread count.
pub fn evaluate_unit(
    plan: &ClimatologyPlan,
    site: &Site,
    profiles: impl IntoIterator<Item = WindInstant>,
) -> Result<UnitResult, ClimatologyError> {
    evaluate_stream(plan, site, profiles.into_iter().map(Ok))
}

/// [`evaluate_unit`] over profiles read as it goes: at most a batch is held besides the rows; a
/// profile that fails to read ends it with that error.
pub fn evaluate_stream(
    plan: &ClimatologyPlan,
    site: &Site,
    profiles: impl Iterator<Item = Result<WindInstant, ClimatologyError>>,
) -> Result<UnitResult, ClimatologyError> {
    let mission = plan.mission_at(site);
    let mut rows: Vec<ProfileRow> = Vec::new();
    let mut batch: Vec<WindInstant> = Vec::with_capacity(BATCH_PROFILES);
    let mut last: Option<DateTime<Utc>> = None;
    let flush = |batch: &mut Vec<WindInstant>, rows: &mut Vec<ProfileRow>| -> Result<(), ClimatologyError> {
        let done: Vec<Result<ProfileRow, ClimatologyError>> =
            batch.par_iter().map(|i| evaluate_profile(plan, site, &mission, i)).collect();
        batch.clear();
        for row in done {
            rows.push(row?);
        }
        Ok(())
    };
    for instant in profiles {
        let instant = instant?;
        if let Some(previous) = last.filter(|&p| instant.time <= p) {
            let source = if previous == instant.time {
                crate::weather::series::SeriesError::DuplicateTime { time: instant.time }
            } else {
                crate::weather::series::SeriesError::UnsortedTime { previous, next: instant.time }
            };
            return Err(ClimatologyError::Series { site: site.name.clone(), source });
        }
        last = Some(instant.time);
        batch.push(instant);
        if batch.len() == BATCH_PROFILES {
            flush(&mut batch, &mut rows)?;
        }
    }
    flush(&mut batch, &mut rows)?;
    Ok(UnitResult { site: site.clone(), rows })
}
