//! Loading what every scenario command needs: the scenario, its envelope, the wind level.

use super::args::{FlightArgs, ScenarioArgs};
use super::outputs::OutputPlan;
use anyhow::{anyhow, bail, Context, Result};
use chrono::{DateTime, NaiveDate, NaiveDateTime, NaiveTime, TimeDelta, Utc};
use sha2::{Digest, Sha256};
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};
use stratotether::io::envelope_csv::{read_envelope_path, EnvelopeFile};
use stratotether::io::mcap_log::Provenance;
use stratotether::io::wind_file::read_wind_file;
use stratotether::mission::flight::Mission;
use stratotether::physics::environment::DensitySource;
use stratotether::physics::wind::WindProfile;
use stratotether::scenario::load::Scenario;
use stratotether::weather::envelope::EnvelopeLevel;
use stratotether::weather::series::WindSeries;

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

/// Parses a UTC time: RFC 3339 (`2019-07-01T00:00:00Z`), or without seconds
/// (`2019-07-01T00:00Z`), or a date (`2019-07-01`).
pub fn parse_utc(text: &str) -> Result<DateTime<Utc>> {
    let t = text.trim();
    if let Ok(d) = DateTime::parse_from_rfc3339(t) {
        return Ok(d.with_timezone(&Utc));
    }
    let bare = t.trim_end_matches('Z').trim_end_matches("+00:00");
    for format in ["%Y-%m-%dT%H:%M", "%Y-%m-%d %H:%M", "%Y-%m-%dT%H:%M:%S"] {
        if let Ok(n) = NaiveDateTime::parse_from_str(bare, format) {
            return Ok(n.and_utc());
        }
    }
    if let Ok(d) = NaiveDate::parse_from_str(bare, "%Y-%m-%d") {
        return Ok(d.and_time(NaiveTime::MIN).and_utc());
    }
    bail!("`{text}` is not a UTC time such as 2019-07-01T00:00Z")
}

/// Parses a time span: `6h`, `30m`, `1d`, `3600s`.
pub fn parse_span(text: &str) -> Result<TimeDelta> {
    let t = text.trim();
    let split = t.find(|c: char| !c.is_ascii_digit()).unwrap_or(t.len());
    let (number, unit) = t.split_at(split);
    let n: i64 = number.parse().map_err(|_| anyhow!("`{text}` is not a span such as 6h, 30m, 1d or 3600s"))?;
    let span = match unit {
        "s" => TimeDelta::try_seconds(n),
        "m" | "min" => TimeDelta::try_minutes(n),
        "h" => TimeDelta::try_hours(n),
        "d" => TimeDelta::try_days(n),
        _ => bail!("`{text}` is not a span such as 6h, 30m, 1d or 3600s"),
    };
    // Ten thousand years is beyond any wind series (and beyond the times chrono represents).
    let span = span
        .filter(|s| s.num_days() <= 3_652_500)
        .ok_or_else(|| anyhow!("`{text}`: the span is too long (at most 3,652,500 days)"))?;
    if span <= TimeDelta::zero() {
        bail!("`{text}`: the span must be positive");
    }
    Ok(span)
}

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

/// A scenario's flight system with the wind series it replays.
pub struct FlightSeries {
    pub scenario: Scenario,
    pub mission: Mission,
    pub design_safety_factor: Option<f64>,
    pub wind_path: PathBuf,
    pub wind_sha256: String,
    pub series: WindSeries,
    pub notices: Vec<String>,
}

/// Loads the scenario's flight system and its wind series (or `--wind`), cut to `--from`…`--to`.
pub fn load_flight_series(args: &FlightArgs) -> Result<FlightSeries> {
    let (scenario_path, wind) = (args.scenario.as_path(), args.wind.as_deref());
    let (from, to) = (args.from.as_deref(), args.to.as_deref());
    let scenario = Scenario::load(scenario_path)?;
    let flight = scenario.require_flight()?.clone();
    let wind_path = wind.map(Path::to_path_buf).or(scenario.series_path.clone()).ok_or_else(|| {
        anyhow!("{}: [wind] names no series; add `series = \"FILE\"` or pass --wind FILE", scenario_path.display())
    })?;
    let read = read_wind_file(&wind_path, scenario.era5_site().as_ref(), &args.read.options(scenario.wind_reading))
        .with_context(|| {
            if wind.is_some() {
                "--wind".to_string()
            } else {
                format!("{}: `wind.series`", scenario_path.display())
            }
        })?;
    let (series, comments) = (read.series, read.comments);
    if scenario.density == DensitySource::Profile {
        if let Some(bare) = series.instants().iter().find(|i| i.profile.thermo().is_none()) {
            bail!(
                "{}: `wind.density = \"profile\"` needs temperature_k and pressure_pa in every profile of {}; \
                 the profile at {} has none",
                scenario_path.display(),
                wind_path.display(),
                stratotether::weather::time::utc_text(bare.time)
            );
        }
    }
    let from = from.map(parse_utc).transpose().context("--from")?;
    let to = to.map(parse_utc).transpose().context("--to")?;
    let series = series.between(from, to)?;
    let bytes = std::fs::read(&wind_path).with_context(|| format!("{}: cannot read", wind_path.display()))?;
    let wind_sha256 = Sha256::digest(&bytes).iter().map(|b| format!("{b:02x}")).collect();
    let mut notices: Vec<String> =
        comments.iter().filter_map(|c| c.strip_prefix("notice:")).map(|n| n.trim().to_string()).collect();
    let mission = scenario.mission()?;
    let above: Vec<f64> = series
        .instants()
        .iter()
        .map(|i| i.profile.bottom_altitude_m())
        .filter(|&b| b > mission.ground_altitude_m)
        .collect();
    if !above.is_empty() {
        notices.push(format!(
            "{} of {} profiles start above the ground at {} m (lowest sample up to {} m): below it the lowest \
             sample's wind is held (docs/model.md §1)",
            super::output::num(above.len() as f64, 0),
            super::output::num(series.len() as f64, 0),
            super::output::num(mission.ground_altitude_m, 0),
            super::output::num(above.iter().copied().fold(f64::NEG_INFINITY, f64::max), 0)
        ));
    }
    let highest_top_m = series.instants().iter().map(|i| i.profile.top_altitude_m()).fold(f64::NEG_INFINITY, f64::max);
    if highest_top_m < mission.target_altitude_m {
        bail!(
            "{}: every profile ends below the target altitude {} m (the highest reaches {} m); \
             use a series that covers the top balloon",
            wind_path.display(),
            super::output::num(mission.target_altitude_m, 0),
            super::output::num(highest_top_m, 0)
        );
    }
    Ok(FlightSeries {
        design_safety_factor: flight.design_safety_factor,
        scenario,
        mission,
        wind_path,
        wind_sha256,
        series,
        notices,
    })
}

/// Where a flight command's numbers come from, for the MCAP metadata.
pub fn provenance(f: &FlightSeries) -> Provenance {
    Provenance {
        scenario_name: f.scenario.name.clone(),
        scenario_path: f.scenario.path.display().to_string(),
        scenario_toml: std::fs::read_to_string(&f.scenario.path).unwrap_or_default(),
        wind_path: f.wind_path.display().to_string(),
        wind_sha256: f.wind_sha256.clone(),
        notices: f.notices.clone(),
    }
}
