//! The jobs: each builds its plan from the scenario and the keyword overrides, runs it with the
//! GIL released (on a pool of `threads` threads when asked), checks for Ctrl-C between batches,
//! and returns the report as the CLI's JSON text (and the replay's instants as columns).

use crate::columns::Columns;
use crate::errors::{raise, to_py};
use crate::scenario::Scenario;
use crate::wind::Wind;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use stratotether::launch::observer::LaunchScreen;
use stratotether::launch::screen::ScreenedLaunch;
use stratotether::log::json::viewer_schema;
use stratotether::log::state::MissionState;
use stratotether::mission::replay::{Replay, ReplayInstant};
use stratotether::observe::{Observer, ObserverError, Observers};
use stratotether::output::{OutputError, OutputPlan};
use stratotether::plan::flight::{FlightOverrides, ReadOverrides, WindInput};
use stratotether::plan::replay::{EnsembleReplayPlan, ReplayOverrides, ReplayPlan};
use stratotether::plan::screen::{DynamicOverrides, EnsembleScreenPlan, ScreenOverrides, ScreenPlan};
use stratotether::weather::series::TimeRange;

/// Checks for Ctrl-C (KeyboardInterrupt) between batches, as the CLI checks for SIGINT: the run
/// stops after the current batch (the replay through its stop flag, the screen through the
/// observer's error) and the exception is raised once the run has finished its outputs.
struct Interrupt<'s> {
    stop: &'s AtomicBool,
    error: Option<PyErr>,
}

impl<'s> Interrupt<'s> {
    fn new(stop: &'s AtomicBool) -> Self {
        Self { stop, error: None }
    }

    fn check(&mut self) -> Result<(), ObserverError> {
        if let Err(e) = Python::attach(|py| py.check_signals()) {
            self.error = Some(e);
            self.stop.store(true, Ordering::SeqCst);
            return Err("interrupted (KeyboardInterrupt)".into());
        }
        Ok(())
    }
}

impl Observer<Replay> for Interrupt<'_> {
    fn record(&mut self, _: &ReplayInstant<'_>) -> Result<(), ObserverError> {
        Ok(())
    }

    fn records(&mut self, _: &[ReplayInstant<'_>]) -> Result<(), ObserverError> {
        // The replay stops at its flag after this batch: the batch itself is delivered.
        let _ = self.check();
        Ok(())
    }
}

impl Observer<LaunchScreen> for Interrupt<'_> {
    fn record(&mut self, _: &ScreenedLaunch) -> Result<(), ObserverError> {
        Ok(())
    }

    fn records(&mut self, _: &[ScreenedLaunch]) -> Result<(), ObserverError> {
        self.check()
    }
}

/// Runs `job` on a pool of `threads` threads (all cores when `None`); called with the GIL
/// released.
fn in_pool<T: Send>(threads: Option<usize>, job: impl FnOnce() -> T + Send) -> Result<T, String> {
    match threads {
        None => Ok(job()),
        Some(0) => Err("threads 0: must be a whole number ≥ 1 (None: all cores)".into()),
        Some(n) => {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(n)
                .build()
                .map_err(|e| format!("threads {n}: cannot start them: {e}"))?;
            Ok(pool.install(job))
        }
    }
}

/// `job` with the GIL released, on `threads` threads.
pub(crate) fn detached<T: Send>(py: Python<'_>, threads: Option<usize>, job: impl FnOnce() -> T + Send) -> PyResult<T> {
    py.detach(|| in_pool(threads, job)).map_err(|e| raise(py, "OptionError", e))
}

/// The flight overrides of the keywords.
fn flight(
    wind: Option<&Bound<'_, PyAny>>,
    start_ns: Option<i64>,
    end_ns: Option<i64>,
    read: ReadOverrides,
) -> PyResult<FlightOverrides> {
    let wind = match wind {
        None => WindInput::Scenario,
        Some(w) => match w.extract::<PyRef<'_, Wind>>() {
            Ok(w) => WindInput::Series { series: w.series.clone(), name: w.name.clone(), notices: w.notices() },
            Err(_) => WindInput::File(w.extract::<PathBuf>()?),
        },
    };
    let time = |ns: Option<i64>| ns.map(chrono::DateTime::from_timestamp_nanos);
    Ok(FlightOverrides { wind, range: TimeRange { from: time(start_ns), to: time(end_ns) }, read })
}

/// Raises the interrupt if there was one, else passes the result on.
fn finish<T>(interrupt: Interrupt<'_>, result: T) -> PyResult<T> {
    match interrupt.error {
        Some(e) => Err(e),
        None => Ok(result),
    }
}

fn json(py: Python<'_>, value: &impl serde::Serialize) -> PyResult<String> {
    serde_json::to_string(value).map_err(|e| raise(py, "RunError", e.to_string()))
}

/// Replays the scenario's system (`replay`): the report's JSON and the instants as columns
/// (`None` for an ensemble, whose report holds the spread).
#[pyfunction]
#[pyo3(signature = (scenario, wind = None, leak = true, mcap = None, csv = None, start_ns = None, end_ns = None, theta_warning_deg = None, nearest = false, altitude_from_pressure = false, member = None, members = false, threads = None))]
#[allow(clippy::too_many_arguments)]
pub fn replay<'py>(
    py: Python<'py>,
    scenario: &Scenario,
    wind: Option<&Bound<'py, PyAny>>,
    leak: bool,
    mcap: Option<PathBuf>,
    csv: Option<PathBuf>,
    start_ns: Option<i64>,
    end_ns: Option<i64>,
    theta_warning_deg: Option<f64>,
    nearest: bool,
    altitude_from_pressure: bool,
    member: Option<i64>,
    members: bool,
    threads: Option<usize>,
) -> PyResult<(String, Option<Bound<'py, PyDict>>)> {
    let read = ReadOverrides { nearest, altitude_from_pressure, member };
    let overrides =
        ReplayOverrides { flight: flight(wind, start_ns, end_ns, read)?, leak, theta_warning_deg, profile_every: 1 };
    let mut outputs = OutputPlan::new();
    if let Some(path) = &mcap {
        outputs.seekable_output("mcap=", path);
    }
    if let Some(path) = &csv {
        outputs.output("csv=", path);
    }
    if let WindInput::File(path) = &overrides.flight.wind {
        outputs.input("wind=", path);
    }
    outputs.scenario_inputs(&scenario.inner);
    outputs.check().map_err(|e| raise(py, "OutputError", e.to_string()))?;
    let stop = AtomicBool::new(false);
    if members {
        if mcap.is_some() || csv.is_some() {
            return Err(raise(py, "OptionError", "mcap=, csv=: one replay's files; an ensemble has none".into()));
        }
        let plan = py.detach(|| EnsembleReplayPlan::new(&scenario.inner, overrides)).map_err(to_py(py))?;
        let done = detached(py, threads, || plan.run(&mut (), &stop))?.map_err(to_py(py))?;
        return Ok((json(py, &done.report())?, None));
    }
    let plan = py.detach(|| ReplayPlan::new(&scenario.inner, overrides)).map_err(to_py(py))?;
    let mut files = if mcap.is_some() || csv.is_some() {
        Some(plan.files(mcap.as_deref(), csv.as_deref()).map_err(output_error(py))?)
    } else {
        None
    };
    let mut columns = Collect::default();
    let mut interrupt = Interrupt::new(&stop);
    let result = detached(py, threads, || {
        let mut observers = Observers::new();
        if let Some(files) = files.as_mut() {
            files.observe(&mut observers);
        }
        observers.push(&mut columns).push(&mut interrupt);
        plan.run(&mut observers, &stop)
    })?;
    // An interrupted replay keeps its files (every delivered instant), then raises.
    if result.is_ok() {
        if let Some(files) = files {
            files.commit().map_err(output_error(py))?;
        }
    }
    let done = finish(interrupt, result)?.map_err(to_py(py))?;
    let columns = columns.0.into_dict(py)?;
    Ok((json(py, &done.report(None))?, Some(columns)))
}

/// The `OutputError` exception of a file that could not be written.
fn output_error(py: Python<'_>) -> impl Fn(OutputError) -> PyErr + '_ {
    move |e| raise(py, "OutputError", e.to_string())
}

/// Every instant's state, as columns.
struct Collect(Columns);

impl Default for Collect {
    fn default() -> Self {
        let types = state_fields().into_iter().map(|(name, _, kind)| (name, kind)).collect();
        Self(Columns::with_types(types))
    }
}

impl Observer<Replay> for Collect {
    fn record(&mut self, ReplayInstant { record, .. }: &ReplayInstant<'_>) -> Result<(), ObserverError> {
        self.0.push(&serde_json::to_value(MissionState::new(record))?);
        Ok(())
    }
}

/// Screens launch windows (`launch`): the report's JSON (one screen, or the ensemble's fractions).
#[pyfunction]
#[pyo3(signature = (scenario, wind = None, start_ns = None, end_ns = None, nearest = false, altitude_from_pressure = false, member = None, members = false, step_m = 500.0, design_ksf = None, safe_factor = 1.0, marginal_factor = 1.2, dynamic = false, payout_rate_m_s = None, max_segment_m = 1000.0, steady_wind = false, payout_schedule = None, optimize_max_rate_m_s = None, turbulence = None, turbulence_seeds = None, turbulence_percentile = None, threads = None))]
#[allow(clippy::too_many_arguments)]
pub fn launch(
    py: Python<'_>,
    scenario: &Scenario,
    wind: Option<&Bound<'_, PyAny>>,
    start_ns: Option<i64>,
    end_ns: Option<i64>,
    nearest: bool,
    altitude_from_pressure: bool,
    member: Option<i64>,
    members: bool,
    step_m: f64,
    design_ksf: Option<f64>,
    safe_factor: f64,
    marginal_factor: f64,
    dynamic: bool,
    payout_rate_m_s: Option<f64>,
    max_segment_m: f64,
    steady_wind: bool,
    payout_schedule: Option<String>,
    optimize_max_rate_m_s: Option<f64>,
    turbulence: Option<String>,
    turbulence_seeds: Option<usize>,
    turbulence_percentile: Option<f64>,
    threads: Option<usize>,
) -> PyResult<String> {
    let read = ReadOverrides { nearest, altitude_from_pressure, member };
    let overrides = ScreenOverrides {
        flight: flight(wind, start_ns, end_ns, read)?,
        step_m,
        design_ksf,
        safe_factor,
        marginal_factor,
        dynamic: dynamic.then_some(DynamicOverrides {
            payout_rate_m_s,
            max_segment_m,
            steady_wind,
            payout_schedule,
            turbulence,
            turbulence_seeds,
            turbulence_percentile,
            optimize_max_rate_m_s,
        }),
    };
    if members {
        let plan = py.detach(|| EnsembleScreenPlan::new(&scenario.inner, overrides)).map_err(to_py(py))?;
        let done = detached(py, threads, || plan.run())?.map_err(to_py(py))?;
        return json(py, &done.report());
    }
    let plan = py.detach(|| ScreenPlan::new(&scenario.inner, overrides)).map_err(to_py(py))?;
    let stop = AtomicBool::new(false);
    let mut interrupt = Interrupt::new(&stop);
    let result = detached(py, threads, || plan.run(&mut interrupt))?;
    let done = finish(interrupt, result)?.map_err(to_py(py))?;
    json(py, &done.report())
}

/// The replay's instant fields, flattened as its columns: (name, description, JSON type), from
/// the same schema the MCAP log carries.
fn state_fields() -> Vec<(String, String, String)> {
    fn walk(prefix: &str, schema: &serde_json::Value, out: &mut Vec<(String, String, String)>) {
        let Some(properties) = schema.get("properties").and_then(|p| p.as_object()) else { return };
        for (key, property) in properties {
            let name = if prefix.is_empty() { key.clone() } else { format!("{prefix}_{key}") };
            if property.get("properties").is_some() {
                walk(&name, property, out);
            } else {
                let text = property.get("description").and_then(|d| d.as_str()).unwrap_or_default();
                let kind = property.get("type").and_then(|t| t.as_str()).unwrap_or("number");
                out.push((name, text.to_string(), kind.to_string()));
            }
        }
    }
    let mut fields = Vec::new();
    walk("", &viewer_schema::<MissionState>(), &mut fields);
    fields
}

/// The replay's instant fields with their descriptions (the Dataset's `long_name`s).
#[pyfunction]
pub fn replay_fields(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
    let out = PyDict::new(py);
    for (name, text, _) in state_fields() {
        out.set_item(name, text)?;
    }
    Ok(out)
}
