//! The NetCDF reader of ERA5 pressure levels (feature `era5`): NetCDF-3 (classic, 64-bit offset,
//! CDF-5) and NetCDF-4/HDF5 through the pure-Rust `netcdf-reader`, in the layouts the parent
//! module lists; a truncated HDF5 file is refused by its superblock's length before the reader
//! reports the missing data as missing variables. The site core (weights, altitudes, profiles) is
//! the parent module's, shared with the GRIB and Zarr readers.

use super::*;
use netcdf_reader::{NcFile, NcFormat, NcVariable};
use std::path::Path;

/// Reads the ERA5 file at `path` at `site`.
pub fn read_era5_path(path: &Path, site: &Era5Site) -> Result<WindSeries, Era5Error> {
    Ok(read_era5_path_with(path, site, &Era5Options::default())?.series)
}

/// Reads ERA5 file contents `bytes` at `site`; `source_name` names them in errors.
pub fn read_era5_bytes(bytes: &[u8], source_name: &str, site: &Era5Site) -> Result<WindSeries, Era5Error> {
    Ok(read_era5_bytes_with(bytes, source_name, site, &Era5Options::default())?.series)
}

/// Reads the NetCDF file at `path` at `site` with `options`.
pub fn read_era5_path_with(path: &Path, site: &Era5Site, options: &Era5Options) -> Result<SiteRead, Era5Error> {
    let source_name = path.display().to_string();
    if let Ok(bytes) = read_head(path) {
        let length_bytes = std::fs::metadata(path).map_or(0, |m| m.len());
        check_hdf5_length(&bytes, length_bytes, &source_name)?;
    }
    let file =
        NcFile::open(path).map_err(|e| Era5Error::Open { source_name: source_name.clone(), message: e.to_string() })?;
    Era5Reader { file: &file, source_name: &source_name }.read(site, options)
}

/// Reads NetCDF contents `bytes` at `site` with `options`; `source_name` names them in errors.
pub fn read_era5_bytes_with(
    bytes: &[u8],
    source_name: &str,
    site: &Era5Site,
    options: &Era5Options,
) -> Result<SiteRead, Era5Error> {
    check_hdf5_length(bytes, bytes.len() as u64, source_name)?;
    let file = NcFile::from_bytes(bytes)
        .map_err(|e| Era5Error::Open { source_name: source_name.to_string(), message: e.to_string() })?;
    Era5Reader { file: &file, source_name }.read(site, options)
}

/// The first bytes of the file at `path`, enough for an HDF5 superblock behind a user block.
fn read_head(path: &Path) -> std::io::Result<Vec<u8>> {
    use std::io::Read;
    let mut head = Vec::with_capacity(HDF5_HEAD_BYTES);
    std::fs::File::open(path)?.take(HDF5_HEAD_BYTES as u64).read_to_end(&mut head)?;
    Ok(head)
}

/// How far into a file an HDF5 superblock is looked for (offsets 0, 512, 1024, …).
const HDF5_HEAD_BYTES: usize = 64 * 1024;

/// The end-of-file address, bytes, of the HDF5 superblock in `head` (NetCDF-4 files are HDF5):
/// the superblock sits at offset 0, 512, 1024, 2048, …; its layout depends on its version
/// (0/1: end-of-file address after base and free-space addresses; 2/3: after base and extension
/// addresses). `None` when `head` holds no recognisable superblock (e.g. NetCDF-3).
pub fn hdf5_end_of_file_bytes(head: &[u8]) -> Option<u64> {
    const SIGNATURE: &[u8; 8] = b"\x89HDF\r\n\x1a\n";
    let mut at = 0usize;
    while at + 8 <= head.len() {
        if &head[at..at + 8] == SIGNATURE {
            let sb = &head[at..];
            let address = |offset: usize, size: usize| -> Option<u64> {
                let raw = sb.get(offset..offset + size)?;
                Some(raw.iter().rev().fold(0u64, |a, &b| (a << 8) | u64::from(b)))
            };
            let (size, base_at, eof_at) = match *sb.get(8)? {
                0 => {
                    let o = usize::from(*sb.get(13)?);
                    (o, 24, 24 + 2 * o)
                }
                1 => {
                    let o = usize::from(*sb.get(13)?);
                    (o, 28, 28 + 2 * o)
                }
                2 | 3 => {
                    let o = usize::from(*sb.get(9)?);
                    (o, 12, 12 + 2 * o)
                }
                _ => return None,
            };
            if !(1..=8).contains(&size) {
                return None;
            }
            let base = address(base_at, size)?;
            let eof = address(eof_at, size)?;
            // An undefined base (all ones) is not written by HDF5; treat base as the superblock's offset.
            let base = if base == u64::MAX >> (64 - 8 * size as u32) { at as u64 } else { base };
            return base.checked_add(eof);
        }
        at = if at == 0 { 512 } else { at * 2 };
    }
    None
}

/// Refuses an HDF5 (NetCDF-4) file shorter than its superblock says, before the reader reports
/// the missing data as missing variables.
fn check_hdf5_length(head: &[u8], length_bytes: u64, source_name: &str) -> Result<(), Era5Error> {
    match hdf5_end_of_file_bytes(head) {
        Some(expected_bytes) if length_bytes < expected_bytes => {
            Err(Era5Error::Truncated { source_name: source_name.to_string(), length_bytes, expected_bytes })
        }
        _ => Ok(()),
    }
}

const WIND_UNITS: [&str; 3] = ["m s**-1", "m s-1", "m/s"];
const GEOPOTENTIAL_UNITS: [&str; 3] = ["m**2 s**-2", "m2 s-2", "m^2/s^2"];
const TEMPERATURE_UNITS: [&str; 1] = ["K"];
const LEVEL_UNITS: [&str; 4] = ["hPa", "millibars", "mbar", "millibar"];
const LEVEL_NAMES: [&str; 3] = ["pressure_level", "level", "isobaricInhPa"];
const TIME_NAMES: [&str; 3] = ["valid_time", "time", "step"];

struct Era5Reader<'a> {
    file: &'a NcFile,
    source_name: &'a str,
}

/// A variable's values with its dimension names and sizes (row-major).
struct Array {
    dims: Vec<String>,
    shape: Vec<usize>,
    data: Vec<f64>,
}

impl Array {
    /// The flat index of the named indices (dimensions not named take index 0).
    fn flat(&self, at: &[(&str, usize)]) -> usize {
        let mut index = 0;
        for (d, name) in self.dims.iter().enumerate() {
            let i = at.iter().find(|(n, _)| n == name).map_or(0, |a| a.1);
            index = index * self.shape[d] + i;
        }
        index
    }
}

impl Era5Reader<'_> {
    fn invalid(&self, message: String) -> Era5Error {
        Era5Error::Invalid { source_name: self.source_name.to_string(), message }
    }

    /// The first of `names` that the file has.
    fn variable(&self, names: &[&str], hint: &str) -> Result<&NcVariable, Era5Error> {
        self.find(names).ok_or_else(|| Era5Error::MissingVariable {
            source_name: self.source_name.to_string(),
            variable: names[0].to_string(),
            hint: hint.to_string(),
        })
    }

    fn find(&self, names: &[&str]) -> Option<&NcVariable> {
        names.iter().find_map(|n| self.file.variable(n).ok())
    }

    fn units(&self, var: &NcVariable, accepted: &[&str]) -> Result<(), Era5Error> {
        let found = units_of(var);
        if accepted.contains(&found.trim()) {
            Ok(())
        } else {
            Err(Era5Error::Units {
                source_name: self.source_name.to_string(),
                variable: var.name().to_string(),
                found,
                expected: accepted.iter().map(|u| format!("`{u}`")).collect::<Vec<_>>().join(" or "),
            })
        }
    }

    fn array(&self, var: &NcVariable, raw: bool) -> Result<Array, Era5Error> {
        let data = if raw {
            self.file.read_variable_as_f64(var.name())
        } else {
            self.file.read_variable_unpacked_masked(var.name())
        }
        .map_err(|e| self.invalid(format!("cannot read `{}`: {e}", var.name())))?;
        Ok(Array {
            dims: var.dimensions().iter().map(|d| d.name.clone()).collect(),
            shape: var.dimensions().iter().map(|d| d.size as usize).collect(),
            data: data.iter().copied().collect(),
        })
    }

    /// Times in milliseconds from a CF `units` attribute, as UTC.
    fn time_values(&self, var: &NcVariable) -> Result<Array, Era5Error> {
        let units = units_of(var);
        if let Some(calendar) = var.attribute("calendar").and_then(|a| a.value.as_string()) {
            if !["standard", "gregorian", "proleptic_gregorian"].contains(&calendar.as_str()) {
                return Err(self.invalid(format!(
                    "`{}` uses calendar `{calendar}`; only the Gregorian calendar is supported",
                    var.name()
                )));
            }
        }
        let (step, epoch_ms) = match parse_time_units(&units) {
            Some((step, epoch)) => (step, epoch.timestamp_millis() as f64),
            None => match span_unit_ms(&units) {
                Some(step) if var.name() == "step" => (step, 0.0),
                _ => {
                    return Err(Era5Error::Units {
                        source_name: self.source_name.to_string(),
                        variable: var.name().to_string(),
                        found: units.clone(),
                        expected: "`seconds|minutes|hours|days since YYYY-MM-DD[ hh:mm:ss]`".into(),
                    })
                }
            },
        };
        let mut array = self.array(var, true)?;
        for v in &mut array.data {
            *v = cf_time_ms(*v, step, epoch_ms).ok_or_else(|| {
                self.invalid(format!(
                    "`{}` holds the time value {v} (`{units}`), outside the years {}…{} this reader accepts",
                    var.name(),
                    TIME_YEARS.start(),
                    TIME_YEARS.end()
                ))
            })?;
        }
        Ok(array)
    }

    fn read(&self, site: &Era5Site, options: &Era5Options) -> Result<SiteRead, Era5Error> {
        let u_var = self.variable(&["u"], "ERA5 short name `u`")?;
        let v_var = self.variable(&["v"], "ERA5 short name `v`")?;
        let dims: Vec<String> = u_var.dimensions().iter().map(|d| d.name.clone()).collect();
        // Time-like dimensions of the data, in their order.
        let time_dims: Vec<String> = dims.iter().filter(|d| TIME_NAMES.contains(&d.as_str())).cloned().collect();
        let level_var = match dims.iter().find(|d| LEVEL_NAMES.contains(&d.as_str())) {
            Some(name) => self.variable(&[name], "the pressure coordinate")?,
            None => self.variable(&LEVEL_NAMES, "the pressure coordinate `pressure_level` or `level`")?,
        };
        self.units(level_var, &LEVEL_UNITS)?;
        let level_name = level_var.name().to_string();
        let levels_hpa = self.array(level_var, false)?.data;
        let lat_var = self.variable(&["latitude", "lat"], "the coordinate `latitude`")?;
        let lon_var = self.variable(&["longitude", "lon"], "the coordinate `longitude`")?;
        let (lat_name, lon_name) = (lat_var.name().to_string(), lon_var.name().to_string());
        let lats = self.array(lat_var, false)?.data;
        let lons = self.array(lon_var, false)?.data;

        // Valid times: one per combination of the time-like dimensions.
        let time_shape: Vec<usize> = time_dims
            .iter()
            .map(|d| u_var.dimensions().iter().find(|x| &x.name == d).map_or(1, |x| x.size as usize))
            .collect();
        let combos: Vec<Vec<(String, usize)>> = {
            let mut all = vec![Vec::new()];
            for (d, &n) in time_dims.iter().zip(&time_shape) {
                all = all
                    .into_iter()
                    .flat_map(|c: Vec<(String, usize)>| {
                        (0..n).map(move |i| {
                            let mut c = c.clone();
                            c.push((d.clone(), i));
                            c
                        })
                    })
                    .collect();
            }
            all
        };
        let valid = self.find(&["valid_time"]);
        let covers = |var: &NcVariable| var.dimensions().iter().all(|d| time_dims.contains(&d.name));
        let (time_name, times_ms): (String, Vec<f64>) = if let Some(valid) = valid.filter(|v| covers(v)) {
            let a = self.time_values(valid)?;
            (valid.name().to_string(), combos.iter().map(|c| a.data[a.flat(&named(c))]).collect())
        } else {
            let time = self.variable(&["time"], "the time coordinate `valid_time` or `time`")?;
            if !covers(time) {
                return Err(self.invalid("the time coordinate `time` has dimensions the data lacks".into()));
            }
            let t = self.time_values(time)?;
            let step = match self.find(&["step"]).filter(|s| covers(s)) {
                Some(s) => Some(self.time_values(s)?),
                None => None,
            };
            let ms = combos
                .iter()
                .map(|c| {
                    let at = named(c);
                    t.data[t.flat(&at)] + step.as_ref().map_or(0.0, |s| s.data[s.flat(&at)])
                })
                .collect();
            (if step.is_some() { "time + step".into() } else { "time".into() }, ms)
        };
        let times: Vec<DateTime<Utc>> = times_ms
            .iter()
            .map(|&ms| {
                cf_time_ms(ms, 1.0, 0.0).and_then(|ms| DateTime::<Utc>::from_timestamp_millis(ms as i64)).ok_or_else(|| {
                    self.invalid(format!(
                        "`{time_name}` gives the time {ms} ms since 1970-01-01, outside the years {}…{} this reader accepts",
                        TIME_YEARS.start(),
                        TIME_YEARS.end()
                    ))
                })
            })
            .collect::<Result<_, _>>()?;
        // cfgrib's time × step grid need not be in valid-time order.
        let mut order: Vec<usize> = (0..times.len()).collect();
        if time_dims.len() > 1 {
            order.sort_by_key(|&i| times[i]);
        }

        // Ensemble members.
        let members: Vec<i64> = match self.find(&["number"]) {
            Some(n) if n.dimensions().iter().any(|d| d.name == "number") => {
                self.array(n, true)?.data.iter().map(|&v| v as i64).collect()
            }
            _ => Vec::new(),
        };
        let member_dim = dims.iter().any(|d| d == "number");
        let member_index = if member_dim {
            match options.member {
                Some(m) => members.iter().position(|&x| x == m).ok_or_else(|| {
                    self.invalid(format!("no ensemble member {m}: the file holds members {}", list(&members)))
                })?,
                None if members.len() == 1 || options.first_member => 0,
                None => {
                    return Err(Era5Error::MemberNeeded {
                        source_name: self.source_name.to_string(),
                        members: members.clone(),
                    })
                }
            }
        } else {
            match (options.member, members.first()) {
                (Some(m), Some(&only)) if m != only => {
                    return Err(self.invalid(format!("no ensemble member {m}: the file holds member {only} only")));
                }
                // `--member N` on a file without members is refused, as `--members all` is.
                (Some(member), None) => {
                    return Err(Era5Error::NoMembers { source_name: self.source_name.to_string(), member })
                }
                _ => {}
            }
            0
        };

        let (lat_w, lon_w, cell, mut notices) = site_weights(&lats, &lons, site, options, self.source_name)?;
        let axes = Axes {
            time_dims: &time_dims,
            level: &level_name,
            lat: &lat_name,
            lon: &lon_name,
            combos: &combos,
            order: &order,
            nl: levels_hpa.len(),
            lat_w: &lat_w,
            lon_w: &lon_w,
            member: member_index,
        };
        let u = self.at_site(u_var, &axes, &WIND_UNITS)?;
        let v = self.at_site(v_var, &axes, &WIND_UNITS)?;
        let z = match self.find(&["z"]) {
            Some(var) => Some(self.at_site(var, &axes, &GEOPOTENTIAL_UNITS)?),
            None => None,
        };
        let t = match self.find(&["t"]) {
            Some(var) => Some(self.at_site(var, &axes, &TEMPERATURE_UNITS)?),
            None => None,
        };
        let variables: Vec<String> = [Some("u"), Some("v"), z.as_ref().map(|_| "z"), t.as_ref().map(|_| "t")]
            .into_iter()
            .flatten()
            .map(String::from)
            .collect();
        let cols = SiteColumns {
            times: order.iter().map(|&i| times[i]).collect(),
            levels_hpa: levels_hpa.clone(),
            u,
            v,
            z,
            t,
        };
        let (series, more) = build_series(&cols, site, options, self.source_name, &time_name)?;
        notices.extend(more);
        let format = match self.file.format() {
            NcFormat::Classic => "NetCDF-3 classic",
            NcFormat::Offset64 => "NetCDF-3 64-bit offset",
            NcFormat::Cdf5 => "NetCDF-3 CDF-5",
            NcFormat::Nc4 => "NetCDF-4/HDF5",
            NcFormat::Nc4Classic => "NetCDF-4/HDF5 (classic model)",
        };
        let layout = match (level_name.as_str(), time_name.as_str()) {
            ("isobaricInhPa", _) => format!("cfgrib/xarray conversion of GRIB ({time_name}, isobaricInhPa)"),
            ("pressure_level", "valid_time") => "new CDS (valid_time, pressure_level)".to_string(),
            ("level", "time") => "legacy CDS (time, level)".to_string(),
            (l, t) => format!("NetCDF ({t}, {l})"),
        };
        let info = WindFileInfo {
            format: format.into(),
            layout: if member_dim { format!("{layout}, ensemble (`number`)") } else { layout },
            variables,
            levels_hpa,
            member: member_dim.then(|| members[member_index]),
            members,
            latitudes_deg: (
                lats.first().copied().unwrap_or(f64::NAN),
                lats.last().copied().unwrap_or(f64::NAN),
                lats.len(),
            ),
            longitudes_deg: (
                lons.first().copied().unwrap_or(f64::NAN),
                lons.last().copied().unwrap_or(f64::NAN),
                lons.len(),
            ),
            cell,
        };
        Ok(SiteRead { series, notices, info })
    }

    /// `var` at the site: [instant][level] in `axes.order`. Collapses an `expver` dimension
    /// (final ERA5 first) and picks the ensemble member.
    fn at_site(&self, var: &NcVariable, axes: &Axes<'_>, units: &[&str]) -> Result<Vec<Vec<f64>>, Era5Error> {
        self.units(var, units)?;
        let dims: Vec<&str> = var.dimensions().iter().map(|d| d.name.as_str()).collect();
        let mut expected: Vec<&str> = axes.time_dims.iter().map(String::as_str).collect();
        expected.extend([axes.level, axes.lat, axes.lon]);
        let known = |d: &&str| expected.contains(d) || *d == "expver" || *d == "number";
        let complete = expected.iter().all(|e| dims.contains(e));
        if !dims.iter().all(known) || !complete {
            return Err(Era5Error::Dimensions {
                source_name: self.source_name.to_string(),
                variable: var.name().to_string(),
                found: dims.join(", "),
                expected: expected.join(", "),
            });
        }
        let a = self.array(var, false)?;
        let size = |name: &str| a.dims.iter().position(|d| d == name).map_or(1, |i| a.shape[i]);
        if size(axes.level) != axes.nl {
            return Err(self.invalid(format!(
                "`{}` has shape {:?}, which does not match its coordinates",
                var.name(),
                a.shape
            )));
        }
        let ne = size("expver");
        // Final ERA5 (expver 1) first, then the rest (ERA5T, expver 5).
        let mut expvers: Vec<usize> = (0..ne).collect();
        if ne > 1 {
            if let Ok(expver) = self.file.read_variable_as_f64("expver") {
                let codes: Vec<f64> = expver.iter().copied().collect();
                expvers.sort_by_key(|&e| if codes.get(e) == Some(&1.0) { 0 } else { 1 });
            }
        }
        let mut out = vec![vec![f64::NAN; axes.nl]; axes.order.len()];
        for (row, &k) in out.iter_mut().zip(axes.order) {
            let mut at: Vec<(&str, usize)> = named(&axes.combos[k]);
            at.push(("number", axes.member));
            let base = at.len();
            for (l, cell) in row.iter_mut().enumerate() {
                *cell = expvers
                    .iter()
                    .map(|&e| {
                        let mut sum = 0.0;
                        for &(i, wi) in axes.lat_w {
                            for &(j, wj) in axes.lon_w {
                                let w = wi * wj;
                                if w != 0.0 {
                                    at.truncate(base);
                                    at.extend([("expver", e), (axes.level, l), (axes.lat, i), (axes.lon, j)]);
                                    sum += w * a.data[a.flat(&at)];
                                }
                            }
                        }
                        sum
                    })
                    .find(|v| !v.is_nan())
                    .unwrap_or(f64::NAN);
            }
        }
        Ok(out)
    }
}

/// Where the data's axes are and how the site sits on them.
struct Axes<'a> {
    time_dims: &'a [String],
    level: &'a str,
    lat: &'a str,
    lon: &'a str,
    combos: &'a [Vec<(String, usize)>],
    order: &'a [usize],
    nl: usize,
    lat_w: &'a Weights,
    lon_w: &'a Weights,
    member: usize,
}

fn named(c: &[(String, usize)]) -> Vec<(&str, usize)> {
    c.iter().map(|(n, i)| (n.as_str(), *i)).collect()
}

fn list(values: &[i64]) -> String {
    values.iter().map(i64::to_string).collect::<Vec<_>>().join(", ")
}

fn units_of(var: &NcVariable) -> String {
    var.attribute("units").and_then(|a| a.value.as_string()).unwrap_or_default()
}

/// The latitudes and longitudes of the NetCDF file at `path`, degrees (its coordinates), without
/// reading its fields.
pub fn read_era5_grid_axes(path: &Path) -> Result<(Vec<f64>, Vec<f64>), Era5Error> {
    let source_name = path.display().to_string();
    let file =
        NcFile::open(path).map_err(|e| Era5Error::Open { source_name: source_name.clone(), message: e.to_string() })?;
    let axis = |names: [&str; 2]| -> Result<Vec<f64>, Era5Error> {
        let name = names.iter().find(|n| file.variable(n).is_ok()).ok_or_else(|| Era5Error::MissingVariable {
            source_name: source_name.clone(),
            variable: names[0].into(),
            hint: "the grid's coordinate".into(),
        })?;
        let values = file.read_variable_as_f64(name).map_err(|e| Era5Error::Invalid {
            source_name: source_name.clone(),
            message: format!("cannot read `{name}`: {e}"),
        })?;
        Ok(values.iter().copied().collect())
    };
    Ok((axis(["latitude", "lat"])?, axis(["longitude", "lon"])?))
}
