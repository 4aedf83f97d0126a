//! Launch-window screening: the lift-off of every profile of a wind series, each classified by
//! its peak tension against the allowable tension F_break/K_SF_design (docs/model.md §8): safe (at or
//! below it), marginal (at most `marginal_factor` × it, 1.2 by default), dangerous (above, or the
//! ascent fails). A launch director's wind limits come first (docs/model.md §8, "Launch criteria";
//! [`LaunchCriteria`], `[launch]`): a profile whose wind at the winch, or anywhere below the
//! low-level height, is above its limit is dangerous whatever its tension, and every instant
//! carries the criterion that decided its class ([`ClassReason`]). With
//! [`ScreenSettings::dynamic`] each lift-off is also flown in time
//! ([`crate::dynamics::liftoff`]) and the class is by its dynamic peak, the quasi-static class kept
//! beside it; the dynamic lift-off starting at a profile's valid time flies through the wind
//! interpolated in time toward the series' next profiles (unless its settings hold the profile
//! steady), and one whose tension passes the breaking force is dangerous for that reason. Runs of consecutive safe instants are the launch windows, so they honour every
//! criterion. Profiles are screened in parallel (rayon); results keep the series' time order.

use super::liftoff::{lift_off, Ascent, LiftoffError, LiftoffSettings};
use crate::dynamics::field::SeriesWind;
use crate::dynamics::field::{ProfileWind, WindField};
use crate::dynamics::integrator::TetherBreak;
use crate::dynamics::liftoff::{
    dynamic_lift_off_in, turbulent_lift_offs, DynamicAscent, DynamicFailure, DynamicLiftoffError,
    DynamicLiftoffSettings, Launch, LiftoffWatch, TurbulentAscents,
};
use crate::dynamics::optimize::{optimize_payout, OptimizeError, OptimizedPayout};
use crate::mission::flight::Mission;
use crate::numerics::parallel::*;
use crate::numerics::text::grouped;
use crate::physics::atmosphere::STANDARD_GRAVITY_M_S2;
use crate::physics::environment::{DensitySource, Environment, EnvironmentError};
use crate::physics::equilibrium::FailureReason;
use crate::weather::series::{WindInstant, WindSeries};
use chrono::{DateTime, Utc};
use serde::Serialize;
use thiserror::Error;

/// The classification thresholds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Thresholds {
    /// Allowable tension, N: F_break / K_SF_design.
    pub allowable_tension_n: f64,
    /// Safe up to `safe_factor` × allowable (default 1.0).
    pub safe_factor: f64,
    /// Marginal up to `marginal_factor` × allowable (default 1.2).
    pub marginal_factor: f64,
}

/// The class of one launch.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum LaunchClass {
    /// Peak tension at or below the safe limit.
    Safe,
    /// Above it, at most the marginal limit.
    Marginal,
    /// Above the marginal limit, or the ascent fails.
    Dangerous,
}

impl LaunchClass {
    /// Its name.
    pub fn name(self) -> &'static str {
        match self {
            Self::Safe => "safe",
            Self::Marginal => "marginal",
            Self::Dangerous => "dangerous",
        }
    }
}

impl Thresholds {
    /// The class of `ascent` by its tension alone (no wind limits).
    pub fn classify(&self, ascent: &Ascent) -> LaunchClass {
        let peak = ascent.peak().map_or(0.0, |p| p.max_tension_n);
        if ascent.failure.is_some() || peak > self.marginal_factor * self.allowable_tension_n {
            LaunchClass::Dangerous
        } else if peak > self.safe_factor * self.allowable_tension_n {
            LaunchClass::Marginal
        } else {
            LaunchClass::Safe
        }
    }
}

/// Default top of the low-level wind band above the winch, m.
pub const DEFAULT_LOW_LEVEL_HEIGHT_M: f64 = 300.0;

/// The wind limits a launch director holds a launch to, besides the tension (`[launch]`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LaunchCriteria {
    /// Largest wind speed at the winch, m/s (`None`: no limit).
    pub max_surface_wind_m_s: Option<f64>,
    /// Top of the low-level band, m above the winch (default 300 m).
    pub low_level_height_m: f64,
    /// Largest wind speed anywhere from the winch up to `low_level_height_m`, m/s (`None`: no limit).
    pub max_low_level_wind_m_s: Option<f64>,
}

impl Default for LaunchCriteria {
    fn default() -> Self {
        Self {
            max_surface_wind_m_s: None,
            low_level_height_m: DEFAULT_LOW_LEVEL_HEIGHT_M,
            max_low_level_wind_m_s: None,
        }
    }
}

/// The criterion that decided a launch's class.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ClassReason {
    /// The peak tension, as a ratio to the allowable tension.
    Tension {
        /// Peak over allowable.
        ratio_to_allowable: f64,
    },
    /// The ascent cannot be held (or the cable came down) before the target.
    AscentFails,
    /// The ascent pulls the tether past its breaking force.
    TetherBreaks {
        /// The tension that breaks it, N.
        tension_n: f64,
        /// The tether's breaking force F_break, N.
        breaking_force_n: f64,
        /// The top balloon's altitude at that step, m.
        top_altitude_m: f64,
    },
    /// The dynamic lift-off's tension passed the tether's breaking force.
    TetherBreaksInMotion(TetherBreak),
    /// The wind at the winch is above the limit.
    SurfaceWind {
        /// Wind speed at the winch, m/s.
        wind_m_s: f64,
        /// The limit, m/s.
        limit_m_s: f64,
    },
    /// The wind in the low-level band is above the limit.
    LowLevelWind {
        /// Largest wind speed in the band, m/s.
        wind_m_s: f64,
        /// The limit, m/s.
        limit_m_s: f64,
        /// Top of the band above the winch, m.
        height_m: f64,
    },
}

impl ClassReason {
    /// Machine-readable name.
    pub fn code(&self) -> &'static str {
        match self {
            Self::Tension { .. } => "tension",
            Self::AscentFails => "ascent_fails",
            Self::TetherBreaks { .. } => "tether_breaks",
            Self::TetherBreaksInMotion(_) => "tether_breaks",
            Self::SurfaceWind { .. } => "surface_wind",
            Self::LowLevelWind { .. } => "low_level_wind",
        }
    }
}

impl std::fmt::Display for ClassReason {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Tension { ratio_to_allowable } => write!(f, "tension {ratio_to_allowable:.2} × allowable"),
            Self::AscentFails => write!(f, "the ascent fails"),
            Self::TetherBreaks { tension_n, breaking_force_n, top_altitude_m } => write!(
                f,
                "the tether breaks: {} kgf > F_break {} kgf with the top at {} m",
                grouped(tension_n / STANDARD_GRAVITY_M_S2, 0),
                grouped(breaking_force_n / STANDARD_GRAVITY_M_S2, 0),
                grouped(*top_altitude_m, 0)
            ),
            Self::TetherBreaksInMotion(at) => write!(f, "{at}"),
            Self::SurfaceWind { wind_m_s, limit_m_s } => {
                write!(f, "surface wind {wind_m_s:.1} m/s > {limit_m_s} m/s")
            }
            Self::LowLevelWind { wind_m_s, limit_m_s, height_m } => {
                write!(f, "wind below {height_m} m {wind_m_s:.1} m/s > {limit_m_s} m/s")
            }
        }
    }
}

/// The winds a launch director looks at: at the winch and the largest up to `height_m` above it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LowWinds {
    /// Wind speed at the winch, m/s.
    pub surface_m_s: f64,
    /// Largest wind speed from the winch up to the criteria's low-level height, m/s.
    pub low_level_m_s: f64,
}

impl LowWinds {
    /// The winds of `environment` over a winch at `ground_m` with the band of `criteria`. The wind
    /// is linear in altitude between samples, so its speed (convex along each piece) is largest at
    /// a sample or at an end of the band.
    pub fn of(environment: &Environment<'_>, ground_m: f64, criteria: &LaunchCriteria) -> Self {
        let top_m = ground_m + criteria.low_level_height_m;
        let speed = |z: f64| environment.wind_m_s(z).norm();
        let samples = environment.breakpoints_m().into_iter().filter(|&z| z > ground_m && z < top_m);
        let low_level_m_s = samples.map(speed).fold(speed(ground_m).max(speed(top_m)), f64::max);
        Self { surface_m_s: speed(ground_m), low_level_m_s }
    }
}

impl Thresholds {
    /// The class of a launch with peak tension `peak_n` (`None`: none held), `failed` if its
    /// ascent stopped short, under the winds `winds` and the limits `criteria`, and why. A wind
    /// limit broken makes it dangerous whatever its tension (the first broken: surface, low level).
    pub fn classify_launch(
        &self,
        peak_n: Option<f64>,
        failed: bool,
        winds: &LowWinds,
        criteria: &LaunchCriteria,
    ) -> (LaunchClass, ClassReason) {
        if let Some(limit_m_s) = criteria.max_surface_wind_m_s.filter(|&l| winds.surface_m_s > l) {
            return (LaunchClass::Dangerous, ClassReason::SurfaceWind { wind_m_s: winds.surface_m_s, limit_m_s });
        }
        if let Some(limit_m_s) = criteria.max_low_level_wind_m_s.filter(|&l| winds.low_level_m_s > l) {
            let height_m = criteria.low_level_height_m;
            return (
                LaunchClass::Dangerous,
                ClassReason::LowLevelWind { wind_m_s: winds.low_level_m_s, limit_m_s, height_m },
            );
        }
        let peak = peak_n.unwrap_or(0.0);
        let reason = if failed {
            ClassReason::AscentFails
        } else {
            ClassReason::Tension { ratio_to_allowable: peak / self.allowable_tension_n }
        };
        let class = if failed || peak > self.marginal_factor * self.allowable_tension_n {
            LaunchClass::Dangerous
        } else if peak > self.safe_factor * self.allowable_tension_n {
            LaunchClass::Marginal
        } else {
            LaunchClass::Safe
        };
        (class, reason)
    }
}

/// One screened instant.
#[derive(Debug, Clone, PartialEq)]
pub struct ScreenedLaunch {
    /// Valid time of the profile.
    pub time: DateTime<Utc>,
    /// The quasi-static ascent.
    pub ascent: Ascent,
    /// The dynamic lift-off, when screened dynamically (its peak then decides the class, unless
    /// it is flown through turbulence too).
    pub dynamic: Option<DynamicAscent>,
    /// The payout schedule that minimises the dynamic peak, when asked: its peak then decides the
    /// class (unless turbulence does).
    pub optimized: Option<OptimizedPayout>,
    /// The dynamic lift-off through each seed's turbulence (with the optimised schedule, if
    /// any), when asked: the peaks' deciding percentile then decides the class.
    pub turbulence: Option<TurbulentAscents>,
    /// The winds at the winch and in the low-level band.
    pub winds: LowWinds,
    /// Its class.
    pub class: LaunchClass,
    /// The criterion that decided it.
    pub reason: ClassReason,
    /// The class by the quasi-static ascent under the same criteria (equal to `class` when the
    /// screen is quasi-static).
    pub quasi_static_class: LaunchClass,
}

impl ScreenedLaunch {
    /// The peak tension that decides the class, N: the dynamic one when screened dynamically.
    pub fn max_tension_n(&self) -> Option<f64> {
        if let Some(t) = &self.turbulence {
            return Some(t.deciding_n()).filter(|n| n.is_finite());
        }
        if let Some(o) = &self.optimized {
            return o.ascent.peak.map(|p| p.tension_n);
        }
        match &self.dynamic {
            Some(d) => d.peak.map(|p| p.tension_n),
            None => self.ascent.peak().map(|p| p.max_tension_n),
        }
    }
}

/// What a screen runs: the quasi-static ascent, optionally the dynamic one, and the wind limits.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ScreenSettings {
    /// The quasi-static ascent.
    pub liftoff: LiftoffSettings,
    /// The dynamic lift-off (`None`: quasi-static screen).
    pub dynamic: Option<DynamicLiftoffSettings>,
    /// The wind limits.
    pub criteria: LaunchCriteria,
}

/// A run of consecutive safe instants.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LaunchWindow {
    /// First safe instant.
    pub start: DateTime<Utc>,
    /// Last safe instant.
    pub end: DateTime<Utc>,
    /// Number of instants.
    pub instants: usize,
}

/// Why a screen could not run.
#[derive(Debug, Error)]
pub enum ScreenError {
    /// Bad lift-off settings or system.
    #[error(transparent)]
    Liftoff(#[from] LiftoffError),
    /// Profile density without profile temperature and pressure.
    #[error(transparent)]
    Environment(#[from] EnvironmentError),
    /// Bad dynamic lift-off settings, or its motion diverged.
    #[error(transparent)]
    Dynamic(#[from] DynamicLiftoffError),
    /// The payout optimiser's settings, or one of its lift-offs.
    #[error(transparent)]
    Optimize(#[from] OptimizeError),
    /// An observer of the screen failed ([`super::observer::LaunchScreen`]).
    #[error(transparent)]
    Observer(crate::observe::ObserverError),
}

/// Screens every profile of `series` quasi-statically by tension alone; `progress` is called once
/// per finished profile.
pub fn screen_launches(
    mission: &Mission,
    series: &WindSeries,
    density: DensitySource,
    settings: &LiftoffSettings,
    thresholds: &Thresholds,
    progress: &(dyn Fn() + Sync),
) -> Result<Vec<ScreenedLaunch>, ScreenError> {
    let settings = ScreenSettings { liftoff: *settings, ..ScreenSettings::default() };
    screen_launches_with(mission, series, density, &settings, thresholds, progress)
}

/// One instant screened: the quasi-static ascent, the dynamic one if asked (through the profile
/// held steady), the winds, the class.
pub fn screen_instant(
    mission: &Mission,
    time: DateTime<Utc>,
    environment: &Environment<'_>,
    settings: &ScreenSettings,
    thresholds: &Thresholds,
) -> Result<ScreenedLaunch, ScreenError> {
    let dynamic = match &settings.dynamic {
        Some(d) => Some(fly(mission, environment, &ProfileWind::new(environment), d)?),
        None => None,
    };
    classified(mission, time, environment, settings, thresholds, dynamic)
}

/// What the dynamic screen flies for one instant: the lift-off, its optimised schedule, its
/// turbulence.
type Flown = (DynamicAscent, Option<OptimizedPayout>, Option<TurbulentAscents>);

/// The dynamic lift-off of `mission` from `start` through `wind`, its best payout schedule and its
/// turbulence (with that schedule) if `settings` asks for them.
fn fly<W: WindField + Sync>(
    mission: &Mission,
    start: &Environment<'_>,
    wind: &W,
    settings: &DynamicLiftoffSettings,
) -> Result<Flown, ScreenError> {
    let launch = Launch::new(&mission.system, mission.ground_altitude_m, mission.target_altitude_m, start, wind);
    let laminar = dynamic_lift_off_in(&launch, settings, None)?;
    let optimized = match &settings.optimize_payout {
        Some(o) => Some(optimize_payout(&launch, settings, o)?),
        None => None,
    };
    let flown = optimized.as_ref().map_or(*settings, |o| o.settings);
    let turbulent = match &settings.turbulence {
        Some(t) => Some(turbulent_lift_offs(&launch, &flown, t)?),
        None => None,
    };
    Ok((laminar, optimized, turbulent))
}

/// The instant `instants[0]` screened, its dynamic lift-off (if asked) through the wind
/// interpolated in time toward the following instants (the profile held when
/// [`DynamicLiftoffSettings::steady_wind`] is set, or when it is the last).
pub fn screen_instant_in(
    mission: &Mission,
    instants: &[WindInstant],
    density: DensitySource,
    settings: &ScreenSettings,
    thresholds: &Thresholds,
) -> Result<ScreenedLaunch, ScreenError> {
    let Some(first) = instants.first() else {
        return Err(no_instants());
    };
    let environment = Environment::new(&first.profile, density)?;
    let dynamic = match &settings.dynamic {
        None => None,
        Some(d) if d.steady_wind || instants.len() == 1 => {
            Some(fly(mission, &environment, &ProfileWind::new(&environment), d)?)
        }
        Some(d) => Some(dynamic_through_series(mission, instants, density, d)?),
    };
    classified(mission, first.time, &environment, settings, thresholds, dynamic)
}

/// The dynamic lift-off from `instants[0]`'s valid time through the series interpolated in time.
fn dynamic_through_series(
    mission: &Mission,
    instants: &[WindInstant],
    density: DensitySource,
    settings: &DynamicLiftoffSettings,
) -> Result<Flown, ScreenError> {
    let (environments, times_s) = launch_environments(mission, instants, density, settings)?;
    let series = series_wind(&environments, times_s)?;
    fly(mission, series.first(), &series, settings)
}

/// The profiles a lift-off from `instants[0]`'s valid time meets: up to twice its estimated
/// duration and the first one beyond, with their times from the launch, s.
fn launch_environments<'a>(
    mission: &Mission,
    instants: &'a [WindInstant],
    density: DensitySource,
    settings: &DynamicLiftoffSettings,
) -> Result<(Vec<Environment<'a>>, Vec<f64>), ScreenError> {
    let (ground_m, target_m) = (mission.ground_altitude_m, mission.target_altitude_m);
    let horizon_s = 2.0 * settings.duration_estimate_s(ground_m, target_m);
    let t0 = instants[0].time;
    let mut times_s = Vec::new();
    let mut environments = Vec::new();
    for instant in instants {
        let t = (instant.time - t0).num_milliseconds() as f64 / 1000.0;
        environments.push(Environment::new(&instant.profile, density)?);
        times_s.push(t);
        if t > horizon_s {
            break;
        }
    }
    Ok((environments, times_s))
}

/// The wind of `environments` interpolated in time.
fn series_wind<'a>(environments: &'a [Environment<'a>], times_s: Vec<f64>) -> Result<SeriesWind<'a>, ScreenError> {
    SeriesWind::new(environments, times_s).map_err(|e| {
        ScreenError::Dynamic(DynamicLiftoffError::Dynamics(crate::dynamics::model::DynamicsError::InvalidParameter {
            name: "wind series times",
            value: f64::NAN,
            expected: match e {
                crate::dynamics::field::SeriesWindError::MixedDensity { .. } => "one density source",
                _ => "increasing valid times",
            },
        }))
    })
}

/// The laminar dynamic lift-off from `instants[0]` with `settings` (e.g. an optimised
/// schedule's), through the wind as the screen flies it (interpolated in time unless
/// [`DynamicLiftoffSettings::steady_wind`]), its frames to `observer`: the motion behind a
/// screened instant, for its log and its time history.
pub fn lift_off_observed(
    mission: &Mission,
    instants: &[WindInstant],
    density: DensitySource,
    settings: &DynamicLiftoffSettings,
    observer: LiftoffWatch<'_>,
) -> Result<DynamicAscent, ScreenError> {
    let Some(first) = instants.first() else {
        return Err(no_instants());
    };
    let (ground_m, target_m) = (mission.ground_altitude_m, mission.target_altitude_m);
    if settings.steady_wind || instants.len() == 1 {
        let start = Environment::new(&first.profile, density)?;
        let wind = ProfileWind::new(&start);
        let launch = Launch::new(&mission.system, ground_m, target_m, &start, &wind);
        return Ok(dynamic_lift_off_in(&launch, settings, Some(observer))?);
    }
    let (environments, times_s) = launch_environments(mission, instants, density, settings)?;
    let series = series_wind(&environments, times_s)?;
    let launch = Launch::new(&mission.system, ground_m, target_m, series.first(), &series);
    Ok(dynamic_lift_off_in(&launch, settings, Some(observer))?)
}

/// The error of an empty list of instants.
fn no_instants() -> ScreenError {
    ScreenError::Dynamic(DynamicLiftoffError::Dynamics(crate::dynamics::model::DynamicsError::InvalidParameter {
        name: "instants",
        value: 0.0,
        expected: "at least one profile",
    }))
}

/// The class of an instant from its quasi-static ascent (solved here) and its dynamic one.
fn classified(
    mission: &Mission,
    time: DateTime<Utc>,
    environment: &Environment<'_>,
    settings: &ScreenSettings,
    thresholds: &Thresholds,
    dynamic: Option<Flown>,
) -> Result<ScreenedLaunch, ScreenError> {
    let (dynamic, optimized, turbulence) = match dynamic {
        Some((d, o, t)) => (Some(d), o, t),
        None => (None, None, None),
    };
    let ascent = lift_off(mission, environment, &settings.liftoff)?;
    let winds = LowWinds::of(environment, mission.ground_altitude_m, &settings.criteria);
    let criteria = &settings.criteria;
    let quasi_peak_n = ascent.peak().map(|p| p.max_tension_n);
    let (quasi_static_class, mut quasi_reason) =
        thresholds.classify_launch(quasi_peak_n, ascent.failure.is_some(), &winds, criteria);
    // A broken tether is the reason the ascent fails, when no wind limit decided first.
    if let (ClassReason::AscentFails, Some((top_altitude_m, f))) = (quasi_reason, &ascent.failure) {
        if let FailureReason::TetherBreaks { tension_n, breaking_force_n } = f.reason {
            quasi_reason = ClassReason::TetherBreaks { tension_n, breaking_force_n, top_altitude_m: *top_altitude_m };
        }
    }
    let deciding = match (&turbulence, &optimized, &dynamic) {
        (Some(t), _, _) => Some((Some(t.deciding_n()).filter(|n| n.is_finite()), t.deciding_failure())),
        (None, Some(o), _) => Some((o.ascent.peak.map(|p| p.tension_n), o.ascent.failure)),
        (None, None, Some(d)) => Some((d.peak.map(|p| p.tension_n), d.failure)),
        (None, None, None) => None,
    };
    let (class, reason) = match deciding {
        Some((peak_n, failure)) => {
            let (class, reason) = thresholds.classify_launch(peak_n, failure.is_some(), &winds, criteria);
            match (reason, failure) {
                (ClassReason::AscentFails, Some(DynamicFailure::TetherBreaks { at, .. })) => {
                    (class, ClassReason::TetherBreaksInMotion(at))
                }
                _ => (class, reason),
            }
        }
        None => (quasi_static_class, quasi_reason),
    };
    Ok(ScreenedLaunch { time, ascent, dynamic, optimized, turbulence, winds, class, reason, quasi_static_class })
}

/// Screens every profile of `series` under `settings` (in parallel, results in time order);
/// `progress` is called once per finished profile. Each dynamic lift-off holds O(N) memory.
pub fn screen_launches_with(
    mission: &Mission,
    series: &WindSeries,
    density: DensitySource,
    settings: &ScreenSettings,
    thresholds: &Thresholds,
    progress: &(dyn Fn() + Sync),
) -> Result<Vec<ScreenedLaunch>, ScreenError> {
    super::liftoff::check_liftoff_profiles(series.instants())?;
    screen_batch(mission, series.instants(), 0..series.len(), density, settings, thresholds, progress)
}

/// Screens `instants[range]` in parallel, results in their order (a dynamic lift-off sees the
/// instants after its own too); `progress` is called once per finished profile.
pub(crate) fn screen_batch(
    mission: &Mission,
    instants: &[WindInstant],
    range: std::ops::Range<usize>,
    density: DensitySource,
    settings: &ScreenSettings,
    thresholds: &Thresholds,
    progress: &(dyn Fn() + Sync),
) -> Result<Vec<ScreenedLaunch>, ScreenError> {
    range
        .into_par_iter()
        .map(|k| {
            let launch = screen_instant_in(mission, &instants[k..], density, settings, thresholds)?;
            progress();
            Ok(launch)
        })
        .collect()
}

/// The runs of consecutive safe instants, longest first (ties: earliest first).
pub fn launch_windows(launches: &[ScreenedLaunch]) -> Vec<LaunchWindow> {
    let mut windows: Vec<LaunchWindow> = Vec::new();
    let mut open: Option<LaunchWindow> = None;
    for launch in launches {
        match (launch.class, open.as_mut()) {
            (LaunchClass::Safe, Some(w)) => {
                w.end = launch.time;
                w.instants += 1;
            }
            (LaunchClass::Safe, None) => {
                open = Some(LaunchWindow { start: launch.time, end: launch.time, instants: 1 })
            }
            (_, _) => windows.extend(open.take()),
        }
    }
    windows.extend(open);
    windows.sort_by(|a, b| b.instants.cmp(&a.instants).then(a.start.cmp(&b.start)));
    windows
}
