//! Loading what every scenario command needs: the scenario, its envelope, the wind level.

use super::args::ScenarioArgs;
use anyhow::{anyhow, Context, Result};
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
                anyhow!("{}: [wind] names no envelope; add `envelope = \"FILE\"` or pass --wind-envelope FILE", path.display())
            })?;
            let envelope = read_envelope_path(&p).with_context(|| format!("{}: `wind.envelope`", path.display()))?;
            (p, envelope)
        }
    };
    Ok(Loaded {
        scenario,
        envelope_path,
        envelope,
    })
}

impl Loaded {
    pub fn from_args(args: &ScenarioArgs) -> Result<Self> {
        load_scenario(&args.scenario, args.wind_envelope.as_deref())
    }

    /// The envelope's profile at `level` (`max`, `p90`, `0.85`).
    pub fn level(&self, level: &str) -> Result<LevelWind> {
        let parsed: EnvelopeLevel = level.parse().context("--envelope")?;
        let names: Vec<_> = self
            .envelope
            .envelope
            .quantile_scales()
            .iter()
            .map(|q| q.name.clone())
            .collect();
        let scale = self.envelope.envelope.scale_of(&parsed).ok_or_else(|| {
            anyhow!(
                "--envelope {level}: {} defines no quantile `{level}` (it has: max{}{})",
                self.envelope_path.display(),
                if names.is_empty() { "" } else { ", " },
                names.join(", ")
            )
        })?;
        Ok(LevelWind {
            level: parsed,
            scale,
            profile: self.envelope.envelope.profile(scale),
        })
    }
}
