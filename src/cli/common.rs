//! Loading what every scenario command needs: the scenario, its envelope, the wind level.

use super::args::{FlightArgs, ScenarioArgs};
use super::output::num;
use super::outputs::OutputPlan;
use anyhow::{anyhow, bail, Context, Result};
use chrono::{DateTime, NaiveDate, NaiveDateTime, NaiveTime, TimeDelta, Utc};
use sha2::{Digest, Sha256};
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};
use stratotether::io::envelope_csv::{read_envelope_path, EnvelopeFile};
use stratotether::io::wind_file::{read_wind_file, survey_wind_file, SurveyedWind};
use stratotether::log::sink::Provenance;
use stratotether::mission::flight::Mission;
use stratotether::physics::environment::DensitySource;
use stratotether::physics::wind::WindProfile;
use stratotether::scenario::load::Scenario;
use stratotether::weather::envelope::EnvelopeLevel;
use stratotether::weather::series::{SeriesSurvey, TimeRange, WindSeries};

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

/// A scenario's flight system with its wind: the series itself ([`FlightSeries`]) or, for a
/// `replay` that streams a long CSV, the file surveyed and checked ([`FlightWind`], issue #16).
pub struct Flight<W> {
    pub scenario: Scenario,
    pub mission: Mission,
    pub design_safety_factor: Option<f64>,
    pub wind_path: PathBuf,
    pub wind_sha256: String,
    pub wind: W,
    pub notices: Vec<String>,
}

/// A scenario's flight system with the wind series it replays.
pub type FlightSeries = Flight<WindSeries>;

/// A scenario's flight system with its wind file surveyed and checked, the profiles not held.
pub type FlightWind = Flight<SurveyedWind>;

/// The SHA-256 of the file at `path`, hex, read in 1 MiB pieces.
pub fn sha256_hex(path: &Path) -> Result<String> {
    use std::io::Read;
    let cannot = || format!("{}: cannot read", path.display());
    let mut file = File::open(path).with_context(cannot)?;
    let (mut hasher, mut buffer) = (Sha256::new(), vec![0u8; 1 << 20]);
    loop {
        match file.read(&mut buffer) {
            Ok(0) => break,
            Ok(n) => hasher.update(&buffer[..n]),
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
            Err(e) => return Err(e).with_context(cannot),
        }
    }
    Ok(hex(hasher))
}

fn hex(hasher: Sha256) -> String {
    hasher.finalize().iter().map(|b| format!("{b:02x}")).collect()
}

/// What a flight command knows before it reads its wind: the scenario, the mission, the wind
/// file and the `--from`/`--to` range (a bad time is reported after the file is read, as always).
struct FlightStart {
    scenario: Scenario,
    mission: Mission,
    design_safety_factor: Option<f64>,
    wind_path: PathBuf,
    range: TimeRange,
    range_error: Option<anyhow::Error>,
    wind_is_override: bool,
}

impl FlightStart {
    fn new(args: &FlightArgs) -> Result<Self> {
        let scenario_path = args.scenario.as_path();
        let scenario = Scenario::load(scenario_path)?;
        let design_safety_factor = scenario.require_flight()?.design_safety_factor;
        let wind_path = args.wind.clone().or(scenario.series_path.clone()).ok_or_else(|| {
            anyhow!("{}: [wind] names no series; add `series = \"FILE\"` or pass --wind FILE", scenario_path.display())
        })?;
        let from = args.from.as_deref().map(parse_utc).transpose().context("--from");
        let to = args.to.as_deref().map(parse_utc).transpose().context("--to");
        let range = TimeRange { from: from.as_ref().ok().copied().flatten(), to: to.as_ref().ok().copied().flatten() };
        let range_error = from.err().or(to.err());
        let mission = scenario.mission()?;
        Ok(Self {
            scenario,
            mission,
            design_safety_factor,
            wind_path,
            range,
            range_error,
            wind_is_override: args.wind.is_some(),
        })
    }

    /// The context of an error reading the wind file: which option or key named it.
    fn wind_context(&self) -> String {
        if self.wind_is_override {
            "--wind".to_string()
        } else {
            format!("{}: `wind.series`", self.scenario.path.display())
        }
    }

    fn survey(&self) -> SeriesSurvey {
        SeriesSurvey::new(self.range, self.mission.ground_altitude_m)
    }

    /// The checks of the profiles in the range, in the order they always ran, and the notices.
    fn check(&mut self, survey: &SeriesSurvey, comments: &[String]) -> Result<Vec<String>> {
        let (scenario_path, wind_path) = (self.scenario.path.display(), self.wind_path.display());
        if let (DensitySource::Profile, Some(bare)) = (self.scenario.density, survey.first_without_thermo) {
            bail!(
                "{scenario_path}: `wind.density = \"profile\"` needs temperature_k and pressure_pa in every profile of \
                 {wind_path}; the profile at {} has none",
                stratotether::weather::time::utc_text(bare)
            );
        }
        if let Some(error) = self.range_error.take() {
            return Err(error);
        }
        if (self.range.from.is_some() || self.range.to.is_some()) && survey.selected == 0 {
            return Err(self.range.empty().into());
        }
        let mut notices: Vec<String> =
            comments.iter().filter_map(|c| c.strip_prefix("notice:")).map(|n| n.trim().to_string()).collect();
        if survey.above_ground > 0 {
            notices.push(format!(
                "{} of {} profiles start above the ground at {} m (lowest sample up to {} m): below it the lowest \
                 sample's wind is held (docs/model.md §1)",
                num(survey.above_ground as f64, 0),
                num(survey.selected as f64, 0),
                num(self.mission.ground_altitude_m, 0),
                num(survey.highest_bottom_m, 0)
            ));
        }
        if survey.highest_top_m < self.mission.target_altitude_m {
            bail!(
                "{wind_path}: every profile ends below the target altitude {} m (the highest reaches {} m); \
                 use a series that covers the top balloon",
                num(self.mission.target_altitude_m, 0),
                num(survey.highest_top_m, 0)
            );
        }
        Ok(notices)
    }
}

/// Loads the scenario's flight system and its wind series (or `--wind`), cut to `--from`…`--to`.
pub fn load_flight_series(args: &FlightArgs) -> Result<FlightSeries> {
    let mut start = FlightStart::new(args)?;
    let options = args.read.options(start.scenario.wind_reading);
    let read = read_wind_file(&start.wind_path, start.scenario.era5_site().as_ref(), &options)
        .with_context(|| start.wind_context())?;
    let survey = SeriesSurvey::of(&read.series, start.range, start.mission.ground_altitude_m);
    let notices = start.check(&survey, &read.comments)?;
    // No copy of the whole series unless a range is asked for (issue #16).
    let range = start.range;
    let series = if range.from.is_some() || range.to.is_some() {
        read.series.between(range.from, range.to)?
    } else {
        read.series
    };
    let wind_sha256 = sha256_hex(&start.wind_path)?;
    let FlightStart { scenario, mission, design_safety_factor, wind_path, .. } = start;
    Ok(Flight { scenario, mission, design_safety_factor, wind_path, wind_sha256, wind: series, notices })
}

/// Surveys the scenario's wind series (or `--wind`) in the range `--from`…`--to` and checks it as
/// [`load_flight_series`] does, with the same messages, without holding a CSV file's profiles: one
/// pass that keeps only what the checks, the notices and the summary need, and hashes the file.
pub fn survey_flight_wind(args: &FlightArgs) -> Result<FlightWind> {
    let mut start = FlightStart::new(args)?;
    let options = args.read.options(start.scenario.wind_reading);
    let mut hasher = Sha256::new();
    let site = start.scenario.era5_site();
    let wind =
        survey_wind_file(&start.wind_path, site.as_ref(), &options, start.survey(), &mut |bytes| hasher.update(bytes))
            .with_context(|| start.wind_context())?;
    let notices = start.check(&wind.survey, &wind.comments)?;
    let FlightStart { scenario, mission, design_safety_factor, wind_path, .. } = start;
    Ok(Flight { scenario, mission, design_safety_factor, wind_path, wind_sha256: hex(hasher), wind, notices })
}

impl<W> Flight<W> {
    /// Where a flight command's numbers come from, for the MCAP metadata.
    pub fn provenance(&self) -> Provenance {
        Provenance {
            scenario_name: self.scenario.name.clone(),
            scenario_path: self.scenario.path.display().to_string(),
            scenario_toml: std::fs::read_to_string(&self.scenario.path).unwrap_or_default(),
            wind_path: self.wind_path.display().to_string(),
            wind_sha256: self.wind_sha256.clone(),
            notices: self.notices.clone(),
        }
    }
}
