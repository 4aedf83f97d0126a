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
//! - cfgrib/xarray conversions of GRIB: `isobaricInhPa`, `time` (+ `step`, `valid_time`);
//! - ensembles (ERA5 EDA, 10 members): a `number` dimension, one member read at a time.
//!
//! Dimensions are found by name, in any order. Geopotential z (m²/s²) becomes geometric altitude by
//! H = z/g₀ and h = R·H/(R − H) with R = 6,371,000 m (z/g alone is 0.5 % off at 30 km). Values are
//! interpolated bilinearly to the site (or taken at the nearest grid point with `nearest`, or at
//! the only point of a 1 × 1 / 1 × n grid within half a grid step); levels at or below the site's
//! ground altitude are dropped (ERA5 extrapolates them underground); the rest, sorted by altitude,
//! keep their temperature and pressure so that density can come from the data (docs/model.md §2).
//!
//! Without temperature `t` the profiles carry no thermodynamics (density then comes from the
//! standard atmosphere). Without geopotential `z` the reader refuses, unless asked to take
//! altitudes from the pressure levels: hypsometric integration of `t` (dry air, anchored at the
//! US-1976 altitude of the deepest level) or, without `t`, the US-1976 altitude of each level.
//! The site core here (`SiteColumns`, `site_weights`, `build_series`) is shared with the
//! GRIB reader (`io/grib.rs`), the Zarr reader and in-memory grids (`era5_grid`), and compiled
//! always; the NetCDF reader itself (`netcdf`) and the GRIB decoder are the feature `era5`.

use crate::numerics::text::grouped;
use crate::physics::atmosphere::{us1976_altitude_of_pressure_m, DRY_AIR_GAS_CONSTANT_J_KG_K, STANDARD_GRAVITY_M_S2};
use crate::physics::wind::WindProfile;
use crate::weather::series::{WindInstant, WindSeries};
use chrono::{DateTime, Utc};
use thiserror::Error;

#[cfg(feature = "era5")]
mod netcdf;
#[cfg(feature = "era5")]
pub use netcdf::{
    hdf5_end_of_file_bytes, read_era5_bytes, read_era5_bytes_with, read_era5_grid_axes, read_era5_path,
    read_era5_path_with,
};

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
    /// Shorter than its HDF5 superblock says: an interrupted download or copy.
    #[error("{source_name}: the file is truncated: it holds {length} bytes but its HDF5 superblock says {expected} bytes (an interrupted download or copy?)", length = grouped(*length_bytes as f64, 0), expected = grouped(*expected_bytes as f64, 0))]
    Truncated {
        /// The file.
        source_name: String,
        /// Its length, bytes.
        length_bytes: u64,
        /// The end-of-file address its superblock records, bytes.
        expected_bytes: u64,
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
    /// No geopotential, and altitudes from pressure were not asked for.
    #[error("{source_name}: no geopotential (variable `z`, ERA5 short name z, GRIB parameter 129): the levels' altitudes are unknown; add geopotential to the CDS request, or read the altitudes from the pressure levels (hypsometric with temperature `t` if present, else US-1976; expect errors of about 100 m with `t`, hundreds of metres without)")]
    NoGeopotential {
        /// The file.
        source_name: String,
    },
    /// An ensemble file, and no member chosen.
    #[error("{source_name}: the file holds {} ensemble members (`number` {}): choose one", members.len(), members.iter().map(i64::to_string).collect::<Vec<_>>().join(", "))]
    MemberNeeded {
        /// The file.
        source_name: String,
        /// Its members.
        members: Vec<i64>,
    },
    /// An ensemble member asked of a file without members.
    #[error("{source_name}: no ensemble member {member}: the file holds no ensemble members (no `number` dimension)")]
    NoMembers {
        /// The file.
        source_name: String,
        /// The member asked for.
        member: i64,
    },
    /// Altitudes from the geopotential that do not rise as the pressure falls (levels in the
    /// wrong order, or a geopotential that is not one): refused, as unsorted times are.
    #[error(
        "{source_name}: at {time} the geopotential altitude does not rise as the pressure falls: {level_hpa} hPa is at \
         {altitude_m:.0} m but {upper_level_hpa} hPa, a lower pressure, at {upper_altitude_m:.0} m (levels or `z` \
         out of order?)"
    )]
    AltitudeNotMonotone {
        /// The file.
        source_name: String,
        /// Valid time.
        time: String,
        /// The higher-pressure level, hPa.
        level_hpa: f64,
        /// Its altitude, m.
        altitude_m: f64,
        /// The lower-pressure level, hPa.
        upper_level_hpa: f64,
        /// Its altitude, not above the other's, m.
        upper_altitude_m: f64,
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

/// How to read a file at the site.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Era5Options {
    /// Take the nearest grid point instead of interpolating bilinearly.
    pub nearest: bool,
    /// Without geopotential, compute altitudes from the pressure levels.
    pub altitude_from_pressure: bool,
    /// The ensemble member (`number`) to read; needed when a file holds several.
    pub member: Option<i64>,
    /// Without `member`, read the first of several members instead of refusing (to list the
    /// members, see [`crate::io::wind_file::ensemble_members`]).
    pub first_member: bool,
}

/// What a wind file holds, as `wind info` reports it.
#[derive(Debug, Clone, PartialEq, Default, serde::Serialize)]
pub struct WindFileInfo {
    /// Detected format: `NetCDF-4/HDF5`, `NetCDF-3 classic`, `GRIB edition 1`, …
    pub format: String,
    /// Detected layout: new CDS, legacy CDS, cfgrib, GRIB messages.
    pub layout: String,
    /// The variables read (ERA5 short names).
    pub variables: Vec<String>,
    /// Pressure levels, hPa, as in the file.
    pub levels_hpa: Vec<f64>,
    /// Ensemble members in the file (empty: none).
    pub members: Vec<i64>,
    /// The member read, if the file has members.
    pub member: Option<i64>,
    /// Grid latitudes, degrees north: first, last, count.
    pub latitudes_deg: (f64, f64, usize),
    /// Grid longitudes, degrees east: first, last, count.
    pub longitudes_deg: (f64, f64, usize),
    /// The grid points used for the site and their weights.
    pub cell: String,
}

/// A series read at a site, with what the reader noticed and what the file holds.
#[derive(Debug, Clone)]
pub struct SiteRead {
    /// The profiles, one per valid time.
    pub series: WindSeries,
    /// Notices for every output (`notice:` lines in CSV, `notices` in JSON).
    pub notices: Vec<String>,
    /// What the file holds.
    pub info: WindFileInfo,
}

/// Geometric altitude, m, of geopotential `z_m2_s2` (m²/s²).
pub fn geometric_altitude_m(z_m2_s2: f64) -> f64 {
    let h = z_m2_s2 / STANDARD_GRAVITY_M_S2;
    EARTH_RADIUS_M * h / (EARTH_RADIUS_M - h)
}

/// Geopotential, m²/s², of geometric altitude `altitude_m` (inverse of [`geometric_altitude_m`]).
pub fn geopotential_m2_s2(altitude_m: f64) -> f64 {
    STANDARD_GRAVITY_M_S2 * EARTH_RADIUS_M * altitude_m / (EARTH_RADIUS_M + altitude_m)
}

/// Interpolation weights of the site on one axis: (index, weight) pairs.
pub type Weights = Vec<(usize, f64)>;

/// The site's four fields at every (valid time, level), before they become profiles.
#[derive(Debug, Clone)]
pub(crate) struct SiteColumns {
    /// Valid times.
    pub times: Vec<DateTime<Utc>>,
    /// Pressure levels, hPa.
    pub levels_hpa: Vec<f64>,
    /// Eastward wind, m/s: [time][level].
    pub u: Vec<Vec<f64>>,
    /// Northward wind, m/s: [time][level].
    pub v: Vec<Vec<f64>>,
    /// Geopotential, m²/s², if the file has it.
    pub z: Option<Vec<Vec<f64>>>,
    /// Temperature, K, if the file has it.
    pub t: Option<Vec<Vec<f64>>>,
}

/// Great-circle distance, km, between two points (spherical Earth, R = 6371 km).
fn distance_km(lat1: f64, lon1: f64, lat2: f64, lon2: f64) -> f64 {
    let (p1, p2) = (lat1.to_radians(), lat2.to_radians());
    let dp = p2 - p1;
    let dl = (lon2 - lon1).to_radians();
    let a = (dp / 2.0).sin().powi(2) + p1.cos() * p2.cos() * (dl / 2.0).sin().powi(2);
    2.0 * EARTH_RADIUS_M / 1000.0 * a.sqrt().min(1.0).asin()
}

/// The smallest spacing between neighbouring values of `axis` (None for fewer than two).
fn axis_step(axis: &[f64]) -> Option<f64> {
    axis.windows(2).map(|w| (w[1] - w[0]).abs()).filter(|d| *d > 0.0).min_by(f64::total_cmp)
}

/// Bracketing indices and weights of `x` on `grid` (any direction), or the nearest index when
/// `nearest` or when the axis has one point, accepted within `half_step` of it.
fn axis_weights(grid: &[f64], x: f64, nearest: bool, half_step: f64) -> Option<Weights> {
    if grid.is_empty() || !x.is_finite() {
        return None;
    }
    if nearest || grid.len() == 1 {
        let (i, g) = grid.iter().enumerate().min_by(|a, b| (a.1 - x).abs().total_cmp(&(b.1 - x).abs()))?;
        return ((g - x).abs() <= half_step + 1e-9).then(|| vec![(i, 1.0)]);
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

/// Default grid step of ERA5 pressure levels, degrees (for 1 × 1 files, which state none).
pub const ERA5_GRID_STEP_DEG: f64 = 0.25;

/// The site's weights on the latitude and longitude axes, a description of the grid points used,
/// and the notices a single or nearest point deserves.
pub(crate) fn site_weights(
    lats: &[f64],
    lons: &[f64],
    site: &Era5Site,
    options: &Era5Options,
    source_name: &str,
) -> Result<(Weights, Weights, String, Vec<String>), Era5Error> {
    let site_lon = normalise_longitude(site.longitude_deg, lons);
    let range = |v: &[f64]| {
        (v.iter().copied().fold(f64::INFINITY, f64::min), v.iter().copied().fold(f64::NEG_INFINITY, f64::max))
    };
    let outside = || {
        let ((lat_min, lat_max), (lon_min, lon_max)) = (range(lats), range(lons));
        Era5Error::OutsideGrid {
            source_name: source_name.to_string(),
            latitude_deg: site.latitude_deg,
            longitude_deg: site.longitude_deg,
            lat_min,
            lat_max,
            lon_min,
            lon_max,
        }
    };
    let step = match (axis_step(lats), axis_step(lons)) {
        (Some(a), Some(b)) => a.min(b),
        (Some(a), None) | (None, Some(a)) => a,
        (None, None) => ERA5_GRID_STEP_DEG,
    };
    let half = step / 2.0;
    let lat_w = axis_weights(lats, site.latitude_deg, options.nearest, half).ok_or_else(outside)?;
    let lon_w = axis_weights(lons, site_lon, options.nearest, half).ok_or_else(outside)?;
    let mut notices = Vec::new();
    let cell = if lat_w.len() == 1 && lon_w.len() == 1 {
        let (lat, lon) = (lats[lat_w[0].0], lons[lon_w[0].0]);
        let km = distance_km(site.latitude_deg, site_lon, lat, lon);
        let why = if options.nearest { "the nearest grid point (as asked)" } else { "the file's only grid point" };
        notices.push(format!(
            "values are those of {why} {lat}° N, {lon}° E, {} km from the site, not interpolated to it",
            (km * 10.0).round() / 10.0
        ));
        format!("grid point {lat}° N, {lon}° E ({why}), {:.1} km from the site", km)
    } else {
        let pts: Vec<String> = lat_w
            .iter()
            .flat_map(|&(i, wi)| {
                lon_w.iter().map(move |&(j, wj)| format!("{}° N {}° E × {:.3}", lats[i], lons[j], wi * wj))
            })
            .collect();
        if lat_w.len() == 1 || lon_w.len() == 1 {
            notices.push(format!(
                "the grid has a single {} ({}°): values are interpolated along the other axis only",
                if lat_w.len() == 1 { "latitude" } else { "longitude" },
                if lat_w.len() == 1 { lats[lat_w[0].0] } else { lons[lon_w[0].0] }
            ));
        }
        format!("bilinear: {}", pts.join(", "))
    };
    Ok((lat_w, lon_w, cell, notices))
}

/// Altitudes, m, of `levels_hpa` from pressure alone: hypsometric with `temperature_k` (dry air,
/// anchored at the US-1976 altitude of the deepest level), else US-1976 at each level. NaN
/// temperatures fall back to US-1976 for the whole column.
pub(crate) fn altitudes_from_pressure_m(levels_hpa: &[f64], temperature_k: Option<&[f64]>) -> Vec<f64> {
    let standard: Vec<f64> = levels_hpa.iter().map(|p| us1976_altitude_of_pressure_m(p * 100.0)).collect();
    let Some(t) = temperature_k.filter(|t| t.iter().all(|v| v.is_finite() && *v > 0.0)) else {
        return standard;
    };
    let mut order: Vec<usize> = (0..levels_hpa.len()).collect();
    order.sort_by(|&a, &b| levels_hpa[b].total_cmp(&levels_hpa[a]));
    let mut out = vec![f64::NAN; levels_hpa.len()];
    let Some(&first) = order.first() else {
        return out;
    };
    let mut z = geopotential_m2_s2(standard[first]);
    out[first] = standard[first];
    for w in order.windows(2) {
        let (a, b) = (w[0], w[1]);
        z += DRY_AIR_GAS_CONSTANT_J_KG_K * 0.5 * (t[a] + t[b]) * (levels_hpa[a] / levels_hpa[b]).ln();
        out[b] = geometric_altitude_m(z);
    }
    out
}

/// Measured error of altitudes from pressure, as the notice states it (README "ERA5 notices").
pub const ALTITUDE_FROM_PRESSURE_NOTICE_HYPSOMETRIC: &str = "altitudes computed from the pressure levels (hypsometric equation with the file's temperature, dry air, anchored at the US-1976 altitude of the deepest level), not from geopotential: expect altitude errors of tens of metres to about 150 m (measured on the EuRoC test files: up to 122 m below 30 km), mostly from the anchor's departure from the standard atmosphere";
/// The same without temperature.
pub const ALTITUDE_FROM_PRESSURE_NOTICE_STANDARD: &str = "altitudes computed from the pressure levels by the US-1976 standard atmosphere, not from geopotential (the file has neither z nor t): expect altitude errors of hundreds of metres (measured on the EuRoC test files: up to 492 m below 30 km)";
/// Density from the standard atmosphere because the file has no temperature.
pub const NO_TEMPERATURE_NOTICE: &str = "the file has no temperature `t`: profiles carry no temperature or pressure, so density can only come from the standard atmosphere, not from the profiles";

/// Turns the site's columns into a series: altitudes, levels above the ground, sorted.
pub(crate) fn build_series(
    cols: &SiteColumns,
    site: &Era5Site,
    options: &Era5Options,
    source_name: &str,
    time_name: &str,
) -> Result<(WindSeries, Vec<String>), Era5Error> {
    let invalid = |message: String| Era5Error::Invalid { source_name: source_name.to_string(), message };
    let missing = |variable: &str, time: &DateTime<Utc>, level_hpa: f64| Era5Error::MissingValue {
        source_name: source_name.to_string(),
        variable: variable.to_string(),
        time: time.to_rfc3339(),
        level_hpa,
    };
    let mut notices = Vec::new();
    if cols.z.is_none() {
        if !options.altitude_from_pressure {
            return Err(Era5Error::NoGeopotential { source_name: source_name.to_string() });
        }
        notices.push(
            if cols.t.is_some() {
                ALTITUDE_FROM_PRESSURE_NOTICE_HYPSOMETRIC
            } else {
                ALTITUDE_FROM_PRESSURE_NOTICE_STANDARD
            }
            .to_string(),
        );
    }
    if cols.t.is_none() {
        notices.push(NO_TEMPERATURE_NOTICE.to_string());
    }
    let levels = &cols.levels_hpa;
    let mut instants = Vec::with_capacity(cols.times.len());
    for (ti, time) in cols.times.iter().enumerate() {
        let altitudes: Vec<f64> = match &cols.z {
            Some(z) => z[ti].iter().map(|&z| if z.is_nan() { f64::NAN } else { geometric_altitude_m(z) }).collect(),
            None => altitudes_from_pressure_m(levels, cols.t.as_ref().map(|t| t[ti].as_slice())),
        };
        check_altitudes_monotone(levels, &altitudes, time, source_name)?;
        // (altitude, level index) of the levels above the ground, lowest first.
        let mut kept: Vec<(f64, usize)> = Vec::new();
        for (li, &h) in altitudes.iter().enumerate() {
            if h.is_nan() {
                // A missing geopotential leaves the level's altitude unknown: the level is
                // needed unless its standard-atmosphere altitude is well underground.
                if us1976_altitude_of_pressure_m(levels[li] * 100.0) < site.ground_altitude_m - 1_000.0 {
                    continue;
                }
                return Err(missing("z", time, levels[li]));
            }
            if h > site.ground_altitude_m {
                kept.push((h, li));
            }
        }
        kept.sort_by(|a, b| a.0.total_cmp(&b.0));
        for &(_, li) in &kept {
            for (name, field) in [("u", Some(&cols.u)), ("v", Some(&cols.v)), ("t", cols.t.as_ref())] {
                if field.is_some_and(|f| f[ti][li].is_nan()) {
                    return Err(missing(name, time, levels[li]));
                }
            }
        }
        let pick = |f: &Vec<Vec<f64>>| kept.iter().map(|&(_, li)| f[ti][li]).collect::<Vec<f64>>();
        let profile = WindProfile::new(kept.iter().map(|k| k.0).collect(), pick(&cols.u), pick(&cols.v))
            .and_then(|p| match &cols.t {
                Some(t) => p.with_thermo(pick(t), kept.iter().map(|&(_, li)| levels[li] * 100.0).collect()),
                None => Ok(p),
            })
            .map_err(|e| invalid(format!("profile at {}: {e}", time.to_rfc3339())))?;
        instants.push(WindInstant { time: *time, profile });
    }
    let series = WindSeries::new(instants).map_err(|e| invalid(format!("`{time_name}`: {e}")))?;
    Ok((series, notices))
}

/// Refuses a profile whose altitudes (NaN: unknown, skipped) do not rise strictly as the pressure
/// of `levels_hpa` falls: the reader sorts the kept levels by altitude, which would otherwise
/// silently pair each wind with another level's height.
fn check_altitudes_monotone(
    levels_hpa: &[f64],
    altitudes_m: &[f64],
    time: &DateTime<Utc>,
    source_name: &str,
) -> Result<(), Era5Error> {
    let mut known: Vec<(f64, f64)> =
        levels_hpa.iter().zip(altitudes_m).filter(|(_, h)| !h.is_nan()).map(|(&p, &h)| (p, h)).collect();
    known.sort_by(|a, b| b.0.total_cmp(&a.0));
    for pair in known.windows(2) {
        let ((level_hpa, altitude_m), (upper_level_hpa, upper_altitude_m)) = (pair[0], pair[1]);
        if upper_level_hpa < level_hpa && upper_altitude_m <= altitude_m {
            return Err(Era5Error::AltitudeNotMonotone {
                source_name: source_name.to_string(),
                time: time.to_rfc3339(),
                level_hpa,
                altitude_m,
                upper_level_hpa,
                upper_altitude_m,
            });
        }
    }
    Ok(())
}

#[cfg(any(feature = "era5", feature = "zarr"))]
/// Milliseconds per unit of a time span unit without epoch (cfgrib's `step`: `hours`).
fn span_unit_ms(units: &str) -> Option<f64> {
    Some(match units.trim() {
        "seconds" | "second" | "s" => 1e3,
        "minutes" | "minute" | "min" => 6e4,
        "hours" | "hour" | "h" => 3.6e6,
        "days" | "day" | "d" => 8.64e7,
        _ => return None,
    })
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

/// The years of the valid times accepted: ERA5 starts in 1940, and RFC 3339 (the series files
/// written from it) has four-digit years.
pub const TIME_YEARS: std::ops::RangeInclusive<i32> = 1900..=9999;

#[cfg(any(feature = "era5", feature = "zarr"))]
/// The time, ms since 1970, of CF time value `value` in units of `step_ms` since `epoch_ms`;
/// `None` when not finite, beyond chrono's range, or outside [`TIME_YEARS`].
pub(crate) fn cf_time_ms(value: f64, step_ms: f64, epoch_ms: f64) -> Option<f64> {
    use chrono::Datelike;
    let ms = epoch_ms + (value * step_ms).round();
    // |ms| < 2^53 keeps the conversion exact; chrono's own range is narrower still.
    if !ms.is_finite() || ms.abs() > 9.0e15 {
        return None;
    }
    let time = DateTime::<Utc>::from_timestamp_millis(ms as i64)?;
    TIME_YEARS.contains(&time.year()).then_some(ms)
}

#[cfg(any(feature = "era5", feature = "zarr"))]
/// Parses CF time units `<unit> since <date>[ <time>]`: (milliseconds per unit, epoch). Also the
/// Zarr reader's (`io::zarr`).
pub(crate) fn parse_time_units(units: &str) -> Option<(f64, DateTime<Utc>)> {
    let (unit, reference) = units.trim().split_once(" since ")?;
    let ms = span_unit_ms(unit)?;
    let reference = reference.trim().trim_end_matches(" UTC").trim_end_matches('Z').replace('T', " ");
    let epoch = ["%Y-%m-%d %H:%M:%S%.f", "%Y-%m-%d %H:%M:%S", "%Y-%m-%d %H:%M"]
        .iter()
        .find_map(|f| chrono::NaiveDateTime::parse_from_str(&reference, f).ok())
        .or_else(|| {
            chrono::NaiveDate::parse_from_str(&reference, "%Y-%m-%d").ok().and_then(|d| d.and_hms_opt(0, 0, 0))
        })?;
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

    #[cfg(any(feature = "era5", feature = "zarr"))]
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

    #[cfg(any(feature = "era5", feature = "zarr"))]
    #[test]
    fn time_values_outside_chrono_or_the_years_are_refused() {
        let hour_ms = 3.6e6;
        let (_, epoch) = parse_time_units("hours since 1900-01-01 00:00:00.0").unwrap();
        let epoch_ms = epoch.timestamp_millis() as f64;
        // 2023-10-12T08:00Z, as the legacy CDS file stores it.
        let ms = cf_time_ms(1_085_024.0, hour_ms, epoch_ms).unwrap();
        assert_eq!(
            DateTime::<Utc>::from_timestamp_millis(ms as i64).unwrap().to_rfc3339(),
            "2023-10-12T08:00:00+00:00"
        );
        // The first and last hours accepted, and one beyond each.
        assert!(cf_time_ms(0.0, hour_ms, epoch_ms).is_some());
        assert!(cf_time_ms(-1.0, hour_ms, epoch_ms).is_none());
        let last = (DateTime::parse_from_rfc3339("9999-12-31T23:00:00Z").unwrap().timestamp_millis() as f64 - epoch_ms)
            / hour_ms;
        assert!(cf_time_ms(last, hour_ms, epoch_ms).is_some());
        assert!(cf_time_ms(last + 1.0, hour_ms, epoch_ms).is_none());
        // Beyond chrono's range (±262,143 years), beyond f64's integers, not finite.
        for v in [i32::MAX as f64, 8.0e12, 1e20, -1e20, f64::MAX, f64::NAN, f64::INFINITY] {
            assert!(cf_time_ms(v, hour_ms, epoch_ms).is_none(), "{v}");
        }
    }

    #[test]
    fn weights_on_descending_and_single_axes() {
        let w = axis_weights(&[42.0, 41.75, 41.5], 41.78, false, 0.125).unwrap();
        assert_eq!(w[0].0, 0);
        assert!((w[0].1 - 0.12).abs() < 1e-9 && (w[1].1 - 0.88).abs() < 1e-9);
        assert!(axis_weights(&[42.0, 41.75], 43.0, false, 0.125).is_none());
        assert_eq!(axis_weights(&[41.78], 41.78, false, 0.125).unwrap(), vec![(0, 1.0)]);
        assert!(axis_weights(&[], 41.78, false, 0.125).is_none());
        // One point: usable within half a grid step, refused beyond.
        assert_eq!(axis_weights(&[41.75], 41.87, false, 0.125).unwrap(), vec![(0, 1.0)]);
        assert!(axis_weights(&[41.75], 41.88, false, 0.125).is_none());
        // Nearest: the closer of the two bracketing points.
        assert_eq!(axis_weights(&[42.0, 41.75, 41.5], 41.78, true, 0.125).unwrap(), vec![(1, 1.0)]);
        assert_eq!(normalise_longitude(-10.0, &[340.0, 350.5]), 350.0);
    }
}
