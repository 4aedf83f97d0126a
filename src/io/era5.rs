//! ERA5 pressure-level NetCDF files, as the Copernicus Climate Data Store delivers them, read at
//! one site into a [`WindSeries`].
//!
//! Two layouts are on users' disks:
//! - new CDS (since 2024): NetCDF-4, `valid_time` (seconds since 1970), `pressure_level` (hPa,
//!   1000 → 1), `latitude` (N → S), `longitude`, float32 `u`, `v`, `z`, `t` with NaN fill, a
//!   string coordinate `expver` and a scalar `number` (both ignored);
//! - legacy CDS: NetCDF-3 64-bit offset, `time` (hours since 1900-01-01), `level` (1 → 1000),
//!   int16 packed with `scale_factor`/`add_offset` and `_FillValue`/`missing_value`, sometimes an
//!   `expver` dimension mixing final ERA5 (expver 1) and preliminary ERA5T (expver 5): each value
//!   is taken from final ERA5 where present, else from ERA5T.
//!
//! Geopotential z (m²/s²) becomes geometric altitude by H = z/g₀ and h = R·H/(R − H) with
//! R = 6,371,000 m (z/g alone is 0.5 % off at 30 km). Values are interpolated bilinearly to the
//! site; levels at or below the site's ground altitude are dropped (ERA5 extrapolates them
//! underground); the rest, sorted by altitude, keep their temperature and pressure so that
//! density can come from the data (MODEL.md §2).

use crate::physics::atmosphere::{us1976_altitude_of_pressure_m, STANDARD_GRAVITY_M_S2};
use crate::physics::wind::WindProfile;
use crate::weather::series::{WindInstant, WindSeries};
use chrono::{DateTime, NaiveDate, NaiveDateTime, TimeDelta, Utc};
use netcdf_reader::{NcFile, NcVariable};
use std::path::Path;
use thiserror::Error;

/// Earth radius of the geopotential-to-geometric conversion, m.
pub const EARTH_RADIUS_M: f64 = 6_371_000.0;

/// Where to read the file.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Era5Site {
    /// Latitude, degrees north.
    pub latitude_deg: f64,
    /// Longitude, degrees east.
    pub longitude_deg: f64,
    /// Winch altitude, m: levels at or below it are dropped.
    pub ground_altitude_m: f64,
}

/// An ERA5 file that cannot be used.
#[derive(Debug, Error)]
pub enum Era5Error {
    /// Not a readable NetCDF file (missing, truncated, not NetCDF).
    #[error("{source_name}: not a readable NetCDF file: {message}")]
    Open {
        /// The file.
        source_name: String,
        /// The reader's message.
        message: String,
    },
    /// A variable or coordinate is missing.
    #[error("{source_name}: missing variable `{variable}` ({hint})")]
    MissingVariable {
        /// The file.
        source_name: String,
        /// The variable.
        variable: String,
        /// What was looked for.
        hint: String,
    },
    /// A variable's units are not the expected ones.
    #[error("{source_name}: variable `{variable}` has units `{found}`, expected {expected}")]
    Units {
        /// The file.
        source_name: String,
        /// The variable.
        variable: String,
        /// Units found.
        found: String,
        /// Units accepted.
        expected: String,
    },
    /// Dimensions not in the expected order or size.
    #[error("{source_name}: variable `{variable}` has dimensions ({found}), expected ({expected})")]
    Dimensions {
        /// The file.
        source_name: String,
        /// The variable.
        variable: String,
        /// Dimensions found.
        found: String,
        /// Dimensions expected.
        expected: String,
    },
    /// The site is outside the file's grid.
    #[error("{source_name}: the site ({latitude_deg}° N, {longitude_deg}° E) is outside the file's grid (latitude {lat_min}…{lat_max}, longitude {lon_min}…{lon_max})")]
    OutsideGrid {
        /// The file.
        source_name: String,
        /// Site latitude.
        latitude_deg: f64,
        /// Site longitude.
        longitude_deg: f64,
        /// Grid latitude range.
        lat_min: f64,
        /// Grid latitude range.
        lat_max: f64,
        /// Grid longitude range.
        lon_min: f64,
        /// Grid longitude range.
        lon_max: f64,
    },
    /// A missing (fill or NaN) value where the profile needs one.
    #[error("{source_name}: variable `{variable}` is missing (fill value or NaN) at {time}, {level_hpa} hPa, inside the needed altitude range")]
    MissingValue {
        /// The file.
        source_name: String,
        /// The variable.
        variable: String,
        /// Valid time.
        time: String,
        /// Pressure level, hPa.
        level_hpa: f64,
    },
    /// Times, coordinates or profile values that make no series.
    #[error("{source_name}: {message}")]
    Invalid {
        /// The file.
        source_name: String,
        /// What is wrong.
        message: String,
    },
}

/// Reads the ERA5 file at `path` at `site`.
pub fn read_era5_path(path: &Path, site: &Era5Site) -> Result<WindSeries, Era5Error> {
    let source_name = path.display().to_string();
    let file =
        NcFile::open(path).map_err(|e| Era5Error::Open { source_name: source_name.clone(), message: e.to_string() })?;
    Era5Reader { file: &file, source_name: &source_name }.read(site)
}

/// Reads ERA5 file contents `bytes` at `site`; `source_name` names them in errors.
pub fn read_era5_bytes(bytes: &[u8], source_name: &str, site: &Era5Site) -> Result<WindSeries, Era5Error> {
    let file = NcFile::from_bytes(bytes)
        .map_err(|e| Era5Error::Open { source_name: source_name.to_string(), message: e.to_string() })?;
    Era5Reader { file: &file, source_name }.read(site)
}

/// Geometric altitude, m, of geopotential `z_m2_s2` (m²/s²).
pub fn geometric_altitude_m(z_m2_s2: f64) -> f64 {
    let h = z_m2_s2 / STANDARD_GRAVITY_M_S2;
    EARTH_RADIUS_M * h / (EARTH_RADIUS_M - h)
}

const WIND_UNITS: [&str; 3] = ["m s**-1", "m s-1", "m/s"];
const GEOPOTENTIAL_UNITS: [&str; 3] = ["m**2 s**-2", "m2 s-2", "m^2/s^2"];
const TEMPERATURE_UNITS: [&str; 1] = ["K"];
const LEVEL_UNITS: [&str; 4] = ["hPa", "millibars", "mbar", "millibar"];

struct Era5Reader<'a> {
    file: &'a NcFile,
    source_name: &'a str,
}

/// Bilinear interpolation weights of the site: (index, weight) pairs on each axis.
type Weights = Vec<(usize, f64)>;

impl Era5Reader<'_> {
    fn invalid(&self, message: String) -> Era5Error {
        Era5Error::Invalid { source_name: self.source_name.to_string(), message }
    }

    /// The first of `names` that the file has.
    fn variable(&self, names: &[&str], hint: &str) -> Result<&NcVariable, Era5Error> {
        names.iter().find_map(|n| self.file.variable(n).ok()).ok_or_else(|| Era5Error::MissingVariable {
            source_name: self.source_name.to_string(),
            variable: names[0].to_string(),
            hint: hint.to_string(),
        })
    }

    fn units(&self, var: &NcVariable, accepted: &[&str]) -> Result<(), Era5Error> {
        let found = var.attribute("units").and_then(|a| a.value.as_string()).unwrap_or_default();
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

    fn values(&self, var: &NcVariable) -> Result<Vec<f64>, Era5Error> {
        let data = self
            .file
            .read_variable_unpacked_masked(var.name())
            .map_err(|e| self.invalid(format!("cannot read `{}`: {e}", var.name())))?;
        Ok(data.iter().copied().collect())
    }

    fn times(&self) -> Result<(String, Vec<DateTime<Utc>>), Era5Error> {
        let var = self.variable(&["valid_time", "time"], "the time coordinate `valid_time` or `time`")?;
        let units = var.attribute("units").and_then(|a| a.value.as_string()).unwrap_or_default();
        let (step, epoch) = parse_time_units(&units).ok_or_else(|| Era5Error::Units {
            source_name: self.source_name.to_string(),
            variable: var.name().to_string(),
            found: units.clone(),
            expected: "`seconds|minutes|hours|days since YYYY-MM-DD[ hh:mm:ss]`".into(),
        })?;
        if let Some(calendar) = var.attribute("calendar").and_then(|a| a.value.as_string()) {
            if !["standard", "gregorian", "proleptic_gregorian"].contains(&calendar.as_str()) {
                return Err(self.invalid(format!(
                    "`{}` uses calendar `{calendar}`; only the Gregorian calendar is supported",
                    var.name()
                )));
            }
        }
        let raw = self
            .file
            .read_variable_as_f64(var.name())
            .map_err(|e| self.invalid(format!("cannot read `{}`: {e}", var.name())))?;
        let times = raw
            .iter()
            .map(|&v| {
                let ms = v * step;
                if !ms.is_finite() || ms.abs() > 1e16 {
                    return Err(self.invalid(format!("`{}` holds an invalid time value {v}", var.name())));
                }
                Ok(epoch + TimeDelta::milliseconds(ms.round() as i64))
            })
            .collect::<Result<Vec<_>, _>>()?;
        Ok((var.name().to_string(), times))
    }

    /// Bracketing indices and weights of `x` on the axis `grid` (any direction).
    fn weights(grid: &[f64], x: f64) -> Option<Weights> {
        if grid.is_empty() {
            return None;
        }
        if grid.len() == 1 {
            return ((grid[0] - x).abs() < 1e-9).then(|| vec![(0, 1.0)]);
        }
        for i in 0..grid.len() - 1 {
            let (a, b) = (grid[i], grid[i + 1]);
            if (a.min(b)..=a.max(b)).contains(&x) && a != b {
                let f = (x - a) / (b - a);
                return Some(vec![(i, 1.0 - f), (i + 1, f)]);
            }
        }
        None
    }

    fn read(&self, site: &Era5Site) -> Result<WindSeries, Era5Error> {
        let (time_name, times) = self.times()?;
        let level_var =
            self.variable(&["pressure_level", "level"], "the pressure coordinate `pressure_level` or `level`")?;
        self.units(level_var, &LEVEL_UNITS)?;
        let level_name = level_var.name().to_string();
        let levels_hpa = self.values(level_var)?;
        let lat_var = self.variable(&["latitude", "lat"], "the coordinate `latitude`")?;
        let lon_var = self.variable(&["longitude", "lon"], "the coordinate `longitude`")?;
        let (lat_name, lon_name) = (lat_var.name().to_string(), lon_var.name().to_string());
        let lats = self.values(lat_var)?;
        let lons = self.values(lon_var)?;
        let site_lon = normalise_longitude(site.longitude_deg, &lons);
        let range = |v: &[f64]| {
            (v.iter().copied().fold(f64::INFINITY, f64::min), v.iter().copied().fold(f64::NEG_INFINITY, f64::max))
        };
        let outside = || {
            let ((lat_min, lat_max), (lon_min, lon_max)) = (range(&lats), range(&lons));
            Era5Error::OutsideGrid {
                source_name: self.source_name.to_string(),
                latitude_deg: site.latitude_deg,
                longitude_deg: site.longitude_deg,
                lat_min,
                lat_max,
                lon_min,
                lon_max,
            }
        };
        let lat_w = Self::weights(&lats, site.latitude_deg).ok_or_else(outside)?;
        let lon_w = Self::weights(&lons, site_lon).ok_or_else(outside)?;

        // The four fields at the site: [field][time][level].
        let names = [
            ("u", &WIND_UNITS[..]),
            ("v", &WIND_UNITS[..]),
            ("z", &GEOPOTENTIAL_UNITS[..]),
            ("t", &TEMPERATURE_UNITS[..]),
        ];
        let mut fields = Vec::with_capacity(4);
        for (name, units) in names {
            let var = self.variable(&[name], &format!("ERA5 short name `{name}`"))?;
            self.units(var, units)?;
            fields.push(self.at_site(
                var,
                &[&time_name, &level_name, &lat_name, &lon_name],
                times.len(),
                levels_hpa.len(),
                &lat_w,
                &lon_w,
            )?);
        }

        let mut instants = Vec::with_capacity(times.len());
        for (ti, time) in times.iter().enumerate() {
            // (altitude, level index) of the levels above the ground, lowest first.
            let mut kept: Vec<(f64, usize)> = Vec::new();
            for li in 0..levels_hpa.len() {
                let z = fields[2][ti][li];
                if z.is_nan() {
                    // A missing geopotential leaves the level's altitude unknown: the level is
                    // needed unless its standard-atmosphere altitude is well underground.
                    if us1976_altitude_of_pressure_m(levels_hpa[li] * 100.0) < site.ground_altitude_m - 1_000.0 {
                        continue;
                    }
                    return Err(self.missing("z", time, levels_hpa[li]));
                }
                let h = geometric_altitude_m(z);
                if h > site.ground_altitude_m {
                    kept.push((h, li));
                }
            }
            kept.sort_by(|a, b| a.0.total_cmp(&b.0));
            for &(_, li) in &kept {
                for (k, name) in ["u", "v", "z", "t"].iter().enumerate() {
                    if fields[k][ti][li].is_nan() {
                        return Err(self.missing(name, time, levels_hpa[li]));
                    }
                }
            }
            let pick = |k: usize| kept.iter().map(|&(_, li)| fields[k][ti][li]).collect::<Vec<f64>>();
            let profile = WindProfile::new(kept.iter().map(|k| k.0).collect(), pick(0), pick(1))
                .and_then(|p| p.with_thermo(pick(3), kept.iter().map(|&(_, li)| levels_hpa[li] * 100.0).collect()))
                .map_err(|e| self.invalid(format!("profile at {}: {e}", time.to_rfc3339())))?;
            instants.push(WindInstant { time: *time, profile });
        }
        WindSeries::new(instants).map_err(|e| self.invalid(format!("`{time_name}`: {e}")))
    }

    fn missing(&self, variable: &str, time: &DateTime<Utc>, level_hpa: f64) -> Era5Error {
        Era5Error::MissingValue {
            source_name: self.source_name.to_string(),
            variable: variable.to_string(),
            time: time.to_rfc3339(),
            level_hpa,
        }
    }

    /// `var` interpolated to the site: [time][level]. Collapses an `expver` dimension.
    fn at_site(
        &self,
        var: &NcVariable,
        axes: &[&str; 4],
        nt: usize,
        nl: usize,
        lat_w: &Weights,
        lon_w: &Weights,
    ) -> Result<Vec<Vec<f64>>, Era5Error> {
        let dims: Vec<&str> = var.dimensions().iter().map(|d| d.name.as_str()).collect();
        let shape: Vec<usize> = var.dimensions().iter().map(|d| d.size as usize).collect();
        let has_expver = dims.len() == 5 && dims[1] == "expver";
        let expected: Vec<&str> =
            if has_expver { vec![axes[0], "expver", axes[1], axes[2], axes[3]] } else { axes.to_vec() };
        if dims != expected {
            return Err(Era5Error::Dimensions {
                source_name: self.source_name.to_string(),
                variable: var.name().to_string(),
                found: dims.join(", "),
                expected: expected.join(", "),
            });
        }
        let data = self.values(var)?;
        let (ne, nlat, nlon) = if has_expver { (shape[1], shape[3], shape[4]) } else { (1, shape[2], shape[3]) };
        if shape[0] != nt || shape[if has_expver { 2 } else { 1 }] != nl {
            return Err(
                self.invalid(format!("`{}` has shape {shape:?}, which does not match its coordinates", var.name()))
            );
        }
        // Final ERA5 (expver 1) first, then the rest (ERA5T, expver 5).
        let mut order: Vec<usize> = (0..ne).collect();
        if has_expver {
            if let Ok(expver) = self.file.read_variable_as_f64("expver") {
                let codes: Vec<f64> = expver.iter().copied().collect();
                order.sort_by_key(|&e| if codes.get(e) == Some(&1.0) { 0 } else { 1 });
            }
        }
        let index = |t: usize, e: usize, l: usize, i: usize, j: usize| (((t * ne + e) * nl + l) * nlat + i) * nlon + j;
        let mut out = vec![vec![f64::NAN; nl]; nt];
        for (t, row) in out.iter_mut().enumerate() {
            for (l, cell) in row.iter_mut().enumerate() {
                *cell = order
                    .iter()
                    .map(|&e| {
                        let mut sum = 0.0;
                        for &(i, wi) in lat_w {
                            for &(j, wj) in lon_w {
                                let w = wi * wj;
                                if w != 0.0 {
                                    sum += w * data[index(t, e, l, i, j)];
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

/// The site's longitude in the grid's convention (0…360 or −180…180).
fn normalise_longitude(longitude_deg: f64, grid: &[f64]) -> f64 {
    let max = grid.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let min = grid.iter().copied().fold(f64::INFINITY, f64::min);
    if longitude_deg < 0.0 && max > 180.0 {
        longitude_deg + 360.0
    } else if longitude_deg > 180.0 && min < 0.0 {
        longitude_deg - 360.0
    } else {
        longitude_deg
    }
}

/// Parses CF time units `<unit> since <date>[ <time>]`: (milliseconds per unit, epoch).
fn parse_time_units(units: &str) -> Option<(f64, DateTime<Utc>)> {
    let (unit, reference) = units.trim().split_once(" since ")?;
    let ms = match unit.trim() {
        "seconds" | "second" | "s" => 1e3,
        "minutes" | "minute" | "min" => 6e4,
        "hours" | "hour" | "h" => 3.6e6,
        "days" | "day" | "d" => 8.64e7,
        _ => return None,
    };
    let reference = reference.trim().trim_end_matches(" UTC").trim_end_matches('Z').replace('T', " ");
    let epoch = ["%Y-%m-%d %H:%M:%S%.f", "%Y-%m-%d %H:%M:%S", "%Y-%m-%d %H:%M"]
        .iter()
        .find_map(|f| NaiveDateTime::parse_from_str(&reference, f).ok())
        .or_else(|| NaiveDate::parse_from_str(&reference, "%Y-%m-%d").ok().and_then(|d| d.and_hms_opt(0, 0, 0)))?;
    Some((ms, epoch.and_utc()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn geopotential_to_geometric_altitude() {
        // z/g alone would be 0.47 % low at 30 km.
        let h = geometric_altitude_m(30_000.0 * STANDARD_GRAVITY_M_S2 * EARTH_RADIUS_M / (EARTH_RADIUS_M + 30_000.0));
        assert!((h - 30_000.0).abs() < 1e-6);
    }

    #[test]
    fn time_units() {
        let (ms, epoch) = parse_time_units("hours since 1900-01-01 00:00:00.0").unwrap();
        assert_eq!(ms, 3.6e6);
        assert_eq!(epoch.to_rfc3339(), "1900-01-01T00:00:00+00:00");
        let (ms, epoch) = parse_time_units("seconds since 1970-01-01").unwrap();
        assert_eq!((ms, epoch.timestamp()), (1e3, 0));
        assert!(parse_time_units("fortnights since 1970-01-01").is_none());
        assert!(parse_time_units("seconds").is_none());
    }

    #[test]
    fn weights_on_descending_and_single_axes() {
        let w = Era5Reader::weights(&[42.0, 41.75, 41.5], 41.78).unwrap();
        assert_eq!(w[0].0, 0);
        assert!((w[0].1 - 0.12).abs() < 1e-9 && (w[1].1 - 0.88).abs() < 1e-9);
        assert!(Era5Reader::weights(&[42.0, 41.75], 43.0).is_none());
        assert_eq!(Era5Reader::weights(&[41.78], 41.78).unwrap(), vec![(0, 1.0)]);
        assert!(Era5Reader::weights(&[], 41.78).is_none());
        assert_eq!(normalise_longitude(-10.0, &[340.0, 350.5]), 350.0);
    }
}
