//! Why a plan cannot be made or run: each variant names the option, key or file and the value.

use crate::design::method::DesignError;
use crate::design::sweep::SweepError;
use crate::dynamics::model::DynamicsError;
use crate::dynamics::run::RunError;
use crate::io::envelope_csv::EnvelopeFileError;
use crate::io::wind_file::WindFileError;
use crate::mission::ensemble::EnsembleError;
use crate::mission::replay::ReplayError;
use crate::numerics::text::grouped;
use crate::observe::ObserverError;
use crate::physics::environment::EnvironmentError;
use crate::physics::equilibrium::SolveError;
use crate::physics::tether::UnknownCable;
#[cfg(feature = "report")]
use crate::report::figures::FigureError;
use crate::scenario::load::ScenarioError;
use crate::studies::compare::CompareError;
use crate::studies::report::ReportError;
use crate::studies::solve::FlownSystemError;
use crate::weather::envelope::BadLevel;
use crate::weather::series::SeriesError;
use crate::weather::synth::SynthError;
use crate::weather::time::utc_text;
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
    /// An envelope level whose wind no atmosphere has.
    #[error("{option} {level}")]
    LevelProfile {
        /// The option (`--envelope`, `--to-envelope`).
        option: &'static str,
        /// The level as given.
        level: String,
        /// Why its profile is refused.
        #[source]
        source: crate::weather::envelope::EnvelopeError,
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
    /// The scenario names no envelope and none was given.
    #[error(
        "{}: [wind] names no envelope; add `envelope = \"FILE\"` or pass --wind-envelope FILE",
        scenario.display()
    )]
    NoEnvelope {
        /// The scenario file.
        scenario: PathBuf,
    },
    /// Profile density asked for with an envelope, which has no temperature and pressure.
    #[error(
        "{}: `wind.density = \"profile\"` takes the air density from the wind's temperature and pressure, but the \
         envelope {} has none; use `density = \"standard\"` with an envelope",
        scenario.display(),
        envelope.display()
    )]
    ProfileDensityEnvelope {
        /// The scenario file.
        scenario: PathBuf,
        /// The envelope file.
        envelope: PathBuf,
    },
    /// An envelope level that does not parse.
    #[error("{option}")]
    BadLevel {
        /// The option (`--envelope`).
        option: &'static str,
        /// Why.
        #[source]
        source: BadLevel,
    },
    /// A quantile the envelope does not define.
    #[error(
        "{option} {level}: {} defines no quantile `{level}` (it has: max{}{})",
        envelope.display(),
        if names.is_empty() { "" } else { ", " },
        names.join(", ")
    )]
    NoQuantile {
        /// The option (`--envelope`).
        option: &'static str,
        /// The level asked for, as given.
        level: String,
        /// The envelope file.
        envelope: PathBuf,
        /// The quantiles it defines.
        names: Vec<String>,
    },
    /// A level whose scale on the maximum curve is not positive.
    #[error("{option} {level}: the wind scale must be a positive number (1 is the maximum curve)")]
    LevelScale {
        /// The option (`--envelope`).
        option: &'static str,
        /// The level asked for, as given.
        level: String,
    },
    /// The envelope ends below the top balloon.
    #[error(
        "{}: the envelope ends at {} m, below the top balloon's {} m",
        envelope.display(),
        grouped(*profile_top_m, 0),
        grouped(*top_altitude_m, 0)
    )]
    EnvelopeTooLow {
        /// The envelope file.
        envelope: PathBuf,
        /// Its highest altitude, m.
        profile_top_m: f64,
        /// The top balloon's altitude, m.
        top_altitude_m: f64,
    },
    /// A wind profile ends below the top balloon.
    #[error(
        "{wind}: the wind ends at {} m, below the top balloon's {} m",
        grouped(*wind_top_m, 0),
        grouped(*top_altitude_m, 0)
    )]
    WindTooLow {
        /// The wind, as the run names it (`envelope max`, `FILE at TIME`, `--gust`).
        wind: String,
        /// The profile's highest altitude, m.
        wind_top_m: f64,
        /// The top balloon's altitude, m.
        top_altitude_m: f64,
    },
    /// The scenario's design has no feasible system where one is needed.
    #[error("{}: {what}", scenario.display())]
    Infeasible {
        /// The scenario file.
        scenario: PathBuf,
        /// What has no solution, and why.
        what: String,
    },
    /// The system the scenario flies cannot be made.
    #[error(transparent)]
    Flown(#[from] FlownSystemError),
    /// A static solve failed (a bad system or altitudes; not "cannot hold", which is a result).
    #[error("{context}")]
    Solve {
        /// The scenario file, or the wind it was solved in.
        context: String,
        /// The solver's error.
        #[source]
        source: SolveError,
    },
    /// `--ksf` is not above 1.
    #[error(
        "--ksf {value}: K_SF must be a number above 1 (at or below 1 the tether's working tension reaches its \
         breaking force)"
    )]
    Ksf {
        /// The value given.
        value: f64,
    },
    /// The design method failed.
    #[error(transparent)]
    Design(#[from] DesignError),
    /// A sweep range that is empty, has no positive step or too many points.
    #[error("--range {lo}:{hi}:{step}: needs HI ≥ LO and a positive STEP giving at most 10,000 points")]
    SweepRange {
        /// First value.
        lo: f64,
        /// Last value.
        hi: f64,
        /// Step.
        step: f64,
    },
    /// A sweep value outside the parameter's physical range.
    #[error("--param {column}: the value {value} is outside {}{lo} … {hi}{unit}", if *excluded { "(excluded) " } else { "" })]
    SweepValue {
        /// The parameter's column (`ksf_design`, `target_altitude_m`).
        column: &'static str,
        /// The value.
        value: f64,
        /// The range's lower end.
        lo: f64,
        /// The range's upper end.
        hi: f64,
        /// Whether the lower end is excluded.
        excluded: bool,
        /// The unit (` mm`, ` m`, or none).
        unit: &'static str,
    },
    /// `--diameters` with a parameter other than K_SF.
    #[error("--diameters goes with --param ksf (a K_SF × diameter grid)")]
    DiametersWithoutKsf,
    /// A grid diameter with no cable in the catalogue.
    #[error("--diameters {diameter_mm}")]
    Cable {
        /// The diameter, mm.
        diameter_mm: f64,
        /// The catalogue's answer.
        #[source]
        source: UnknownCable,
    },
    /// A sweep stage whose system the scenario lacks.
    #[error("the {stage} stage needs {needs}")]
    StageNeeds {
        /// `design` or `flight`.
        stage: &'static str,
        /// What the scenario must have.
        needs: &'static str,
    },
    /// A sweep that cannot run.
    #[error(transparent)]
    Sweep(#[from] SweepError),
    /// A comparison row that cannot be computed.
    #[error(transparent)]
    Compare(#[from] CompareError),
    /// The report's study failed.
    #[error(transparent)]
    Report(#[from] ReportError),
    /// A figure cannot be drawn.
    #[cfg(feature = "report")]
    #[error(transparent)]
    Figure(#[from] FigureError),
    /// A number of a run out of its range (`simulate`).
    #[error("{option} = {value} must be {rule}")]
    OutOfRange {
        /// The option (`--duration-s`).
        option: &'static str,
        /// The value given.
        value: f64,
        /// What it must be (`a finite number > 0`).
        rule: &'static str,
    },
    /// A gust spec without four to six numbers.
    #[error("--gust wants AMPLITUDE_M_S,DURATION_S,BOTTOM_M,TOP_M[,START_S[,FROM_DEG]], got `{spec}`")]
    GustForm {
        /// The spec, as given.
        spec: String,
    },
    /// A gust spec with a part that is not a number.
    #[error("--gust: `{part}` is not a number")]
    GustNumber {
        /// The part, as given.
        part: String,
        /// Why.
        #[source]
        source: std::num::ParseFloatError,
    },
    /// A gust whose numbers cannot make a gust.
    #[error("--gust `{spec}`: {rule}")]
    Gust {
        /// The spec, as given.
        spec: String,
        /// What they must be.
        rule: &'static str,
    },
    /// No profile of a wind file at the valid time an option names.
    #[error(
        "{option} {}: {} has no profile at that valid time (its {profiles} profiles run from {first} to {last})",
        utc_text(*time),
        wind.display()
    )]
    NoProfileIn {
        /// The option (`--at`, `--to-at`).
        option: &'static str,
        /// The time asked for.
        time: chrono::DateTime<chrono::Utc>,
        /// The wind file.
        wind: PathBuf,
        /// Its number of profiles.
        profiles: usize,
        /// Its first valid time.
        first: String,
        /// Its last valid time.
        last: String,
    },
    /// A wind field that cannot be frozen into a profile.
    #[error(transparent)]
    Run(#[from] RunError),
    /// The dynamic model refused its inputs or diverged.
    #[error(transparent)]
    Dynamics(#[from] DynamicsError),
    /// An observer of a run failed (a sink that cannot write).
    #[error(transparent)]
    Observer(ObserverError),
    /// A synthetic series of too few or too many profiles.
    #[error("--count {count}: a synthetic series has from 2 to {} profiles", grouped(*max as f64, 0))]
    SynthCount {
        /// Profiles asked for.
        count: usize,
        /// The most allowed.
        max: usize,
    },
    /// A synthetic series that would end after the year 9999.
    #[error(
        "--start {} --count {count} --every {every}: the last profile would fall after the year 9999",
        utc_text(*start)
    )]
    SynthEnd {
        /// First valid time.
        start: chrono::DateTime<chrono::Utc>,
        /// Profiles.
        count: usize,
        /// Time between profiles (`6h`).
        every: String,
    },
    /// The synthetic series cannot be made.
    #[error(transparent)]
    Synth(#[from] SynthError),
    /// An envelope file that cannot be read.
    #[error(transparent)]
    EnvelopeFile(#[from] EnvelopeFileError),
    /// A wind file that cannot be read.
    #[error(transparent)]
    WindFile(#[from] WindFileError),
    /// A gridded file and no site to read it at.
    #[error(
        "a NetCDF or GRIB file is read at a site: give --scenario S, or all of --lat, --lon and --ground-altitude-m"
    )]
    NoSite,
    /// A file that is not NetCDF or GRIB where one is needed.
    #[error("{}: not a NetCDF or GRIB file (by its first bytes); `wind convert` reads ERA5 NetCDF or GRIB", file.display())]
    NotGridded {
        /// The file.
        file: PathBuf,
    },
}

impl PlanError {
    /// The wind file's error behind this one, if there is one (so that a front can say which
    /// flag or key supplies what the file lacks).
    pub fn wind_file_error(&self) -> Option<&WindFileError> {
        match self {
            Self::Wind { source, .. } => Some(source),
            Self::WindFile(error) => Some(error),
            Self::Member { source, .. } => source.wind_file_error(),
            _ => None,
        }
    }
}

/// What kind of input a plan error is about: every front maps it to its own way of saying so
/// (the Python package to an exception class).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PlanErrorKind {
    /// The scenario: a key, a missing section, a design that cannot exist.
    Scenario,
    /// An option (keyword) out of its range.
    Option,
    /// A wind or envelope file, or the series in it: unreadable, implausible, out of range.
    Wind,
    /// A file to write or hash.
    Output,
    /// A run that stopped with an error after it started (an observer, the model).
    Run,
}

impl PlanError {
    /// The kind of input the error is about.
    pub fn kind(&self) -> PlanErrorKind {
        use PlanErrorKind::{Option, Output, Run, Scenario, Wind};
        match self {
            Self::Scenario(_)
            | Self::NoSeries { .. }
            | Self::Missing { .. }
            | Self::NoEnvelope { .. }
            | Self::ProfileDensityEnvelope { .. }
            | Self::Infeasible { .. }
            | Self::Flown(_)
            | Self::StageNeeds { .. }
            | Self::NoSite => Scenario,
            Self::Invalid { .. }
            | Self::FactorsOutOfOrder { .. }
            | Self::BadLevel { .. }
            | Self::NoQuantile { .. }
            | Self::LevelScale { .. }
            | Self::LevelProfile { .. }
            | Self::Ksf { .. }
            | Self::SweepRange { .. }
            | Self::SweepValue { .. }
            | Self::DiametersWithoutKsf
            | Self::Cable { .. }
            | Self::OutOfRange { .. }
            | Self::GustForm { .. }
            | Self::GustNumber { .. }
            | Self::Gust { .. }
            | Self::SynthCount { .. }
            | Self::SynthEnd { .. }
            | Self::NoProfileAt { .. } => Option,
            Self::Wind { .. }
            | Self::Envelope { .. }
            | Self::ProfileDensityWithoutThermo { .. }
            | Self::BelowTarget { .. }
            | Self::Series(_)
            | Self::NoMembers { .. }
            | Self::EnvelopeTooLow { .. }
            | Self::WindTooLow { .. }
            | Self::NoProfileIn { .. }
            | Self::EnvelopeFile(_)
            | Self::WindFile(_)
            | Self::NotGridded { .. } => Wind,
            Self::Member { source, .. } => source.kind(),
            Self::Io { .. } => Output,
            Self::Environment(_)
            | Self::Replay(_)
            | Self::Screen(_)
            | Self::Ensemble(_)
            | Self::Solve { .. }
            | Self::Design(_)
            | Self::Sweep(_)
            | Self::Compare(_)
            | Self::Report(_)
            | Self::Run(_)
            | Self::Dynamics(_)
            | Self::Observer(_)
            | Self::Synth(_) => Run,
            #[cfg(feature = "report")]
            Self::Figure(_) => Run,
        }
    }
}
