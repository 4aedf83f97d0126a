//! The envelope jobs: one equilibrium (`solve`), the constant-K_SF design (`design`), the
//! sensitivity sweeps (`sweep`) and the tether dynamics in time (`simulate`), each through its
//! plan, returning the CLI's JSON report (and the tether nodes, the motion rows).

use crate::errors::{raise, to_py};
use crate::scenario::Scenario;
use crate::wind::Wind;
use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;
use stratotether::design::sweep::{Stage, SweepParameter, WindDirection};
use stratotether::log::simulate_csv::SimulateCsv;
use stratotether::plan::design::{DesignOverrides, DesignPlan};
use stratotether::plan::flight::ReadOverrides;
use stratotether::plan::simulate::{MotionWind, SimulateOverrides, SimulatePlan};
use stratotether::plan::solve::{NamedProfile, SolveOverrides, SolvePlan};
use stratotether::plan::sweep::{SweepOverrides, SweepPlan, SweepValues};
use stratotether::weather::time::utc_text;

fn json(py: Python<'_>, value: &impl serde::Serialize) -> PyResult<String> {
    serde_json::to_string(value).map_err(|e| raise(py, "RunError", e.to_string()))
}

/// The profile of `wind` at `time_ns` (its only one when `None`).
fn profile_of(py: Python<'_>, wind: &Wind, time_ns: Option<i64>) -> PyResult<NamedProfile> {
    let instants = wind.series.instants();
    let instant = match time_ns {
        Some(ns) => {
            let time = chrono::DateTime::from_timestamp_nanos(ns);
            instants
                .iter()
                .find(|i| i.time == time)
                .ok_or_else(|| raise(py, "WindFileError", format!("{}: no profile at {}", wind.name, utc_text(time))))?
        }
        None if instants.len() == 1 => &instants[0],
        None => {
            return Err(raise(
                py,
                "OptionError",
                format!(
                    "{}: {} profiles; pick one with time= (or pass a Dataset at one time)",
                    wind.name,
                    instants.len()
                ),
            ))
        }
    };
    Ok(NamedProfile { name: format!("{} at {}", wind.name, utc_text(instant.time)), profile: instant.profile.clone() })
}

/// One equilibrium (`solve`): the report's JSON and the tether nodes (None when it cannot hold).
#[pyfunction]
#[pyo3(signature = (scenario, envelope = "max".to_string(), wind = None, time_ns = None, elastic = false, envelope_file = None))]
pub fn solve<'py>(
    py: Python<'py>,
    scenario: &Scenario,
    envelope: String,
    wind: Option<PyRef<'py, Wind>>,
    time_ns: Option<i64>,
    elastic: bool,
    envelope_file: Option<PathBuf>,
) -> PyResult<(String, Option<Bound<'py, PyDict>>)> {
    let profile = wind.map(|w| profile_of(py, &w, time_ns)).transpose()?;
    let overrides = SolveOverrides { envelope_file, level: envelope, elastic, profile };
    let done = py.detach(|| SolvePlan::new(&scenario.inner, overrides)?.run()).map_err(to_py(py))?;
    let nodes = match done.solution() {
        None => None,
        Some(solution) => {
            let column = |f: &dyn Fn(&stratotether::physics::equilibrium::TetherNode) -> f64| {
                PyArray1::from_vec(py, solution.nodes.iter().map(f).collect())
            };
            let out = PyDict::new(py);
            out.set_item("arc_length_m", column(&|n| n.arc_length_m))?;
            out.set_item("east_m", column(&|n| n.position_enu_m.x))?;
            out.set_item("north_m", column(&|n| n.position_enu_m.y))?;
            out.set_item("altitude_m", column(&|n| n.position_enu_m.z))?;
            out.set_item("tension_n", column(&|n| n.tension_n.norm()))?;
            out.set_item("tension_east_n", column(&|n| n.tension_n.x))?;
            out.set_item("tension_north_n", column(&|n| n.tension_n.y))?;
            out.set_item("tension_up_n", column(&|n| n.tension_n.z))?;
            Some(out)
        }
    };
    Ok((json(py, &done.report())?, nodes))
}

/// The constant-K_SF design (`design`): the report's JSON.
#[pyfunction]
#[pyo3(signature = (scenario, ksf = None, max_ksf = false, envelope = "max".to_string(), envelope_file = None))]
pub fn design(
    py: Python<'_>,
    scenario: &Scenario,
    ksf: Option<f64>,
    max_ksf: bool,
    envelope: String,
    envelope_file: Option<PathBuf>,
) -> PyResult<String> {
    let overrides = DesignOverrides { envelope_file, level: envelope, ksf, max_ksf };
    let done = py.detach(|| DesignPlan::new(&scenario.inner, overrides)?.run()).map_err(to_py(py))?;
    json(py, &done.report())
}

/// A sensitivity sweep (`sweep`): the report's JSON.
#[pyfunction]
#[pyo3(signature = (scenario, param, values = None, stage = "design".to_string(), direction = None, diameters_mm = Vec::new(), envelope_file = None))]
#[allow(clippy::too_many_arguments)]
pub fn sweep(
    py: Python<'_>,
    scenario: &Scenario,
    param: String,
    values: Option<Vec<f64>>,
    stage: String,
    direction: Option<f64>,
    diameters_mm: Vec<f64>,
    envelope_file: Option<PathBuf>,
) -> PyResult<String> {
    let names: Vec<&str> = SweepParameter::ALL.iter().map(|p| p.name()).collect();
    let parameter = SweepParameter::from_name(&param).ok_or_else(|| {
        raise(py, "OptionError", format!("param {param}: not a sweep parameter (one of {})", names.join(", ")))
    })?;
    let stage = match stage.as_str() {
        "design" => Stage::Design,
        "flight" => Stage::Flight,
        _ => return Err(raise(py, "OptionError", format!("stage {stage}: `design` or `flight`"))),
    };
    let overrides = SweepOverrides {
        envelope_file,
        parameter,
        values: values.map_or(SweepValues::Paper, SweepValues::List),
        stage,
        direction: direction.map_or(WindDirection::Actual, WindDirection::Constant),
        diameters_mm,
    };
    let done = py.detach(|| SweepPlan::new(&scenario.inner, overrides)?.run(&|| {})).map_err(to_py(py))?;
    json(py, &done.report())
}

/// The tether dynamics in time (`simulate`): the report's JSON (`None` when the system cannot
/// hold at the start wind, with the reason) and the motion as the `--csv` text.
#[pyfunction]
#[pyo3(signature = (scenario, envelope = "max".to_string(), to_envelope = None, wind = None, at_ns = None, to_at_ns = None, change_at_s = 10.0, change_over_s = 60.0, gust = None, duration_s = 600.0, segments = 100, time_step_s = None, payout_m = 0.0, winch_rate_m_s = 2.0, winch_acceleration_m_s2 = 0.1, every_s = 1.0, envelope_file = None))]
#[allow(clippy::too_many_arguments)]
pub fn simulate(
    py: Python<'_>,
    scenario: &Scenario,
    envelope: String,
    to_envelope: Option<String>,
    wind: Option<PathBuf>,
    at_ns: Option<i64>,
    to_at_ns: Option<i64>,
    change_at_s: f64,
    change_over_s: f64,
    gust: Option<String>,
    duration_s: f64,
    segments: usize,
    time_step_s: Option<f64>,
    payout_m: f64,
    winch_rate_m_s: f64,
    winch_acceleration_m_s2: f64,
    every_s: f64,
    envelope_file: Option<PathBuf>,
) -> PyResult<(Option<String>, Option<String>, String)> {
    let wind = match wind {
        None => MotionWind::Envelope { start: envelope, end: to_envelope },
        Some(file) => {
            let at = at_ns.map(chrono::DateTime::from_timestamp_nanos).ok_or_else(|| {
                raise(py, "OptionError", "wind=: pass at= (the valid time of the start profile)".into())
            })?;
            let to_at = to_at_ns.map(chrono::DateTime::from_timestamp_nanos);
            MotionWind::Series { file, at, to_at, read: ReadOverrides::default() }
        }
    };
    let overrides = SimulateOverrides {
        envelope_file,
        wind,
        change_at_s,
        change_over_s,
        gust,
        duration_s,
        segments,
        time_step_s,
        payout_m,
        winch_rate_m_s,
        winch_acceleration_m_s2,
        every_s,
        ..SimulateOverrides::default()
    };
    let plan = py.detach(|| SimulatePlan::new(&scenario.inner, overrides)).map_err(to_py(py))?;
    let mut csv = SimulateCsv::new(Vec::new(), every_s, plan.observe_every_s());
    let done = py.detach(|| plan.run(&mut csv)).map_err(to_py(py))?;
    let motion = String::from_utf8_lossy(&csv.into_inner()).into_owned();
    let failure = done.start_failure().map(|f| f.to_string());
    let report = done.report().map(|r| json(py, &r)).transpose()?;
    Ok((report, failure, motion))
}
