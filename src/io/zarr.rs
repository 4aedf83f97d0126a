//! ERA5 pressure levels from a Zarr store (v2 or v3, read with `zarrs`), read at one site a time
//! chunk at a time: the ARCO-ERA5 layout (`u_component_of_wind`, `v_component_of_wind`,
//! `temperature`, `geopotential` over `time, level, latitude, longitude`, as Google's
//! Analysis-Ready Cloud-Optimised ERA5 and xarray's `to_zarr` write it) or the ERA5 short names
//! (`u`, `v`, `t`, `z`; `valid_time`, `pressure_level`). Dimensions are found by name (the v3
//! `dimension_names`, the v2 `_ARRAY_DIMENSIONS` attribute) in any order; packed integers are
//! unpacked by `scale_factor` / `add_offset`, `_FillValue` and `missing_value` become missing.
//! The site core is the NetCDF reader's (`super::era5::site_weights`,
//! `super::era5::build_series`): the same bilinear weights, altitudes from geopotential and
//! levels above the ground, so a store written from a NetCDF file reads as that file does.

use super::era5::{build_series, cf_time_ms, parse_time_units, site_weights, Era5Options, Era5Site, SiteColumns};
use crate::weather::series::WindInstant;
use chrono::{DateTime, Datelike, Utc};
use std::ops::{Range, RangeInclusive};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use thiserror::Error;
use zarrs::array::{Array, ArraySubset};
use zarrs::filesystem::FilesystemStore;

/// A Zarr store that cannot be used.
#[derive(Debug, Error)]
pub enum ZarrError {
    /// The store or an array cannot be opened or read.
    #[error("{store}: {what}: {message}")]
    Read {
        /// The store.
        store: String,
        /// The array or key.
        what: String,
        /// The reader's message.
        message: String,
    },
    /// A variable or coordinate is missing.
    #[error("{store}: missing variable `{variable}` (looked for {names})")]
    MissingVariable {
        /// The store.
        store: String,
        /// The variable's ARCO-ERA5 name.
        variable: String,
        /// The names tried.
        names: String,
    },
    /// A variable's dimensions or attributes are not usable.
    #[error("{store}: variable `{variable}`: {message}")]
    Invalid {
        /// The store.
        store: String,
        /// The variable.
        variable: String,
        /// What is wrong.
        message: String,
    },
    /// The site's profile cannot be built (the NetCDF reader's error).
    #[error(transparent)]
    Site(#[from] super::era5::Era5Error),
}

const U: [&str; 2] = ["u_component_of_wind", "u"];
const V: [&str; 2] = ["v_component_of_wind", "v"];
const Z: [&str; 2] = ["geopotential", "z"];
const T: [&str; 2] = ["temperature", "t"];
const TIME: [&str; 2] = ["time", "valid_time"];
const LEVEL: [&str; 3] = ["level", "pressure_level", "isobaricInhPa"];
const LAT: [&str; 2] = ["latitude", "lat"];
const LON: [&str; 2] = ["longitude", "lon"];

/// One data variable: its array, where its four axes are, and how its values are packed.
#[derive(Debug)]
struct Variable {
    name: String,
    array: Array<FilesystemStore>,
    /// Position of (time, level, latitude, longitude) among the array's dimensions.
    axes: [usize; 4],
    scale: f64,
    offset: f64,
    missing: Vec<f64>,
}

/// An opened store: its coordinates and its four variables (temperature and geopotential
/// optional, as in the NetCDF reader).
#[derive(Debug)]
pub struct ZarrStore {
    path: PathBuf,
    times: Vec<DateTime<Utc>>,
    levels_hpa: Vec<f64>,
    lats: Vec<f64>,
    lons: Vec<f64>,
    u: Variable,
    v: Variable,
    z: Option<Variable>,
    t: Option<Variable>,
    time_chunk: usize,
    identity: String,
}

impl ZarrStore {
    /// Opens the store at `path` (v2 or v3) and reads its coordinates.
    pub fn open(path: &Path) -> Result<Self, ZarrError> {
        let shown = path.display().to_string();
        let read_error = |what: &str, e: &dyn std::fmt::Display| ZarrError::Read {
            store: shown.clone(),
            what: what.to_string(),
            message: e.to_string(),
        };
        let store = Arc::new(FilesystemStore::new(path).map_err(|e| read_error("open", &e))?);
        let find = |names: &[&str]| -> Result<(String, Array<FilesystemStore>), ZarrError> {
            names
                .iter()
                .find_map(|n| Array::open(store.clone(), &format!("/{n}")).ok().map(|a| (n.to_string(), a)))
                .ok_or_else(|| ZarrError::MissingVariable {
                    store: shown.clone(),
                    variable: names[0].to_string(),
                    names: names.iter().map(|n| format!("`{n}`")).collect::<Vec<_>>().join(", "),
                })
        };
        let (u_name, u_array) = find(&U)?;
        let dims = dimension_names(&u_array, &u_name, &shown)?;
        let axis_name = |names: &[&str], what: &str| -> Result<String, ZarrError> {
            dims.iter().find(|d| names.contains(&d.as_str())).cloned().ok_or_else(|| ZarrError::Invalid {
                store: shown.clone(),
                variable: u_name.clone(),
                message: format!("no {what} dimension ({}) among ({})", names.join(", "), dims.join(", ")),
            })
        };
        let names = [
            axis_name(&TIME, "time")?,
            axis_name(&LEVEL, "level")?,
            axis_name(&LAT, "latitude")?,
            axis_name(&LON, "longitude")?,
        ];
        let coordinate = |name: &str| -> Result<(Array<FilesystemStore>, Vec<f64>), ZarrError> {
            let array = Array::open(store.clone(), &format!("/{name}")).map_err(|e| ZarrError::MissingVariable {
                store: shown.clone(),
                variable: name.to_string(),
                names: format!("the coordinate `{name}` ({e})"),
            })?;
            let values = read_f64(&array, &ArraySubset::new_with_shape(array.shape().to_vec()), name, &shown)?;
            Ok((array, values))
        };
        let (time_array, raw_times) = coordinate(&names[0])?;
        let (level_array, levels_hpa) = coordinate(&names[1])?;
        let (_, lats) = coordinate(&names[2])?;
        let (_, lons) = coordinate(&names[3])?;
        let level_units = text_attribute(&level_array, "units").unwrap_or_else(|| "hPa".into());
        let levels_hpa = match level_units.as_str() {
            "hPa" | "millibars" | "mbar" | "millibar" => levels_hpa,
            "Pa" => levels_hpa.iter().map(|p| p / 100.0).collect(),
            other => {
                return Err(ZarrError::Invalid {
                    store: shown.clone(),
                    variable: names[1].clone(),
                    message: format!("units `{other}`, expected hPa, millibars or Pa"),
                })
            }
        };
        let times = decode_times(&time_array, &raw_times, &names[0], &shown)?;
        let variable = |name: String, array: Array<FilesystemStore>| -> Result<Variable, ZarrError> {
            let dims = dimension_names(&array, &name, &shown)?;
            let mut axes = [0usize; 4];
            for (k, axis) in names.iter().enumerate() {
                axes[k] = dims.iter().position(|d| d == axis).ok_or_else(|| ZarrError::Invalid {
                    store: shown.clone(),
                    variable: name.clone(),
                    message: format!("dimensions ({}), expected ({})", dims.join(", "), names.join(", ")),
                })?;
            }
            if dims.len() != 4 {
                return Err(ZarrError::Invalid {
                    store: shown.clone(),
                    variable: name,
                    message: format!("dimensions ({}), expected ({})", dims.join(", "), names.join(", ")),
                });
            }
            let number = |key: &str| array.attributes().get(key).and_then(serde_json::Value::as_f64);
            let missing = ["_FillValue", "missing_value"].iter().filter_map(|k| number(k)).collect();
            Ok(Variable {
                scale: number("scale_factor").unwrap_or(1.0),
                offset: number("add_offset").unwrap_or(0.0),
                missing,
                axes,
                name,
                array,
            })
        };
        let u = variable(u_name, u_array)?;
        let (v_name, v_array) = find(&V)?;
        let v = variable(v_name, v_array)?;
        let z = find(&Z).ok().map(|(n, a)| variable(n, a)).transpose()?;
        let t = find(&T).ok().map(|(n, a)| variable(n, a)).transpose()?;
        let time_chunk = u
            .array
            .chunk_grid()
            .chunk_shape(&[0; 4])
            .ok()
            .flatten()
            .map_or(24, |shape| shape[u.axes[0]].get() as usize)
            .max(1);
        let identity = [Some(&u), Some(&v), z.as_ref(), t.as_ref()]
            .into_iter()
            .flatten()
            .map(|var| {
                format!(
                    "{} {:?} {}",
                    var.name,
                    var.array.shape(),
                    serde_json::to_string(var.array.metadata()).unwrap_or_default()
                )
            })
            .collect::<Vec<_>>()
            .join("; ");
        let identity = format!("{shown}: {} times {:?} … {:?}; {identity}", times.len(), times.first(), times.last());
        Ok(Self { path: path.to_path_buf(), times, levels_hpa, lats, lons, u, v, z, t, time_chunk, identity })
    }

    /// The valid times, in store order.
    pub fn times(&self) -> &[DateTime<Utc>] {
        &self.times
    }

    /// Grid latitudes, degrees north.
    pub fn latitudes_deg(&self) -> &[f64] {
        &self.lats
    }

    /// Grid longitudes, degrees east.
    pub fn longitudes_deg(&self) -> &[f64] {
        &self.lons
    }

    /// Pressure levels, hPa.
    pub fn levels_hpa(&self) -> &[f64] {
        &self.levels_hpa
    }

    /// Time steps per chunk of the wind arrays (the stream reads this many at a time).
    pub fn time_chunk(&self) -> usize {
        self.time_chunk
    }

    /// What identifies the store's contents: its path, shapes, array metadata and time span.
    pub fn identity(&self) -> String {
        self.identity.clone()
    }

    /// The profiles at `site` of the times with index in `range`, and the reader's notices.
    pub fn read_site(
        &self,
        site: &Era5Site,
        options: &Era5Options,
        range: Range<usize>,
    ) -> Result<(Vec<WindInstant>, Vec<String>), ZarrError> {
        let shown = self.path.display().to_string();
        let (lat_w, lon_w, _cell, mut notices) = site_weights(&self.lats, &self.lons, site, options, &shown)?;
        let span = |w: &[(usize, f64)]| {
            let lo = w.iter().map(|p| p.0).min().unwrap_or(0);
            let hi = w.iter().map(|p| p.0).max().unwrap_or(0);
            lo..hi + 1
        };
        let (lat_span, lon_span) = (span(&lat_w), span(&lon_w));
        let at_site = |var: &Variable| -> Result<Vec<Vec<f64>>, ZarrError> {
            let mut ranges = vec![0..0; 4];
            let wanted = [
                range.start as u64..range.end as u64,
                0..self.levels_hpa.len() as u64,
                lat_span.start as u64..lat_span.end as u64,
                lon_span.start as u64..lon_span.end as u64,
            ];
            for (k, r) in wanted.iter().enumerate() {
                ranges[var.axes[k]] = r.clone();
            }
            let values = read_f64(&var.array, &ArraySubset::new_with_ranges(&ranges), &var.name, &shown)?;
            let shape: Vec<usize> = ranges.iter().map(|r| (r.end - r.start) as usize).collect();
            let flat = |index: [usize; 4]| {
                let mut full = [0usize; 4];
                for k in 0..4 {
                    full[var.axes[k]] = index[k];
                }
                full.iter().zip(&shape).fold(0, |acc, (&i, &n)| acc * n + i)
            };
            let unpack = |raw: f64| {
                if raw.is_nan() || var.missing.contains(&raw) {
                    f64::NAN
                } else {
                    raw * var.scale + var.offset
                }
            };
            Ok((0..range.len())
                .map(|ti| {
                    (0..self.levels_hpa.len())
                        .map(|li| {
                            let mut sum = 0.0;
                            for &(i, wi) in &lat_w {
                                for &(j, wj) in &lon_w {
                                    let w = wi * wj;
                                    if w != 0.0 {
                                        sum +=
                                            w * unpack(values[flat([ti, li, i - lat_span.start, j - lon_span.start])]);
                                    }
                                }
                            }
                            sum
                        })
                        .collect()
                })
                .collect())
        };
        let cols = SiteColumns {
            times: self.times[range.clone()].to_vec(),
            levels_hpa: self.levels_hpa.clone(),
            u: at_site(&self.u)?,
            v: at_site(&self.v)?,
            z: self.z.as_ref().map(at_site).transpose()?,
            t: self.t.as_ref().map(at_site).transpose()?,
        };
        let (series, more) = build_series(&cols, site, options, &shown, "time")?;
        notices.extend(more);
        Ok((series.into_instants(), notices))
    }

    /// The profiles at `site` in the calendar years `years`, read a time chunk at a time.
    pub fn site_stream<'a>(
        &'a self,
        site: &Era5Site,
        options: &Era5Options,
        years: RangeInclusive<i32>,
    ) -> Result<impl Iterator<Item = Result<WindInstant, ZarrError>> + 'a, ZarrError> {
        let start = self.times.partition_point(|t| t.year() < *years.start());
        let end = self.times.partition_point(|t| t.year() <= *years.end());
        let (site, options, chunk) = (*site, *options, self.time_chunk);
        // Chunks aligned with the store's, so that each is decoded once.
        let first_chunk = start / chunk;
        let pieces =
            (first_chunk..end.div_ceil(chunk)).map(move |c| (c * chunk).max(start)..((c + 1) * chunk).min(end));
        Ok(pieces.filter(|r| !r.is_empty()).flat_map(move |range| {
            let items: Vec<Result<WindInstant, ZarrError>> = match self.read_site(&site, &options, range) {
                Ok((instants, _)) => instants.into_iter().map(Ok).collect(),
                Err(e) => vec![Err(e)],
            };
            items
        }))
    }
}

/// The dimension names of `array`: v3 `dimension_names`, else the v2 `_ARRAY_DIMENSIONS`
/// attribute that xarray writes.
fn dimension_names(array: &Array<FilesystemStore>, name: &str, store: &str) -> Result<Vec<String>, ZarrError> {
    if let Some(names) = array.dimension_names() {
        if names.iter().all(Option::is_some) {
            return Ok(names.iter().flatten().cloned().collect());
        }
    }
    array
        .attributes()
        .get("_ARRAY_DIMENSIONS")
        .and_then(|v| v.as_array())
        .map(|a| a.iter().filter_map(|d| d.as_str().map(String::from)).collect())
        .ok_or_else(|| ZarrError::Invalid {
            store: store.to_string(),
            variable: name.to_string(),
            message: "no dimension names (v3 `dimension_names` or the v2 attribute `_ARRAY_DIMENSIONS`)".into(),
        })
}

fn text_attribute(array: &Array<FilesystemStore>, key: &str) -> Option<String> {
    array.attributes().get(key).and_then(|v| v.as_str()).map(String::from)
}

/// The values of `subset` of `array` as f64, whatever its numeric data type.
fn read_f64(
    array: &Array<FilesystemStore>,
    subset: &ArraySubset,
    name: &str,
    store: &str,
) -> Result<Vec<f64>, ZarrError> {
    use zarrs::array::data_type as dt;
    let err = |e: zarrs::array::ArrayError| ZarrError::Read {
        store: store.to_string(),
        what: format!("`{name}`"),
        message: e.to_string(),
    };
    let t = array.data_type();
    macro_rules! as_f64 {
        ($($make:ident => $ty:ty),*) => {
            $(if *t == dt::$make() {
                return Ok(array.retrieve_array_subset::<Vec<$ty>>(subset).map_err(err)?.into_iter().map(|x| x as f64).collect());
            })*
        };
    }
    as_f64!(float32 => f32, float64 => f64, int16 => i16, int32 => i32, int64 => i64, uint16 => u16, uint32 => u32, int8 => i8, uint8 => u8);
    Err(ZarrError::Invalid {
        store: store.to_string(),
        variable: name.to_string(),
        message: "a data type other than numbers".into(),
    })
}

/// The valid times of a CF-encoded time coordinate (`units`: `hours since …`).
fn decode_times(
    array: &Array<FilesystemStore>,
    raw: &[f64],
    name: &str,
    store: &str,
) -> Result<Vec<DateTime<Utc>>, ZarrError> {
    let invalid =
        |message: String| ZarrError::Invalid { store: store.to_string(), variable: name.to_string(), message };
    let units = text_attribute(array, "units").unwrap_or_default();
    if let Some(calendar) = text_attribute(array, "calendar") {
        if !["standard", "gregorian", "proleptic_gregorian"].contains(&calendar.as_str()) {
            return Err(invalid(format!("calendar `{calendar}`; only the Gregorian calendar is supported")));
        }
    }
    let (step_ms, epoch) = parse_time_units(&units).ok_or_else(|| {
        invalid(format!("units `{units}`, expected `seconds|minutes|hours|days since YYYY-MM-DD[ hh:mm:ss]`"))
    })?;
    let epoch_ms = epoch.timestamp_millis() as f64;
    raw.iter()
        .map(|&v| {
            cf_time_ms(v, step_ms, epoch_ms)
                .and_then(|ms| DateTime::<Utc>::from_timestamp_millis(ms as i64))
                .ok_or_else(|| {
                    invalid(format!("the time value {v} (`{units}`) is outside the years the reader accepts"))
                })
        })
        .collect()
}
