//! The report's study: every number behind `stratotether report`'s figures and tables, for one
//! flight system over its wind month (docs/model.md §7–§10).
//!
//! Four parts, computed in this order: the system (and the same system without its middle
//! balloon) solved at the envelope's 70, 80, 90 and 100 % winds (the paper's Figs. 9–12 and
//! Table 3, Eqs. 12–17); the month replayed with the winch holding the target altitude and the
//! helium leaking (Figs. 29–30, §5.3); the quasi-static lift-off screened through every profile
//! against F_break / K_SF_design, with one ascent in detail (Figs. 33–34); and the scenario's
//! `DesignSpec`, if any, designed at the maximum wind (Eqs. 18–19, Table 2). The result is plain
//! data: the binary draws the figures and writes the HTML from it, and tests read it directly.

use crate::design::method::{design_system, DesignError, DesignOutcome, DesignSpec};
use crate::launch::liftoff::{lift_off, Ascent, LiftoffError, LiftoffSettings};
use crate::launch::screen::{
    launch_windows, screen_launches, LaunchClass, LaunchWindow, ScreenError, ScreenedLaunch, Thresholds,
};
use crate::mission::flight::Mission;
use crate::mission::replay::{replay, InstantRecord, Range, Replay, ReplayError, ReplayInstant, ReplaySettings};
use crate::observe::{Observer, ObserverError};
use crate::physics::environment::{DensitySource, Environment, EnvironmentError};
use crate::physics::equilibrium::{
    solve_equilibrium, Solution, SolveError, SolveOutcome, SolverSettings, TetherSystem,
};
use crate::physics::wind::WindProfile;
use crate::weather::envelope::WindEnvelope;
use crate::weather::series::WindSeries;
use chrono::{DateTime, Utc};
use std::sync::atomic::AtomicBool;
use thiserror::Error;

/// The envelope levels the report solves at, in order (the last is the maximum curve).
pub const REPORT_LEVELS: [&str; 4] = ["p70", "p80", "p90", "max"];

/// A launch peak below this multiple of the allowable tension is marginal, above it dangerous.
pub const MARGINAL_FACTOR: f64 = 1.2;

/// What the report study needs: validated domain values.
#[derive(Debug, Clone, Copy)]
pub struct ReportInput<'a> {
    /// The system flown, its target altitude and leaks.
    pub mission: &'a Mission,
    /// The month it flies.
    pub series: &'a WindSeries,
    /// The site's wind envelope.
    pub envelope: &'a WindEnvelope,
    /// The scale on the maximum curve of each level of [`REPORT_LEVELS`].
    pub level_scales: [f64; 4],
    /// Density source of every solve.
    pub density: DensitySource,
    /// Solver settings of every solve (the replay, the lift-off and the design too).
    pub solver: SolverSettings,
    /// The design the system came from, designed again at the maximum wind (none: no design).
    pub design: Option<DesignSpec>,
    /// K_SF the system was designed for: the launch screen's allowable tension is F_break / K_SF.
    pub design_safety_factor: f64,
    /// The valid time of the ascent shown in detail (none: the one with the lowest peak).
    pub ascent_at: Option<DateTime<Utc>>,
}

/// Why the study could not be made.
#[derive(Debug, Error)]
pub enum ReportError {
    /// A wind profile makes no environment.
    #[error(transparent)]
    Environment(#[from] EnvironmentError),
    /// A static solve failed (not: the system cannot hold, which is a result).
    #[error(transparent)]
    Solve(#[from] SolveError),
    /// The replay failed.
    #[error(transparent)]
    Replay(#[from] ReplayError),
    /// The launch screen failed.
    #[error(transparent)]
    Screen(#[from] ScreenError),
    /// The detailed lift-off failed.
    #[error(transparent)]
    Liftoff(#[from] LiftoffError),
    /// The design method failed.
    #[error(transparent)]
    Design(#[from] DesignError),
    /// The series has no profile at the requested ascent time.
    #[error("no profile at the valid time {0}")]
    NoProfileAt(DateTime<Utc>),
    /// The series is empty, so no launch was screened.
    #[error("no launch screened")]
    NoLaunch,
}

/// The system at one envelope level, with and without its middle balloon.
#[derive(Debug, Clone, PartialEq)]
pub struct LevelResult {
    /// The level's name, from [`REPORT_LEVELS`].
    pub level: &'static str,
    /// Its scale on the maximum curve.
    pub scale: f64,
    /// The tandem system.
    pub tandem: SolveOutcome,
    /// The same system without the middle balloon.
    pub single: SolveOutcome,
}

/// A quantity of the month's table and figures, read off each held instant.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MonthQuantity {
    /// Maximum tension, N.
    MaxTensionN,
    /// K_SF.
    SafetyFactor,
    /// θ(h_gnd), degrees.
    GroundAngleDeg,
    /// Tether length, m.
    TetherLengthM,
    /// Middle balloon altitude, m (none when the middle balloon is not on the tether).
    MiddleAltitudeM,
}

impl MonthQuantity {
    /// Every quantity, in the table's order.
    pub const ALL: [MonthQuantity; 5] = [
        MonthQuantity::MaxTensionN,
        MonthQuantity::SafetyFactor,
        MonthQuantity::GroundAngleDeg,
        MonthQuantity::TetherLengthM,
        MonthQuantity::MiddleAltitudeM,
    ];

    /// Its value in one solution.
    pub fn of(self, s: &Solution) -> Option<f64> {
        match self {
            MonthQuantity::MaxTensionN => Some(s.max_tension_n),
            MonthQuantity::SafetyFactor => Some(s.safety_factor()),
            MonthQuantity::GroundAngleDeg => Some(s.ground_angle_deg()),
            MonthQuantity::TetherLengthM => Some(s.tether_length_m),
            MonthQuantity::MiddleAltitudeM => s.middle.map(|m| m.altitude_m),
        }
    }
}

/// Everything the report shows, as numbers.
#[derive(Debug, Clone, PartialEq)]
pub struct ReportStudy {
    /// The system at each level of [`REPORT_LEVELS`], in order.
    pub levels: Vec<LevelResult>,
    /// Every instant of the month's replay, in time order.
    pub records: Vec<InstantRecord>,
    /// The launch screen's allowable tension F_break / K_SF_design, N.
    pub allowable_tension_n: f64,
    /// The lift-off settings of the screen and the detailed ascent.
    pub liftoff: LiftoffSettings,
    /// Every profile's lift-off, classed.
    pub launches: Vec<ScreenedLaunch>,
    /// The runs of safe launches, longest first.
    pub windows: Vec<LaunchWindow>,
    /// The launch shown in detail.
    pub chosen: ScreenedLaunch,
    /// Its ascent, step by step.
    pub ascent: Ascent,
    /// The scenario's design at the maximum wind (none: the scenario has no design).
    pub design: Option<DesignOutcome>,
}

/// Keeps every record of a replay.
struct Keep(Vec<InstantRecord>);

impl Observer<Replay> for Keep {
    fn record(&mut self, ReplayInstant { record, .. }: &ReplayInstant<'_>) -> Result<(), ObserverError> {
        self.0.push(record.clone());
        Ok(())
    }
}

/// Makes the study; `progress` is called after each of its four parts.
pub fn report_study(input: &ReportInput<'_>, progress: &(dyn Fn() + Sync)) -> Result<ReportStudy, ReportError> {
    let levels = solve_levels(input)?;
    progress();
    // The launch screen's bound on profile sizes, before the month's replay is done for nothing.
    crate::launch::liftoff::check_liftoff_profiles(input.series.instants()).map_err(ScreenError::from)?;
    let records = replay_month(input)?;
    progress();
    let allowable_tension_n = input.mission.system.tether.breaking_force_n / input.design_safety_factor;
    let thresholds = Thresholds { allowable_tension_n, safe_factor: 1.0, marginal_factor: MARGINAL_FACTOR };
    let liftoff = LiftoffSettings { solver: input.solver, ..LiftoffSettings::default() };
    let launches = screen_launches(input.mission, input.series, input.density, &liftoff, &thresholds, &|| {})?;
    let chosen = choose_launch(&launches, input.ascent_at)?.clone();
    let profile = input
        .series
        .instants()
        .iter()
        .find(|i| i.time == chosen.time)
        .map_or_else(|| &input.series.instants()[0].profile, |i| &i.profile);
    let ascent = lift_off(input.mission, &Environment::new(profile, input.density)?, &liftoff)?;
    let windows = launch_windows(&launches);
    progress();
    let design = match &input.design {
        Some(spec) => {
            Some(design_system(spec, &Environment::new(input.envelope.max_profile(), input.density)?, &input.solver)?)
        }
        None => None,
    };
    progress();
    Ok(ReportStudy { levels, records, allowable_tension_n, liftoff, launches, windows, chosen, ascent, design })
}

fn solve_levels(input: &ReportInput<'_>) -> Result<Vec<LevelResult>, ReportError> {
    let m = input.mission;
    let single_system = TetherSystem { middle: None, ..m.system };
    let solve = |system: &TetherSystem, profile: &WindProfile| -> Result<SolveOutcome, ReportError> {
        let environment = Environment::new(profile, input.density)?;
        Ok(solve_equilibrium(system, &environment, m.target_altitude_m, m.ground_altitude_m, &input.solver)?)
    };
    REPORT_LEVELS
        .iter()
        .zip(input.level_scales)
        .map(|(&level, scale)| {
            let profile = input.envelope.profile(scale);
            let tandem = solve(&m.system, &profile)?;
            let single = solve(&single_system, &profile)?;
            Ok(LevelResult { level, scale, tandem, single })
        })
        .collect()
}

fn replay_month(input: &ReportInput<'_>) -> Result<Vec<InstantRecord>, ReportError> {
    let mut keep = Keep(Vec::new());
    let settings = ReplaySettings { density: input.density, solver: input.solver, ..ReplaySettings::default() };
    replay(input.mission, input.series, &settings, &mut keep, &AtomicBool::new(false))?;
    Ok(keep.0)
}

/// The launch at `at`, or else the one with the lowest peak tension (a failed ascent counts as
/// an infinite peak).
fn choose_launch(launches: &[ScreenedLaunch], at: Option<DateTime<Utc>>) -> Result<&ScreenedLaunch, ReportError> {
    match at {
        Some(t) => launches.iter().find(|l| l.time == t).ok_or(ReportError::NoProfileAt(t)),
        None => {
            let peak = |l: &ScreenedLaunch| l.ascent.peak().map_or(f64::INFINITY, |p| p.max_tension_n);
            launches.iter().min_by(|a, b| peak(a).total_cmp(&peak(b))).ok_or(ReportError::NoLaunch)
        }
    }
}

impl ReportStudy {
    /// The system at the maximum wind (the last level).
    pub fn max_level(&self) -> &LevelResult {
        &self.levels[self.levels.len() - 1]
    }

    /// The instants the system could not hold.
    pub fn failed_instants(&self) -> usize {
        self.records.iter().filter(|r| r.solution().is_none()).count()
    }

    /// `quantity` at each held instant, against days since `start`.
    pub fn month_series(&self, quantity: MonthQuantity, start: DateTime<Utc>) -> Vec<(f64, f64)> {
        self.records
            .iter()
            .filter_map(|r| Some(((r.time - start).num_seconds() as f64 / 86_400.0, quantity.of(r.solution()?)?)))
            .collect()
    }

    /// The smallest and largest `quantity` over the held instants (none: never held, or no value).
    pub fn month_range(&self, quantity: MonthQuantity) -> Option<Range> {
        self.records.iter().filter_map(|r| quantity.of(r.solution()?)).fold(None, |acc: Option<Range>, v| {
            Some(acc.map_or(Range { min: v, max: v }, |r| Range { min: r.min.min(v), max: r.max.max(v) }))
        })
    }

    /// How many launches fell in `class`.
    pub fn launch_count(&self, class: LaunchClass) -> usize {
        self.launches.iter().filter(|l| l.class == class).count()
    }
}
