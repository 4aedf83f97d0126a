//! The simulate plan: the lumped-mass dynamics of the system a scenario flies
//! ([`crate::dynamics::run`]), released at rest on its elastic static solution in a start wind
//! while the wind changes to another (an envelope level, or another profile of a wind series,
//! over a half-cosine ramp) or a 1-cosine gust passes; beside it the elastic static solutions in
//! the start wind, the end wind and the wind frozen at the gust's peak.
//!
//! Checked before any solve: the options of the run (intervals, winch limits, the log's frame
//! rate, the change's timing), the envelope and its levels, the profiles of a wind series at the
//! valid times asked for, that every wind reaches the top balloon, and the gust. The simulated
//! time and the winch's payout are the dynamics' own checks ([`run_from_static`]), reported under
//! their options. A system that cannot hold in the start wind is a result (no run), not an error.
//!
//! The run is observed as a [`Motion`]: every frame at the observation interval (the CSV's
//! interval, or the log's frame interval when that is shorter), with the wind field it moves in.
//!
//! # Example
//! ```
//! use stratotether::plan::simulate::{SimulateOverrides, SimulatePlan};
//! use stratotether::scenario::load::Scenario;
//!
//! let scenario = Scenario::load("scenarios/t1.toml".as_ref())?;
//! let overrides = SimulateOverrides { duration_s: 5.0, segments: 20, ..SimulateOverrides::default() };
//! let done = SimulatePlan::new(&scenario, overrides)?.run(&mut ())?;
//! let report = done.report().expect("T1 holds at the envelope's maximum wind");
//! // Released on its static solution in a steady wind, the system stays near it.
//! assert!((report.dynamic_over_quasi_static - 1.0).abs() < 0.05);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use super::envelope::EnvelopeScenario;
use super::flight::ReadOverrides;
use super::PlanError;
use crate::dynamics::field::{ProfileChange, SteadyWind, WindField};
use crate::dynamics::gust::{Gust, Gusty};
use crate::dynamics::integrator::IntegrationSettings;
use crate::dynamics::model::DynamicsError;
use crate::dynamics::run::{elastic_static, frozen_profile, run_from_static, Frame, RunResult, RunSettings};
use crate::dynamics::winch::Winch;
use crate::io::wind_file::read_wind_file;
#[cfg(feature = "mcap")]
use crate::log::motion::{MotionInfo, MotionLog};
use crate::log::simulate_csv::SimulateCsv;
use crate::observe::{Observer, ObserverError, RunKind};
use crate::physics::atmosphere::STANDARD_GRAVITY_M_S2 as G;
use crate::physics::environment::Environment;
use crate::physics::equilibrium::{Failure, Solution, SolveOutcome, TetherSystem};
use crate::physics::wind::{wind_direction_deg, WindProfile};
use crate::scenario::load::Scenario;
use crate::weather::time::utc_text;
use chrono::{DateTime, Utc};
use serde::Serialize;
#[cfg(feature = "mcap")]
use std::collections::BTreeMap;
#[cfg(feature = "mcap")]
use std::io::Seek;
use std::io::Write;
use std::path::PathBuf;

/// The motion log's default frame rate, Hz: smooth when played in real time.
pub const DEFAULT_MCAP_RATE_HZ: f64 = 10.0;

/// A run of the dynamic model observed frame by frame.
#[derive(Debug, Clone, Copy)]
pub struct Motion;

/// One observed instant of a run: the frame and the wind field it moves in (whose air gives the
/// balloons' gas state).
#[derive(Clone, Copy)]
pub struct MotionFrame<'a> {
    /// Nodes, segment tensions and the snapshot.
    pub frame: Frame<'a>,
    /// The wind and air in altitude and time.
    pub wind: &'a dyn WindField,
}

impl MotionFrame<'_> {
    /// Simulation time, s.
    pub fn time_s(&self) -> f64 {
        self.frame.snapshot.time_s
    }
}

impl RunKind for Motion {
    type Start<'a> = ();
    type Record<'a> = MotionFrame<'a>;
    type Summary<'a> = RunResult;
}

impl<W: Write> Observer<Motion> for SimulateCsv<W> {
    fn start(&mut self, _start: &()) -> Result<(), ObserverError> {
        Ok(self.header()?)
    }

    fn record(&mut self, record: &MotionFrame<'_>) -> Result<(), ObserverError> {
        Ok(self.write_frame(&record.frame)?)
    }

    fn finish(&mut self, _summary: Option<&RunResult>) -> Result<(), ObserverError> {
        Ok(self.flush()?)
    }
}

#[cfg(feature = "mcap")]
impl<W: Write + Seek + Send + 'static> Observer<Motion> for MotionLog<W> {
    fn record(&mut self, record: &MotionFrame<'_>) -> Result<(), ObserverError> {
        Ok(self.write_frame(&record.frame, record.wind)?)
    }
}

/// The winds a run starts in and changes to.
#[derive(Debug, Clone, PartialEq)]
pub enum MotionWind {
    /// Envelope levels: `start` (`--envelope LEVEL`, default `max`) and the level the wind changes
    /// to (`--to-envelope LEVEL`, default none: no change).
    Envelope {
        /// The start level.
        start: String,
        /// The end level.
        end: Option<String>,
    },
    /// Profiles of a wind series (`--wind FILE`, CSV, ERA5 NetCDF or GRIB read at the site).
    Series {
        /// The file.
        file: PathBuf,
        /// The valid time of the start profile (`--at TIME`).
        at: DateTime<Utc>,
        /// The valid time of the profile the wind changes to (`--to-at TIME`; default none).
        to_at: Option<DateTime<Utc>>,
        /// How a gridded file is read.
        read: ReadOverrides,
    },
}

impl Default for MotionWind {
    fn default() -> Self {
        Self::Envelope { start: "max".into(), end: None }
    }
}

/// What a run takes besides the scenario.
#[derive(Debug, Clone, PartialEq)]
pub struct SimulateOverrides {
    /// An envelope file instead of the scenario's `[wind] envelope` (`--wind-envelope FILE`;
    /// default none).
    pub envelope_file: Option<PathBuf>,
    /// The start and end winds (default: the envelope's maximum, no change).
    pub wind: MotionWind,
    /// When the wind change begins, s ≥ 0 (`--change-at-s`; default 10).
    pub change_at_s: f64,
    /// How long it takes (a half-cosine ramp), s ≥ 0; 0 is a step (`--change-over-s`; default 60).
    pub change_over_s: f64,
    /// A 1-cosine gust `AMPLITUDE_M_S,DURATION_S,BOTTOM_M,TOP_M[,START_S[,FROM_DEG]]` (`--gust`;
    /// default none; start 10 s, direction that of the wind at the band's middle).
    pub gust: Option<String>,
    /// Simulated time, s > 0 (`--duration-s`; default 600).
    pub duration_s: f64,
    /// Tether segments N (`--segments`; default 100).
    pub segments: usize,
    /// Time step, s (`--time-step-s`; default half the axial wave's Courant limit).
    pub time_step_s: Option<f64>,
    /// Tether paid out (positive) or hauled in (negative) during the run, m (`--payout-m`;
    /// default 0).
    pub payout_m: f64,
    /// Winch speed limit, m/s > 0 (`--winch-rate-m-s`; default 2).
    pub winch_rate_m_s: f64,
    /// Winch acceleration limit, m/s² > 0 (`--winch-acceleration-m-s2`; default 0.1).
    pub winch_acceleration_m_s2: f64,
    /// Interval of the observed frames (the CSV rows), s > 0 (`--every-s`; default 1).
    pub every_s: f64,
    /// Frames per second of simulated time of the motion log, > 0 (`--mcap-rate-hz`; default
    /// 10).
    pub mcap_rate_hz: f64,
    /// Whether the motion log is written (`--mcap FILE`; default false): frames are then observed
    /// at least at its rate.
    pub mcap: bool,
}

impl Default for SimulateOverrides {
    fn default() -> Self {
        Self {
            envelope_file: None,
            wind: MotionWind::default(),
            change_at_s: 10.0,
            change_over_s: 60.0,
            gust: None,
            duration_s: 600.0,
            segments: 100,
            time_step_s: None,
            payout_m: 0.0,
            winch_rate_m_s: Winch::default().max_rate_m_s,
            winch_acceleration_m_s2: Winch::default().max_acceleration_m_s2,
            every_s: 1.0,
            mcap_rate_hz: DEFAULT_MCAP_RATE_HZ,
            mcap: false,
        }
    }
}

/// A wind a run starts in or changes to: its profile and how it is named.
#[derive(Debug, Clone, PartialEq)]
pub struct NamedWind {
    /// `envelope max`, `FILE at TIME`.
    pub label: String,
    /// The envelope level, for an envelope wind.
    pub level: Option<String>,
    /// The profile.
    pub profile: WindProfile,
}

fn check(option: &'static str, value: f64, rule: &'static str, ok: bool) -> Result<(), PlanError> {
    if value.is_finite() && ok {
        Ok(())
    } else {
        Err(PlanError::OutOfRange { option, value, rule })
    }
}

/// The options the plan checks itself (the duration and the payout are the dynamics').
fn check_options(o: &SimulateOverrides) -> Result<(), PlanError> {
    let positive = "a finite number > 0";
    check("--every-s", o.every_s, positive, o.every_s > 0.0)?;
    check("--winch-rate-m-s", o.winch_rate_m_s, positive, o.winch_rate_m_s > 0.0)?;
    check("--winch-acceleration-m-s2", o.winch_acceleration_m_s2, positive, o.winch_acceleration_m_s2 > 0.0)?;
    check("--mcap-rate-hz", o.mcap_rate_hz, positive, o.mcap_rate_hz > 0.0)?;
    check("--change-at-s", o.change_at_s, "a finite number >= 0", o.change_at_s >= 0.0)?;
    check("--change-over-s", o.change_over_s, "a finite number >= 0", o.change_over_s >= 0.0)
}

/// The start and end winds: envelope levels, or profiles of a series at their valid times.
fn resolve_winds(envelope: &EnvelopeScenario, wind: &MotionWind) -> Result<(NamedWind, Option<NamedWind>), PlanError> {
    let (file, at, to_at, read) = match wind {
        MotionWind::Envelope { start, end } => {
            let named = |level: &str| -> Result<NamedWind, PlanError> {
                let w = envelope.level(level)?;
                let label = format!("envelope {}", w.level);
                Ok(NamedWind { label, level: Some(w.level.to_string()), profile: w.profile })
            };
            return Ok((named(start)?, end.as_deref().map(named).transpose()?));
        }
        MotionWind::Series { file, at, to_at, read } => (file, *at, *to_at, read),
    };
    let scenario = &envelope.scenario;
    let options = read.options(scenario.wind_reading);
    let series = read_wind_file(file, scenario.era5_site().as_ref(), &options)
        .map_err(|source| PlanError::Wind { context: "--wind".into(), source: Box::new(source) })?
        .series;
    let profile_at = |option: &'static str, time: DateTime<Utc>| -> Result<NamedWind, PlanError> {
        let instant = series.instants().iter().find(|i| i.time == time).ok_or_else(|| PlanError::NoProfileIn {
            option,
            time,
            wind: file.clone(),
            profiles: series.len(),
            first: utc_text(series.start()),
            last: utc_text(series.end()),
        })?;
        let label = format!("{} at {}", file.display(), utc_text(time));
        Ok(NamedWind { label, level: None, profile: instant.profile.clone() })
    };
    Ok((profile_at("--at", at)?, to_at.map(|t| profile_at("--to-at", t)).transpose()?))
}

/// The gust of `spec` over the base wind (whose direction at the band's middle it takes unless
/// the spec gives one).
fn parse_gust(spec: &str, base: &dyn WindField) -> Result<Gust, PlanError> {
    let parts: Vec<f64> = spec
        .split(',')
        .map(|p| p.trim().parse::<f64>().map_err(|source| PlanError::GustNumber { part: p.to_string(), source }))
        .collect::<Result<_, _>>()?;
    if !(4..=6).contains(&parts.len()) {
        return Err(PlanError::GustForm { spec: spec.to_string() });
    }
    let (amplitude, duration, bottom, top) = (parts[0], parts[1], parts[2], parts[3]);
    let valid = amplitude.is_finite() && duration.is_finite() && duration > 0.0 && bottom < top && top.is_finite();
    if !valid {
        let rule = "the amplitude must be finite, the duration > 0 and the band's bottom below its top";
        return Err(PlanError::Gust { spec: spec.to_string(), rule });
    }
    let start_s = parts.get(4).copied().unwrap_or(10.0);
    let direction_deg = match parts.get(5) {
        Some(&d) => d,
        None => {
            let w = base.wind_m_s(0.5 * (bottom + top), 0.0);
            wind_direction_deg(w.x, w.y)
        }
    };
    if !start_s.is_finite() || !direction_deg.is_finite() {
        return Err(PlanError::Gust { spec: spec.to_string(), rule: "start and direction must be finite" });
    }
    Ok(Gust {
        amplitude_m_s: amplitude,
        direction_deg,
        start_s,
        duration_s: duration,
        bottom_m: bottom,
        top_m: top,
        edge_m: 500.0,
    })
}

/// The wind fields of a run: steady in the start wind, or changing to the end wind; with a gust.
struct Fields<'e> {
    steady: SteadyWind<'e>,
    change: Option<ProfileChange<'e>>,
}

impl<'e> Fields<'e> {
    fn new(start: &'e Environment<'e>, end: Option<&'e Environment<'e>>, at_s: f64, over_s: f64) -> Self {
        let change = end.map(|after| ProfileChange { before: start, after, start_s: at_s, ramp_s: over_s });
        Self { steady: SteadyWind { environment: start }, change }
    }

    /// The wind without the gust.
    fn base(&self) -> &dyn WindField {
        self.change.as_ref().map_or(&self.steady as &dyn WindField, |c| c)
    }
}

/// A run ready to start.
#[derive(Debug, Clone)]
pub struct SimulatePlan {
    envelope: EnvelopeScenario,
    system: TetherSystem,
    top_altitude_m: f64,
    start: NamedWind,
    end: Option<NamedWind>,
    gust: Option<(Gust, String)>,
    change_at_s: f64,
    change_over_s: f64,
    settings: RunSettings,
    #[cfg_attr(not(feature = "mcap"), allow(dead_code))]
    mcap_rate_hz: f64,
}

impl SimulatePlan {
    /// Checks the options, reads the envelope (and the wind series), resolves the winds and the
    /// system, checks that every wind reaches the top balloon and parses the gust.
    pub fn new(scenario: &Scenario, overrides: SimulateOverrides) -> Result<Self, PlanError> {
        check_options(&overrides)?;
        let envelope = EnvelopeScenario::load(scenario, overrides.envelope_file.as_deref())?;
        let (system, top_altitude_m) = envelope.flown_system()?;
        let (start, end) = resolve_winds(&envelope, &overrides.wind)?;
        for wind in std::iter::once(&start).chain(&end) {
            let wind_top_m = wind.profile.top_altitude_m();
            if wind_top_m < top_altitude_m {
                return Err(PlanError::WindTooLow { wind: wind.label.clone(), wind_top_m, top_altitude_m });
            }
        }
        let (at_s, over_s) = (overrides.change_at_s, overrides.change_over_s);
        let gust = {
            let start_env = Environment::new(&start.profile, scenario.density)?;
            let end_env = end.as_ref().map(|w| Environment::new(&w.profile, scenario.density)).transpose()?;
            let fields = Fields::new(&start_env, end_env.as_ref(), at_s, over_s);
            match overrides.gust {
                Some(spec) => Some((parse_gust(&spec, fields.base())?, spec)),
                None => None,
            }
        };
        let observe_s =
            if overrides.mcap { overrides.every_s.min(1.0 / overrides.mcap_rate_hz) } else { overrides.every_s };
        let settings = RunSettings {
            segments: overrides.segments,
            integration: IntegrationSettings { time_step_s: overrides.time_step_s, ..IntegrationSettings::default() },
            winch: Winch {
                max_rate_m_s: overrides.winch_rate_m_s,
                max_acceleration_m_s2: overrides.winch_acceleration_m_s2,
            },
            payout_m: overrides.payout_m,
            duration_s: overrides.duration_s,
            every_s: observe_s,
        };
        Ok(Self {
            envelope,
            system,
            top_altitude_m,
            start,
            end,
            gust,
            change_at_s: at_s,
            change_over_s: over_s,
            settings,
            mcap_rate_hz: overrides.mcap_rate_hz,
        })
    }

    /// The interval at which the run's frames are observed, s.
    pub fn observe_every_s(&self) -> f64 {
        self.settings.every_s
    }

    /// The simulated time, s.
    pub fn duration_s(&self) -> f64 {
        self.settings.duration_s
    }

    /// The start wind.
    pub fn start_wind(&self) -> &NamedWind {
        &self.start
    }

    /// What the motion log records besides the frames: the scenario, its TOML and the start wind
    /// as metadata (a front adds its own, such as the command line), the system, the `[events]`
    /// thresholds and the frame rate (feature `mcap`).
    #[cfg(feature = "mcap")]
    pub fn motion_info(&self) -> MotionInfo {
        let scenario = &self.envelope.scenario;
        let wind = &self.start.label;
        let metadata = BTreeMap::from([
            ("scenario".into(), scenario.name.clone()),
            ("scenario_path".into(), scenario.path.display().to_string()),
            ("scenario_toml".into(), scenario.source_toml.clone()),
            ("wind".into(), wind.clone()),
        ]);
        MotionInfo {
            metadata,
            system: self.system,
            ground_altitude_m: scenario.site.ground_altitude_m,
            design_safety_factor: scenario.flight.as_ref().and_then(|f| f.design_safety_factor),
            events: scenario.events,
            rate_hz: self.mcap_rate_hz,
            description: format!("{} released on its elastic static solution in {wind}", scenario.name),
        }
    }

    /// The elastic static solution in `profile`, named `wind` in its errors.
    fn solve(&self, wind: &str, profile: &WindProfile) -> Result<SolveOutcome, PlanError> {
        let scenario = &self.envelope.scenario;
        let environment = Environment::new(profile, scenario.density)?;
        let ground_m = scenario.site.ground_altitude_m;
        elastic_static(&self.system, &environment, self.top_altitude_m, ground_m, &scenario.solver)
            .map_err(|source| PlanError::Solve { context: wind.to_string(), source })
    }

    /// The elastic static references: the start wind, the end wind, the wind at the gust's peak.
    fn references(&self, start: &Solution, wind: &dyn WindField) -> Result<Vec<QuasiStaticReport>, PlanError> {
        let mut held = vec![(self.start.label.clone(), start.clone())];
        if let Some(w) = &self.end {
            if let SolveOutcome::Held(s) = self.solve(&w.label, &w.profile)? {
                held.push((w.label.clone(), s));
            }
        }
        if let Some((g, _)) = &self.gust {
            // At the start profile's altitudes: it reaches the top, as the start does.
            let peak = frozen_profile(wind, &self.start.profile, g.start_s + 0.5 * g.duration_s)?;
            if let SolveOutcome::Held(s) = self.solve("--gust", &peak)? {
                held.push(("gust peak, frozen".into(), s));
            }
        }
        Ok(held
            .into_iter()
            .map(|(wind, s)| QuasiStaticReport {
                wind,
                max_tension_kgf: s.max_tension_n / G,
                theta_ground_deg: s.ground_angle_deg(),
                tether_length_m: s.tether_length_m,
            })
            .collect())
    }

    /// Solves the start, then runs the dynamics, each observed frame to `observer` (an observer's
    /// first error ends the observing; the run finishes and the error is returned).
    pub fn run(self, observer: &mut dyn Observer<Motion>) -> Result<SimulateDone, PlanError> {
        let start = match self.solve(&self.start.label, &self.start.profile)? {
            SolveOutcome::Held(s) => s,
            SolveOutcome::CannotHold(f) => return Ok(SimulateDone::new(self, Err(f))),
        };
        let density = self.envelope.scenario.density;
        let start_env = Environment::new(&self.start.profile, density)?;
        let end_env = self.end.as_ref().map(|w| Environment::new(&w.profile, density)).transpose()?;
        let fields = Fields::new(&start_env, end_env.as_ref(), self.change_at_s, self.change_over_s);
        let gusty = self.gust.as_ref().map(|(gust, _)| Gusty { base: fields.base(), gust: *gust });
        let wind: &dyn WindField = gusty.as_ref().map_or(fields.base(), |g| g);
        let quasi_static = self.references(&start, wind)?;
        observer.start(&()).map_err(PlanError::Observer)?;
        let mut failed: Option<ObserverError> = None;
        let result = run_from_static(&self.system, &start, wind, &self.settings, |frame| {
            if failed.is_none() {
                failed = observer.record(&MotionFrame { frame: *frame, wind }).err();
            }
        });
        let result = match (result, failed) {
            (Ok(result), None) => result,
            (Err(e), _) => {
                let _ = observer.finish(None);
                return Err(dynamics_error(e));
            }
            (Ok(_), Some(e)) => {
                let _ = observer.finish(None);
                return Err(PlanError::Observer(e));
            }
        };
        observer.finish(Some(&result)).map_err(PlanError::Observer)?;
        Ok(SimulateDone::new(self, Ok((result, quasi_static))))
    }
}

/// The dynamics' error, its checks of the simulated time and the payout named by their options.
fn dynamics_error(error: DynamicsError) -> PlanError {
    match error {
        DynamicsError::InvalidParameter { name: "duration_s", value, .. } => {
            PlanError::OutOfRange { option: "--duration-s", value, rule: "a finite number > 0" }
        }
        DynamicsError::InvalidParameter { name: "payout_m", value, .. } => {
            PlanError::OutOfRange { option: "--payout-m", value, rule: "finite" }
        }
        other => other.into(),
    }
}

/// A finished run, or the start wind the system cannot hold in.
#[derive(Debug, Clone)]
pub struct SimulateDone {
    plan: SimulatePlan,
    /// The run and its quasi-static references, or why the system cannot hold at the start.
    pub outcome: Result<(RunResult, Vec<QuasiStaticReport>), Failure>,
}

/// The state at the end of a run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EndStateReport {
    /// Simulation time, s.
    pub time_s: f64,
    /// Largest segment tension, kgf.
    pub max_tension_kgf: f64,
    /// θ(h_gnd), degrees.
    pub theta_ground_deg: f64,
    /// Top balloon altitude, m.
    pub top_altitude_m: f64,
    /// Top balloon east and north of the winch, m.
    pub top_offset_m: [f64; 2],
    /// Middle balloon altitude, m.
    pub middle_altitude_m: Option<f64>,
    /// Unstretched tether paid out, m.
    pub tether_length_m: f64,
    /// Stretched tether length, m.
    pub stretched_tether_length_m: f64,
    /// Fastest node, m/s.
    pub max_node_speed_m_s: f64,
    /// Whether every node is slower than the settled speed.
    pub settled: bool,
}

/// The extremes over a run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PeaksReport {
    /// Largest segment tension, kgf.
    pub max_tension_kgf: f64,
    /// When, s.
    pub max_tension_time_s: f64,
    /// Where, below the top, m.
    pub max_tension_arc_length_m: f64,
    /// Smallest θ(h_gnd), degrees.
    pub min_theta_ground_deg: f64,
    /// Lowest and highest top altitude, m.
    pub top_altitude_range_m: [f64; 2],
    /// Largest horizontal distance of the top balloon, m.
    pub max_top_offset_m: f64,
    /// Fastest payout or haul-in, m/s.
    pub max_winch_rate_m_s: f64,
}

/// An elastic static solution beside the run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct QuasiStaticReport {
    /// The wind it was solved in.
    pub wind: String,
    /// Largest tension, kgf.
    pub max_tension_kgf: f64,
    /// θ(h_gnd), degrees.
    pub theta_ground_deg: f64,
    /// Tether length paid out, m.
    pub tether_length_m: f64,
}

/// A run in the units a user reads (`simulate --format json`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SimulateReport {
    /// Scenario name.
    pub scenario: String,
    /// The start wind.
    pub wind: String,
    /// The wind it changes to.
    pub to_wind: Option<String>,
    /// The start wind's envelope level.
    pub envelope_level: Option<String>,
    /// The end wind's envelope level.
    pub to_envelope_level: Option<String>,
    /// The gust, as given.
    pub gust: Option<String>,
    /// Simulated time, s.
    pub duration_s: f64,
    /// Tether segments.
    pub segments: usize,
    /// The time step, s.
    pub time_step_s: f64,
    /// Steps taken.
    pub steps: u64,
    /// The state at the end.
    pub end: EndStateReport,
    /// The extremes over the run.
    pub peaks: PeaksReport,
    /// The elastic static solutions beside it.
    pub quasi_static: Vec<QuasiStaticReport>,
    /// The dynamic peak tension over the largest quasi-static one.
    pub dynamic_over_quasi_static: f64,
}

impl SimulateDone {
    fn new(plan: SimulatePlan, outcome: Result<(RunResult, Vec<QuasiStaticReport>), Failure>) -> Self {
        Self { plan, outcome }
    }

    /// The scenario's name.
    pub fn scenario_name(&self) -> &str {
        &self.plan.envelope.scenario.name
    }

    /// The start wind.
    pub fn start_wind(&self) -> &NamedWind {
        &self.plan.start
    }

    /// Why the system cannot hold in the start wind, if it cannot (then nothing ran).
    pub fn start_failure(&self) -> Option<&Failure> {
        self.outcome.as_ref().err()
    }

    /// The report of the run (none when the system cannot hold at the start).
    pub fn report(&self) -> Option<SimulateReport> {
        let (result, quasi_static) = self.outcome.as_ref().ok()?;
        let plan = &self.plan;
        let (e, x) = (&result.end, &result.extremes);
        let quasi_peak = quasi_static.iter().map(|q| q.max_tension_kgf).fold(0.0, f64::max);
        Some(SimulateReport {
            scenario: plan.envelope.scenario.name.clone(),
            wind: plan.start.label.clone(),
            to_wind: plan.end.as_ref().map(|w| w.label.clone()),
            envelope_level: plan.start.level.clone(),
            to_envelope_level: plan.end.as_ref().and_then(|w| w.level.clone()),
            gust: plan.gust.as_ref().map(|(_, spec)| spec.clone()),
            duration_s: plan.settings.duration_s,
            segments: plan.settings.segments,
            time_step_s: result.time_step_s,
            steps: result.steps,
            end: EndStateReport {
                time_s: e.time_s,
                max_tension_kgf: e.max_tension_n / G,
                theta_ground_deg: e.ground_angle_deg(),
                top_altitude_m: e.top_position_m.z,
                top_offset_m: [e.top_position_m.x, e.top_position_m.y],
                middle_altitude_m: e.middle_position_m.map(|m| m.z),
                tether_length_m: e.tether_length_m,
                stretched_tether_length_m: e.stretched_length_m,
                max_node_speed_m_s: e.max_node_speed_m_s,
                settled: result.settled(),
            },
            peaks: PeaksReport {
                max_tension_kgf: x.tension.tension_n / G,
                max_tension_time_s: x.tension.time_s,
                max_tension_arc_length_m: x.tension.arc_length_m,
                min_theta_ground_deg: x.min_theta_ground_deg,
                top_altitude_range_m: x.top_altitude_range_m,
                max_top_offset_m: x.max_top_offset_m,
                max_winch_rate_m_s: x.max_winch_rate_m_s,
            },
            dynamic_over_quasi_static: x.tension.tension_n / G / quasi_peak,
            quasi_static: quasi_static.clone(),
        })
    }
}
