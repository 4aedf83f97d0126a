//! Where a climatology's profiles come from, streamed a site and a stretch of years at a time
//! (never the whole period at once):
//! - wind-series CSV files, one site each (named by the file's stem): read a profile at a time;
//! - ERA5 pressure-level files as the CDS delivers them (NetCDF or GRIB, typically one a month
//!   over a region), read at every grid point of a region or at listed sites by the existing
//!   site readers ([`crate::io::wind_file::read_wind_file`]), one file at a time;
//! - a Zarr store (v2 or v3) of ERA5 pressure levels ([`crate::io::zarr`]), read a time chunk at
//!   a time.
//!
//! The gridded readers decode a whole file for each site they read it at: fine for a few
//! sites, slow for a large region from many files (a Zarr store then reads only its chunks).

use super::plan::ClimatologyError;
use super::units::{Site, Unit};
use crate::io::era5::{Era5Options, Era5Site};
use crate::io::wind_csv::WindCsvReader;
use crate::io::wind_file::{detect_format, read_wind_file, WindFormat};
use crate::weather::series::WindInstant;
use chrono::{DateTime, Datelike, Utc};
use std::ops::RangeInclusive;
use std::path::{Path, PathBuf};

/// Which points to compute at.
#[derive(Debug, Clone, PartialEq)]
pub enum SiteSelection {
    /// The scenario's site (or, for CSV files, one site per file at the scenario's coordinates).
    Scenario,
    /// Every grid point inside the box: latitudes `lat_deg.0 … lat_deg.1`, longitudes
    /// `lon_deg.0 … lon_deg.1`, degrees (bounds included, either order).
    Region {
        /// Latitude bounds, degrees north.
        lat_deg: (f64, f64),
        /// Longitude bounds, degrees east.
        lon_deg: (f64, f64),
    },
    /// Named points (for CSV files: matched to the files by name).
    Sites(Vec<Site>),
}

impl std::str::FromStr for SiteSelection {
    type Err = ClimatologyError;

    /// `LAT0:LAT1,LON0:LON1`, degrees.
    fn from_str(text: &str) -> Result<Self, Self::Err> {
        let bad = || {
            ClimatologyError::Input(format!(
                "region `{text}`: expected LAT0:LAT1,LON0:LON1 in degrees (e.g. 39:40,-9:-8)"
            ))
        };
        let (lat, lon) = text.split_once(',').ok_or_else(bad)?;
        let pair = |s: &str| -> Result<(f64, f64), ClimatologyError> {
            let (a, b) = s.split_once(':').ok_or_else(bad)?;
            let (a, b): (f64, f64) = (a.trim().parse().map_err(|_| bad())?, b.trim().parse().map_err(|_| bad())?);
            if a.is_finite() && b.is_finite() {
                Ok((a.min(b), a.max(b)))
            } else {
                Err(bad())
            }
        };
        let (lat_deg, lon_deg) = (pair(lat)?, pair(lon)?);
        if lat_deg.0 < -90.0 || lat_deg.1 > 90.0 {
            return Err(bad());
        }
        Ok(Self::Region { lat_deg, lon_deg })
    }
}

/// Reads a sites file: CSV with a header `name,latitude_deg,longitude_deg[,ground_altitude_m]`
/// (`ground_default_m` where the column or the value is missing).
pub fn read_sites(path: &Path, ground_default_m: f64) -> Result<Vec<Site>, ClimatologyError> {
    let shown = path.display().to_string();
    let mut reader = csv::ReaderBuilder::new()
        .comment(Some(b'#'))
        .trim(csv::Trim::All)
        .from_path(path)
        .map_err(|e| ClimatologyError::Input(format!("{shown}: cannot read: {e}")))?;
    let header = reader.headers().map_err(|e| ClimatologyError::Input(format!("{shown}: {e}")))?.clone();
    let column = |name: &str| header.iter().position(|h| h == name);
    let (Some(name_at), Some(lat_at), Some(lon_at)) = (column("name"), column("latitude_deg"), column("longitude_deg"))
    else {
        return Err(ClimatologyError::Input(format!(
            "{shown}: the header must name the columns name, latitude_deg, longitude_deg (and optionally \
             ground_altitude_m); it has: {}",
            header.iter().collect::<Vec<_>>().join(", ")
        )));
    };
    let ground_at = column("ground_altitude_m");
    let mut sites: Vec<Site> = Vec::new();
    for (k, record) in reader.records().enumerate() {
        let record = record.map_err(|e| ClimatologyError::Input(format!("{shown}: {e}")))?;
        let line = record.position().map_or(k as u64 + 2, |p| p.line());
        let number = |at: usize, key: &str, range: RangeInclusive<f64>| -> Result<f64, ClimatologyError> {
            let text = record.get(at).unwrap_or("");
            text.parse::<f64>().ok().filter(|v| range.contains(v)).ok_or_else(|| {
                ClimatologyError::Input(format!(
                    "{shown}, line {line}: `{key}` = `{text}` is not a number in {}…{}",
                    range.start(),
                    range.end()
                ))
            })
        };
        let name = record.get(name_at).unwrap_or("").to_string();
        if name.is_empty() || sites.iter().any(|s| s.name == name) {
            return Err(ClimatologyError::Input(format!("{shown}, line {line}: `name` `{name}` is empty or repeated")));
        }
        let ground_altitude_m = match ground_at.and_then(|at| record.get(at)).filter(|t| !t.is_empty()) {
            Some(_) => number(ground_at.unwrap_or(0), "ground_altitude_m", -500.0..=9000.0)?,
            None => ground_default_m,
        };
        sites.push(Site {
            name,
            latitude_deg: number(lat_at, "latitude_deg", -90.0..=90.0)?,
            longitude_deg: number(lon_at, "longitude_deg", -360.0..=360.0)?,
            ground_altitude_m,
        });
    }
    if sites.is_empty() {
        return Err(ClimatologyError::Input(format!("{shown}: no sites")));
    }
    Ok(sites)
}

/// A gridded file and the valid times it covers.
#[derive(Debug, Clone, PartialEq)]
struct GriddedFile {
    path: PathBuf,
    first: DateTime<Utc>,
    last: DateTime<Utc>,
    identity: String,
}

#[derive(Debug)]
enum Kind {
    Csv(Vec<PathBuf>),
    Gridded {
        files: Vec<GriddedFile>,
        options: Era5Options,
    },
    #[cfg(feature = "zarr")]
    Zarr {
        store: Box<crate::io::zarr::ZarrStore>,
        options: Era5Options,
        identity: String,
    },
}

/// The climatology's wind input, opened and checked: its sites, the years it covers, and the
/// profiles of a site over a stretch of years as a stream.
#[derive(Debug)]
pub struct WindSource {
    kind: Kind,
    sites: Vec<Site>,
    years: RangeInclusive<i32>,
}

/// A stream of profiles in time order.
pub type ProfileStream<'a> = Box<dyn Iterator<Item = Result<WindInstant, ClimatologyError>> + 'a>;

/// What identifies a file's contents cheaply: its path, length and modification time.
fn file_identity(path: &Path) -> Result<String, ClimatologyError> {
    let meta = std::fs::metadata(path)
        .map_err(|e| ClimatologyError::Input(format!("{}: cannot read: {e}", path.display())))?;
    let modified = meta.modified().ok().and_then(|t| t.duration_since(std::time::UNIX_EPOCH).ok());
    Ok(format!("{} {} bytes, modified {:?}", path.display(), meta.len(), modified.map(|d| d.as_nanos())))
}

/// Whether `path` is a Zarr store (a folder with `zarr.json`, `.zgroup` or `.zmetadata`).
pub fn is_zarr_store(path: &Path) -> bool {
    path.is_dir() && ["zarr.json", ".zgroup", ".zmetadata"].iter().any(|f| path.join(f).is_file())
}

/// `paths` with every `*` / `?` pattern in a file name expanded (sorted), others kept as given.
pub fn expand_globs(paths: &[PathBuf]) -> Result<Vec<PathBuf>, ClimatologyError> {
    let mut out = Vec::new();
    for path in paths {
        let name = path.file_name().map(|n| n.to_string_lossy().to_string()).unwrap_or_default();
        if !name.contains(['*', '?']) || path.exists() {
            out.push(path.clone());
            continue;
        }
        let folder = path.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
        let entries = std::fs::read_dir(folder)
            .map_err(|e| ClimatologyError::Input(format!("{}: cannot list: {e}", folder.display())))?;
        let mut found: Vec<PathBuf> = entries
            .filter_map(Result::ok)
            .filter(|e| wildcard(&name, &e.file_name().to_string_lossy()))
            .map(|e| folder.join(e.file_name()))
            .collect();
        if found.is_empty() {
            return Err(ClimatologyError::Input(format!("{}: no file matches", path.display())));
        }
        found.sort();
        out.extend(found);
    }
    Ok(out)
}

/// Whether `text` matches `pattern` (`*` any run, `?` any one character).
fn wildcard(pattern: &str, text: &str) -> bool {
    let (p, t): (Vec<char>, Vec<char>) = (pattern.chars().collect(), text.chars().collect());
    let (mut pi, mut ti, mut star, mut mark) = (0, 0, None, 0);
    while ti < t.len() {
        if pi < p.len() && (p[pi] == '?' || p[pi] == t[ti]) {
            pi += 1;
            ti += 1;
        } else if pi < p.len() && p[pi] == '*' {
            star = Some(pi);
            mark = ti;
            pi += 1;
        } else if let Some(s) = star {
            pi = s + 1;
            mark += 1;
            ti = mark;
        } else {
            return false;
        }
    }
    p[pi..].iter().all(|&c| c == '*')
}

fn input_error(context: &str, e: impl std::fmt::Display) -> ClimatologyError {
    ClimatologyError::Input(format!("{context}: {e}"))
}

impl WindSource {
    /// Opens `paths` (after [`expand_globs`]): one Zarr store, or gridded files (NetCDF / GRIB),
    /// or CSV series; `selection` chooses the sites, `scenario_site` gives the defaults (name,
    /// coordinates, winch altitude). Every file is checked here (gridded ones read at the first
    /// site to learn their times), so that bad input fails before any work.
    pub fn open(
        paths: &[PathBuf],
        selection: &SiteSelection,
        scenario_site: &Site,
        options: Era5Options,
    ) -> Result<Self, ClimatologyError> {
        let paths = expand_globs(paths)?;
        let Some(first) = paths.first() else {
            return Err(ClimatologyError::Input("no wind input given".into()));
        };
        if is_zarr_store(first) {
            if paths.len() > 1 {
                return Err(ClimatologyError::Input(format!(
                    "{}: a Zarr store is read alone; {} more inputs given",
                    first.display(),
                    paths.len() - 1
                )));
            }
            return Self::open_zarr(first, selection, scenario_site, options);
        }
        let formats: Vec<WindFormat> = paths
            .iter()
            .map(|p| detect_format(p).map_err(|e| input_error(&p.display().to_string(), e)))
            .collect::<Result<_, _>>()?;
        if formats.iter().all(|f| *f == WindFormat::Csv) {
            return Self::open_csv(paths, selection, scenario_site);
        }
        if let Some(k) = formats.iter().position(|f| !f.is_gridded()) {
            return Err(ClimatologyError::Input(format!(
                "{}: a {:?} file among gridded files: give either CSV series or ERA5 files",
                paths[k].display(),
                formats[k]
            )));
        }
        Self::open_gridded(paths, selection, scenario_site, options)
    }

    fn open_csv(paths: Vec<PathBuf>, selection: &SiteSelection, default: &Site) -> Result<Self, ClimatologyError> {
        let stem = |p: &Path| p.file_stem().map_or("site".to_string(), |s| s.to_string_lossy().to_string());
        let sites: Vec<Site> = match selection {
            SiteSelection::Region { .. } => {
                return Err(ClimatologyError::Input(
                    "--region needs gridded input (ERA5 files or a Zarr store); CSV series are one site each".into(),
                ))
            }
            SiteSelection::Scenario if paths.len() == 1 => vec![default.clone()],
            SiteSelection::Scenario => paths.iter().map(|p| Site { name: stem(p), ..default.clone() }).collect(),
            SiteSelection::Sites(list) => paths
                .iter()
                .map(|p| {
                    list.iter().find(|s| s.name == stem(p)).cloned().ok_or_else(|| {
                        ClimatologyError::Input(format!(
                            "{}: no site named `{}` in the sites file (CSV series are matched to sites by file stem)",
                            p.display(),
                            stem(p)
                        ))
                    })
                })
                .collect::<Result<_, _>>()?,
        };
        check_unique(&sites)?;
        // One pass over each file for its years (and its errors, before any work).
        let mut years: Option<RangeInclusive<i32>> = None;
        for path in &paths {
            let mut first_last: Option<(i32, i32)> = None;
            for instant in csv_stream(path)? {
                let year = instant?.time.year();
                first_last = Some((first_last.map_or(year, |f| f.0), year));
            }
            let (a, b) = first_last.ok_or_else(|| input_error(&path.display().to_string(), "no profiles"))?;
            years = Some(years.map_or(a..=b, |y| (*y.start()).min(a)..=(*y.end()).max(b)));
        }
        let years = years.ok_or_else(|| ClimatologyError::Input("no wind input given".into()))?;
        Ok(Self { kind: Kind::Csv(paths), sites, years })
    }

    fn open_gridded(
        mut paths: Vec<PathBuf>,
        selection: &SiteSelection,
        default: &Site,
        options: Era5Options,
    ) -> Result<Self, ClimatologyError> {
        paths.dedup();
        let sites = match selection {
            SiteSelection::Scenario => vec![default.clone()],
            SiteSelection::Sites(list) => list.clone(),
            SiteSelection::Region { lat_deg, lon_deg } => {
                let (lats, lons) = grid_axes(&paths[0])?;
                region_sites(&lats, &lons, *lat_deg, *lon_deg, default.ground_altitude_m, &paths[0])?
            }
        };
        check_unique(&sites)?;
        let mut files = Vec::with_capacity(paths.len());
        for path in &paths {
            let read = read_wind_file(path, Some(&era5_site(&sites[0])), &options)
                .map_err(|e| input_error(&format!("{} (site {})", path.display(), sites[0].name), e))?;
            files.push(GriddedFile {
                path: path.clone(),
                first: read.series.start(),
                last: read.series.end(),
                identity: file_identity(path)?,
            });
        }
        files.sort_by_key(|f| f.first);
        if let Some(pair) = files.windows(2).find(|w| w[1].first <= w[0].last) {
            return Err(ClimatologyError::Input(format!(
                "{} and {} overlap in time ({} … {} and {} … {}): give each month once",
                pair[0].path.display(),
                pair[1].path.display(),
                pair[0].first,
                pair[0].last,
                pair[1].first,
                pair[1].last
            )));
        }
        let years = files[0].first.year()..=files[files.len() - 1].last.year();
        Ok(Self { kind: Kind::Gridded { files, options }, sites, years })
    }

    #[cfg(feature = "zarr")]
    fn open_zarr(
        path: &Path,
        selection: &SiteSelection,
        default: &Site,
        options: Era5Options,
    ) -> Result<Self, ClimatologyError> {
        let store = crate::io::zarr::ZarrStore::open(path).map_err(|e| ClimatologyError::Input(e.to_string()))?;
        let sites = match selection {
            SiteSelection::Scenario => vec![default.clone()],
            SiteSelection::Sites(list) => list.clone(),
            SiteSelection::Region { lat_deg, lon_deg } => region_sites(
                store.latitudes_deg(),
                store.longitudes_deg(),
                *lat_deg,
                *lon_deg,
                default.ground_altitude_m,
                path,
            )?,
        };
        check_unique(&sites)?;
        let times = store.times();
        let (Some(first), Some(last)) = (times.first(), times.last()) else {
            return Err(ClimatologyError::Input(format!("{}: the store has no times", path.display())));
        };
        let years = first.year()..=last.year();
        let identity = store.identity();
        Ok(Self { kind: Kind::Zarr { store: Box::new(store), options, identity }, sites, years })
    }

    #[cfg(not(feature = "zarr"))]
    fn open_zarr(path: &Path, _: &SiteSelection, _: &Site, _: Era5Options) -> Result<Self, ClimatologyError> {
        Err(ClimatologyError::Input(format!("{}: Zarr stores need the `zarr` feature", path.display())))
    }

    /// The sites, in the run's order.
    pub fn sites(&self) -> &[Site] {
        &self.sites
    }

    /// The calendar years the input covers (UTC).
    pub fn years(&self) -> RangeInclusive<i32> {
        self.years.clone()
    }

    /// What identifies the inputs of `unit` (paths, lengths, modification times; the store's
    /// metadata), recorded in its part file.
    pub fn unit_inputs(&self, unit: Unit) -> Result<String, ClimatologyError> {
        Ok(match &self.kind {
            Kind::Csv(paths) => file_identity(&paths[unit.site])?,
            Kind::Gridded { files, options } => {
                let used: Vec<&str> = files
                    .iter()
                    .filter(|f| f.first.year() <= unit.year && f.last.year() >= unit.year)
                    .map(|f| f.identity.as_str())
                    .collect();
                format!("{options:?}; {}", used.join("; "))
            }
            #[cfg(feature = "zarr")]
            Kind::Zarr { identity, options, .. } => format!("{options:?}; {identity}"),
        })
    }

    /// The profiles of site `site` in the years `years`, in time order, read as they are used.
    pub fn profiles(&self, site: usize, years: RangeInclusive<i32>) -> Result<ProfileStream<'_>, ClimatologyError> {
        let wanted = years.clone();
        let keep = move |i: &Result<WindInstant, ClimatologyError>| {
            i.as_ref().map_or(true, |i| wanted.contains(&i.time.year()))
        };
        let year_range = years.clone();
        let past = move |i: &Result<WindInstant, ClimatologyError>| {
            i.as_ref().is_ok_and(|i| i.time.year() > *year_range.end())
        };
        match &self.kind {
            Kind::Csv(paths) => {
                let stream = csv_stream(&paths[site])?;
                Ok(Box::new(stream.take_while(move |i| !past(i)).filter(keep)))
            }
            Kind::Gridded { files, options } => {
                let at = era5_site(&self.sites[site]);
                let name = self.sites[site].name.clone();
                let options = *options;
                let chosen: Vec<PathBuf> = files
                    .iter()
                    .filter(|f| f.last.year() >= *years.start() && f.first.year() <= *years.end())
                    .map(|f| f.path.clone())
                    .collect();
                let per_file = chosen.into_iter().flat_map(move |path| {
                    let read = read_wind_file(&path, Some(&at), &options)
                        .map_err(|e| input_error(&format!("{} (site {name})", path.display()), e));
                    let items: Vec<Result<WindInstant, ClimatologyError>> = match read {
                        Ok(r) => r.series.into_instants().into_iter().map(Ok).collect(),
                        Err(e) => vec![Err(e)],
                    };
                    items
                });
                Ok(Box::new(per_file.filter(keep)))
            }
            #[cfg(feature = "zarr")]
            Kind::Zarr { store, options, .. } => {
                let stream = store
                    .site_stream(&era5_site(&self.sites[site]), options, years.clone())
                    .map_err(|e| ClimatologyError::Input(e.to_string()))?
                    .map(|r| r.map_err(|e| ClimatologyError::Input(e.to_string())));
                Ok(Box::new(stream))
            }
        }
    }
}

fn check_unique(sites: &[Site]) -> Result<(), ClimatologyError> {
    for (k, s) in sites.iter().enumerate() {
        if sites[..k].iter().any(|o| o.name == s.name) {
            return Err(ClimatologyError::Input(format!("site `{}` is given twice", s.name)));
        }
    }
    Ok(())
}

/// The scenario's site as the climatology's default site (`None` without its coordinates): its
/// `site.name`, else the grid-point name of its coordinates.
pub fn scenario_site(scenario: &crate::scenario::load::Scenario) -> Option<Site> {
    let (latitude_deg, longitude_deg) = scenario.site.latitude_deg.zip(scenario.site.longitude_deg)?;
    Some(Site {
        name: scenario.site.name.clone().unwrap_or_else(|| Site::grid_name(latitude_deg, longitude_deg)),
        latitude_deg,
        longitude_deg,
        ground_altitude_m: scenario.site.ground_altitude_m,
    })
}

/// The ERA5 reader's site of `site`.
pub fn era5_site(site: &Site) -> Era5Site {
    Era5Site {
        latitude_deg: site.latitude_deg,
        longitude_deg: site.longitude_deg,
        ground_altitude_m: site.ground_altitude_m,
    }
}

fn csv_stream(path: &Path) -> Result<impl Iterator<Item = Result<WindInstant, ClimatologyError>>, ClimatologyError> {
    let shown = path.display().to_string();
    let file = std::fs::File::open(path).map_err(|e| input_error(&shown, format!("cannot read: {e}")))?;
    let reader = WindCsvReader::new(std::io::BufReader::with_capacity(1 << 20, file), &shown)
        .map_err(|e| ClimatologyError::Input(e.to_string()))?;
    Ok(reader.map(|r| r.map_err(|e| ClimatologyError::Input(e.to_string()))))
}

/// Latitudes and longitudes of a gridded file's grid, degrees.
fn grid_axes(path: &Path) -> Result<(Vec<f64>, Vec<f64>), ClimatologyError> {
    crate::io::wind_file::grid_axes(path).map_err(|e| ClimatologyError::Input(e.to_string()))
}

/// The grid points inside the box, named by their coordinates, latitude-major (north first as
/// the grid runs).
pub fn region_sites(
    lats: &[f64],
    lons: &[f64],
    lat_deg: (f64, f64),
    lon_deg: (f64, f64),
    ground_altitude_m: f64,
    source: &Path,
) -> Result<Vec<Site>, ClimatologyError> {
    let inside = |v: f64, (a, b): (f64, f64)| v >= a - 1e-9 && v <= b + 1e-9;
    // The box's longitudes in the grid's convention (0…360 or −180…180).
    let wraps = lons.iter().any(|&l| l > 180.0);
    let lon_in = |l: f64| {
        let signed = if wraps && l > 180.0 { l - 360.0 } else { l };
        inside(l, lon_deg) || inside(signed, lon_deg)
    };
    let sites: Vec<Site> = lats
        .iter()
        .filter(|&&la| inside(la, lat_deg))
        .flat_map(|&la| {
            lons.iter().filter(|&&lo| lon_in(lo)).map(move |&lo| {
                let lon = if lo > 180.0 { lo - 360.0 } else { lo };
                Site { name: Site::grid_name(la, lon), latitude_deg: la, longitude_deg: lon, ground_altitude_m }
            })
        })
        .collect();
    if sites.is_empty() {
        return Err(ClimatologyError::Input(format!(
            "{}: no grid point inside the region {}…{}° N, {}…{}° E",
            source.display(),
            lat_deg.0,
            lat_deg.1,
            lon_deg.0,
            lon_deg.1
        )));
    }
    Ok(sites)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn regions_parse_and_wildcards_match() {
        let r: SiteSelection = "40:39,-9:-8".parse().unwrap();
        assert_eq!(r, SiteSelection::Region { lat_deg: (39.0, 40.0), lon_deg: (-9.0, -8.0) });
        for bad in ["39:40", "a:b,c:d", "39:40,-9", "-95:0,0:1"] {
            assert!(bad.parse::<SiteSelection>().unwrap_err().to_string().contains(bad), "{bad}");
        }
        assert!(wildcard("era5-*.nc", "era5-2019-07.nc"));
        assert!(wildcard("e?a*", "era5"));
        assert!(!wildcard("era5-*.nc", "era5-2019-07.grib"));
    }

    #[test]
    fn region_points_inside_the_box() {
        let sites = region_sites(
            &[40.0, 39.75, 39.5],
            &[350.75, 351.0, 351.25],
            (39.6, 40.0),
            (-9.0, -8.8),
            0.0,
            Path::new("f"),
        )
        .unwrap();
        let names: Vec<&str> = sites.iter().map(|s| s.name.as_str()).collect();
        assert_eq!(names, ["40.000N_9.000W", "39.750N_9.000W"]);
        assert_eq!(sites[0].longitude_deg, -9.0);
        assert!(region_sites(&[1.0], &[1.0], (2.0, 3.0), (0.0, 1.0), 0.0, Path::new("f")).is_err());
    }
}
