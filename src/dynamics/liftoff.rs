//! One lift-off in time: the dynamic counterpart of the quasi-static ascent of
//! [`crate::launch::liftoff`] (§5.3, Figs. 33–34; docs/guide/dynamics.md).
//!
//! Start: the top balloon on [`DynamicLiftoffSettings::start_height_m`] of tether above the winch,
//! at rest on its elastic static solution (the middle balloon still at the winch), the winch at
//! rest. The winch then pays out toward an unbounded length under its rate and acceleration limits
//! (the scenario's `[launch]` payout keys), at the rate of a [`PayoutSchedule`] for the band the
//! top balloon is in if one is given, and the top balloon climbs as the cable and its drag on the
//! relative wind let it. The middle balloon leaves the winch when its attachment point, L₁₂ below
//! the top, is 2 m above it: from then on its body rides on the node at L₁₂ with the cable's
//! velocity there. When the top balloon reaches the target altitude the winch brakes to a stop (at
//! its acceleration limit) and the run goes on for [`DynamicLiftoffSettings::settle_s`]. A step
//! that would cross the target or a schedule band's edge is shortened to land on it, so that the
//! winch brakes or changes rate where the top crosses it, whatever the step. The peak is the
//! largest node-end tension over the whole run ([`super::line`]); the tension passing the cable's
//! breaking force stops the lift-off with [`DynamicFailure::TetherBreaks`].
//!
//! The wind is any [`WindField`]: [`dynamic_lift_off`] holds one profile
//! ([`super::field::ProfileWind`]); the launch screen gives a series' profiles interpolated in
//! time from the launch's valid time on ([`super::field::SeriesWind`]), and
//! [`turbulent_lift_offs`] adds each seed's gust field ([`super::turbulence`]).
//!
//! The mesh follows the paid-out cable: segments are at most
//! [`DynamicLiftoffSettings::max_segment_length_m`] long (N ≈ L/l_max to 2·L/l_max at the end). The
//! payout stretches the segments below the middle balloon in their material coordinate
//! ([`crate::dynamics::model`]), at the strain rate of a growing segment ([`super::line`]); when
//! they grow beyond l_max each is split at its midpoint, which keeps every strain, tension and
//! velocity exactly (the segments are straight). The step (implicit by default,
//! [`super::integrator`]) follows the transverse wave on the longest segment and is re-chosen every
//! second of simulated time; once the winch brakes at the target it is cut to a quarter
//! ([`BRAKING_COURANT_FACTOR`]). Memory is O(N), no history is kept; an observer
//! ([`LiftoffWatch`], an observer of the [`Liftoff`] run kind) sees the motion frame by frame.
//!
//! Assumptions: a zero-pressure balloon above its fill altitude loses the lift of the helium it
//! cannot hold (the balloon's load) but does not vent for good (the ascent is monotone, so this
//! differs from the quasi-static ascent's venting only if the top balloon overshoots and sinks
//! back). A node other than the winch's below the ground means the cable lies on the ground: the
//! launch fails there, like a quasi-static step that cannot be held.

use super::bodies::BalloonBody;
use super::field::{ProfileWind, WindField};
use super::integrator::{IntegrationSettings, Simulation, TetherBreak};
use super::line::LineProperties;
use super::model::{check, check_strain, check_work, DynamicState, DynamicSystem, DynamicsError, MiddleBody, TopEnd};
use super::run::Frame;
use super::schedule::{PayoutSchedule, ScheduleError, MAX_BANDS};
use super::turbulence::{percentile, TurbulenceError, TurbulenceField, TurbulenceSettings, Turbulent};
use super::winch::Winch;
use crate::observe::{Observer, RunKind};
use crate::physics::environment::Environment;
use crate::physics::equilibrium::{solve_equilibrium, Failure, SolveError, SolveOutcome, SolverSettings, TetherSystem};
use nalgebra::Vector3;
use thiserror::Error;

/// Settings of one dynamic lift-off. Every bound is checked before any work
/// ([`DynamicLiftoffSettings::validate`], and the duration and work estimates of the lift-off).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DynamicLiftoffSettings {
    /// The winch's limits (`[launch] payout_rate_m_s`, `payout_acceleration_m_s2`): without a
    /// schedule it pays out at its rate limit (default 5 m/s, 0.1 m/s²).
    pub winch: Winch,
    /// The payout rate by top-balloon altitude (`None`: the winch's rate limit throughout). Every
    /// rate must be within the winch's limit.
    pub schedule: Option<PayoutSchedule>,
    /// Longest tether segment, m, in [10, 10,000] (default 1,000 m: 33 to 66 segments on T1 at
    /// the target).
    pub max_segment_length_m: f64,
    /// Tether paid out at the start, as the top balloon's height above the winch, m, in
    /// [10, 5,000] (default 200).
    pub start_height_m: f64,
    /// The time scheme and its Courant numbers (default [`default_liftoff_integration`]:
    /// implicit, transverse Courant number 3, a quarter of it from the braking at the target on).
    pub integration: IntegrationSettings,
    /// Simulated time after the winch has stopped at the target, s, in [0, 3,600] (default 120).
    pub settle_s: f64,
    /// Solver settings of the starting static solution.
    pub solver: SolverSettings,
    /// Hold the launch profile for the whole ascent (`true`) instead of the wind interpolated in
    /// time between the series' profiles (default `false`; a lift-off given one profile holds it
    /// either way).
    pub steady_wind: bool,
    /// Turbulence (`None`, the default: laminar): the launch screen then also flies the lift-off
    /// through the seeds' gust fields ([`turbulent_lift_offs`]) and classes it by their peaks'
    /// percentile.
    pub turbulence: Option<TurbulenceSettings>,
    /// The payout optimiser (`None`, the default: the settings' own payout): the launch screen then
    /// searches each lift-off's best schedule ([`super::optimize::optimize_payout`]) and classes it
    /// by that schedule's peak (and flies the turbulence, if asked, with it).
    pub optimize_payout: Option<super::optimize::PayoutOptimizer>,
}

impl Default for DynamicLiftoffSettings {
    fn default() -> Self {
        Self {
            winch: Winch {
                max_rate_m_s: DEFAULT_PAYOUT_RATE_M_S,
                max_acceleration_m_s2: DEFAULT_PAYOUT_ACCELERATION_M_S2,
            },
            schedule: None,
            max_segment_length_m: 1000.0,
            start_height_m: 200.0,
            integration: default_liftoff_integration(),
            settle_s: 120.0,
            solver: SolverSettings::default(),
            steady_wind: false,
            turbulence: None,
            optimize_payout: None,
        }
    }
}

/// Default payout rate, m/s: 5 m/s (300 m/min), a convention kept from the first dynamic screen.
/// It is not a free balloon's ascent rate: T1's top balloon with its free lift would climb at
/// 21–29 m/s untethered, so the tether, not the balloon, sets the climb. No published line speed
/// of a winch for a tether of this size was found (a stratospheric balloon-borne winch reeling a
/// 1.75 mm Kevlar line was flight-tested at 5–9 m/s, within a 0–9 m/s range); the peak depends
/// strongly on the rate (docs/guide/dynamics.md), so the rate to recommend for a given day is the
/// schedule the payout optimiser finds ([`super::optimize::optimize_payout`]) within the winch's
/// limits, not this default.
pub const DEFAULT_PAYOUT_RATE_M_S: f64 = 5.0;
/// Default payout acceleration limit, m/s² (the dynamic model's winch default: 50 s to 5 m/s).
pub const DEFAULT_PAYOUT_ACCELERATION_M_S2: f64 = 0.1;

/// The longest lift-off accepted, s (48 h): the duration estimate of a slow payout is refused
/// above it ([`DynamicsError::LiftoffTooLong`]).
pub const MAX_LIFTOFF_DURATION_S: f64 = 172_800.0;

/// The largest tension of a dynamic lift-off.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DynamicPeak {
    /// |T|, N: the largest end tension of any segment.
    pub tension_n: f64,
    /// When, s after the start.
    pub time_s: f64,
    /// Top balloon altitude then, m.
    pub top_altitude_m: f64,
    /// Unstretched arc length below the top of the node where the tension peaked, m.
    pub arc_length_m: f64,
    /// Altitude of that node, m.
    pub altitude_m: f64,
    /// Tether paid out then, m.
    pub tether_length_m: f64,
    /// The top balloon's relative wind then, m/s (wind − balloon velocity, magnitude).
    pub top_relative_wind_m_s: f64,
    /// The top balloon's climb rate then, m/s.
    pub top_climb_rate_m_s: f64,
    /// The payout rate then, m/s.
    pub payout_rate_m_s: f64,
}

/// Why a dynamic lift-off did not reach the target.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum DynamicFailure {
    /// The starting static solution cannot be held.
    Start(Failure),
    /// The cable came down to the ground (a node other than the winch's below it).
    TetherOnGround {
        /// When, s.
        time_s: f64,
        /// Top balloon altitude then, m.
        top_altitude_m: f64,
    },
    /// The winch paid out the solver's longest tether without the top balloon reaching the target.
    TargetNotReached {
        /// Highest top altitude, m.
        top_altitude_m: f64,
    },
    /// The tension passed the cable's breaking force: the tether parts (the lift-off stops there).
    TetherBreaks {
        /// Where, when and how hard.
        at: TetherBreak,
        /// Top balloon altitude then, m.
        top_altitude_m: f64,
    },
}

impl DynamicFailure {
    /// A short machine-readable code.
    pub fn code(&self) -> &'static str {
        match self {
            Self::Start(f) => f.reason.code(),
            Self::TetherOnGround { .. } => "tether_on_ground",
            Self::TargetNotReached { .. } => "target_not_reached",
            Self::TetherBreaks { .. } => "tether_breaks",
        }
    }

    /// Top altitude at which the lift-off stopped, m (`None` at the start).
    pub fn top_altitude_m(&self) -> Option<f64> {
        match self {
            Self::Start(_) => None,
            Self::TetherOnGround { top_altitude_m, .. }
            | Self::TargetNotReached { top_altitude_m }
            | Self::TetherBreaks { top_altitude_m, .. } => Some(*top_altitude_m),
        }
    }
}

impl std::fmt::Display for DynamicFailure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Start(failure) => write!(f, "the start cannot be held: {failure}"),
            Self::TetherOnGround { time_s, top_altitude_m } => {
                write!(f, "the cable comes down to the ground at t = {time_s:.0} s (top at {top_altitude_m:.0} m)")
            }
            Self::TargetNotReached { top_altitude_m } => {
                write!(f, "the longest tether is paid out with the top at {top_altitude_m:.0} m")
            }
            Self::TetherBreaks { at, .. } => write!(f, "{at}"),
        }
    }
}

/// How fast the balloons climbed.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ClimbRates {
    /// The top balloon's mean climb rate from the start to the target (or to where it stopped),
    /// m/s.
    pub top_mean_m_s: f64,
    /// The top balloon's fastest climb, m/s.
    pub top_max_m_s: f64,
    /// The middle balloon's mean climb rate from its join to the end of the climb, m/s.
    pub middle_mean_m_s: Option<f64>,
    /// The middle balloon's fastest climb, m/s.
    pub middle_max_m_s: Option<f64>,
    /// The top balloon's mean climb rate through each band of the schedule (the first
    /// `bands` entries; a band not crossed is `None`), m/s.
    pub band_mean_m_s: [Option<f64>; MAX_BANDS],
    /// Number of bands in `band_mean_m_s` (1 without a schedule: the whole climb).
    pub bands: usize,
}

/// The result of one dynamic lift-off.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DynamicAscent {
    /// The largest tension (`None` if the start could not be held).
    pub peak: Option<DynamicPeak>,
    /// The largest tension once the middle balloon is on the tether (`None` before it joins, and
    /// for a single balloon).
    pub peak_with_middle: Option<DynamicPeak>,
    /// Why it stopped short, if it did.
    pub failure: Option<DynamicFailure>,
    /// Top altitude at which the middle balloon left the winch, m.
    pub middle_join_top_altitude_m: Option<f64>,
    /// Highest top altitude, m.
    pub highest_top_altitude_m: f64,
    /// Time from the start until the top balloon reached the target altitude, s (`None` if it
    /// did not): the lift-off's duration before the winch brakes and the system settles.
    pub climb_duration_s: Option<f64>,
    /// Simulated time, s (the climb, the braking and the settling).
    pub duration_s: f64,
    /// The balloons' climb rates.
    pub climb: ClimbRates,
    /// Time steps taken.
    pub steps: u64,
    /// Segments at the end.
    pub segments: usize,
}

/// Why a dynamic lift-off could not run.
#[derive(Debug, Error)]
pub enum DynamicLiftoffError {
    /// A setting is NaN, negative or out of range, the work or duration is beyond its bound, or
    /// the motion diverged.
    #[error(transparent)]
    Dynamics(#[from] DynamicsError),
    /// The system or its altitudes are invalid.
    #[error(transparent)]
    Solve(#[from] SolveError),
    /// The payout schedule does not fit the winch.
    #[error(transparent)]
    Schedule(#[from] ScheduleError),
    /// An observer of the motion failed (the lift-off stopped there).
    #[error("an observer of the dynamic lift-off failed")]
    Observer(#[source] Box<dyn std::error::Error + Send + Sync>),
    /// The turbulence settings are out of range.
    #[error(transparent)]
    Turbulence(#[from] TurbulenceError),
}

/// A dynamic lift-off as a kind of run ([`crate::observe`]): its observers see a start, the
/// motion as [`LiftoffFrame`]s — the same [`Frame`] that [`super::run`] gives a `simulate`
/// observer, with the wind flown through — every [`LiftoffWatch::interval_s`] of simulated time
/// (the first step past each mark) and at the end, then the ascent (`None` when the lift-off
/// failed). An observer's error stops the lift-off. Nothing is built for frames when no observer
/// is given.
#[derive(Debug, Clone, Copy)]
pub struct Liftoff;

/// One frame of a lift-off's motion.
pub struct LiftoffFrame<'a> {
    /// The state of every node and segment.
    pub frame: &'a Frame<'a>,
    /// The wind the lift-off flies through (the air for the balloons' gas state).
    pub wind: &'a dyn WindField,
}

impl RunKind for Liftoff {
    type Start<'a> = ();
    type Record<'a> = LiftoffFrame<'a>;
    type Summary<'a> = DynamicAscent;
}

/// An observer of a lift-off and how often it sees a frame.
pub struct LiftoffWatch<'o> {
    /// The observer.
    pub observer: &'o mut dyn Observer<Liftoff>,
    /// Simulated time between frames, s (> 0).
    pub interval_s: f64,
}

impl<'o> LiftoffWatch<'o> {
    /// `observer`, a frame every `interval_s` of simulated time.
    pub fn new(observer: &'o mut dyn Observer<Liftoff>, interval_s: f64) -> Self {
        Self { observer, interval_s }
    }
}

impl DynamicLiftoffSettings {
    /// Checks every setting, naming the bad one.
    pub fn validate(&self) -> Result<(), DynamicsError> {
        let w = &self.winch;
        check("payout_rate_m_s", w.max_rate_m_s, "> 0", w.max_rate_m_s > 0.0)?;
        check("payout_acceleration_m_s2", w.max_acceleration_m_s2, "> 0", w.max_acceleration_m_s2 > 0.0)?;
        let l = self.max_segment_length_m;
        check("max_segment_length_m", l, "in [10, 10000]", (10.0..=10_000.0).contains(&l))?;
        let h = self.start_height_m;
        check("start_height_m", h, "in [10, 5000]", (10.0..=5_000.0).contains(&h))?;
        self.integration.validate()?;
        check("settle_s", self.settle_s, "in [0, 3600] s", (0.0..=3_600.0).contains(&self.settle_s))
    }

    /// [`DynamicLiftoffSettings::validate`], the schedule against the winch and the turbulence.
    pub fn validate_all(&self) -> Result<(), DynamicLiftoffError> {
        self.validate()?;
        if let Some(schedule) = &self.schedule {
            schedule.check_within(&self.winch)?;
        }
        if let Some(t) = &self.turbulence {
            t.validate()?;
        }
        Ok(())
    }

    /// The payout rate for a top balloon at `top_altitude_m`, m/s.
    pub fn payout_rate_at_m_s(&self, top_altitude_m: f64) -> f64 {
        self.schedule.map_or(self.winch.max_rate_m_s, |s| s.rate_at_m_s(top_altitude_m))
    }

    /// An estimate of the lift-off's duration from a winch at `ground_m` to a top at `target_m`,
    /// s: the climb at the payout rate (the cable paid out ≥ the climb), the winch's acceleration
    /// and braking, the settling.
    pub fn duration_estimate_s(&self, ground_m: f64, target_m: f64) -> f64 {
        let from = ground_m + self.start_height_m;
        let climb = match &self.schedule {
            Some(s) => s.climb_time_s(from, target_m),
            None => (target_m - from) / self.winch.max_rate_m_s,
        };
        let ramps = 2.0 * self.winch.max_rate_m_s / self.winch.max_acceleration_m_s2;
        climb + ramps + self.settle_s
    }

    /// Refuses a lift-off that would take longer than [`MAX_LIFTOFF_DURATION_S`] or more work
    /// than the run limits ([`super::model::MAX_SEGMENT_STEPS`]), naming the setting.
    pub fn check_work(&self, ground_m: f64, target_m: f64, system: &TetherSystem) -> Result<(), DynamicsError> {
        let duration_s = self.duration_estimate_s(ground_m, target_m);
        if duration_s.is_nan() || duration_s > MAX_LIFTOFF_DURATION_S {
            let (setting, value) = match &self.schedule {
                Some(s) => (
                    "payout schedule's slowest rate",
                    s.bands().iter().map(|b| b.rate_m_s).fold(f64::INFINITY, f64::min),
                ),
                None => ("payout_rate_m_s", self.winch.max_rate_m_s),
            };
            return Err(DynamicsError::LiftoffTooLong { setting, value, duration_s, limit_s: MAX_LIFTOFF_DURATION_S });
        }
        // The mesh at the target: segments of l_max/2 to l_max over about 1.2 × the height.
        let length_m = 1.2 * (target_m - ground_m);
        let segments = (2.0 * length_m / self.max_segment_length_m).ceil().max(2.0) as usize;
        let line = LineProperties::new(system.tether);
        let probe = DynamicSystem { line, top: TopEnd::Fixed, middle: None, winch: self.winch, segments };
        // The tension at the start is about the top balloon's free lift: bound the transverse
        // wave's step by the breaking force (the fastest wave a tether that holds can carry).
        let winch = super::winch::WinchState::holding(length_m);
        let dt = self.integration.time_step_for(&probe, &winch, system.tether.breaking_force_n);
        let (setting, value) = match (self.integration.time_step_s, self.integration.scheme) {
            (Some(dt), _) => ("time_step_s", dt),
            (None, super::integrator::Scheme::Explicit) => ("axial_stiffness_n", system.tether.axial_stiffness_n),
            (None, super::integrator::Scheme::Implicit) => ("max_segment_length_m", self.max_segment_length_m),
        };
        check_work(setting, value, (duration_s / dt).ceil(), dt, segments)
    }
}

/// The middle balloon leaves the winch once this much cable is paid out below it, m (within the
/// next second of payout). Short, so that it joins within a few metres of L₁₂ as the quasi-static
/// ascent has it; the time step shrinks with the short segment below it for a few seconds.
const JOIN_LENGTH_M: f64 = 2.0;

/// Simulated time between checks of the ground, the mesh and the time step, s (at least a step).
const CHUNK_S: f64 = 1.0;

/// The implicit step's transverse Courant number once the winch brakes at the target, as a
/// fraction of the climb's: the balloons' deceleration is the lift-off's sharpest transient (their
/// drag relaxes their climb in ≈ 5 s at 30 km). Measured on the five profiles of the speed test
/// (the peak once the middle balloon is on, which on calm days comes in this braking): with steps
/// of 2 s through the braking 0.28 % from the explicit scheme's, with the default climb's steps cut
/// to a quarter there 0.05 %.
pub const BRAKING_COURANT_FACTOR: f64 = 0.25;

/// The lift-off's default integration: implicit, a transverse Courant number of 3 (steps of
/// 2–4 s through most of the climb, at most [`super::integrator::MAX_IMPLICIT_STEP_S`]).
pub fn default_liftoff_integration() -> IntegrationSettings {
    IntegrationSettings { transverse_courant_number: 3.0, ..IntegrationSettings::default() }
}

/// How close below an event altitude (the target, a band's edge) a step landing on it counts as
/// there, m.
const LANDING_M: f64 = 0.01;

/// What a lift-off flies: the system (fresh balloons), the winch's altitude, the top balloon's
/// target altitude, the launch profile (its elastic static solution is the start) and the wind
/// the ascent flies through (time 0 the launch).
#[derive(Debug)]
pub struct Launch<'a, W> {
    /// The system.
    pub system: &'a TetherSystem,
    /// Winch altitude, m.
    pub ground_m: f64,
    /// The top balloon's target altitude, m.
    pub target_m: f64,
    /// The launch profile and its atmosphere.
    pub start: &'a Environment<'a>,
    /// The wind in time.
    pub wind: &'a W,
}

impl<W> Clone for Launch<'_, W> {
    fn clone(&self) -> Self {
        *self
    }
}

impl<W> Copy for Launch<'_, W> {}

impl<'a, W> Launch<'a, W> {
    /// The launch of `system` from a winch at `ground_m` to `target_m`, started in `start`, in `wind`.
    pub fn new(
        system: &'a TetherSystem,
        ground_m: f64,
        target_m: f64,
        start: &'a Environment<'a>,
        wind: &'a W,
    ) -> Self {
        Self { system, ground_m, target_m, start, wind }
    }

    /// The same launch in another wind.
    pub fn in_wind<'b, V>(&self, wind: &'b V) -> Launch<'b, V>
    where
        'a: 'b,
    {
        Launch { system: self.system, ground_m: self.ground_m, target_m: self.target_m, start: self.start, wind }
    }
}

/// The lift-off of `system` (fresh balloons) from a winch at `ground_m` to a top altitude
/// `target_m` through the wind of `environment`, held for the whole ascent.
pub fn dynamic_lift_off(
    system: &TetherSystem,
    ground_m: f64,
    target_m: f64,
    environment: &Environment<'_>,
    settings: &DynamicLiftoffSettings,
) -> Result<DynamicAscent, DynamicLiftoffError> {
    let wind = ProfileWind::new(environment);
    dynamic_lift_off_in(&Launch::new(system, ground_m, target_m, environment, &wind), settings, None)
}

/// The lift-off of `launch` (fresh balloons) in its wind field, started on the elastic static
/// solution in its launch profile, with an optional `observer` of its motion. Refused before any
/// work: a bad setting, a schedule beyond the winch, a duration beyond
/// [`MAX_LIFTOFF_DURATION_S`], more work than the run limits, a static strain outside
/// [[`super::model::MIN_STRAIN`], [`super::model::MAX_STRAIN`]].
pub fn dynamic_lift_off_in<W: WindField>(
    launch: &Launch<'_, W>,
    settings: &DynamicLiftoffSettings,
    mut observer: Option<LiftoffWatch<'_>>,
) -> Result<DynamicAscent, DynamicLiftoffError> {
    let flown = lift_off_watched(launch, settings, observer.as_mut());
    if let Some(watch) = observer {
        // The observer completes its work whether the lift-off flew, failed or was stopped by it.
        let finished = watch.observer.finish(flown.as_ref().ok());
        if flown.is_ok() {
            finished.map_err(DynamicLiftoffError::Observer)?;
        }
    }
    flown
}

/// [`dynamic_lift_off_in`] before the observer's finish.
fn lift_off_watched<W: WindField>(
    launch: &Launch<'_, W>,
    settings: &DynamicLiftoffSettings,
    observer: Option<&mut LiftoffWatch<'_>>,
) -> Result<DynamicAscent, DynamicLiftoffError> {
    let Launch { system, ground_m, target_m, start, wind } = *launch;
    settings.validate_all()?;
    check("target_altitude_m", target_m, "above the start", target_m > ground_m + settings.start_height_m)?;
    super::model::check_axial_stiffness(system.tether.axial_stiffness_n)?;
    settings.check_work(ground_m, target_m, system)?;
    let mut observer = observer;
    if let Some(watch) = observer.as_deref_mut() {
        let every = watch.interval_s;
        check("observer interval_s", every, "> 0 s", every > 0.0)?;
        watch.observer.start(&()).map_err(DynamicLiftoffError::Observer)?;
    }
    let system = *system;
    let alone = TetherSystem { middle: None, ..system };
    let start_m = ground_m + settings.start_height_m;
    let max_step_m = settings.start_height_m / 20.0;
    let solver = SolverSettings { elastic_tether: true, record_profile: true, max_step_m, ..settings.solver };
    let start = match solve_equilibrium(&alone, start, start_m, ground_m, &solver)? {
        SolveOutcome::Held(s) => s,
        SolveOutcome::CannotHold(f) => {
            return Ok(DynamicAscent {
                peak: None,
                peak_with_middle: None,
                failure: Some(DynamicFailure::Start(f)),
                middle_join_top_altitude_m: None,
                highest_top_altitude_m: ground_m,
                climb_duration_s: None,
                duration_s: 0.0,
                climb: ClimbRates::default(),
                steps: 0,
                segments: 0,
            })
        }
    };
    check_strain(start.max_tension_n, system.tether.axial_stiffness_n)?;
    let mut segments = 2;
    while start.tether_length_m / segments as f64 > settings.max_segment_length_m {
        segments *= 2;
    }
    let winch = Winch { max_rate_m_s: settings.payout_rate_at_m_s(start_m), ..settings.winch };
    let model = DynamicSystem {
        line: LineProperties::new(system.tether),
        top: TopEnd::Balloon(BalloonBody::new(system.top)),
        middle: None,
        winch,
        segments,
    };
    let mut state = model.state_from_static(&start)?;
    state.winch.target_length_m = settings.solver.max_tether_length_m;
    Run { system: &system, target_m, settings, wind, ground_m, start_m }.go(model, state, observer)
}

/// A lift-off flown through the gust fields of several seeds.
#[derive(Debug, Clone, PartialEq)]
pub struct TurbulentAscents {
    /// The settings flown.
    pub settings: TurbulenceSettings,
    /// Each seed and its lift-off.
    pub ascents: Vec<(u64, DynamicAscent)>,
    /// The seeds' peaks, N, ascending; a lift-off that failed counts as an infinite peak.
    pub sorted_peaks_n: Vec<f64>,
}

impl TurbulentAscents {
    /// The peaks' percentile `p`, N (infinite when it falls on failed lift-offs).
    pub fn percentile_n(&self, p: f64) -> f64 {
        percentile(&self.sorted_peaks_n, p)
    }

    /// The median peak, N.
    pub fn p50_n(&self) -> f64 {
        self.percentile_n(50.0)
    }

    /// The 95th percentile of the peaks, N.
    pub fn p95_n(&self) -> f64 {
        self.percentile_n(95.0)
    }

    /// The peak at the settings' deciding percentile, N (infinite: see [`Self::deciding_failure`]).
    pub fn deciding_n(&self) -> f64 {
        self.percentile_n(self.settings.percentile)
    }

    /// Lift-offs that failed.
    pub fn failed(&self) -> usize {
        self.ascents.iter().filter(|(_, a)| a.failure.is_some()).count()
    }

    /// The failure that decides the class when the deciding percentile falls on failed lift-offs
    /// (the first seed's that failed).
    pub fn deciding_failure(&self) -> Option<DynamicFailure> {
        if self.deciding_n().is_finite() {
            return None;
        }
        self.ascents.iter().find_map(|(_, a)| a.failure)
    }
}

/// The lift-off of [`dynamic_lift_off_in`] flown through the gust field of each of the
/// `turbulence` settings' seeds added to the launch's wind (in parallel), with the peaks'
/// distribution. The gust fields cover the column to 1 km above the target and 1.2 times the
/// estimated duration and 5 minutes (held after it).
pub fn turbulent_lift_offs<W: WindField + Sync>(
    launch: &Launch<'_, W>,
    settings: &DynamicLiftoffSettings,
    turbulence: &TurbulenceSettings,
) -> Result<TurbulentAscents, DynamicLiftoffError> {
    use crate::numerics::parallel::*;
    let Launch { ground_m, target_m, start, wind, .. } = *launch;
    turbulence.validate()?;
    settings.validate_all()?;
    let duration_s = 1.2 * settings.duration_estimate_s(ground_m, target_m) + 300.0;
    let seeds: Vec<u64> = (0..turbulence.seeds as u64).map(|k| turbulence.first_seed.wrapping_add(k)).collect();
    let ascents = seeds
        .par_iter()
        .map(|&seed| {
            let top_m = target_m + 1_000.0;
            let climb_m_s = settings.schedule.map_or(settings.winch.max_rate_m_s, |s| s.max_rate_m_s());
            let start_m = ground_m + settings.start_height_m;
            let field =
                TurbulenceField::generate(turbulence, seed, start, ground_m, top_m, duration_s, start_m, climb_m_s);
            let gusty = Turbulent { base: wind, field: &field };
            dynamic_lift_off_in(&launch.in_wind(&gusty), settings, None).map(|a| (seed, a))
        })
        .collect::<Result<Vec<_>, _>>()?;
    let mut sorted_peaks_n: Vec<f64> = ascents
        .iter()
        .map(|(_, a)| if a.failure.is_some() { f64::INFINITY } else { a.peak.map_or(0.0, |p| p.tension_n) })
        .collect();
    sorted_peaks_n.sort_by(f64::total_cmp);
    Ok(TurbulentAscents { settings: *turbulence, ascents, sorted_peaks_n })
}

struct Run<'a, W> {
    system: &'a TetherSystem,
    target_m: f64,
    settings: &'a DynamicLiftoffSettings,
    wind: &'a W,
    ground_m: f64,
    start_m: f64,
}

/// What the run keeps between the rebuilt simulations.
struct Record {
    peak: Option<DynamicPeak>,
    peak_with_middle: Option<DynamicPeak>,
    top_max_climb_m_s: f64,
    middle_max_climb_m_s: Option<f64>,
    /// When the middle balloon joined: time, top altitude, middle altitude.
    join: Option<(f64, f64, f64)>,
    /// When the top reached the target, and the middle balloon's altitude then.
    reached: Option<(f64, f64)>,
    /// When the top balloon first reached each band's bottom (time, altitude).
    band_entered: [Option<(f64, f64)>; MAX_BANDS],
}

impl<'a, W: WindField> Run<'a, W> {
    fn simulation(&self, system: DynamicSystem, state: DynamicState) -> Result<Simulation<'a, W>, DynamicsError> {
        Simulation::new(system, state, self.wind, &self.settings.integration)
    }

    fn go(
        &self,
        mut system: DynamicSystem,
        state: DynamicState,
        mut observer: Option<&mut LiftoffWatch<'_>>,
    ) -> Result<DynamicAscent, DynamicLiftoffError> {
        let s = self.settings;
        let target_m = self.target_m;
        let longest_m = s.solver.max_tether_length_m;
        let mut sim = self.simulation(system, state)?;
        let mut steps = 0;
        let mut highest_m = self.ground_m;
        let mut stop_at_s: Option<f64> = None;
        let mut failure = None;
        let mut rec = Record {
            peak: None,
            peak_with_middle: None,
            top_max_climb_m_s: 0.0,
            middle_max_climb_m_s: None,
            join: None,
            reached: None,
            band_entered: [None; MAX_BANDS],
        };
        rec.band_entered[self.band(self.start_m)] = Some((0.0, self.start_m));
        record(&sim, &mut rec.peak);
        let every_s = observer.as_ref().map_or(f64::INFINITY, |o| o.interval_s);
        let mut next_frame_s = 0.0;
        self.observe(&sim, &mut observer, &mut next_frame_s, every_s)?;
        let chunk_s = CHUNK_S.max(sim.time_step_s());
        loop {
            let chunk_end_s = sim.state().time_s + chunk_s;
            while sim.state().time_s < chunk_end_s {
                // Land a step on the target altitude and on the schedule's band edges, so that the
                // winch brakes (or changes rate) where the top balloon crosses them, whatever the
                // step: the braking transient's peak depends on it.
                let dt = sim.time_step_s();
                let landing = stop_at_s.is_none().then(|| self.landing_step_s(&sim)).flatten();
                if let Some(short) = landing {
                    sim.set_time_step_s(short);
                }
                let before = sim.peak().tension_n;
                sim.step()?;
                if landing.is_some() {
                    sim.set_time_step_s(dt);
                }
                if sim.peak().tension_n > before {
                    record(&sim, &mut rec.peak);
                    if system.middle.is_some() {
                        record(&sim, &mut rec.peak_with_middle);
                    }
                }
                self.climbs(&sim, &mut rec);
                if stop_at_s.is_none() {
                    let st = sim.state();
                    let (time_s, top_m) = (st.time_s, st.positions_m[0].z);
                    let (length_m, rate) = (st.winch.length_m, st.winch.rate_m_s);
                    if top_m >= target_m - LANDING_M {
                        let braking_m = rate * rate / (2.0 * s.winch.max_acceleration_m_s2);
                        sim.set_winch_target_m(length_m + braking_m);
                        stop_at_s = Some(time_s + rate / s.winch.max_acceleration_m_s2);
                        let braking = sim.wanted_time_step_s(&self.integration(true));
                        sim.set_time_step_s(braking);
                    } else {
                        sim.set_winch_rate_limit_m_s(s.payout_rate_at_m_s(top_m + LANDING_M));
                    }
                }
                self.observe(&sim, &mut observer, &mut next_frame_s, every_s)?;
                if sim.tether_break().is_some() {
                    break;
                }
            }
            let st = sim.state();
            let (time_s, top_m, length_m) = (st.time_s, st.positions_m[0].z, st.winch.length_m);
            highest_m = highest_m.max(top_m);
            if let Some(at) = sim.tether_break() {
                failure = Some(DynamicFailure::TetherBreaks { at, top_altitude_m: top_m });
                break;
            }
            if st.positions_m[..system.segments].iter().any(|r| r.z < self.ground_m) {
                failure = Some(DynamicFailure::TetherOnGround { time_s, top_altitude_m: top_m });
                break;
            }
            match stop_at_s {
                None if length_m >= longest_m => {
                    failure = Some(DynamicFailure::TargetNotReached { top_altitude_m: highest_m });
                    break;
                }
                Some(stop) if time_s >= stop + s.settle_s => break,
                _ => {}
            }
            // Remesh (split the growing segments, or put the middle balloon on), and re-time.
            let (next, joined) = self.remeshed(&system, length_m);
            let wanted_dt = sim.wanted_time_step_s(&self.integration(stop_at_s.is_some()));
            if next == system && (wanted_dt > 1.02 * sim.time_step_s() || wanted_dt < sim.time_step_s() / 1.02) {
                sim.set_time_step_s(wanted_dt);
            } else if next != system {
                if joined {
                    let middle_m = sim.state().positions_m[system.segments].z;
                    rec.join = Some((time_s, top_m, middle_m));
                }
                steps += sim.steps();
                let winch = sim.system().winch;
                let mut state = remesh_state(&system, sim.state(), &next);
                if joined {
                    to_material_velocities(&next, &mut state);
                    hand_over_to_the_cable(&next, &mut state, self.wind);
                }
                system = DynamicSystem { winch, ..next };
                sim = self.simulation(system, state)?;
            }
        }
        let st = sim.state();
        let end_s = st.time_s;
        let climb = self.climb_rates(&rec, &sim, highest_m);
        Ok(DynamicAscent {
            peak: rec.peak,
            peak_with_middle: rec.peak_with_middle,
            failure,
            middle_join_top_altitude_m: rec.join.map(|(_, top_m, _)| top_m),
            highest_top_altitude_m: highest_m,
            climb_duration_s: rec.reached.map(|(t, _)| t),
            duration_s: end_s,
            climb,
            steps: steps + sim.steps(),
            segments: system.segments,
        })
    }

    /// The integration settings of the climb, or of the braking and settling at the target
    /// (`braking`: the transverse Courant number times [`BRAKING_COURANT_FACTOR`]).
    fn integration(&self, braking: bool) -> IntegrationSettings {
        let mut integration = self.settings.integration;
        if braking {
            integration.transverse_courant_number *= BRAKING_COURANT_FACTOR;
        }
        integration
    }

    /// A step shorter than the current one that lands the top balloon on the next event altitude
    /// above it (the target, or a schedule band's edge) if the step would cross it, s.
    fn landing_step_s(&self, sim: &Simulation<'_, W>) -> Option<f64> {
        let st = sim.state();
        let (z, climb) = (st.positions_m[0].z, st.velocities_m_s[0].z);
        if climb <= 0.0 {
            return None;
        }
        let mut event = self.target_m;
        if let Some(schedule) = &self.settings.schedule {
            let edge = schedule.bands()[schedule.band_index(z)].top_altitude_m;
            if edge > z && edge < event {
                event = edge;
            }
        }
        let dt = sim.time_step_s();
        let short = (event - z) / climb;
        (z < event - LANDING_M && short < dt).then_some(short.max(1e-3 * dt))
    }

    /// The schedule's band of a top balloon at `top_m` (0 without a schedule).
    fn band(&self, top_m: f64) -> usize {
        self.settings.schedule.map_or(0, |s| s.band_index(top_m))
    }

    /// Tracks the climb after a step: the fastest climbs, the target reached, the bands entered.
    fn climbs(&self, sim: &Simulation<'_, W>, rec: &mut Record) {
        let st = sim.state();
        let (t, top) = (st.time_s, st.positions_m[0]);
        if rec.reached.is_some() {
            return;
        }
        rec.top_max_climb_m_s = rec.top_max_climb_m_s.max(st.velocities_m_s[0].z);
        let middle = sim.system().middle.map(|m| (st.positions_m[m.node].z, st.velocities_m_s[m.node].z));
        if let Some((_, climb)) = middle {
            rec.middle_max_climb_m_s = Some(rec.middle_max_climb_m_s.map_or(climb, |c| c.max(climb)));
        }
        if top.z >= self.target_m {
            rec.reached = Some((t, middle.map_or(f64::NAN, |m| m.0)));
        }
        let band = self.band(top.z);
        if rec.band_entered[band].is_none() {
            rec.band_entered[band] = Some((t, top.z));
        }
    }

    /// The climb rates from what [`Run::climbs`] recorded, at the end of the run `sim`.
    fn climb_rates(&self, rec: &Record, sim: &Simulation<'_, W>, highest_m: f64) -> ClimbRates {
        let st = sim.state();
        let (end_s, end_m) = rec.reached.map_or((st.time_s, highest_m), |(t, _)| (t, self.target_m));
        let top_mean_m_s = if end_s > 0.0 { (end_m - self.start_m) / end_s } else { 0.0 };
        let middle_mean_m_s = rec.join.and_then(|(t0, _, z0)| {
            let (t1, z1) = match rec.reached {
                Some((t, z)) if z.is_finite() => (t, z),
                _ => (st.time_s, sim.system().middle.map_or(z0, |m| st.positions_m[m.node].z)),
            };
            (t1 > t0).then(|| (z1 - z0) / (t1 - t0))
        });
        let bands = self.settings.schedule.map_or(1, |s| s.bands().len());
        let mut band_mean_m_s = [None; MAX_BANDS];
        for (k, mean) in band_mean_m_s.iter_mut().enumerate().take(bands) {
            let Some((t0, z0)) = rec.band_entered[k] else { continue };
            let exit = rec.band_entered[k + 1..bands].iter().flatten().next().copied().or(Some((end_s, end_m)));
            if let Some((t1, z1)) = exit.filter(|(t1, _)| *t1 > t0) {
                *mean = Some((z1 - z0) / (t1 - t0));
            }
        }
        ClimbRates {
            top_mean_m_s,
            top_max_m_s: rec.top_max_climb_m_s,
            middle_mean_m_s,
            middle_max_m_s: rec.middle_max_climb_m_s,
            band_mean_m_s,
            bands,
        }
    }

    /// Gives `observer` a frame if one is due (and steps on the mark).
    fn observe(
        &self,
        sim: &Simulation<'_, W>,
        observer: &mut Option<&mut LiftoffWatch<'_>>,
        next_s: &mut f64,
        every_s: f64,
    ) -> Result<(), DynamicLiftoffError> {
        let Some(watch) = observer.as_deref_mut() else { return Ok(()) };
        let t = sim.state().time_s;
        let half = 0.5 * sim.time_step_s();
        if t < *next_s - half && sim.tether_break().is_none() {
            return Ok(());
        }
        *next_s = ((t + half) / every_s).floor() * every_s + every_s;
        let frame = super::run::frame(sim);
        watch.observer.record(&LiftoffFrame { frame: &frame, wind: self.wind }).map_err(DynamicLiftoffError::Observer)
    }
    /// The mesh for `length_m` paid out: the segments below the middle balloon (all, before it
    /// joins) doubled while longer than the limit, and the middle balloon on once its point is a
    /// segment above the winch. Also whether the middle balloon joins now.
    fn remeshed(&self, system: &DynamicSystem, length_m: f64) -> (DynamicSystem, bool) {
        let limit = self.settings.max_segment_length_m;
        let mut next = *system;
        match (&system.middle, &self.system.middle) {
            (None, Some(m)) if length_m - m.tether_length_below_top_m >= JOIN_LENGTH_M => {
                let node = next.segments;
                next.middle = Some(MiddleBody {
                    body: BalloonBody::new(m.balloon),
                    node,
                    arc_length_m: m.tether_length_below_top_m,
                });
                next.segments += 1;
                (next, true)
            }
            (None, _) => {
                while length_m / next.segments as f64 > limit {
                    next.segments *= 2;
                }
                (next, false)
            }
            (Some(m), _) => {
                let mut below = next.segments - m.node;
                while (length_m - m.arc_length_m) / below as f64 > limit {
                    below *= 2;
                }
                next.segments = m.node + below;
                (next, false)
            }
        }
    }
}

/// Before the join every node is a point at a fixed fraction of the paid-out length, spreading
/// as the winch pays out (the material-coordinate stretch of [`crate::dynamics::model`]); after
/// it the nodes above the middle balloon are material points of the cable. A point at arc length
/// s below the top of the spreading mesh moves at v − (∂r/∂s)·L̇·s/L relative to the material
/// there, so the material moves at v + t·(1 + ε)·L̇·s/L (t the unit tangent upward): the cable
/// above the winch streams out at the payout speed, as it does off a drum. Nodes 1…n get that
/// velocity; the top (s = 0) keeps its own.
fn to_material_velocities(system: &DynamicSystem, state: &mut DynamicState) {
    let Some(m) = system.middle else { return };
    let length = state.winch.length_m;
    let rate = state.winch.rate_m_s;
    for i in 1..=m.node {
        let up = state.positions_m[i - 1] - state.positions_m[i];
        let l = system.segment_length_m(i - 1, length);
        let s = system.node_arc_length_m(i, length);
        // t·(1 + ε) is the stretched-over-unstretched chord of the segment above.
        state.velocities_m_s[i] += up * (rate * s / (length * l));
    }
}

/// The middle balloon's lift handed to the cable below it without a shock: the balloon on node n
/// held by the short segment to the winch, that segment stretched to carry the pull of the
/// segment above plus the balloon's force (so node n starts in equilibrium), and the tether
/// above moved with node n (its strains unchanged). The balloon starts with the cable's velocity.
fn hand_over_to_the_cable<W: WindField>(system: &DynamicSystem, state: &mut DynamicState, wind: &W) {
    let Some(m) = system.middle else { return };
    let n = m.node;
    let (r, v) = (&state.positions_m, &state.velocities_m_s);
    let length = state.winch.length_m;
    let l_above = system.segment_length_m(n - 1, length);
    let above = super::line::segment_state(&system.line, l_above, 0.0, 0.0, &r[n - 1], &r[n], &v[n - 1], &v[n]);
    let (z, t) = (r[n].z, state.time_s);
    let balloon = m.body.force_n(&wind.air_at(z, t), &wind.wind_m_s(z, t), &Vector3::zeros(), &v[n]);
    let pull = above.tension_vector_n() + balloon;
    let winch = r[system.segments];
    if pull.norm() == 0.0 || pull.z <= 0.0 {
        return;
    }
    let l_below = system.segment_length_m(n, length);
    let stretch = 1.0 + pull.norm() / system.line.tether.axial_stiffness_n;
    let shift = winch + pull.normalize() * (l_below * stretch) - r[n];
    for p in &mut state.positions_m[..=n] {
        *p += shift;
    }
}

/// Keeps the simulation's peak in `peak` if it is a new largest, with the state at that instant.
fn record<W: WindField>(sim: &Simulation<'_, W>, peak: &mut Option<DynamicPeak>) {
    let p = sim.peak();
    if peak.is_none_or(|q| p.tension_n > q.tension_n) {
        let st = sim.state();
        let (top, v) = (st.positions_m[0], st.velocities_m_s[0]);
        let relative = sim.wind().wind_m_s(top.z, st.time_s) - v;
        *peak = Some(DynamicPeak {
            tension_n: p.tension_n,
            time_s: st.time_s,
            top_altitude_m: top.z,
            arc_length_m: p.arc_length_m,
            altitude_m: p.altitude_m,
            tether_length_m: st.winch.length_m,
            top_relative_wind_m_s: relative.norm(),
            top_climb_rate_m_s: v.z,
            payout_rate_m_s: st.winch.rate_m_s,
        });
    }
}

/// The state of `old` moved onto the mesh of `new` (same paid-out length): every new node where
/// the old polyline is at its unstretched arc length, with the velocity interpolated alike.
pub fn remesh_state(old: &DynamicSystem, state: &DynamicState, new: &DynamicSystem) -> DynamicState {
    let length = state.winch.length_m;
    let arcs: Vec<f64> = (0..=old.segments).map(|i| old.node_arc_length_m(i, length)).collect();
    let mut k = 0;
    let mut positions_m = Vec::with_capacity(new.segments + 1);
    let mut velocities_m_s = Vec::with_capacity(new.segments + 1);
    for i in 0..=new.segments {
        let s = if i == new.segments { length } else { new.node_arc_length_m(i, length).min(length) };
        while k + 2 < arcs.len() && arcs[k + 1] < s {
            k += 1;
        }
        let span = arcs[k + 1] - arcs[k];
        let f = if span > 0.0 { ((s - arcs[k]) / span).clamp(0.0, 1.0) } else { 1.0 };
        let lerp = |v: &[Vector3<f64>]| v[k] + (v[k + 1] - v[k]) * f;
        positions_m.push(lerp(&state.positions_m));
        velocities_m_s.push(lerp(&state.velocities_m_s));
    }
    DynamicState { time_s: state.time_s, positions_m, velocities_m_s, winch: state.winch }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bad_settings_name_the_key() {
        let bad = DynamicLiftoffSettings {
            winch: Winch { max_rate_m_s: -1.0, max_acceleration_m_s2: 0.1 },
            ..Default::default()
        };
        let e = bad.validate().unwrap_err().to_string();
        assert!(e.contains("payout_rate_m_s") && e.contains("-1"), "{e}");
        let nan = DynamicLiftoffSettings {
            winch: Winch { max_rate_m_s: 5.0, max_acceleration_m_s2: f64::NAN },
            ..Default::default()
        };
        assert!(nan.validate().unwrap_err().to_string().contains("payout_acceleration_m_s2"));
        assert!(DynamicLiftoffSettings::default().validate().is_ok());
    }

    #[test]
    fn splitting_at_midpoints_keeps_positions_on_the_line() {
        let line = LineProperties::new(crate::physics::tether::Tether::from_catalogue(12.0, 1.17).unwrap());
        let old = DynamicSystem { line, top: TopEnd::Fixed, middle: None, winch: Winch::default(), segments: 2 };
        let positions = vec![Vector3::new(0.0, 0.0, 200.0), Vector3::new(30.0, 0.0, 100.0), Vector3::zeros()];
        let mut state = DynamicState::at_rest(positions, 220.0);
        state.velocities_m_s[1] = Vector3::new(2.0, 0.0, 0.0);
        let new = DynamicSystem { segments: 4, ..old };
        let moved = remesh_state(&old, &state, &new);
        assert_eq!(moved.positions_m.len(), 5);
        assert_eq!(moved.positions_m[2], state.positions_m[1]);
        assert_eq!(moved.positions_m[1], Vector3::new(15.0, 0.0, 150.0));
        assert_eq!(moved.velocities_m_s[3], Vector3::new(1.0, 0.0, 0.0));
        assert_eq!(moved.positions_m[4], Vector3::zeros());
    }
}
