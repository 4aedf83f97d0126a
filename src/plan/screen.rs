//! The launch-screen plan: every profile of a wind series lifted off quasi-statically
//! ([`crate::launch::liftoff`]), optionally also in time ([`crate::dynamics::liftoff`]), and
//! classed against F_break/K_SF_design and the scenario's `[launch]` wind limits
//! ([`crate::launch::screen`]) — for one wind series or for every member of an ensemble file,
//! with the same settings built in one place.
//!
//! # Example
//! ```
//! use stratotether::plan::screen::{ScreenOverrides, ScreenPlan};
//! use stratotether::scenario::load::Scenario;
//!
//! let scenario = Scenario::load("scenarios/t1.toml".as_ref())?;
//! let mut overrides = ScreenOverrides::default();
//! overrides.flight.range.to = Some("2019-07-01T18:00:00Z".parse()?);
//! let done = ScreenPlan::new(&scenario, overrides)?.run(&mut ())?;
//! let report = done.report();
//! assert_eq!(report.instants.len(), 4);
//! assert_eq!(report.summary.safe + report.summary.marginal + report.summary.dangerous, 4);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use super::flight::{Flight, FlightOverrides};
use super::PlanError;
use crate::dynamics::liftoff::{DynamicAscent, DynamicLiftoffSettings, Liftoff, LiftoffFrame, LiftoffWatch};
use crate::dynamics::optimize::PayoutOptimizer;
use crate::dynamics::schedule::{PayoutSchedule, ScheduleError};
use crate::dynamics::turbulence::TurbulenceSettings;
use crate::launch::ensemble::{launch_fractions, LaunchFraction};
use crate::launch::liftoff::LiftoffSettings;
use crate::launch::observer::{screen_launches_observed, LaunchScreen};
use crate::launch::screen::{
    launch_windows, lift_off_observed, LaunchWindow, ScreenSettings, ScreenedLaunch, Thresholds,
};
#[cfg(feature = "mcap")]
use crate::log::launch_files::{LaunchFiles, LaunchLogInfo};
#[cfg(feature = "mcap")]
use crate::log::motion::MotionInfo;
use crate::observe::{Observer, ObserverError};
use crate::physics::atmosphere::STANDARD_GRAVITY_M_S2 as G;
use crate::scenario::load::Scenario;
use crate::weather::series::WindSeries;
use crate::weather::time::utc_text;
use chrono::{DateTime, Utc};
use serde::Serialize;

/// The dynamic lift-off's options (`launch --dynamic`); each one unset keeps the scenario's
/// `[launch]` key ([`crate::scenario::launch::LaunchConfig::dynamic_settings`]).
#[derive(Debug, Clone, PartialEq)]
pub struct DynamicOverrides {
    /// Payout speed limit, m/s (`--payout-rate-m-s`; default the scenario's
    /// `[launch] payout_rate_m_s`).
    pub payout_rate_m_s: Option<f64>,
    /// Longest tether segment, m (`--max-segment-m`, default 1,000).
    pub max_segment_m: f64,
    /// Hold the launch profile for the whole ascent (`--steady-wind`; default the scenario's
    /// `[launch] steady_wind`, else the wind interpolated in time between the series' profiles).
    pub steady_wind: bool,
    /// The payout rate by top-balloon altitude, `H:R,…` in m and m/s (`--payout-schedule`;
    /// default the scenario's `[launch] payout_schedule`, else the rate limit throughout).
    pub payout_schedule: Option<String>,
    /// Turbulence: `light`, `moderate`, `severe` or a probability of exceedance
    /// (`--turbulence`; default the scenario's `[launch] turbulence`, else none).
    pub turbulence: Option<String>,
    /// Seeds flown through turbulence (`--turbulence-seeds`; default the scenario's, else 20).
    pub turbulence_seeds: Option<usize>,
    /// The seeds' peak percentile that classes a lift-off (`--turbulence-percentile`; default the
    /// scenario's, else 95).
    pub turbulence_percentile: Option<f64>,
    /// Search each lift-off's payout schedule of least peak tension between 1 m/s and this rate,
    /// m/s (`--optimize-payout` with `--optimize-max-rate-m-s`, default 10), and class by its peak.
    pub optimize_max_rate_m_s: Option<f64>,
}

impl Default for DynamicOverrides {
    fn default() -> Self {
        Self {
            payout_rate_m_s: None,
            max_segment_m: DynamicLiftoffSettings::default().max_segment_length_m,
            steady_wind: false,
            payout_schedule: None,
            turbulence: None,
            turbulence_seeds: None,
            turbulence_percentile: None,
            optimize_max_rate_m_s: None,
        }
    }
}

impl DynamicOverrides {
    /// The dynamic lift-off's settings: these options over the scenario's `[launch]` keys, checked.
    pub fn settings(&self, scenario: &Scenario) -> Result<DynamicLiftoffSettings, PlanError> {
        let invalid = |option: &'static str, value: String, rule: String| PlanError::Invalid { option, value, rule };
        let mut settings = scenario.launch.dynamic_settings();
        settings.solver = scenario.solver;
        settings.max_segment_length_m = self.max_segment_m;
        settings.steady_wind |= self.steady_wind;
        if let Some(rate) = self.payout_rate_m_s {
            settings.winch.max_rate_m_s = positive("--payout-rate-m-s", rate, "must be a positive number of m/s")?;
        }
        if let Some(text) = &self.payout_schedule {
            let schedule: PayoutSchedule =
                text.parse().map_err(|e: ScheduleError| invalid("--payout-schedule", text.clone(), e.to_string()))?;
            schedule
                .check_within(&settings.winch)
                .map_err(|e| invalid("--payout-schedule", text.clone(), e.to_string()))?;
            settings.schedule = Some(schedule);
        } else if let Some(schedule) = &settings.schedule {
            // The scenario's schedule against a rate limit lowered here.
            schedule.check_within(&settings.winch).map_err(|e| {
                invalid("--payout-rate-m-s", settings.winch.max_rate_m_s.to_string(), format!("[launch] {e}"))
            })?;
        }
        let turbulence = match &self.turbulence {
            Some(level) => Some(turbulence_level(level)?),
            None => settings.turbulence,
        };
        if turbulence.is_none() && (self.turbulence_seeds.is_some() || self.turbulence_percentile.is_some()) {
            return Err(invalid(
                "--turbulence-seeds/--turbulence-percentile",
                "set".into(),
                "need --turbulence or the scenario's `[launch] turbulence`".into(),
            ));
        }
        settings.turbulence = turbulence
            .map(|t| {
                let t = TurbulenceSettings {
                    seeds: self.turbulence_seeds.unwrap_or(t.seeds),
                    percentile: self.turbulence_percentile.unwrap_or(t.percentile),
                    ..t
                };
                let what = format!("{} seeds, percentile {}", t.seeds, t.percentile);
                t.validate().map(|()| t).map_err(|e| invalid("--turbulence", what, e.to_string()))
            })
            .transpose()?;
        settings.optimize_payout = self
            .optimize_max_rate_m_s
            .map(|rate| {
                let o = PayoutOptimizer { max_rate_m_s: rate, ..PayoutOptimizer::default() };
                o.validate()
                    .map(|()| o)
                    .map_err(|e| invalid("--optimize-max-rate-m-s", rate.to_string(), e.to_string()))
            })
            .transpose()?;
        settings.validate().map_err(|e| invalid("--max-segment-m", self.max_segment_m.to_string(), e.to_string()))?;
        Ok(settings)
    }
}

/// `light`, `moderate`, `severe` or a probability of exceedance, as `[launch] turbulence` takes.
fn turbulence_level(level: &str) -> Result<TurbulenceSettings, PlanError> {
    let settings = match level.trim().parse::<f64>() {
        Ok(p) => TurbulenceSettings { probability_of_exceedance: p, ..TurbulenceSettings::default() },
        Err(_) => TurbulenceSettings::severity(level.trim()).ok_or_else(|| PlanError::Invalid {
            option: "--turbulence",
            value: level.into(),
            rule: "must be light, moderate, severe or a probability of exceedance".into(),
        })?,
    };
    settings.validate().map_err(|e| PlanError::Invalid {
        option: "--turbulence",
        value: level.into(),
        rule: e.to_string(),
    })?;
    Ok(settings)
}

/// What a launch screen takes besides the scenario.
#[derive(Debug, Clone)]
pub struct ScreenOverrides {
    /// The wind and the stretch of it.
    pub flight: FlightOverrides,
    /// Altitude step of the coarse scan of the ascent, m (`--step-m`, default 500, at most 1,000).
    pub step_m: f64,
    /// K_SF_design of the allowable tension (`--design-ksf`; default the scenario's
    /// `mission.design_safety_factor`).
    pub design_ksf: Option<f64>,
    /// Safe up to this factor on the allowable tension (`--safe-factor`, default 1).
    pub safe_factor: f64,
    /// Marginal up to this factor on the allowable tension (`--marginal-factor`, default 1.2).
    pub marginal_factor: f64,
    /// Also fly every lift-off in time and class it by its dynamic peak (`--dynamic`).
    pub dynamic: Option<DynamicOverrides>,
}

impl Default for ScreenOverrides {
    fn default() -> Self {
        Self {
            flight: FlightOverrides::default(),
            step_m: 500.0,
            design_ksf: None,
            safe_factor: 1.0,
            marginal_factor: 1.2,
            dynamic: None,
        }
    }
}

/// A positive, finite number, or the option's error.
fn positive(option: &'static str, value: f64, rule: &str) -> Result<f64, PlanError> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(PlanError::Invalid { option, value: value.to_string(), rule: rule.into() })
    }
}

/// The screen's settings and thresholds, checked: the one place a screen is configured, for a
/// single series and for every ensemble member alike.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ScreenSetup {
    /// The design K_SF of the allowable tension.
    pub design_ksf: f64,
    /// The classification thresholds.
    pub thresholds: Thresholds,
    /// The ascent(s) and the wind limits.
    pub settings: ScreenSettings,
}

impl ScreenSetup {
    /// The settings of `overrides` over the scenario's `[launch]`, `[solver]` and mission keys.
    pub fn new(scenario: &Scenario, overrides: &ScreenOverrides) -> Result<Self, PlanError> {
        let flight = scenario.require_flight()?;
        let design_ksf = overrides.design_ksf.or(flight.design_safety_factor).ok_or_else(|| PlanError::Missing {
            scenario: scenario.path.clone(),
            what: "set `mission.design_safety_factor` or pass --design-ksf K".into(),
        })?;
        positive("--step-m", overrides.step_m, "must be a positive number of metres")?;
        for (option, value) in [
            ("--design-ksf", design_ksf),
            ("--safe-factor", overrides.safe_factor),
            ("--marginal-factor", overrides.marginal_factor),
        ] {
            positive(option, value, "must be a positive number")?;
        }
        if overrides.marginal_factor < overrides.safe_factor {
            return Err(PlanError::FactorsOutOfOrder {
                marginal: overrides.marginal_factor,
                safe: overrides.safe_factor,
            });
        }
        let thresholds = Thresholds {
            allowable_tension_n: flight.system.tether.breaking_force_n / design_ksf,
            safe_factor: overrides.safe_factor,
            marginal_factor: overrides.marginal_factor,
        };
        let launch = scenario.launch;
        let dynamic = overrides.dynamic.as_ref().map(|d| d.settings(scenario)).transpose()?;
        // The scenario's [solver] section (the lift-off records the profile only when asked).
        let liftoff = LiftoffSettings { step_m: overrides.step_m, solver: scenario.solver, keep_solutions: false };
        let settings = ScreenSettings { liftoff, dynamic, criteria: launch.criteria };
        Ok(Self { design_ksf, thresholds, settings })
    }
}

/// A launch screen ready to run.
#[derive(Debug)]
pub struct ScreenPlan {
    flight: Flight<WindSeries>,
    setup: ScreenSetup,
}

impl ScreenPlan {
    /// Checks the options, reads the wind once and checks that it can be flown.
    pub fn new(scenario: &Scenario, overrides: ScreenOverrides) -> Result<Self, PlanError> {
        let setup = ScreenSetup::new(scenario, &overrides)?;
        let flight = Flight::load(scenario, &overrides.flight)?;
        Ok(Self { flight, setup })
    }

    /// The flight (scenario, mission, the series, provenance, notices).
    pub fn flight(&self) -> &Flight<WindSeries> {
        &self.flight
    }

    /// The settings and thresholds.
    pub fn setup(&self) -> &ScreenSetup {
        &self.setup
    }

    /// The screen's ascents' MCAP log at `mcap` and its rows ([`ScreenedInstant`], as in the
    /// report) as CSV at `csv` (either or both), opened as temporaries with the flight's
    /// provenance, to be fed as the run's observers and committed after it (feature `mcap`).
    #[cfg(feature = "mcap")]
    pub fn files(
        &self,
        mcap: Option<&std::path::Path>,
        csv: Option<&std::path::Path>,
    ) -> Result<LaunchFiles<impl Fn(&ScreenedLaunch) -> ScreenedInstant>, crate::output::OutputError> {
        let (flight, setup) = (&self.flight, &self.setup);
        let info = LaunchLogInfo {
            provenance: flight.provenance(),
            system: flight.mission.system,
            ground_altitude_m: flight.mission.ground_altitude_m,
            design_safety_factor: setup.design_ksf,
        };
        let allowable_n = setup.thresholds.allowable_tension_n;
        LaunchFiles::create(info, mcap, csv, move |launch: &ScreenedLaunch| ScreenedInstant::new(launch, allowable_n))
    }

    /// Screens every profile, each to `observer` in time order.
    pub fn run(self, observer: &mut dyn Observer<LaunchScreen>) -> Result<ScreenDone, PlanError> {
        let Self { flight, setup } = self;
        let density = flight.scenario.density;
        let launches = screen_launches_observed(
            &flight.mission,
            &flight.wind,
            density,
            &setup.settings,
            &setup.thresholds,
            observer,
        )?;
        Ok(ScreenDone { flight, setup, launches })
    }
}

/// A finished launch screen.
#[derive(Debug, Clone)]
pub struct ScreenDone {
    /// The flight and its wind.
    pub flight: Flight<WindSeries>,
    /// The settings and thresholds it ran with.
    pub setup: ScreenSetup,
    /// Every screened instant, in time order.
    pub launches: Vec<ScreenedLaunch>,
}

/// One screened instant (a row of `launch --format json` and `--csv`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ScreenedInstant {
    /// Valid time, RFC 3339 UTC.
    pub time: String,
    /// The peak that decides the class (the dynamic one when screened dynamically), kgf.
    pub max_tension_kgf: Option<f64>,
    /// The top balloon's altitude at that peak, m.
    pub max_tension_top_altitude_m: Option<f64>,
    /// The arc length below the top of that peak, m.
    pub max_tension_arc_length_m: Option<f64>,
    /// The peak over the allowable tension.
    pub ratio_to_allowable: Option<f64>,
    /// The quasi-static peak, kgf.
    pub quasi_static_max_tension_kgf: Option<f64>,
    /// `safe`, `marginal` or `dangerous`.
    pub class: &'static str,
    /// The criterion that decided the class (code).
    pub class_reason: &'static str,
    /// The same in words.
    pub class_reason_text: String,
    /// Wind at the winch, m/s.
    pub surface_wind_m_s: f64,
    /// Strongest wind in the low-level band, m/s.
    pub low_level_wind_m_s: f64,
    /// Why the ascent fails (code), if it does.
    pub failure_reason: Option<&'static str>,
    /// The top altitude where it fails, m.
    pub failure_top_altitude_m: Option<f64>,
    /// The top altitude at which the middle balloon joins, m.
    pub middle_join_top_altitude_m: Option<f64>,
    /// The dynamic lift-off's duration, s.
    pub dynamic_duration_s: Option<f64>,
    /// The dynamic lift-off's segments at the end.
    pub dynamic_segments: Option<usize>,
    /// The dynamic lift-off's peak at the payout given (before the optimiser and turbulence), kgf.
    pub dynamic_laminar_max_tension_kgf: Option<f64>,
    /// The deciding laminar lift-off's climb to the target (the optimised one when optimised), s.
    pub climb_duration_s: Option<f64>,
    /// Its top balloon's mean climb rate, m/s.
    pub top_climb_mean_m_s: Option<f64>,
    /// Its top balloon's fastest climb, m/s.
    pub top_climb_max_m_s: Option<f64>,
    /// Its middle balloon's mean climb rate from its join, m/s.
    pub middle_climb_mean_m_s: Option<f64>,
    /// The optimiser's payout schedule, as `--payout-schedule` takes it (`H:R,…`, m and m/s).
    pub payout_schedule: Option<String>,
    /// The optimised schedule's peak, kgf.
    pub optimized_max_tension_kgf: Option<f64>,
    /// The median of the turbulent lift-offs' peaks, kgf.
    pub turbulent_p50_kgf: Option<f64>,
    /// Their 95th percentile, kgf.
    pub turbulent_p95_kgf: Option<f64>,
    /// Turbulent lift-offs that failed (counted as infinite peaks).
    pub turbulent_failed: Option<usize>,
}

impl ScreenedInstant {
    /// The row of `launch`, its peak compared with `allowable_n`.
    pub fn new(launch: &ScreenedLaunch, allowable_n: f64) -> Self {
        let quasi = launch.ascent.peak();
        // The laminar lift-off that decides: the optimised schedule's when it was optimised.
        let deciding = launch.optimized.as_ref().map(|o| &o.ascent).or(launch.dynamic.as_ref());
        let (peak_altitude_m, peak_arc_m, failure_reason, failure_m, join_m) = match deciding {
            Some(d) => (
                d.peak.map(|p| p.top_altitude_m),
                d.peak.map(|p| p.arc_length_m),
                d.failure.map(|f| f.code()),
                d.failure.and_then(|f| f.top_altitude_m()),
                d.middle_join_top_altitude_m,
            ),
            None => (
                quasi.map(|p| p.top_altitude_m),
                quasi.map(|p| p.max_tension_arc_length_m),
                launch.ascent.failure.as_ref().map(|(_, f)| f.reason.code()),
                launch.ascent.failure.as_ref().map(|(h, _)| *h),
                launch.ascent.middle_join_altitude_m(),
            ),
        };
        let peak_n = launch.max_tension_n();
        let turbulence = launch.turbulence.as_ref();
        Self {
            time: utc_text(launch.time),
            max_tension_kgf: peak_n.map(|t| t / G),
            max_tension_top_altitude_m: peak_altitude_m,
            max_tension_arc_length_m: peak_arc_m,
            ratio_to_allowable: peak_n.map(|t| t / allowable_n),
            quasi_static_max_tension_kgf: quasi.map(|p| p.max_tension_n / G),
            class: launch.class.name(),
            class_reason: launch.reason.code(),
            class_reason_text: launch.reason.to_string(),
            surface_wind_m_s: launch.winds.surface_m_s,
            low_level_wind_m_s: launch.winds.low_level_m_s,
            failure_reason,
            failure_top_altitude_m: failure_m,
            middle_join_top_altitude_m: join_m,
            dynamic_duration_s: launch.dynamic.map(|d| d.duration_s),
            dynamic_segments: launch.dynamic.map(|d| d.segments),
            dynamic_laminar_max_tension_kgf: launch.dynamic.and_then(|d| d.peak).map(|p| p.tension_n / G),
            climb_duration_s: deciding.and_then(|d| d.climb_duration_s),
            top_climb_mean_m_s: deciding.map(|d| d.climb.top_mean_m_s),
            top_climb_max_m_s: deciding.map(|d| d.climb.top_max_m_s),
            middle_climb_mean_m_s: deciding.and_then(|d| d.climb.middle_mean_m_s),
            payout_schedule: launch.optimized.map(|o| o.schedule.to_string()),
            optimized_max_tension_kgf: launch.optimized.and_then(|o| o.ascent.peak).map(|p| p.tension_n / G),
            turbulent_p50_kgf: turbulence.map(|t| t.p50_n() / G).filter(|v| v.is_finite()),
            turbulent_p95_kgf: turbulence.map(|t| t.p95_n() / G).filter(|v| v.is_finite()),
            turbulent_failed: turbulence.map(|t| t.failed()),
        }
    }
}

/// The dynamic lift-off's settings in the report.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DynamicSummary {
    /// Payout speed limit, m/s.
    pub payout_rate_m_s: f64,
    /// The payout schedule flown (`H:R,…`), if any.
    pub payout_schedule: Option<String>,
    /// Whether the launch profile is held for the whole ascent (else the wind is interpolated in
    /// time between the series' profiles).
    pub steady_wind: bool,
    /// The turbulence flown, if any.
    pub turbulence: Option<TurbulenceSummary>,
    /// The payout optimiser's fastest rate, m/s, when each lift-off's schedule is optimised.
    pub optimize_max_rate_m_s: Option<f64>,
    /// Payout acceleration limit, m/s².
    pub payout_acceleration_m_s2: f64,
    /// Longest segment, m.
    pub max_segment_length_m: f64,
    /// Instants whose class differs from the quasi-static one.
    pub class_changed: usize,
}

/// The turbulence in the report.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TurbulenceSummary {
    /// Probability of exceedance of the intensity (MIL-HDBK-1797's high-altitude curves).
    pub probability_of_exceedance: f64,
    /// Seeds flown per lift-off.
    pub seeds: usize,
    /// The peaks' percentile that classes a lift-off.
    pub percentile: f64,
}

/// The wind limits in the report.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct CriteriaSummary {
    /// Wind limit at the winch, m/s.
    pub max_surface_wind_m_s: Option<f64>,
    /// Top of the low-level band above the winch, m.
    pub low_level_height_m: f64,
    /// Wind limit in the low-level band, m/s.
    pub max_low_level_wind_m_s: Option<f64>,
}

/// What a launch screen found (the `summary` of `launch --format json`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ScreenSummary {
    /// Scenario name.
    pub scenario: String,
    /// The wind file.
    pub wind: String,
    /// Notices.
    pub notices: Vec<String>,
    /// Coarse altitude step, m.
    pub step_m: f64,
    /// K_SF_design of the allowable tension.
    pub design_ksf: f64,
    /// F_break / K_SF_design, kgf.
    pub allowable_tension_kgf: f64,
    /// The dynamic lift-off, when screened dynamically.
    pub dynamic: Option<DynamicSummary>,
    /// The wind limits.
    pub criteria: CriteriaSummary,
    /// Instants classed safe.
    pub safe: usize,
    /// Instants classed marginal.
    pub marginal: usize,
    /// Instants classed dangerous.
    pub dangerous: usize,
    /// Runs of consecutive safe instants, longest first.
    pub windows: Vec<LaunchWindow>,
}

/// A launch screen's report (`launch --format json`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ScreenReport {
    /// The summary.
    pub summary: ScreenSummary,
    /// Every instant.
    pub instants: Vec<ScreenedInstant>,
}

impl ScreenDone {
    /// The allowable tension, N.
    pub fn allowable_tension_n(&self) -> f64 {
        self.setup.thresholds.allowable_tension_n
    }

    /// The screened instant at valid time `time`.
    pub fn launch_at(&self, time: DateTime<Utc>) -> Result<&ScreenedLaunch, PlanError> {
        self.launches.iter().find(|l| l.time == time).ok_or(PlanError::NoProfileAt { option: "--detail", time })
    }

    /// What the motion log of the lift-off at `time` records besides the frames (one a second;
    /// feature `mcap`).
    #[cfg(feature = "mcap")]
    pub fn motion_info(&self, time: DateTime<Utc>) -> MotionInfo {
        let flight = &self.flight;
        MotionInfo {
            metadata: flight.provenance().metadata(),
            system: flight.mission.system,
            ground_altitude_m: flight.mission.ground_altitude_m,
            design_safety_factor: Some(self.setup.design_ksf),
            events: flight.scenario.events,
            rate_hz: 1.0,
            description: format!("{} lifted off at {}", flight.scenario.name, utc_text(time)),
        }
    }

    /// The lift-off at `time` flown again ([`ScreenDone::fly_again`]): its time history every
    /// `every_s` of simulated time, and its frames to `log` if given (the motion log).
    pub fn lift_off_history(
        &self,
        time: DateTime<Utc>,
        every_s: f64,
        log: Option<LiftoffWatch<'_>>,
    ) -> Result<(DynamicAscent, Vec<LiftoffRow>), PlanError> {
        // The log takes its own rate; the rows alone need far fewer frames.
        let interval_s = log.as_ref().map_or(every_s.min(10.0), |log| log.interval_s);
        let mut history = History { rows: Vec::new(), every_s, next_s: 0.0, log: log.map(|l| l.observer) };
        let ascent = self.fly_again(time, LiftoffWatch::new(&mut history, interval_s))?;
        Ok((ascent, history.rows))
    }

    /// The dynamic lift-off of the instant at `time` flown again as the screen flew it (with its
    /// optimised schedule, if it was optimised; without turbulence), its frames to `observer`:
    /// the motion behind the row, for `--detail` and `--mcap`.
    pub fn fly_again(&self, time: DateTime<Utc>, observer: LiftoffWatch<'_>) -> Result<DynamicAscent, PlanError> {
        let launch = self.launch_at(time)?;
        let settings =
            launch.optimized.map(|o| o.settings).or(self.setup.settings.dynamic).ok_or(PlanError::Invalid {
                option: "--detail",
                value: utc_text(time),
                rule: "the motion of a lift-off needs --dynamic".into(),
            })?;
        let settings = DynamicLiftoffSettings { turbulence: None, optimize_payout: None, ..settings };
        let instants = self.flight.wind.instants();
        let from = instants.partition_point(|i| i.time < time);
        let density = self.flight.scenario.density;
        Ok(lift_off_observed(&self.flight.mission, &instants[from..], density, &settings, observer)?)
    }

    /// The report.
    pub fn report(&self) -> ScreenReport {
        let allowable_n = self.allowable_tension_n();
        let instants: Vec<ScreenedInstant> =
            self.launches.iter().map(|l| ScreenedInstant::new(l, allowable_n)).collect();
        let count = |name: &str| instants.iter().filter(|i| i.class == name).count();
        let (settings, c) = (&self.setup.settings, &self.setup.settings.criteria);
        let summary = ScreenSummary {
            scenario: self.flight.scenario.name.clone(),
            wind: self.flight.wind_path.display().to_string(),
            notices: self.flight.notices.clone(),
            step_m: settings.liftoff.step_m,
            design_ksf: self.setup.design_ksf,
            allowable_tension_kgf: allowable_n / G,
            dynamic: settings.dynamic.map(|d| DynamicSummary {
                payout_rate_m_s: d.winch.max_rate_m_s,
                payout_schedule: d.schedule.map(|s| s.to_string()),
                steady_wind: d.steady_wind,
                turbulence: d.turbulence.map(|t| TurbulenceSummary {
                    probability_of_exceedance: t.probability_of_exceedance,
                    seeds: t.seeds,
                    percentile: t.percentile,
                }),
                optimize_max_rate_m_s: d.optimize_payout.map(|o| o.max_rate_m_s),
                payout_acceleration_m_s2: d.winch.max_acceleration_m_s2,
                max_segment_length_m: d.max_segment_length_m,
                class_changed: self.launches.iter().filter(|l| l.class != l.quasi_static_class).count(),
            }),
            criteria: CriteriaSummary {
                max_surface_wind_m_s: c.max_surface_wind_m_s,
                low_level_height_m: c.low_level_height_m,
                max_low_level_wind_m_s: c.max_low_level_wind_m_s,
            },
            safe: count("safe"),
            marginal: count("marginal"),
            dangerous: count("dangerous"),
            windows: launch_windows(&self.launches),
        };
        ScreenReport { summary, instants }
    }
}

/// One row of a lift-off's time history.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct LiftoffRow {
    /// Simulated time from the start, s.
    pub time_s: f64,
    /// The top balloon's altitude, m.
    pub top_altitude_m: f64,
    /// The middle balloon's altitude, m (`None` while it waits at the winch).
    pub middle_altitude_m: Option<f64>,
    /// Tether paid out, m.
    pub tether_length_m: f64,
    /// Payout rate, m/s.
    pub payout_rate_m_s: f64,
    /// The largest node-end tension, kgf.
    pub max_tension_kgf: f64,
}

/// The lift-off's frames: a row every `every_s`, every frame to the log.
struct History<'l> {
    rows: Vec<LiftoffRow>,
    every_s: f64,
    next_s: f64,
    log: Option<&'l mut dyn Observer<Liftoff>>,
}

impl Observer<Liftoff> for History<'_> {
    fn start(&mut self, start: &()) -> Result<(), ObserverError> {
        self.log.as_mut().map_or(Ok(()), |log| log.start(start))
    }

    fn record(&mut self, record: &LiftoffFrame<'_>) -> Result<(), ObserverError> {
        let s = &record.frame.snapshot;
        if s.time_s >= self.next_s {
            self.next_s += self.every_s;
            self.rows.push(LiftoffRow {
                time_s: s.time_s,
                top_altitude_m: s.top_position_m.z,
                middle_altitude_m: s.middle_position_m.map(|p| p.z),
                tether_length_m: s.tether_length_m,
                payout_rate_m_s: s.winch_rate_m_s,
                max_tension_kgf: s.max_tension_n / G,
            });
        }
        self.log.as_mut().map_or(Ok(()), |log| log.record(record))
    }

    fn finish(&mut self, ascent: Option<&DynamicAscent>) -> Result<(), ObserverError> {
        self.log.as_mut().map_or(Ok(()), |log| log.finish(ascent))
    }
}

/// A launch screen over every member of an ensemble file, ready to run: the same settings as a
/// single screen ([`ScreenSetup`]), the file read once.
#[derive(Debug)]
pub struct EnsembleScreenPlan {
    flight: Flight<()>,
    members: Vec<(i64, WindSeries)>,
    setup: ScreenSetup,
}

impl EnsembleScreenPlan {
    /// The same checks as [`ScreenPlan::new`], for every member.
    pub fn new(scenario: &Scenario, overrides: ScreenOverrides) -> Result<Self, PlanError> {
        let setup = ScreenSetup::new(scenario, &overrides)?;
        let (flight, members) = Flight::load_members(scenario, &overrides.flight)?;
        Ok(Self { flight: flight.into_parts().0, members, setup })
    }

    /// Screens every member.
    pub fn run(self) -> Result<EnsembleScreenDone, PlanError> {
        let Self { flight, members, setup } = self;
        let density = flight.scenario.density;
        let screened = members
            .iter()
            .map(|(member, series)| {
                screen_launches_observed(&flight.mission, series, density, &setup.settings, &setup.thresholds, &mut ())
                    .map(|launches| (*member, launches))
                    .map_err(|e| PlanError::Member { member: *member, source: Box::new(e.into()) })
            })
            .collect::<Result<Vec<_>, _>>()?;
        let profiles = launch_fractions(&screened)?;
        Ok(EnsembleScreenDone { flight, setup, members: screened.iter().map(|(m, _)| *m).collect(), profiles })
    }
}

/// A finished ensemble launch screen.
#[derive(Debug, Clone)]
pub struct EnsembleScreenDone {
    /// The flight of the first member.
    pub flight: Flight<()>,
    /// The settings and thresholds.
    pub setup: ScreenSetup,
    /// The members.
    pub members: Vec<i64>,
    /// Per profile, the classes over the members.
    pub profiles: Vec<LaunchFraction>,
}

/// What an ensemble launch screen found (`launch --members all --format json`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EnsembleScreenReport {
    /// Scenario name.
    pub scenario: String,
    /// The wind file.
    pub wind: String,
    /// Notices.
    pub notices: Vec<String>,
    /// The members.
    pub members: Vec<i64>,
    /// K_SF_design of the allowable tension.
    pub design_ksf: f64,
    /// F_break / K_SF_design, kgf.
    pub allowable_tension_kgf: f64,
    /// Per profile, the classes over the members.
    pub profiles: Vec<LaunchFraction>,
}

impl EnsembleScreenDone {
    /// The report.
    pub fn report(&self) -> EnsembleScreenReport {
        EnsembleScreenReport {
            scenario: self.flight.scenario.name.clone(),
            wind: self.flight.wind_path.display().to_string(),
            notices: self.flight.notices.clone(),
            members: self.members.clone(),
            design_ksf: self.setup.design_ksf,
            allowable_tension_kgf: self.setup.thresholds.allowable_tension_n / G,
            profiles: self.profiles.clone(),
        }
    }
}
