//! What every scenario command shares: the inputs of its [`OutputPlan`], the flight overrides of
//! the flags, the time formats, atomic writes.

use super::args::{FlightArgs, ScenarioArgs};
use super::outputs::OutputPlan;
use anyhow::{Context, Result};
use stratotether::plan::flight::{FlightOverrides, WindInput};
use stratotether::scenario::load::Scenario;
use stratotether::weather::series::TimeRange;

pub use stratotether::output::write_file;
pub use stratotether::weather::time::{parse_span, parse_utc};

/// The inputs of a flight command, for its [`OutputPlan`]: the scenario, the files it names and
/// the `--wind` override.
pub fn flight_plan(args: &FlightArgs) -> Result<OutputPlan> {
    let mut plan = OutputPlan::new();
    plan.scenario_inputs(&Scenario::load(&args.scenario)?);
    if let Some(p) = &args.wind {
        plan.input("--wind", p);
    }
    Ok(plan)
}

/// The inputs of a scenario command, for its [`OutputPlan`].
pub fn scenario_plan(args: &ScenarioArgs) -> Result<OutputPlan> {
    let mut plan = OutputPlan::new();
    plan.input("SCENARIO", &args.scenario);
    let scenario = Scenario::load(&args.scenario)?;
    if let Some(p) = &scenario.envelope_path {
        plan.input("wind.envelope", p);
    }
    if let Some(p) = &args.wind_envelope {
        plan.input("--wind-envelope", p);
    }
    Ok(plan)
}

/// The flight overrides of `args`: `--wind`, `--from`/`--to`, how a gridded file is read.
pub fn flight_overrides(args: &FlightArgs) -> Result<FlightOverrides> {
    let from = args.from.as_deref().map(parse_utc).transpose().context("--from")?;
    let to = args.to.as_deref().map(parse_utc).transpose().context("--to")?;
    Ok(FlightOverrides {
        wind: args.wind.clone().map_or(WindInput::Scenario, WindInput::File),
        range: TimeRange { from, to },
        read: args.read.overrides(),
    })
}
