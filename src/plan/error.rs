//! Why a plan cannot be made or run: each variant names the option, key or file and the value.

use crate::io::envelope_csv::EnvelopeFileError;
use crate::io::wind_file::WindFileError;
use crate::mission::ensemble::EnsembleError;
use crate::mission::replay::ReplayError;
use crate::numerics::text::grouped;
use crate::physics::environment::EnvironmentError;
use crate::scenario::load::ScenarioError;
use crate::weather::series::SeriesError;
use std::path::PathBuf;
use thiserror::Error;

/// Why a plan cannot be made or run.
#[derive(Debug, Error)]
pub enum PlanError {
    /// The scenario lacks what the job needs, or a key is out of range.
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    /// An option's value is out of its range.
    #[error("{option} {value}: {rule}")]
    Invalid {
        /// The option as the command line spells it (`--step-m`).
        option: &'static str,
        /// The value given, as given.
        value: String,
        /// What it must be.
        rule: String,
    },
    /// The marginal factor is below the safe one.
    #[error("--marginal-factor {marginal} is below --safe-factor {safe}")]
    FactorsOutOfOrder {
        /// `--marginal-factor`.
        marginal: f64,
        /// `--safe-factor`.
        safe: f64,
    },
    /// The scenario lacks a value the job needs and no option gave it.
    #[error("{}: {what}", scenario.display())]
    Missing {
        /// The scenario file.
        scenario: PathBuf,
        /// What to set or pass.
        what: String,
    },
    /// No profile at the valid time an option names.
    #[error("{option} {time}: no profile at that valid time")]
    NoProfileAt {
        /// The option (`--detail`, `--ascent`).
        option: &'static str,
        /// The time asked for.
        time: chrono::DateTime<chrono::Utc>,
    },
    /// The wind file cannot be read; `context` names the option or key that named it.
    #[error("{context}")]
    Wind {
        /// `--wind`, or `SCENARIO: \`wind.series\``.
        context: String,
        /// The reader's error.
        #[source]
        source: Box<WindFileError>,
    },
    /// The envelope file cannot be read; `context` names the option or key that named it.
    #[error("{context}")]
    Envelope {
        /// `--wind-envelope`, or `SCENARIO: \`wind.envelope\``.
        context: String,
        /// The reader's error.
        #[source]
        source: EnvelopeFileError,
    },
    /// The scenario names no wind series and none was given.
    #[error("{}: [wind] names no series; add `series = \"FILE\"` or pass --wind FILE", scenario.display())]
    NoSeries {
        /// The scenario file.
        scenario: PathBuf,
    },
    /// Profile density asked for, and a profile of the series has no temperature and pressure.
    #[error(
        "{}: `wind.density = \"profile\"` needs temperature_k and pressure_pa in every profile of {}; the profile at {time} has none",
        scenario.display(),
        wind.display()
    )]
    ProfileDensityWithoutThermo {
        /// The scenario file.
        scenario: PathBuf,
        /// The wind file.
        wind: PathBuf,
        /// The first profile without them, RFC 3339.
        time: String,
    },
    /// Every profile ends below the target altitude.
    #[error(
        "{}: every profile ends below the target altitude {} m (the highest reaches {} m); use a series that covers the top balloon",
        wind.display(),
        grouped(*target_altitude_m, 0),
        grouped(*highest_top_m, 0)
    )]
    BelowTarget {
        /// The wind file.
        wind: PathBuf,
        /// The top balloon's altitude, m.
        target_altitude_m: f64,
        /// The highest profile top, m.
        highest_top_m: f64,
    },
    /// `--from`/`--to` select nothing, or the series is not one.
    #[error(transparent)]
    Series(#[from] SeriesError),
    /// A file asked for its ensemble members has none.
    #[error("--members all: {} holds no ensemble members (no `number` dimension)", wind.display())]
    NoMembers {
        /// The wind file.
        wind: PathBuf,
    },
    /// An ensemble member cannot be flown.
    #[error("ensemble member {member}")]
    Member {
        /// The member (`number`).
        member: i64,
        /// Why.
        #[source]
        source: Box<PlanError>,
    },
    /// The wind file cannot be hashed for the provenance.
    #[error("{}: cannot read: {message}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The system's message.
        message: String,
    },
    /// Profile density without temperature and pressure.
    #[error(transparent)]
    Environment(#[from] EnvironmentError),
    /// The replay stopped with an error (a later bad row, an observer that failed).
    #[error(transparent)]
    Replay(#[from] ReplayError),
    /// The launch screen stopped with an error.
    #[error(transparent)]
    Screen(#[from] crate::launch::screen::ScreenError),
    /// An ensemble member's replay failed.
    #[error(transparent)]
    Ensemble(#[from] EnsembleError),
}
