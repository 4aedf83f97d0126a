//! The wind plans: a synthetic series from an envelope ([`crate::weather::synth`]), what a wind
//! file holds (times, altitude coverage, per-altitude speed quantiles), and an ERA5 NetCDF or GRIB
//! file converted to the long CSV format at a site.
//!
//! A NetCDF or GRIB file is read at a site: a scenario's `[site]` (with its `[wind]` reading keys),
//! or a latitude, longitude and ground altitude given together. Checked before anything is
//! written: the synthetic series' size (2 to 200,000 profiles, ending by the year 9999), the
//! site's coordinates, and that a file to convert is NetCDF or GRIB by its first bytes.
//!
//! # Example
//! ```
//! use stratotether::plan::wind::{SiteOverrides, WindInfoPlan};
//!
//! let file = "scenarios/wind/siziwangqi-2019-07-synthetic.csv";
//! let report = WindInfoPlan::new(file.as_ref(), SiteOverrides::default())?.run().report();
//! assert_eq!((report.instants, report.spacing_s), (124, [21_600, 21_600]));
//! assert_eq!(report.notices.len(), 1, "the series says it is synthetic");
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use super::flight::ReadOverrides;
use super::PlanError;
use crate::io::envelope_csv::{read_envelope_path, EnvelopeFile};
use crate::io::era5::{Era5Site, WindFileInfo};
use crate::io::wind_csv::write_wind_csv;
use crate::io::wind_file::{is_gridded, read_wind_file, WindRead};
use crate::numerics::text::grouped;
use crate::scenario::load::{Scenario, WindReading};
use crate::weather::series::WindSeries;
use crate::weather::stats::{altitude_stats, report_altitudes_m, AltitudeStats};
use crate::weather::synth::{synthesize, SynthSettings};
use crate::weather::time::utc_text;
use chrono::{DateTime, Datelike, TimeDelta, Utc};
use serde::Serialize;
use std::io::Write;
use std::path::{Path, PathBuf};

/// The most profiles a synthetic series has (a 6-hourly series of 137 years).
pub const MAX_SYNTH_COUNT: usize = 200_000;

/// The `# notice:` lines among a file's comments.
fn notices(comments: &[String]) -> Vec<String> {
    comments.iter().filter_map(|c| c.strip_prefix("notice:")).map(|n| n.trim().to_string()).collect()
}

/// What a synthetic series takes besides the envelope.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SynthOverrides {
    /// First valid time (`--start TIME`; default 2019-07-01T00:00Z, the bundled month's).
    pub start: DateTime<Utc>,
    /// Number of profiles, 2 to [`MAX_SYNTH_COUNT`] (`--count N`; default 124: July at 6 h).
    pub count: usize,
    /// Time between profiles (`--every SPAN`; default 6 h).
    pub every: TimeDelta,
    /// Seed of the random stream: the same seed gives the same series (`--seed N`; default 2019).
    pub seed: u64,
}

impl Default for SynthOverrides {
    fn default() -> Self {
        Self {
            start: DateTime::from_timestamp(1_561_939_200, 0).unwrap_or_default(),
            count: 124,
            every: TimeDelta::hours(6),
            seed: 2019,
        }
    }
}

/// `span` as `parse_span` reads it: whole days, hours, minutes or seconds (`6h`, `1d`).
fn span_text(span: TimeDelta) -> String {
    let s = span.num_seconds();
    match s {
        s if s % 86_400 == 0 => format!("{}d", s / 86_400),
        s if s % 3_600 == 0 => format!("{}h", s / 3_600),
        s if s % 60 == 0 => format!("{}m", s / 60),
        s => format!("{s}s"),
    }
}

/// A synthetic series ready to generate.
///
/// # Example
/// ```
/// use stratotether::plan::wind::{SynthOverrides, SynthPlan};
///
/// let envelope = "scenarios/wind/siziwangqi-2019-07-envelope.csv";
/// let overrides = SynthOverrides { count: 8, ..SynthOverrides::default() };
/// let done = SynthPlan::new(envelope.as_ref(), overrides)?.run()?;
/// let mut csv = Vec::new();
/// done.write_csv(&mut csv, "my notebook")?;
/// assert!(String::from_utf8(csv)?.starts_with("# SYNTHETIC wind series"));
/// assert_eq!(done.series.len(), 8);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone)]
pub struct SynthPlan {
    envelope_path: PathBuf,
    envelope: EnvelopeFile,
    settings: SynthSettings,
}

impl SynthPlan {
    /// Reads the envelope and checks the series' size and end.
    pub fn new(envelope: &Path, overrides: SynthOverrides) -> Result<Self, PlanError> {
        let file = read_envelope_path(envelope)?;
        let SynthOverrides { start, count, every, seed } = overrides;
        if !(2..=MAX_SYNTH_COUNT).contains(&count) {
            return Err(PlanError::SynthCount { count, max: MAX_SYNTH_COUNT });
        }
        i32::try_from(count - 1)
            .ok()
            .and_then(|n| every.checked_mul(n))
            .and_then(|span| start.checked_add_signed(span))
            .filter(|t| t.year() <= 9999)
            .ok_or(PlanError::SynthEnd { start, count, every: span_text(every) })?;
        let settings = SynthSettings::new(start, count, every, seed);
        Ok(Self { envelope_path: envelope.to_path_buf(), envelope: file, settings })
    }

    /// Generates the series.
    pub fn run(self) -> Result<SynthDone, PlanError> {
        let series = synthesize(&self.envelope.envelope, &self.settings)?;
        Ok(SynthDone { plan: self, series })
    }
}

/// A synthetic series.
#[derive(Debug, Clone)]
pub struct SynthDone {
    plan: SynthPlan,
    /// The profiles.
    pub series: WindSeries,
}

/// What `wind synth` wrote (`wind synth --format json`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SynthReport {
    /// The CSV file written.
    pub output: PathBuf,
    /// Profiles.
    pub instants: usize,
    /// The command that made it, as recorded in the file's header.
    pub command: String,
}

impl SynthDone {
    /// The file's header: that the series is synthetic, `command` that made it, the method, and
    /// the envelope's notices.
    pub fn comments(&self, command: &str) -> Vec<String> {
        let mut comments = vec![
            format!("SYNTHETIC wind series, generated by stratotether {} with:", env!("CARGO_PKG_VERSION")),
            format!("  {command}"),
            format!("from the envelope {} (its header says where that comes from).", self.plan.envelope_path.display()),
            "Method: a Gaussian copula. A latent Gaussian field, autoregressive in time (lag-one 0.85) and".into(),
            "along altitude (correlation length 6 km), is mapped level by level through its ranks onto the".into(),
            "envelope's quantile function, so each altitude's maximum and quantiles are the envelope's;".into(),
            "directions follow the envelope's mean profile shifted by -400..+900 m (the reversal layer".into(),
            "moving) plus an 8-degree scatter. These are not measurements.".into(),
            "notice: synthetic wind series generated from the envelope; not ECMWF data".into(),
        ];
        comments.extend(self.plan.envelope.notices.iter().map(|n| format!("envelope notice: {n}")));
        comments
    }

    /// Writes the series as the long wind CSV, its header naming `command`.
    pub fn write_csv(&self, writer: impl Write, command: &str) -> Result<(), csv::Error> {
        write_wind_csv(writer, &self.series, &self.comments(command))
    }

    /// The report of the series written to `output` by `command`.
    pub fn report(&self, output: &Path, command: &str) -> SynthReport {
        SynthReport { output: output.to_path_buf(), instants: self.series.len(), command: command.to_string() }
    }
}

/// Where a gridded wind file is read: a scenario's site, or coordinates given together.
#[derive(Debug, Clone, Default)]
pub struct SiteOverrides {
    /// The site (latitude, longitude, ground altitude), top altitude and `[wind]` reading keys
    /// of this scenario (`--scenario S`; default none).
    pub scenario: Option<Scenario>,
    /// Site latitude, degrees north, −90 to 90 (`--lat`; given with `--lon` and
    /// `--ground-altitude-m`; default none).
    pub latitude_deg: Option<f64>,
    /// Site longitude, degrees east, −180 to 360 (`--lon`; default none).
    pub longitude_deg: Option<f64>,
    /// Ground (winch) altitude, m: levels at or below it are dropped (`--ground-altitude-m`;
    /// default none).
    pub ground_altitude_m: Option<f64>,
    /// How the file is read (`--nearest`, `--altitude-from-pressure`, `--member N`; default:
    /// as the scenario's `[wind]` keys say, bilinear otherwise).
    pub read: ReadOverrides,
}

/// A site and, from a scenario, its top altitude and reading keys.
#[derive(Debug, Clone, Copy)]
struct ResolvedSite {
    site: Option<Era5Site>,
    top_altitude_m: Option<f64>,
    reading: WindReading,
}

impl SiteOverrides {
    /// The site; `needed` for a gridded file (a CSV file needs none).
    fn resolve(&self, needed: bool) -> Result<ResolvedSite, PlanError> {
        if let Some(scenario) = &self.scenario {
            let top = scenario
                .flight
                .as_ref()
                .map(|f| f.target_altitude_m)
                .or(scenario.design.as_ref().map(|d| d.target_altitude_m));
            let site = scenario.era5_site();
            if needed && site.is_none() {
                return Err(PlanError::Missing {
                    scenario: scenario.path.clone(),
                    what: "[site] needs latitude_deg and longitude_deg to read a NetCDF or GRIB file".into(),
                });
            }
            return Ok(ResolvedSite { site, top_altitude_m: top, reading: scenario.wind_reading });
        }
        let site = match (self.latitude_deg, self.longitude_deg, self.ground_altitude_m) {
            (Some(latitude_deg), Some(longitude_deg), Some(ground_altitude_m)) => {
                for (option, v, range) in
                    [("--lat", latitude_deg, -90.0..=90.0), ("--lon", longitude_deg, -180.0..=360.0)]
                {
                    if !range.contains(&v) {
                        return Err(PlanError::Invalid { option, value: v.to_string(), rule: "out of range".into() });
                    }
                }
                Some(Era5Site { latitude_deg, longitude_deg, ground_altitude_m })
            }
            (None, None, None) if !needed => None,
            _ => return Err(PlanError::NoSite),
        };
        Ok(ResolvedSite { site, top_altitude_m: None, reading: WindReading::default() })
    }

    /// Reads `file` at the site.
    fn read(&self, file: &Path, site: &ResolvedSite) -> Result<WindRead, PlanError> {
        Ok(read_wind_file(file, site.site.as_ref(), &self.read.options(site.reading))?)
    }
}

/// A wind file read, ready to summarise.
#[derive(Debug, Clone)]
pub struct WindInfoPlan {
    file: PathBuf,
    read: WindRead,
    top_altitude_m: Option<f64>,
}

impl WindInfoPlan {
    /// Reads `file` (CSV, or NetCDF or GRIB at the site).
    pub fn new(file: &Path, site: SiteOverrides) -> Result<Self, PlanError> {
        let resolved = site.resolve(is_gridded(file))?;
        let read = site.read(file, &resolved)?;
        Ok(Self { file: file.to_path_buf(), read, top_altitude_m: resolved.top_altitude_m })
    }

    /// Summarises the series.
    pub fn run(self) -> WindInfoDone {
        WindInfoDone { plan: self }
    }
}

/// A wind file summarised.
#[derive(Debug, Clone)]
pub struct WindInfoDone {
    plan: WindInfoPlan,
}

/// What a wind file holds (`wind info --format json`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct WindInfoReport {
    /// The file.
    pub file: String,
    /// Its notices.
    pub notices: Vec<String>,
    /// Profiles.
    pub instants: usize,
    /// First valid time.
    pub first: String,
    /// Last valid time.
    pub last: String,
    /// Shortest and longest time between profiles, s.
    pub spacing_s: [i64; 2],
    /// Lowest and highest bottom sample, m.
    pub bottom_m: [f64; 2],
    /// Lowest and highest top sample, m.
    pub top_m: [f64; 2],
    /// Speed quantiles and mean direction at each reported altitude.
    pub altitudes: Vec<AltitudeStats>,
    /// Profiles that end below the scenario's top altitude.
    pub warnings: Vec<String>,
    /// What a NetCDF or GRIB file holds (absent for CSV).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub grid_file: Option<WindFileInfo>,
}

fn spacing_s(series: &WindSeries) -> [i64; 2] {
    let gaps: Vec<i64> = series.instants().windows(2).map(|w| (w[1].time - w[0].time).num_seconds()).collect();
    [gaps.iter().copied().min().unwrap_or(0), gaps.iter().copied().max().unwrap_or(0)]
}

fn range(values: impl Iterator<Item = f64> + Clone) -> [f64; 2] {
    [values.clone().fold(f64::INFINITY, f64::min), values.fold(f64::NEG_INFINITY, f64::max)]
}

impl WindInfoDone {
    /// The series.
    pub fn series(&self) -> &WindSeries {
        &self.plan.read.series
    }

    /// The report.
    pub fn report(&self) -> WindInfoReport {
        let (series, comments) = (&self.plan.read.series, &self.plan.read.comments);
        let mut warnings = Vec::new();
        if let Some(top) = self.plan.top_altitude_m {
            let short: Vec<_> = series.instants().iter().filter(|i| i.profile.top_altitude_m() < top).collect();
            if let Some(first) = short.first() {
                warnings.push(format!(
                    "{} of {} profiles end below the scenario's top altitude {} m (first: {} ends at {} m)",
                    short.len(),
                    series.len(),
                    grouped(top, 0),
                    utc_text(first.time),
                    grouped(first.profile.top_altitude_m(), 0)
                ));
            }
        }
        WindInfoReport {
            file: self.plan.file.display().to_string(),
            notices: notices(comments),
            instants: series.len(),
            first: utc_text(series.start()),
            last: utc_text(series.end()),
            spacing_s: spacing_s(series),
            bottom_m: range(series.instants().iter().map(|i| i.profile.bottom_altitude_m())),
            top_m: range(series.instants().iter().map(|i| i.profile.top_altitude_m())),
            altitudes: altitude_stats(series, &report_altitudes_m(series, 1000.0)),
            warnings,
            grid_file: self.plan.read.info.clone(),
        }
    }
}

/// An ERA5 file read at a site, ready to write as CSV.
///
/// # Example
/// ```
/// use stratotether::plan::wind::{SiteOverrides, WindConvertPlan};
///
/// let site = SiteOverrides {
///     latitude_deg: Some(39.389),
///     longitude_deg: Some(-8.288),
///     ground_altitude_m: Some(100.0),
///     ..SiteOverrides::default()
/// };
/// let done = WindConvertPlan::new("tests/data/era5/euroc-2022-10-new-cds.nc".as_ref(), site)?.run();
/// assert_eq!(done.series().len(), 40);
/// assert!(done.comments()[0].starts_with("ERA5 pressure levels from tests/data/era5/euroc-2022-10-new-cds.nc"));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone)]
pub struct WindConvertPlan {
    input: PathBuf,
    site: Era5Site,
    read: WindRead,
    info: WindFileInfo,
}

impl WindConvertPlan {
    /// Checks that `input` is NetCDF or GRIB and reads it at the site.
    pub fn new(input: &Path, site: SiteOverrides) -> Result<Self, PlanError> {
        let resolved = site.resolve(true)?;
        let not_gridded = || PlanError::NotGridded { file: input.to_path_buf() };
        let era5_site = resolved.site.ok_or(PlanError::NoSite)?;
        if !is_gridded(input) {
            return Err(not_gridded());
        }
        let read = site.read(input, &resolved)?;
        let info = read.info.clone().ok_or_else(not_gridded)?;
        Ok(Self { input: input.to_path_buf(), site: era5_site, read, info })
    }

    /// The series at the site.
    pub fn run(self) -> WindConvertDone {
        WindConvertDone { plan: self }
    }
}

/// An ERA5 file converted.
#[derive(Debug, Clone)]
pub struct WindConvertDone {
    plan: WindConvertPlan,
}

/// What `wind convert` wrote (`wind convert --format json`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ConvertReport {
    /// The CSV file written.
    pub output: PathBuf,
    /// Profiles.
    pub instants: usize,
}

impl WindConvertDone {
    /// The series.
    pub fn series(&self) -> &WindSeries {
        &self.plan.read.series
    }

    /// The CSV's header: the source, the site, how the altitudes were found, the attribution
    /// Copernicus asks for, and the reader's notices.
    pub fn comments(&self) -> Vec<String> {
        let (info, site) = (&self.plan.info, &self.plan.site);
        let altitude = if info.variables.iter().any(|v| v == "z") {
            "altitude = geometric from geopotential (R = 6371 km)"
        } else {
            "altitude = from the pressure levels (see the notice)"
        };
        let mut comments = vec![
            format!(
                "ERA5 pressure levels from {} ({}, {}), converted by stratotether {}",
                self.plan.input.display(),
                info.format,
                info.layout,
                env!("CARGO_PKG_VERSION")
            ),
            format!(
                "at {}° N, {}° E, levels above the ground at {} m; {altitude}; {}",
                site.latitude_deg, site.longitude_deg, site.ground_altitude_m, info.cell
            ),
            "Contains modified Copernicus Climate Change Service information; neither the European Commission nor \
             ECMWF is responsible for any use of it."
                .into(),
        ];
        comments.extend(self.plan.read.comments.iter().filter(|c| c.starts_with("notice:")).cloned());
        comments
    }

    /// Writes the series as the long wind CSV.
    pub fn write_csv(&self, writer: impl Write) -> Result<(), csv::Error> {
        write_wind_csv(writer, &self.plan.read.series, &self.comments())
    }

    /// The report of the series written to `output`.
    pub fn report(&self, output: &Path) -> ConvertReport {
        ConvertReport { output: output.to_path_buf(), instants: self.plan.read.series.len() }
    }
}
