//! The flight a replay or a launch screen flies: a scenario's fixed system, the wind series it
//! flies through, and the checks that decide whether that series can be flown at all.
//!
//! The wind comes from the scenario's `[wind] series`, from a file given instead (`--wind`), or
//! from a series already in memory (a Python caller's `xarray.Dataset`). A file is read once: a
//! long CSV is surveyed in one pass that keeps only what the checks need and is streamed again by
//! the run ([`SurveyedWind`]); a gridded file (NetCDF, GRIB) is read whole — every ensemble
//! member from the same bytes. The checks, in the order a user meets them: profile density
//! without temperature and pressure, a `--from`/`--to` range that selects nothing, profiles that
//! start above the ground (a notice), and a series whose every profile ends below the target
//! altitude (refused before any solve).

use super::PlanError;
use crate::io::era5::Era5Options;
use crate::io::wind_file::{read_wind_file, read_wind_members, survey_wind_file, SurveyedWind};
use crate::mission::flight::Mission;
use crate::numerics::text::grouped;
use crate::output::Provenance;
use crate::physics::environment::DensitySource;
use crate::scenario::load::{Scenario, WindReading};
use crate::weather::series::{SeriesSurvey, TimeRange, WindSeries};
use sha2::{Digest, Sha256};
use std::path::{Path, PathBuf};

/// Where a plan takes its wind series from.
#[derive(Debug, Clone, Default)]
pub enum WindInput {
    /// The scenario's `[wind] series` (the default).
    #[default]
    Scenario,
    /// A file instead (CSV, ERA5 NetCDF or GRIB read at the site), as `--wind FILE`.
    File(PathBuf),
    /// A series in memory, named `name` in the provenance (no file to hash: its SHA-256 is that
    /// of nothing, and the notices are `notices`).
    Series {
        /// The profiles.
        series: WindSeries,
        /// What the provenance calls it.
        name: String,
        /// Notices to show beside every result (synthetic data, …).
        notices: Vec<String>,
    },
}

/// How a gridded file is read, over the scenario's `[wind]` keys: a flag switches on what the
/// scenario leaves off; `member` replaces the scenario's member.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct ReadOverrides {
    /// The nearest grid point instead of bilinear interpolation (`--nearest`).
    pub nearest: bool,
    /// Without geopotential, altitudes from the pressure levels (`--altitude-from-pressure`).
    pub altitude_from_pressure: bool,
    /// The ensemble member to read (`--member N`).
    pub member: Option<i64>,
}

impl ReadOverrides {
    /// The reader's options: these over the scenario's `[wind]` keys.
    pub fn options(&self, keys: WindReading) -> Era5Options {
        Era5Options {
            nearest: self.nearest || keys.nearest,
            altitude_from_pressure: self.altitude_from_pressure || keys.altitude_from_pressure,
            member: self.member.or(keys.member),
            first_member: false,
        }
    }
}

/// What a flight job takes besides the scenario: the wind, the stretch of it, how to read it.
#[derive(Debug, Clone, Default)]
pub struct FlightOverrides {
    /// The wind series.
    pub wind: WindInput,
    /// The profiles to fly (`--from`, `--to`; both bounds included).
    pub range: TimeRange,
    /// How a gridded file is read.
    pub read: ReadOverrides,
}

/// A scenario's flight system with its wind (`W`: the series, or the file surveyed and streamed).
#[derive(Debug, Clone)]
pub struct Flight<W> {
    /// The scenario.
    pub scenario: Scenario,
    /// The flight system as a mission.
    pub mission: Mission,
    /// The K_SF the system was designed for (`mission.design_safety_factor`).
    pub design_safety_factor: Option<f64>,
    /// The wind file (or the in-memory series' name).
    pub wind_path: PathBuf,
    /// SHA-256 of the wind file, hex.
    pub wind_sha256: String,
    /// The wind.
    pub wind: W,
    /// Notices to show beside every result.
    pub notices: Vec<String>,
}

impl<W> Flight<W> {
    /// Where the flight's numbers come from, for the logs' metadata.
    pub fn provenance(&self) -> Provenance {
        Provenance {
            scenario_name: self.scenario.name.clone(),
            scenario_path: self.scenario.path.display().to_string(),
            scenario_toml: self.scenario.source_toml.clone(),
            wind_path: self.wind_path.display().to_string(),
            wind_sha256: self.wind_sha256.clone(),
            notices: self.notices.clone(),
        }
    }

    /// The flight without its wind, and the wind.
    pub fn into_parts(self) -> (Flight<()>, W) {
        let Flight { scenario, mission, design_safety_factor, wind_path, wind_sha256, wind, notices } = self;
        (Flight { scenario, mission, design_safety_factor, wind_path, wind_sha256, wind: (), notices }, wind)
    }

    /// The same flight with another wind.
    pub fn with_wind<V>(self, wind: V) -> Flight<V> {
        let Flight { scenario, mission, design_safety_factor, wind_path, wind_sha256, notices, .. } = self;
        Flight { scenario, mission, design_safety_factor, wind_path, wind_sha256, wind, notices }
    }
}

/// The parts every flight job starts from, before its wind is read.
#[derive(Clone)]
struct Start {
    scenario: Scenario,
    mission: Mission,
    design_safety_factor: Option<f64>,
    range: TimeRange,
    read: ReadOverrides,
}

/// The file a flight reads: its path and the context its errors are reported under.
struct WindFile {
    path: PathBuf,
    context: String,
}

impl Start {
    fn new(scenario: &Scenario, overrides: &FlightOverrides) -> Result<Self, PlanError> {
        let design_safety_factor = scenario.require_flight()?.design_safety_factor;
        let mission = scenario.mission()?;
        Ok(Self {
            scenario: scenario.clone(),
            mission,
            design_safety_factor,
            range: overrides.range,
            read: overrides.read,
        })
    }

    /// The wind file of `input` (`None` for a series in memory).
    fn file(&self, input: &WindInput) -> Result<Option<WindFile>, PlanError> {
        match input {
            WindInput::File(path) => Ok(Some(WindFile { path: path.clone(), context: "--wind".into() })),
            WindInput::Scenario => {
                let path = self
                    .scenario
                    .series_path
                    .clone()
                    .ok_or_else(|| PlanError::NoSeries { scenario: self.scenario.path.clone() })?;
                Ok(Some(WindFile { path, context: format!("{}: `wind.series`", self.scenario.path.display()) }))
            }
            WindInput::Series { .. } => Ok(None),
        }
    }

    fn options(&self) -> Era5Options {
        self.read.options(self.scenario.wind_reading)
    }

    /// The checks of the profiles in the range, in the order they always ran; the notices.
    fn check(&self, wind: &Path, survey: &SeriesSurvey, comments: &[String]) -> Result<Vec<String>, PlanError> {
        if let (DensitySource::Profile, Some(bare)) = (self.scenario.density, survey.first_without_thermo) {
            return Err(PlanError::ProfileDensityWithoutThermo {
                scenario: self.scenario.path.clone(),
                wind: wind.to_path_buf(),
                time: crate::weather::time::utc_text(bare),
            });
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
                grouped(survey.above_ground as f64, 0),
                grouped(survey.selected as f64, 0),
                grouped(self.mission.ground_altitude_m, 0),
                grouped(survey.highest_bottom_m, 0)
            ));
        }
        if survey.highest_top_m < self.mission.target_altitude_m {
            return Err(PlanError::BelowTarget {
                wind: wind.to_path_buf(),
                target_altitude_m: self.mission.target_altitude_m,
                highest_top_m: survey.highest_top_m,
            });
        }
        Ok(notices)
    }

    fn into_flight<W>(self, wind_path: PathBuf, wind_sha256: String, wind: W, notices: Vec<String>) -> Flight<W> {
        let Start { scenario, mission, design_safety_factor, .. } = self;
        Flight { scenario, mission, design_safety_factor, wind_path, wind_sha256, wind, notices }
    }

    /// A series checked and cut to the range, from a file or from memory.
    fn series(
        self,
        path: PathBuf,
        sha256: String,
        series: WindSeries,
        comments: &[String],
    ) -> Result<Flight<WindSeries>, PlanError> {
        let survey = SeriesSurvey::of(&series, self.range, self.mission.ground_altitude_m);
        let notices = self.check(&path, &survey, comments)?;
        // No copy of the whole series unless a range is asked for.
        let range = self.range;
        let series =
            if range.from.is_some() || range.to.is_some() { series.between(range.from, range.to)? } else { series };
        Ok(self.into_flight(path, sha256, series, notices))
    }
}

/// The SHA-256 of nothing: the provenance of a series that came from no file.
fn sha256_of_nothing() -> String {
    hex(Sha256::new())
}

fn hex(hasher: Sha256) -> String {
    hasher.finalize().iter().map(|b| format!("{b:02x}")).collect()
}

/// The SHA-256 of the file at `path`, hex, read in 1 MiB pieces.
pub fn sha256_hex(path: &Path) -> Result<String, PlanError> {
    use std::io::Read;
    let cannot = |e: std::io::Error| PlanError::Io { path: path.to_path_buf(), message: e.to_string() };
    let mut file = std::fs::File::open(path).map_err(cannot)?;
    let (mut hasher, mut buffer) = (Sha256::new(), vec![0u8; 1 << 20]);
    loop {
        match file.read(&mut buffer) {
            Ok(0) => break,
            Ok(n) => hasher.update(&buffer[..n]),
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
            Err(e) => return Err(cannot(e)),
        }
    }
    Ok(hex(hasher))
}

impl Flight<WindSeries> {
    /// The scenario's flight system and its wind series, cut to the range and checked.
    pub fn load(scenario: &Scenario, overrides: &FlightOverrides) -> Result<Self, PlanError> {
        let start = Start::new(scenario, overrides)?;
        match start.file(&overrides.wind)? {
            Some(file) => {
                let read = read_wind_file(&file.path, start.scenario.era5_site().as_ref(), &start.options())
                    .map_err(|source| PlanError::Wind { context: file.context.clone(), source: Box::new(source) })?;
                let sha256 = sha256_hex(&file.path)?;
                start.series(file.path, sha256, read.series, &read.comments)
            }
            None => {
                let WindInput::Series { series, name, notices } = &overrides.wind else {
                    unreachable!("only a series in memory has no file")
                };
                let comments: Vec<String> = notices.iter().map(|n| format!("notice: {n}")).collect();
                start.series(PathBuf::from(name), sha256_of_nothing(), series.clone(), &comments)
            }
        }
    }

    /// Every ensemble member of the wind file, each read as `member = N` would be, the file read
    /// from disk once: the flight of the first member and every member's series.
    pub fn load_members(
        scenario: &Scenario,
        overrides: &FlightOverrides,
    ) -> Result<(Self, Vec<(i64, WindSeries)>), PlanError> {
        let start = Start::new(scenario, overrides)?;
        let Some(file) = start.file(&overrides.wind)? else {
            return Err(PlanError::NoMembers { wind: PathBuf::from("the wind in memory") });
        };
        let site = start.scenario.era5_site();
        let members = read_wind_members(&file.path, site.as_ref(), &start.options()).map_err(|source| {
            PlanError::Wind { context: format!("--members all: {}", file.path.display()), source: Box::new(source) }
        })?;
        if members.is_empty() {
            return Err(PlanError::NoMembers { wind: file.path });
        }
        let sha256 = sha256_hex(&file.path)?;
        let mut first = None;
        let mut per_member = Vec::with_capacity(members.len());
        for (member, read) in members {
            let flight = start.clone().series(file.path.clone(), sha256.clone(), read.series, &read.comments);
            let flight = flight.map_err(|e| PlanError::Member { member, source: Box::new(e) })?;
            per_member.push((member, flight.wind.clone()));
            first.get_or_insert(flight);
        }
        Ok((first.expect("at least one member"), per_member))
    }
}

/// A flight's wind for a replay: a file surveyed and streamed again as the replay goes (a CSV
/// file is never held), or a series in memory.
#[derive(Debug)]
pub enum FlownWind {
    /// A file, surveyed.
    Surveyed(SurveyedWind),
    /// A series in memory, cut to the range.
    Held(WindSeries),
}

impl FlownWind {
    /// The number of profiles the replay will fly.
    pub fn len(&self) -> usize {
        match self {
            Self::Surveyed(s) => s.survey.selected,
            Self::Held(series) => series.len(),
        }
    }

    /// Never true: a flight has at least one profile.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The first and last valid time flown.
    pub fn span(&self) -> Option<(chrono::DateTime<chrono::Utc>, chrono::DateTime<chrono::Utc>)> {
        match self {
            Self::Surveyed(s) => s.survey.span,
            Self::Held(series) => Some((series.start(), series.end())),
        }
    }
}

impl Flight<FlownWind> {
    /// The scenario's flight system with its wind file surveyed in the range and checked as
    /// [`Flight::load`] does, with the same messages, without holding a CSV file's profiles: one
    /// pass that keeps only what the checks, the notices and the summary need, and hashes the file.
    pub fn survey(scenario: &Scenario, overrides: &FlightOverrides) -> Result<Self, PlanError> {
        let start = Start::new(scenario, overrides)?;
        let Some(file) = start.file(&overrides.wind)? else {
            let flight = Flight::load(scenario, overrides)?;
            let series = flight.wind.clone();
            return Ok(flight.with_wind(FlownWind::Held(series)));
        };
        let mut hasher = Sha256::new();
        let site = start.scenario.era5_site();
        let survey = SeriesSurvey::new(start.range, start.mission.ground_altitude_m);
        let wind = survey_wind_file(&file.path, site.as_ref(), &start.options(), survey, &mut |b| hasher.update(b))
            .map_err(|source| PlanError::Wind { context: file.context.clone(), source: Box::new(source) })?;
        let notices = start.check(&file.path, &wind.survey, &wind.comments)?;
        Ok(start.into_flight(file.path, hex(hasher), FlownWind::Surveyed(wind), notices))
    }
}
