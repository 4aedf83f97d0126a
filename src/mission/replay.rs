//! Long-duration replay of a fixed system over a wind time series (§5.3; docs/model.md §7).
//!
//! At each instant: the helium masses after the time elapsed since the first instant (constant
//! leak rates, §5.3), the static solve with the winch holding the top balloon at the target
//! altitude (docs/model.md §5), and a record of what a mission log needs — tether length and the
//! winch's pay-out since the previous instant, the tension maximum and where it is, K_SF,
//! θ(h_gnd), ground tension, balloon altitudes and offsets, helium and net lifts, the profile.
//! Instants are solved in parallel (rayon) a batch at a time; records reach the observers in time
//! order, identical whatever the thread count. A failed instant is a record too, and the replay
//! goes on. The driver knows no observer: the MCAP and CSV writers and the progress bar sit
//! outside, and a stop flag ends the run between batches with every finished record delivered.
//!
//! The gas state is carried through time: each balloon's helium is
//! filled − leaked − vented. The gas temperature is the air's plus a superheat that follows the
//! sun at the site ([`crate::physics::solar`]). A zero-pressure balloon holds at most what fills
//! its design volume at the altitude where the equilibrium puts it; the excess vents for good.
//! Because the balloon's load already counts only the helium it can hold
//! ([`crate::physics::gas`]), the solve with the helium before venting *is* the fixed point: venting
//! to the capacity at the equilibrium altitude and solving again gives the same equilibrium (a
//! test checks it), so one solve per instant suffices. Venting changes every later instant, so a
//! batch is solved in parallel assuming no new venting; at the first instant that vents the
//! records after it are dropped and solved again from the new helium, in a window of a few
//! instants that doubles back to the batch size while nothing vents (the replay's `solves`
//! counts the work).

use super::flight::Mission;
use crate::numerics::parallel::*;
use crate::observe::{Observer, ObserverError, RunKind};
use crate::physics::atmosphere::STANDARD_GRAVITY_M_S2;
use crate::physics::environment::{DensitySource, Environment, EnvironmentError};
use crate::physics::equilibrium::{solve_equilibrium, Failure, Solution, SolveError, SolveOutcome, SolverSettings};
use crate::physics::gas::GasState;
use crate::physics::solar::sun_position;
use crate::physics::wind::WindProfile;
use crate::weather::series::{InstantStream, WindInstant, WindSeries};
use chrono::{DateTime, Utc};
use std::sync::atomic::{AtomicBool, Ordering};
use thiserror::Error;

/// Settings of a replay.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReplaySettings {
    /// Apply the helium leak (default true; false flies the helium the system starts with).
    pub leakage: bool,
    /// Density source (default: the standard atmosphere).
    pub density: DensitySource,
    /// Solver settings.
    pub solver: SolverSettings,
    /// Instants solved in parallel before their records are delivered (default 64): the most
    /// work an interruption can lose.
    pub batch_size: usize,
}

impl Default for ReplaySettings {
    fn default() -> Self {
        Self { leakage: true, density: DensitySource::Standard, solver: SolverSettings::default(), batch_size: 64 }
    }
}

/// Everything known about one instant of the replay.
#[derive(Debug, Clone, PartialEq)]
pub struct InstantRecord {
    /// Position in the series, from 0.
    pub index: usize,
    /// Valid time of the profile.
    pub time: DateTime<Utc>,
    /// Days since the first instant (the leakage clock).
    pub elapsed_days: f64,
    /// Top balloon helium, kg.
    pub top_helium_kg: f64,
    /// Middle balloon helium, kg.
    pub middle_helium_kg: Option<f64>,
    /// Top balloon net static lift at the target altitude, N.
    pub top_net_lift_n: f64,
    /// The top balloon's gas at this instant (after any venting).
    pub top_gas: BalloonGas,
    /// The middle balloon's gas at this instant (after any venting).
    pub middle_gas: Option<BalloonGas>,
    /// Solar elevation at the site, degrees (`None` without a site position).
    pub sun_elevation_deg: Option<f64>,
    /// The equilibrium, or why the system cannot hold.
    pub outcome: SolveOutcome,
    /// Tether paid out since the previous instant, m (negative: reeled in); `None` after a
    /// failed instant or at the first.
    pub payout_m: Option<f64>,
    /// The same per hour, m/h.
    pub payout_rate_m_per_h: Option<f64>,
}

impl InstantRecord {
    /// The solution, if the system held.
    pub fn solution(&self) -> Option<&Solution> {
        self.outcome.solution()
    }

    /// The failure, if it did not.
    pub fn failure(&self) -> Option<&Failure> {
        self.outcome.failure()
    }
}

/// One balloon's helium account and gas state at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BalloonGas {
    /// How the envelope holds its gas.
    pub model: crate::physics::gas::GasModel,
    /// Where the balloon is, m (`None`: the middle balloon of an instant that cannot hold).
    pub altitude_m: Option<f64>,
    /// Helium filled at launch, kg.
    pub filled_kg: f64,
    /// Helium inside now, kg: filled − leaked − vented.
    pub helium_kg: f64,
    /// Helium leaked since the first instant, kg (cumulative).
    pub leaked_kg: f64,
    /// Helium vented since the first instant, kg (cumulative; zero-pressure only).
    pub vented_kg: f64,
    /// Helium vented at this instant, kg.
    pub vented_now_kg: f64,
    /// The gas at the balloon's altitude after venting (`None` where the altitude is unknown).
    pub state: Option<GasState>,
}

/// The replay as a kind of run ([`crate::observe`]): observers start with the series (for a
/// streamed file, a series of its first instant), see every [`ReplayInstant`] in time order, and
/// finish with the [`ReplaySummary`]. An instant that cannot hold is notable: an observer that
/// sees only every N-th instant sees it too.
#[derive(Debug, Clone, Copy)]
pub struct Replay;

/// One instant as observers see it: the record and the wind profile it was solved in.
#[derive(Debug, Clone, PartialEq)]
pub struct ReplayInstant<'a> {
    /// The record.
    pub record: InstantRecord,
    /// The wind profile of the instant.
    pub wind: &'a WindProfile,
}

impl RunKind for Replay {
    type Start<'a> = WindSeries;
    type Record<'a> = ReplayInstant<'a>;
    type Summary<'a> = ReplaySummary;

    fn is_notable(instant: &ReplayInstant<'_>) -> bool {
        instant.record.failure().is_some()
    }
}

/// Why a replay could not run or stopped.
#[derive(Debug, Error)]
pub enum ReplayError {
    /// The system or its altitudes are invalid.
    #[error(transparent)]
    Solve(#[from] SolveError),
    /// Profile density was asked for and the series has no temperature and pressure.
    #[error(transparent)]
    Environment(#[from] EnvironmentError),
    /// The streamed wind source failed (a bad row further on in the file); the records before it
    /// were delivered.
    #[error("wind series, after {delivered} instants: {error}")]
    Source {
        /// Records delivered before the failure.
        delivered: usize,
        /// The source's error.
        error: ObserverError,
    },
    /// An observer failed (disk full, closed pipe…); the records before it were delivered.
    #[error("after {delivered} instants: {error}")]
    Observer {
        /// Records delivered before the failure.
        delivered: usize,
        /// The observer's error.
        error: ObserverError,
    },
}

/// Smallest and largest value of a quantity over the held instants.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Range {
    /// Smallest.
    pub min: f64,
    /// Largest.
    pub max: f64,
}

impl Range {
    fn empty() -> Self {
        Self { min: f64::INFINITY, max: f64::NEG_INFINITY }
    }

    fn add(&mut self, value: f64) {
        self.min = self.min.min(value);
        self.max = self.max.max(value);
    }

    /// `None` if no value was added.
    pub fn get(self) -> Option<Self> {
        (self.min <= self.max).then_some(self)
    }
}

/// What a replay found (the paper's Fig. 30 in numbers).
#[derive(Debug, Clone, PartialEq)]
pub struct ReplaySummary {
    /// Instants in the series.
    pub instants: usize,
    /// Instants delivered (fewer if stopped).
    pub delivered: usize,
    /// Failed instants: time and failure.
    pub failed: Vec<(DateTime<Utc>, Failure)>,
    /// Max tension, kgf.
    pub max_tension_kgf: Range,
    /// K_SF.
    pub ksf: Range,
    /// θ(h_gnd), degrees.
    pub theta_ground_deg: Range,
    /// Tether length, m.
    pub tether_length_m: Range,
    /// Tether length under tension, m (equal to the unstretched length unless the solver's
    /// `elastic_tether` is on).
    pub stretched_tether_length_m: Range,
    /// Middle balloon altitude, m.
    pub middle_altitude_m: Range,
    /// Largest winch speed, m/h (absolute).
    pub max_payout_rate_m_per_h: Option<f64>,
    /// Helium lost by the last delivered instant: top, middle, kg.
    pub helium_lost_kg: (f64, f64),
    /// Net static lift of the top balloon at the target altitude: first and last instant, N.
    pub top_net_lift_n: (f64, f64),
    /// Helium vented by the last delivered instant: top, middle, kg.
    pub helium_vented_kg: (f64, f64),
    /// Overpressure of the top balloon over the delivered instants, Pa.
    pub top_superpressure_pa: Range,
    /// Overpressure of the middle balloon over the held instants, Pa.
    pub middle_superpressure_pa: Range,
    /// Instants whose overpressure exceeds a balloon's rating (burst risk): time, balloon
    /// (`top` or `middle`), overpressure Pa.
    pub over_rating: Vec<(DateTime<Utc>, &'static str, f64)>,
    /// Equilibrium solves done, counting those dropped after a venting instant (≥ `delivered`).
    pub solves: usize,
    /// The stop flag ended the run early.
    pub interrupted: bool,
}

/// Replays `mission` over `series`, delivering each record to every observer in time order.
/// Setting `stop` ends the run after the current batch. Every observer is started before the
/// first instant and finished at the end, whether the run completed, was stopped or failed.
///
/// # Example
/// ```
/// use std::sync::atomic::AtomicBool;
/// use stratotether::prelude::*;
///
/// let scenario = Scenario::load("scenarios/t1.toml".as_ref())?;
/// let mission = scenario.mission()?;
/// let (month, _notices) = read_wind_series("scenarios/wind/siziwangqi-2019-07-synthetic.csv".as_ref(), None)?;
/// let first_day = month.between(None, Some(month.start() + chrono::TimeDelta::hours(18)))?;
/// let summary = replay(&mission, &first_day, &ReplaySettings::default(), &mut (), &AtomicBool::new(false))?;
/// assert_eq!(summary.delivered, 4);
/// assert!(summary.failed.is_empty());
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn replay(
    mission: &Mission,
    series: &WindSeries,
    settings: &ReplaySettings,
    observer: &mut dyn Observer<Replay>,
    stop: &AtomicBool,
) -> Result<ReplaySummary, ReplayError> {
    observer.start(series).map_err(|error| ReplayError::Observer { delivered: 0, error })?;
    let result = replay_records(mission, Source::Series(series.instants()), settings, observer, stop);
    finish(observer, result)
}

/// Finishes the observer, even after a failure; the run's error comes before the observer's.
fn finish(
    observer: &mut dyn Observer<Replay>,
    result: Result<ReplaySummary, ReplayError>,
) -> Result<ReplaySummary, ReplayError> {
    let finished = observer.finish(result.as_ref().ok());
    let summary = result?;
    let delivered = summary.delivered;
    finished.map_err(|error| ReplayError::Observer { delivered, error })?;
    Ok(summary)
}

/// Where the driver takes its instants from.
enum Source<'a> {
    /// A series in memory.
    Series(&'a [WindInstant]),
    /// The first instant, already read, and the rest as they come; `expected` instants in all.
    Stream { first: Vec<WindInstant>, rest: &'a mut InstantStream<'a>, expected: usize },
}

/// [`replay`] over instants read as it goes: at most a batch ([`ReplaySettings::batch_size`]) of
/// profiles is held at a time. `expected` is the number of instants the stream holds (for the
/// summary's `instants`; a first pass over the file counts them). The observers' `start` sees a
/// series of the first instant only. The records are the same as [`replay`]'s over the same
/// instants; a stream that fails ends the replay with [`ReplayError::Source`] after the records
/// before it were delivered.
pub fn replay_stream<'a>(
    mission: &Mission,
    instants: &'a mut InstantStream<'a>,
    expected: usize,
    settings: &ReplaySettings,
    observer: &mut dyn Observer<Replay>,
    stop: &AtomicBool,
) -> Result<ReplaySummary, ReplayError> {
    let first = match instants.next() {
        Some(Ok(first)) => first,
        Some(Err(error)) => return Err(ReplayError::Source { delivered: 0, error }),
        None => return Err(ReplayError::Source { delivered: 0, error: "the wind stream has no profiles".into() }),
    };
    let head =
        WindSeries::new(vec![first.clone()]).map_err(|e| ReplayError::Source { delivered: 0, error: e.into() })?;
    observer.start(&head).map_err(|error| ReplayError::Observer { delivered: 0, error })?;
    let source = Source::Stream { first: vec![first], rest: instants, expected };
    let result = replay_records(mission, source, settings, observer, stop);
    finish(observer, result)
}

/// The driver loop: solves the instants batch by batch and delivers their records.
fn replay_records(
    mission: &Mission,
    mut source: Source<'_>,
    settings: &ReplaySettings,
    observer: &mut dyn Observer<Replay>,
    stop: &AtomicBool,
) -> Result<ReplaySummary, ReplayError> {
    let (first, instants) = match &source {
        Source::Series(series) => (&series[0], series.len()),
        Source::Stream { first, expected, .. } => (&first[0], *expected),
    };
    let start = first.time;
    Environment::new(&first.profile, settings.density)?;
    let mut summary = ReplaySummary {
        instants,
        delivered: 0,
        failed: Vec::new(),
        max_tension_kgf: Range::empty(),
        ksf: Range::empty(),
        theta_ground_deg: Range::empty(),
        tether_length_m: Range::empty(),
        stretched_tether_length_m: Range::empty(),
        middle_altitude_m: Range::empty(),
        max_payout_rate_m_per_h: None,
        helium_lost_kg: (0.0, 0.0),
        top_net_lift_n: (f64::NAN, f64::NAN),
        helium_vented_kg: (0.0, 0.0),
        top_superpressure_pa: Range::empty(),
        middle_superpressure_pa: Range::empty(),
        over_rating: Vec::new(),
        solves: 0,
        interrupted: false,
    };
    let mut previous: Option<(DateTime<Utc>, f64)> = None;
    let batch = settings.batch_size.max(1);
    let after_vent_window = (2 * crate::numerics::parallel::current_num_threads()).clamp(1, batch);
    let mut vented = Vented::default();
    let mut buffer: Vec<WindInstant> = Vec::new();
    for batch_index in 0.. {
        if stop.load(Ordering::SeqCst) {
            summary.interrupted = true;
            break;
        }
        let chunk: &[WindInstant] = match &mut source {
            Source::Series(series) => {
                let from = (batch_index * batch).min(series.len());
                &series[from..(from + batch).min(series.len())]
            }
            Source::Stream { first, rest, .. } => {
                buffer.clear();
                buffer.append(first);
                while buffer.len() < batch {
                    match rest.next() {
                        Some(Ok(instant)) => buffer.push(instant),
                        Some(Err(error)) => {
                            return Err(ReplayError::Source { delivered: summary.delivered, error });
                        }
                        None => break,
                    }
                }
                &buffer
            }
        };
        if chunk.is_empty() {
            break;
        }
        let mut done = 0;
        let mut window = chunk.len();
        while done < chunk.len() {
            let end = (done + window).min(chunk.len());
            let first = batch_index * batch + done;
            let solved: Vec<Result<InstantRecord, ReplayError>> = chunk[done..end]
                .par_iter()
                .enumerate()
                .map(|(k, instant)| solve_instant(mission, settings, start, first + k, instant, vented))
                .collect();
            summary.solves += solved.len();
            let mut new_venting = false;
            let mut deliver: Vec<ReplayInstant<'_>> = Vec::with_capacity(solved.len());
            let mut failure = None;
            for (record, instant) in solved.into_iter().zip(&chunk[done..end]) {
                let mut record = match record {
                    Ok(record) => record,
                    Err(e) => {
                        failure = Some(e);
                        break;
                    }
                };
                done += 1;
                let length = record.solution().map(|s| s.tether_length_m);
                if let (Some(length), Some((time, before))) = (length, previous) {
                    let hours = (record.time - time).num_milliseconds() as f64 / 3.6e6;
                    record.payout_m = Some(length - before);
                    record.payout_rate_m_per_h = (hours > 0.0).then(|| (length - before) / hours);
                }
                previous = length.map(|l| (record.time, l));
                let middle_now = record.middle_gas.map_or(0.0, |g| g.vented_now_kg);
                let vents = record.top_gas.vented_now_kg > 0.0 || middle_now > 0.0;
                if vents {
                    vented = Vented {
                        top_kg: record.top_gas.vented_kg,
                        middle_kg: record.middle_gas.map_or(0.0, |g| g.vented_kg),
                    };
                }
                deliver.push(ReplayInstant { record, wind: &instant.profile });
                if vents {
                    new_venting = true;
                    break;
                }
            }
            // The observer takes the window's records at once (in time order).
            observer
                .records(&deliver)
                .map_err(|error| ReplayError::Observer { delivered: summary.delivered, error })?;
            for instant in &deliver {
                summarise(&mut summary, mission, &instant.record);
            }
            if let Some(e) = failure {
                return Err(e);
            }
            window = if new_venting { after_vent_window } else { (2 * window).min(chunk.len()) };
        }
    }
    Ok(summary)
}

/// Helium vented so far, kg.
#[derive(Debug, Clone, Copy, Default)]
struct Vented {
    top_kg: f64,
    middle_kg: f64,
}

/// The balloon after `leak_days` of leaking at `rate_kg_per_day` and `vented_kg` vented, with the
/// gas `excess_k` warmer than the air, and the helium leaked, kg.
fn balloon_now(
    balloon: &crate::physics::balloon::Balloon,
    rate_kg_per_day: f64,
    leak_days: f64,
    vented_kg: f64,
    excess_k: f64,
) -> (crate::physics::balloon::Balloon, f64) {
    let after_venting = (balloon.helium_mass_kg - vented_kg).max(0.0);
    let leaked_kg = (rate_kg_per_day * leak_days).clamp(0.0, after_venting);
    let now = crate::physics::balloon::Balloon {
        helium_mass_kg: after_venting - leaked_kg,
        gas_temperature_excess_k: balloon.gas_temperature_excess_k + excess_k,
        ..*balloon
    };
    (now, leaked_kg)
}

/// The account of a balloon `now` at `altitude_m` in air `air` (if known): what it vents there.
fn account(
    filled_kg: f64,
    now: &crate::physics::balloon::Balloon,
    leaked_kg: f64,
    vented_before_kg: f64,
    at: Option<(f64, crate::physics::atmosphere::AirState)>,
) -> BalloonGas {
    let (vented_now_kg, state, altitude_m) = match at {
        Some((altitude_m, air)) => {
            let (after, vented_now) = now.vented(&air);
            (vented_now, Some(after.gas_state(&air)), Some(altitude_m))
        }
        None => (0.0, None, None),
    };
    BalloonGas {
        model: now.gas,
        altitude_m,
        filled_kg,
        helium_kg: now.helium_mass_kg - vented_now_kg,
        leaked_kg,
        vented_kg: vented_before_kg + vented_now_kg,
        vented_now_kg,
        state,
    }
}

/// Solves instant `index` of the replay with the helium vented before it.
fn solve_instant(
    mission: &Mission,
    settings: &ReplaySettings,
    start: DateTime<Utc>,
    index: usize,
    instant: &crate::weather::series::WindInstant,
    vented: Vented,
) -> Result<InstantRecord, ReplayError> {
    let elapsed_days = (instant.time - start).num_milliseconds() as f64 / 86_400_000.0;
    let leak_days = if settings.leakage { elapsed_days } else { 0.0 };
    let sun_elevation_deg =
        mission.site.map(|p| sun_position(&instant.time, p.latitude_deg, p.longitude_deg).elevation_deg);
    let sun = sun_elevation_deg.unwrap_or(0.0);
    let mut system = mission.system;
    let top_excess = mission.top_superheat.excess_k(sun, mission.target_altitude_m);
    let (top, top_leaked) = balloon_now(&system.top, mission.top_leak_kg_per_day, leak_days, vented.top_kg, top_excess);
    system.top = top;
    let mut middle_leaked = 0.0;
    if let Some(m) = system.middle.as_mut() {
        // The middle balloon's horizon, reckoned at the altitude the upper tether reaches hanging
        // straight down (its dip changes by 0.1° per km).
        let altitude = mission.target_altitude_m - m.tether_length_below_top_m;
        let excess = mission.middle_superheat.excess_k(sun, altitude);
        let (b, leaked) = balloon_now(&m.balloon, mission.middle_leak_kg_per_day, leak_days, vented.middle_kg, excess);
        m.balloon = b;
        middle_leaked = leaked;
    }
    let environment = Environment::new(&instant.profile, settings.density)?;
    let air = environment.air(mission.target_altitude_m);
    let top_net_lift_n = system.top.load(&air, &environment.wind_m_s(mission.target_altitude_m)).net_lift_n;
    let outcome = solve_equilibrium(
        &system,
        &environment,
        mission.target_altitude_m,
        mission.ground_altitude_m,
        &settings.solver,
    )?;
    let top_gas = account(
        mission.system.top.helium_mass_kg,
        &system.top,
        top_leaked,
        vented.top_kg,
        Some((mission.target_altitude_m, air)),
    );
    let middle_gas = system.middle.zip(mission.system.middle).map(|(now, filled)| {
        let at = outcome.solution().and_then(|s| s.middle).map(|m| (m.altitude_m, environment.air(m.altitude_m)));
        account(filled.balloon.helium_mass_kg, &now.balloon, middle_leaked, vented.middle_kg, at)
    });
    Ok(InstantRecord {
        index,
        time: instant.time,
        elapsed_days,
        top_helium_kg: top_gas.helium_kg,
        middle_helium_kg: middle_gas.map(|g| g.helium_kg),
        top_net_lift_n,
        top_gas,
        middle_gas,
        sun_elevation_deg,
        outcome,
        payout_m: None,
        payout_rate_m_per_h: None,
    })
}

fn summarise(summary: &mut ReplaySummary, mission: &Mission, record: &InstantRecord) {
    summary.delivered += 1;
    if summary.delivered == 1 {
        summary.top_net_lift_n.0 = record.top_net_lift_n;
    }
    summary.top_net_lift_n.1 = record.top_net_lift_n;
    summary.helium_vented_kg = (record.top_gas.vented_kg, record.middle_gas.map_or(0.0, |g| g.vented_kg));
    for (name, gas, range) in [
        ("top", Some(record.top_gas), &mut summary.top_superpressure_pa),
        ("middle", record.middle_gas, &mut summary.middle_superpressure_pa),
    ] {
        if let Some(state) = gas.and_then(|g| g.state) {
            range.add(state.superpressure_pa);
            if state.is_over_rating() {
                summary.over_rating.push((record.time, name, state.superpressure_pa));
            }
        }
    }
    summary.helium_lost_kg = (
        mission.system.top.helium_mass_kg - record.top_helium_kg,
        mission.system.middle.map_or(0.0, |m| m.balloon.helium_mass_kg) - record.middle_helium_kg.unwrap_or(0.0),
    );
    match &record.outcome {
        SolveOutcome::Held(s) => {
            summary.max_tension_kgf.add(s.max_tension_n / STANDARD_GRAVITY_M_S2);
            summary.ksf.add(s.safety_factor());
            summary.theta_ground_deg.add(s.ground_angle_deg());
            summary.tether_length_m.add(s.tether_length_m);
            summary.stretched_tether_length_m.add(s.stretched_tether_length_m);
            if let Some(m) = &s.middle {
                summary.middle_altitude_m.add(m.altitude_m);
            }
        }
        SolveOutcome::CannotHold(f) => summary.failed.push((record.time, *f)),
    }
    if let Some(rate) = record.payout_rate_m_per_h {
        summary.max_payout_rate_m_per_h = Some(summary.max_payout_rate_m_per_h.unwrap_or(0.0).max(rate.abs()));
    }
}
