//! Reading a wind series from whichever file a user has, recognised by its content (never its
//! name): the long CSV format, ERA5 NetCDF-3 (`CDF\x01`, `CDF\x02`, `CDF\x05`), NetCDF-4/HDF5
//! (`\x89HDF`), or GRIB editions 1 and 2 (`GRIB`), read at the site. A zip archive (`PK`, what the
//! CDS returns for some requests) is refused with the name of the member that looks like data.
//! This is the one entry point of every wind-series file the program reads: a scenario's series,
//! an override of it, and the files inspected or converted.

#[cfg(feature = "era5")]
use super::era5::{read_era5_bytes_with, read_era5_grid_axes, read_era5_path_with};
use super::era5::{Era5Error, Era5Options, Era5Site, SiteRead, WindFileInfo};
#[cfg(feature = "era5")]
use super::grib::{read_grib_bytes, read_grib_grid_axes, read_grib_path, GribError};
use super::wind_csv::{read_wind_csv_path, survey_wind_csv, WindCsvError, WindCsvReader};
use crate::weather::series::{InstantStream, SeriesSurvey, StreamError, WindInstant, WindSeries};
use std::io::Read;
use std::path::{Path, PathBuf};
use thiserror::Error;

/// A wind file that cannot be read.
#[derive(Debug, Error)]
pub enum WindFileError {
    /// The CSV reader's error.
    #[error(transparent)]
    Csv(#[from] WindCsvError),
    /// The NetCDF reader's error.
    #[error(transparent)]
    Era5(#[from] Era5Error),
    /// The GRIB reader's error.
    #[cfg(feature = "era5")]
    #[error(transparent)]
    Grib(#[from] GribError),
    /// A NetCDF or GRIB file, and a build without their readers.
    #[error("{0}: a {1} file, and this build has no ERA5 reader (build with the Cargo feature `era5`)")]
    NoReader(String, &'static str),
    /// A file without a grid where one is needed (a region's grid points).
    #[error("{0}: a {1} file has no grid: a region's grid points need a NetCDF or GRIB file")]
    NotGridded(String, &'static str),
    /// A gridded file but no site to read it at.
    #[error("{0}: a {1} file is read at a site: give the site's latitude and longitude")]
    NoSite(String, &'static str),
    /// A zip archive.
    #[error(
        "{path}: this is a zip archive (the CDS zips some downloads), not a wind file: unzip it and read {member}"
    )]
    Zip {
        /// The file.
        path: String,
        /// Which member looks like the data.
        member: String,
    },
    /// The file cannot be opened.
    #[error("{path}: cannot read: {message}")]
    Io {
        /// The file.
        path: String,
        /// The system's message.
        message: String,
    },
}

/// A wind file's format, from its first bytes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum WindFormat {
    /// NetCDF-3 (classic, 64-bit offset or CDF-5).
    NetCdf3,
    /// NetCDF-4 (an HDF5 file).
    NetCdf4,
    /// GRIB edition 1 or 2.
    Grib,
    /// A zip archive.
    Zip,
    /// Anything else: read as the long CSV format.
    Csv,
}

impl WindFormat {
    /// Whether the format is a grid read at a site.
    pub fn is_gridded(self) -> bool {
        matches!(self, Self::NetCdf3 | Self::NetCdf4 | Self::Grib)
    }

    fn name(self) -> &'static str {
        match self {
            Self::NetCdf3 | Self::NetCdf4 => "NetCDF",
            Self::Grib => "GRIB",
            Self::Zip => "zip",
            Self::Csv => "CSV",
        }
    }
}

/// The format of `magic`, a file's first bytes.
pub fn format_of(magic: &[u8]) -> WindFormat {
    match magic {
        [b'C', b'D', b'F', 1 | 2 | 5, ..] => WindFormat::NetCdf3,
        [0x89, b'H', b'D', b'F', ..] => WindFormat::NetCdf4,
        [b'G', b'R', b'I', b'B', ..] => WindFormat::Grib,
        [b'P', b'K', 3, 4, ..] | [b'P', b'K', 5, 6, ..] => WindFormat::Zip,
        _ => WindFormat::Csv,
    }
}

/// The format of the file at `path`, from its first bytes.
pub fn detect_format(path: &Path) -> Result<WindFormat, WindFileError> {
    let io = |e: std::io::Error| WindFileError::Io { path: path.display().to_string(), message: e.to_string() };
    let mut magic = Vec::with_capacity(8);
    std::fs::File::open(path).map_err(io)?.take(8).read_to_end(&mut magic).map_err(io)?;
    Ok(format_of(&magic))
}

/// Whether `path` holds a gridded file (NetCDF or GRIB) that needs a site.
pub fn is_gridded(path: &Path) -> bool {
    detect_format(path).is_ok_and(WindFormat::is_gridded)
}

/// Whether `path` holds a NetCDF or GRIB file (by content).
pub fn is_netcdf(path: &Path) -> bool {
    is_gridded(path)
}

/// A series read from a file, with its comment lines (`notice: …` among them) and, for gridded
/// files, what the file holds.
#[derive(Debug, Clone)]
pub struct WindRead {
    /// The profiles.
    pub series: WindSeries,
    /// Comment lines; notices start with `notice:`.
    pub comments: Vec<String>,
    /// What a NetCDF or GRIB file holds (None for CSV).
    pub info: Option<WindFileInfo>,
}

/// Reads the series in `path`, whatever its format, at `site` with `options`.
pub fn read_wind_file(path: &Path, site: Option<&Era5Site>, options: &Era5Options) -> Result<WindRead, WindFileError> {
    let format = detect_format(path)?;
    let source = path.display().to_string();
    let gridded = |site: Option<&Era5Site>| site.copied().ok_or(WindFileError::NoSite(source.clone(), format.name()));
    let read = match format {
        WindFormat::Csv => {
            refuse_member(options, &source)?;
            let (series, comments) = read_wind_csv_path(path)?;
            return Ok(WindRead { series, comments, info: None });
        }
        WindFormat::Zip => {
            let bytes =
                std::fs::read(path).map_err(|e| WindFileError::Io { path: source.clone(), message: e.to_string() })?;
            return Err(WindFileError::Zip { path: source.clone(), member: zip_data_member(&bytes) });
        }
        WindFormat::NetCdf3 | WindFormat::NetCdf4 | WindFormat::Grib => {
            read_gridded_path(path, format, &gridded(site)?, options)?
        }
    };
    Ok(gridded_read(read, &source))
}

/// The NetCDF or GRIB file at `path` read at `site`.
#[cfg(feature = "era5")]
fn read_gridded_path(
    path: &Path,
    format: WindFormat,
    site: &Era5Site,
    options: &Era5Options,
) -> Result<SiteRead, WindFileError> {
    Ok(match format {
        WindFormat::Grib => read_grib_path(path, site, options)?,
        _ => read_era5_path_with(path, site, options)?,
    })
}

/// Without the readers, a gridded file is refused by its format.
#[cfg(not(feature = "era5"))]
fn read_gridded_path(
    path: &Path,
    format: WindFormat,
    _: &Era5Site,
    _: &Era5Options,
) -> Result<SiteRead, WindFileError> {
    Err(WindFileError::NoReader(path.display().to_string(), format.name()))
}

/// The latitudes and longitudes of the gridded file at `path`, degrees (NetCDF coordinates, or
/// the first GRIB message's grid), without reading its fields.
pub fn grid_axes(path: &Path) -> Result<(Vec<f64>, Vec<f64>), WindFileError> {
    let format = detect_format(path)?;
    let source = path.display().to_string();
    if !format.is_gridded() {
        return Err(WindFileError::NotGridded(source, format.name()));
    }
    #[cfg(feature = "era5")]
    return Ok(match format {
        WindFormat::Grib => read_grib_grid_axes(path)?,
        _ => read_era5_grid_axes(path)?,
    });
    #[cfg(not(feature = "era5"))]
    Err(WindFileError::NoReader(source, format.name()))
}

/// A gridded file's reading with its comment lines.
fn gridded_read(read: SiteRead, source: &str) -> WindRead {
    let mut comments = vec![format!("ERA5 pressure levels ({}, {}) from {source}", read.info.format, read.info.layout)];
    comments.extend(read.notices.iter().map(|n| format!("notice: {n}")));
    WindRead { series: read.series, comments, info: Some(read.info) }
}

/// Every ensemble member of the gridded file at `path` at `site`, each read as
/// `options.member = N` would read it, the file read from disk once; empty for a file without
/// members (and for CSV).
pub fn read_wind_members(
    path: &Path,
    site: Option<&Era5Site>,
    options: &Era5Options,
) -> Result<Vec<(i64, WindRead)>, WindFileError> {
    let format = detect_format(path)?;
    if !format.is_gridded() {
        return Ok(Vec::new());
    }
    let source = path.display().to_string();
    let site = site.copied().ok_or(WindFileError::NoSite(source.clone(), format.name()))?;
    let bytes = std::fs::read(path).map_err(|e| WindFileError::Io { path: source.clone(), message: e.to_string() })?;
    let read = |options: &Era5Options| read_gridded_bytes(&bytes, &source, format, &site, options);
    let members = read(&Era5Options { member: None, first_member: true, ..*options })?.info.members;
    members
        .into_iter()
        .map(|member| Ok((member, gridded_read(read(&Era5Options { member: Some(member), ..*options })?, &source))))
        .collect()
}

/// NetCDF or GRIB contents `bytes` read at `site`; `source` names them in errors.
#[cfg(feature = "era5")]
fn read_gridded_bytes(
    bytes: &[u8],
    source: &str,
    format: WindFormat,
    site: &Era5Site,
    options: &Era5Options,
) -> Result<SiteRead, WindFileError> {
    Ok(match format {
        WindFormat::Grib => read_grib_bytes(bytes, source, site, options)?,
        _ => read_era5_bytes_with(bytes, source, site, options)?,
    })
}

/// Without the readers, gridded contents are refused by their format.
#[cfg(not(feature = "era5"))]
fn read_gridded_bytes(
    _: &[u8],
    source: &str,
    format: WindFormat,
    _: &Era5Site,
    _: &Era5Options,
) -> Result<SiteRead, WindFileError> {
    Err(WindFileError::NoReader(source.to_string(), format.name()))
}

/// A wind file surveyed for a replay: what its checks need ([`SeriesSurvey`]), its
/// comment lines, and how to read its profiles in the survey's range. A CSV file is read twice, a
/// profile at a time — the survey, then the replay — so that a decade of hourly profiles is never
/// held; a NetCDF or GRIB file, read whole by its reader (a month at a site is small), is held.
#[derive(Debug)]
pub struct SurveyedWind {
    /// What the checks of the replay need.
    pub survey: SeriesSurvey,
    /// Comment lines; notices start with `notice:`.
    pub comments: Vec<String>,
    source: Surveyed,
}

#[derive(Debug)]
enum Surveyed {
    Held(WindSeries),
    Csv(PathBuf),
}

/// Surveys the series in `path` (as [`read_wind_file`] reads it) into `survey`; `tap` sees every
/// byte of the file once, in order (the caller hashes it for the provenance).
pub fn survey_wind_file(
    path: &Path,
    site: Option<&Era5Site>,
    options: &Era5Options,
    mut survey: SeriesSurvey,
    tap: &mut dyn FnMut(&[u8]),
) -> Result<SurveyedWind, WindFileError> {
    let source_name = path.display().to_string();
    let io = |e: std::io::Error| WindFileError::Io { path: source_name.clone(), message: e.to_string() };
    if detect_format(path)? != WindFormat::Csv {
        let read = read_wind_file(path, site, options)?;
        read.series.instants().iter().for_each(|i| survey.add(i));
        let mut file = std::fs::File::open(path).map_err(io)?;
        let mut buffer = vec![0u8; 1 << 20];
        loop {
            match file.read(&mut buffer) {
                Ok(0) => break,
                Ok(n) => tap(&buffer[..n]),
                Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
                Err(e) => return Err(io(e)),
            }
        }
        return Ok(SurveyedWind { survey, comments: read.comments, source: Surveyed::Held(read.series) });
    }
    refuse_member(options, &source_name)?;
    let file =
        std::fs::File::open(path).map_err(|error| WindCsvError::Io { source_name: source_name.clone(), error })?;
    let comments = survey_wind_csv(Tap { inner: file, tap }, &source_name, &mut survey)?;
    Ok(SurveyedWind { survey, comments, source: Surveyed::Csv(path.to_path_buf()) })
}

/// A CSV series has no ensemble members: a member asked of it is refused, as `--members all` is,
/// not ignored.
fn refuse_member(options: &Era5Options, source_name: &str) -> Result<(), WindFileError> {
    match options.member {
        Some(member) => Err(Era5Error::NoMembers { source_name: source_name.to_string(), member }.into()),
        None => Ok(()),
    }
}

/// A reader that shows every byte it reads to `tap`.
struct Tap<'a, R> {
    inner: R,
    tap: &'a mut dyn FnMut(&[u8]),
}

impl<R: Read> Read for Tap<'_, R> {
    fn read(&mut self, buffer: &mut [u8]) -> std::io::Result<usize> {
        let n = self.inner.read(buffer)?;
        (self.tap)(&buffer[..n]);
        Ok(n)
    }
}

impl SurveyedWind {
    /// The profiles in the survey's range, in time order: a held series handed over one at a
    /// time, a CSV file read again as the replay goes.
    pub fn instants(self) -> Result<Box<InstantStream<'static>>, WindFileError> {
        self.instants_with(|path| std::fs::File::open(path))
    }

    /// [`Self::instants`] with the CSV file opened by `open` (a test counts what is read).
    pub fn instants_with<R: Read + Send + 'static>(
        self,
        open: impl FnOnce(&Path) -> std::io::Result<R>,
    ) -> Result<Box<InstantStream<'static>>, WindFileError> {
        let (range, expected) = (self.survey.range, self.survey.selected);
        let path = match self.source {
            Surveyed::Held(series) => {
                return Ok(Box::new(series.into_instants().into_iter().filter(move |i| range.contains(i.time)).map(Ok)))
            }
            Surveyed::Csv(path) => path,
        };
        let source_name = path.display().to_string();
        let file = open(&path).map_err(|error| WindCsvError::Io { source_name: source_name.clone(), error })?;
        let reader = WindCsvReader::new(std::io::BufReader::with_capacity(1 << 16, file), &source_name)?;
        let selected = reader.filter(move |i| i.as_ref().map_or(true, |i| range.contains(i.time)));
        Ok(Box::new(Prefetch::new(Expected { inner: selected, expected, seen: 0, source_name })))
    }
}

/// Profiles a `Prefetch` reads ahead of the replay: one default batch (about 50 kB hourly).
pub const PREFETCH_PROFILES: usize = 64;

/// An iterator run on its own thread, at most [`PREFETCH_PROFILES`] items ahead: the CSV's second
/// reading (a sixth of a decade's CPU) overlaps the solves instead of coming between batches.
struct Prefetch<T> {
    items: Option<std::sync::mpsc::Receiver<T>>,
    thread: Option<std::thread::JoinHandle<()>>,
}

impl<T: Send + 'static> Prefetch<T> {
    fn new(inner: impl Iterator<Item = T> + Send + 'static) -> Self {
        let (send, items) = std::sync::mpsc::sync_channel(PREFETCH_PROFILES);
        // The thread ends at the end of `inner` or when the receiver is gone (a stopped replay).
        let thread =
            std::thread::spawn(move || inner.map(|item| send.send(item)).take_while(Result::is_ok).for_each(drop));
        Self { items: Some(items), thread: Some(thread) }
    }
}

impl<T> Iterator for Prefetch<T> {
    type Item = T;

    fn next(&mut self) -> Option<T> {
        let item = self.items.as_ref()?.recv().ok();
        if item.is_none() {
            // The end, or the reader panicked: pass the panic on rather than end the series early.
            if let Some(Err(panic)) = self.thread.take().map(std::thread::JoinHandle::join) {
                std::panic::resume_unwind(panic);
            }
        }
        item
    }
}

impl<T> Drop for Prefetch<T> {
    fn drop(&mut self) {
        // Hang up first, so that a reader blocked on a full channel ends, then wait for it.
        drop(self.items.take());
        if let Some(thread) = self.thread.take() {
            let _ = thread.join();
        }
    }
}

/// The profiles of a file read a second time: as many as the survey counted, or an error if the
/// file changed in between (it would otherwise replay other profiles than it was checked for).
struct Expected<I> {
    inner: I,
    expected: usize,
    seen: usize,
    source_name: String,
}

impl<I: Iterator<Item = Result<WindInstant, WindCsvError>>> Iterator for Expected<I> {
    type Item = Result<WindInstant, StreamError>;

    fn next(&mut self) -> Option<Self::Item> {
        if self.seen >= self.expected {
            // The last profile in the range is read: the rest of the file is not needed.
            return None;
        }
        self.seen += 1;
        match self.inner.next() {
            Some(item) => Some(item.map_err(Into::into)),
            None => {
                let message =
                    format!("{}: the file changed during the replay (fewer profiles than checked)", self.source_name);
                self.seen = self.expected;
                Some(Err(message.into()))
            }
        }
    }
}

/// The ensemble members of `path` (empty for CSV and files without members).
pub fn ensemble_members(
    path: &Path,
    site: Option<&Era5Site>,
    options: &Era5Options,
) -> Result<Vec<i64>, WindFileError> {
    let options = Era5Options { member: None, first_member: true, ..*options };
    Ok(read_wind_file(path, site, &options)?.info.map(|i| i.members).unwrap_or_default())
}

/// Reads the series in `path` (CSV, NetCDF or GRIB at `site`), with the comment lines.
pub fn read_wind_series(path: &Path, site: Option<&Era5Site>) -> Result<(WindSeries, Vec<String>), WindFileError> {
    let read = read_wind_file(path, site, &Era5Options::default())?;
    Ok((read.series, read.comments))
}

/// The member of a zip archive that looks like the data (a NetCDF or GRIB name, else the
/// largest), named for the error message.
pub fn zip_data_member(bytes: &[u8]) -> String {
    let u16_at = |i: usize| bytes.get(i..i + 2).map(|b| u16::from_le_bytes([b[0], b[1]]) as usize);
    let u32_at = |i: usize| bytes.get(i..i + 4).map(|b| u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as usize);
    // (name, uncompressed size) from the central directory.
    let mut members: Vec<(String, usize)> = Vec::new();
    if let Some(end) = bytes.windows(4).rposition(|w| w == [b'P', b'K', 5, 6]) {
        let (count, mut at) = (u16_at(end + 10).unwrap_or(0), u32_at(end + 16).unwrap_or(usize::MAX));
        for _ in 0..count {
            if bytes.get(at..at + 4) != Some(&[b'P', b'K', 1, 2][..]) {
                break;
            }
            let (Some(size), Some(n), Some(extra), Some(comment)) =
                (u32_at(at + 24), u16_at(at + 28), u16_at(at + 30), u16_at(at + 32))
            else {
                break;
            };
            let Some(name) = bytes.get(at + 46..at + 46 + n) else { break };
            members.push((String::from_utf8_lossy(name).into_owned(), size));
            at += 46 + n + extra + comment;
        }
    }
    let data_like = |n: &str| {
        let n = n.to_ascii_lowercase();
        [".nc", ".nc4", ".netcdf", ".grib", ".grb", ".grib1", ".grib2", ".grb2"].iter().any(|e| n.ends_with(e))
    };
    let mut data: Vec<&(String, usize)> = members.iter().filter(|m| data_like(&m.0)).collect();
    if data.is_empty() {
        data = members.iter().collect();
    }
    data.sort_by_key(|m| std::cmp::Reverse(m.1));
    match (data.first(), members.len()) {
        (Some(m), 1) => format!("its only member `{}`", m.0),
        (Some(m), n) => format!("its member `{}` (the largest data-like of {n} members)", m.0),
        (None, _) => "the NetCDF or GRIB file inside".to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A build without the ERA5 readers refuses a NetCDF or GRIB file by name and by the feature
    /// that reads it, and reads CSV as before (CI runs this with `--no-default-features`).
    #[cfg(not(feature = "era5"))]
    #[test]
    fn gridded_files_are_refused_without_the_readers() {
        let root = Path::new(env!("CARGO_MANIFEST_DIR"));
        let site = Era5Site { latitude_deg: 51.0, longitude_deg: 10.0, ground_altitude_m: 0.0 };
        for (file, format) in
            [("tests/data/era5/euroc-2022-10-new-cds.nc", "NetCDF"), ("tests/data/era5/euroc-ensemble.grib1", "GRIB")]
        {
            let path = root.join(file);
            let error = read_wind_file(&path, Some(&site), &Era5Options::default()).unwrap_err().to_string();
            assert_eq!(
                error,
                format!(
                    "{}: a {format} file, and this build has no ERA5 reader (build with the Cargo feature `era5`)",
                    path.display()
                )
            );
            assert!(grid_axes(&path).unwrap_err().to_string().ends_with("the Cargo feature `era5`)"));
        }
        let (series, _) =
            read_wind_series(&root.join("scenarios/wind/siziwangqi-2019-07-synthetic.csv"), None).unwrap();
        assert_eq!(series.len(), 124);
    }

    #[test]
    fn formats_by_magic() {
        assert_eq!(format_of(b"CDF\x01\0\0"), WindFormat::NetCdf3);
        assert_eq!(format_of(b"CDF\x02\0\0"), WindFormat::NetCdf3);
        assert_eq!(format_of(b"\x89HDF\r\n\x1a\n"), WindFormat::NetCdf4);
        assert_eq!(format_of(b"GRIB\0\0\0\x01"), WindFormat::Grib);
        assert_eq!(format_of(b"PK\x03\x04"), WindFormat::Zip);
        assert_eq!(format_of(b"time,altitude_m"), WindFormat::Csv);
        assert_eq!(format_of(b""), WindFormat::Csv);
    }
}
