//! Loading what every scenario command needs: the scenario, its envelope, the wind level.

use super::args::{FlightArgs, ScenarioArgs};
use super::outputs::OutputPlan;
use anyhow::{anyhow, bail, Context, Result};
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};
use stratotether::io::envelope_csv::{read_envelope_path, EnvelopeFile};
use stratotether::physics::environment::DensitySource;
use stratotether::physics::wind::WindProfile;
use stratotether::plan::flight::{Flight, FlightOverrides, WindInput};
use stratotether::scenario::load::Scenario;
use stratotether::weather::envelope::EnvelopeLevel;
use stratotether::weather::series::{TimeRange, WindSeries};

/// A scenario with its envelope loaded.
pub struct Loaded {
    pub scenario: Scenario,
    pub envelope_path: PathBuf,
    pub envelope: EnvelopeFile,
}

/// A resolved envelope level: the profile and how it was named.
pub struct LevelWind {
    pub level: EnvelopeLevel,
    pub scale: f64,
    pub profile: WindProfile,
}

/// Loads `path` and the envelope it names (or `override_envelope`).
pub fn load_scenario(path: &Path, override_envelope: Option<&Path>) -> Result<Loaded> {
    let scenario = Scenario::load(path)?;
    let (envelope_path, envelope) = match override_envelope {
        Some(p) => (p.to_path_buf(), read_envelope_path(p).context("--wind-envelope")?),
        None => {
            let p = scenario.envelope_path.clone().ok_or_else(|| {
                anyhow!(
                    "{}: [wind] names no envelope; add `envelope = \"FILE\"` or pass --wind-envelope FILE",
                    path.display()
                )
            })?;
            let envelope = read_envelope_path(&p).with_context(|| format!("{}: `wind.envelope`", path.display()))?;
            (p, envelope)
        }
    };
    if scenario.density == DensitySource::Profile && envelope.envelope.max_profile().thermo().is_none() {
        bail!(
            "{}: `wind.density = \"profile\"` takes the air density from the wind's temperature and pressure, \
             but the envelope {} has none; use `density = \"standard\"` with an envelope",
            path.display(),
            envelope_path.display()
        );
    }
    Ok(Loaded { scenario, envelope_path, envelope })
}

impl Loaded {
    pub fn from_args(args: &ScenarioArgs) -> Result<Self> {
        load_scenario(&args.scenario, args.wind_envelope.as_deref())
    }

    /// The envelope's profile at `level` (`max`, `p90`, `0.85`).
    pub fn level(&self, level: &str) -> Result<LevelWind> {
        let parsed: EnvelopeLevel = level.parse().context("--envelope")?;
        let names: Vec<_> = self.envelope.envelope.quantile_scales().iter().map(|q| q.name.clone()).collect();
        let scale = self.envelope.envelope.scale_of(&parsed).ok_or_else(|| {
            anyhow!(
                "--envelope {level}: {} defines no quantile `{level}` (it has: max{}{})",
                self.envelope_path.display(),
                if names.is_empty() { "" } else { ", " },
                names.join(", ")
            )
        })?;
        if !(scale.is_finite() && scale > 0.0) {
            bail!("--envelope {level}: the wind scale must be a positive number (1 is the maximum curve)");
        }
        Ok(LevelWind { level: parsed, scale, profile: self.envelope.envelope.profile(scale) })
    }
}

pub use stratotether::weather::time::{parse_span, parse_utc};

/// Writes `path` whole or not at all: into a temporary file beside it, synced and renamed at the
/// end (see `outputs`).
pub fn write_atomically(path: &Path, write: impl FnOnce(&mut BufWriter<File>) -> Result<()>) -> Result<()> {
    super::outputs::write_file(path, write)
}

/// The inputs of a flight command, for its [`OutputPlan`]: the scenario, the files it names and
/// the `--wind` override.
pub fn flight_plan(args: &FlightArgs) -> Result<OutputPlan> {
    let mut plan = OutputPlan::new();
    plan.input("SCENARIO", &args.scenario);
    let scenario = Scenario::load(&args.scenario)?;
    if let Some(p) = &scenario.series_path {
        plan.input("wind.series", p);
    }
    if let Some(p) = &scenario.envelope_path {
        plan.input("wind.envelope", p);
    }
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

/// A scenario's flight system with the wind series it flies.
pub type FlightSeries = Flight<WindSeries>;

/// Loads the scenario's flight system and its wind series (or `--wind`), cut to `--from`…`--to`.
pub fn load_flight_series(args: &FlightArgs) -> Result<FlightSeries> {
    Ok(Flight::load(&Scenario::load(&args.scenario)?, &flight_overrides(args)?)?)
}
