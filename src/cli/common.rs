//! Loading what every scenario command needs: the scenario, its envelope, the wind level.

use super::args::ScenarioArgs;
use anyhow::{anyhow, bail, Context, Result};
use chrono::{DateTime, NaiveDate, NaiveDateTime, NaiveTime, TimeDelta, Utc};
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use stratotether::io::envelope_csv::{read_envelope_path, EnvelopeFile};
use stratotether::physics::envelope::EnvelopeLevel;
use stratotether::physics::wind::WindProfile;
use stratotether::scenario::load::Scenario;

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
        "s" => TimeDelta::seconds(n),
        "m" | "min" => TimeDelta::minutes(n),
        "h" => TimeDelta::hours(n),
        "d" => TimeDelta::days(n),
        _ => bail!("`{text}` is not a span such as 6h, 30m, 1d or 3600s"),
    };
    if span <= TimeDelta::zero() {
        bail!("`{text}`: the span must be positive");
    }
    Ok(span)
}

/// Writes `path` whole or not at all: into a temporary file beside it, renamed at the end.
pub fn write_atomically(path: &Path, write: impl FnOnce(&mut BufWriter<File>) -> Result<()>) -> Result<()> {
    let name = path.file_name().ok_or_else(|| anyhow!("{}: not a file name", path.display()))?;
    let temporary = path.with_file_name(format!(".{}.partial", name.to_string_lossy()));
    let file = File::create(&temporary).with_context(|| format!("{}: cannot create", path.display()))?;
    let mut writer = BufWriter::new(file);
    let result = write(&mut writer).and_then(|()| writer.flush().map_err(anyhow::Error::from));
    match result {
        Ok(()) => std::fs::rename(&temporary, path).with_context(|| format!("{}: cannot write", path.display())),
        Err(e) => {
            let _ = std::fs::remove_file(&temporary);
            Err(e.context(format!("{}: not written", path.display())))
        }
    }
}
