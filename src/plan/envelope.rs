//! The scenario of an envelope-based job (`solve`, `design`, `sweep`, `table4`, `compare`,
//! `simulate`, `report`): the scenario with its wind envelope read once and checked, and the
//! envelope's levels resolved by name.
//!
//! The envelope is the scenario's `[wind] envelope` or a file given instead (`--wind-envelope`).
//! Profile density (`wind.density = "profile"`) needs temperature and pressure, which an envelope
//! never has: refused here, before any solve. A level is `max`, a quantile the file defines
//! (`p90`: the maximum curve times the file's `quantile-scale`) or a positive scale factor on the
//! maximum curve (`0.85`), as the envelope file format says ([`crate::io::envelope_csv`]).
//!
//! # Example
//! ```
//! use stratotether::plan::envelope::EnvelopeScenario;
//! use stratotether::scenario::load::Scenario;
//!
//! let scenario = Scenario::load("scenarios/t1.toml".as_ref())?;
//! let envelope = EnvelopeScenario::load(&scenario, None)?;
//! let p90 = envelope.level("p90")?;
//! assert_eq!(p90.scale, 0.745);
//! assert!(envelope.level("p42").is_err(), "the envelope defines no quantile p42");
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use super::PlanError;
use crate::io::envelope_csv::{read_envelope_path, EnvelopeFile};
use crate::physics::environment::DensitySource;
use crate::physics::equilibrium::TetherSystem;
use crate::physics::wind::WindProfile;
use crate::scenario::load::Scenario;
use crate::studies::solve::{flown_system, FlownSystemError};
use crate::weather::envelope::{EnvelopeLevel, WindEnvelope};
use std::path::{Path, PathBuf};

/// A scenario with its wind envelope.
#[derive(Debug, Clone)]
pub struct EnvelopeScenario {
    /// The scenario.
    pub scenario: Scenario,
    /// The envelope file read.
    pub envelope_path: PathBuf,
    /// The envelope and its notices.
    pub envelope: EnvelopeFile,
}

/// An envelope level resolved: its name, its scale on the maximum curve and the profile.
#[derive(Debug, Clone, PartialEq)]
pub struct LevelWind {
    /// The level as named (`max`, `p90`, `0.85`).
    pub level: EnvelopeLevel,
    /// Its scale on the maximum curve (1 for `max`).
    pub scale: f64,
    /// The envelope's maximum curve times the scale, with its mean direction.
    pub profile: WindProfile,
}

impl EnvelopeScenario {
    /// `scenario` with the envelope it names, or `envelope` instead (`--wind-envelope`).
    pub fn load(scenario: &Scenario, envelope: Option<&Path>) -> Result<Self, PlanError> {
        let (envelope_path, file) = match envelope {
            Some(p) => (
                p.to_path_buf(),
                read_envelope_path(p)
                    .map_err(|source| PlanError::Envelope { context: "--wind-envelope".into(), source })?,
            ),
            None => {
                let p = scenario
                    .envelope_path
                    .clone()
                    .ok_or_else(|| PlanError::NoEnvelope { scenario: scenario.path.clone() })?;
                let file = read_envelope_path(&p).map_err(|source| PlanError::Envelope {
                    context: format!("{}: `wind.envelope`", scenario.path.display()),
                    source,
                })?;
                (p, file)
            }
        };
        if scenario.density == DensitySource::Profile && file.envelope.max_profile().thermo().is_none() {
            return Err(PlanError::ProfileDensityEnvelope { scenario: scenario.path.clone(), envelope: envelope_path });
        }
        Ok(Self { scenario: scenario.clone(), envelope_path, envelope: file })
    }

    /// The envelope itself.
    pub fn wind_envelope(&self) -> &WindEnvelope {
        &self.envelope.envelope
    }

    /// The envelope file's notices (reconstructed data, …), shown beside every result.
    pub fn notices(&self) -> &[String] {
        &self.envelope.notices
    }

    /// The envelope's profile at `level` (`max`, `p90`, `0.85`), as `--envelope LEVEL` names it.
    pub fn level(&self, level: &str) -> Result<LevelWind, PlanError> {
        let parsed: EnvelopeLevel =
            level.parse().map_err(|source| PlanError::BadLevel { option: "--envelope", source })?;
        let envelope = self.wind_envelope();
        let scale = envelope.scale_of(&parsed).ok_or_else(|| PlanError::NoQuantile {
            option: "--envelope",
            level: level.to_string(),
            envelope: self.envelope_path.clone(),
            names: envelope.quantile_scales().iter().map(|q| q.name.clone()).collect(),
        })?;
        if !(scale.is_finite() && scale > 0.0) {
            return Err(PlanError::LevelScale { option: "--envelope", level: level.to_string() });
        }
        let profile = envelope.checked_profile(scale).map_err(|source| PlanError::LevelProfile {
            option: "--envelope",
            level: level.to_string(),
            source,
        })?;
        Ok(LevelWind { level: parsed, scale, profile })
    }
}

impl EnvelopeScenario {
    /// The system the scenario flies and the altitude its winch holds the top balloon at, m: its
    /// flight system, or else its `[design]` designed at the envelope's maximum wind
    /// ([`flown_system`]); the errors name the scenario and the section it lacks.
    pub fn flown_system(&self) -> Result<(TetherSystem, f64), PlanError> {
        let scenario = &self.scenario;
        let flight = scenario.flight.as_ref().map(|f| (f.system, f.target_altitude_m));
        let max = self.wind_envelope().max_profile();
        match flown_system(flight, scenario.design.as_ref(), max, scenario.density, &scenario.solver) {
            Ok(flown) => Ok(flown),
            // Neither a flight system nor a design: name the design section.
            Err(FlownSystemError::Nothing) => Err(scenario.require_design().map_or_else(Into::into, |_| {
                PlanError::Missing { scenario: scenario.path.clone(), what: "no flight system".into() }
            })),
            Err(FlownSystemError::Infeasible(why)) => Err(PlanError::Infeasible {
                scenario: scenario.path.clone(),
                what: format!("the [design] section has no feasible design: {why}"),
            }),
            Err(other) => Err(other.into()),
        }
    }
}
