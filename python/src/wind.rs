//! Wind series between Python and the engine: read from a file by the CLI's own reader, built
//! from profile arrays (a Dataset in `read_wind`'s layout), or from ERA5 fields on a grid (a
//! Dataset the user opened from a CDS file), read at the site by the file reader's own weights.

use crate::errors::{message, raise};
use chrono::{DateTime, Utc};
use numpy::{PyArray1, PyArray2, PyReadonlyArray1, PyReadonlyArray2, PyReadonlyArrayDyn};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;
use stratotether::io::era5::{Era5Options, Era5Site};
use stratotether::io::era5_grid::{read_era5_grid, Era5Grid};
use stratotether::io::wind_file::read_wind_file;
use stratotether::physics::wind::WindProfile;
use stratotether::weather::series::{WindInstant, WindSeries};

/// A wind series in the engine (`stratotether._core.Wind`): pass it as `wind=`.
#[pyclass(frozen, module = "stratotether._core")]
pub struct Wind {
    pub series: WindSeries,
    /// What the provenance calls it.
    pub name: String,
    /// Comment lines of the file it came from (notices start with `notice:`).
    pub comments: Vec<String>,
}

fn wind_error(py: Python<'_>, error: &dyn std::error::Error) -> PyErr {
    raise(py, "WindFileError", message(error))
}

fn time_of(py: Python<'_>, ns: i64, source: &str) -> PyResult<DateTime<Utc>> {
    if ns == i64::MIN {
        return Err(raise(py, "WindFileError", format!("{source}: a valid time is NaT (not a time)")));
    }
    Ok(DateTime::from_timestamp_nanos(ns))
}

fn ns_of(time: DateTime<Utc>) -> i64 {
    time.timestamp_nanos_opt().unwrap_or(i64::MIN)
}

#[pymethods]
impl Wind {
    /// The profiles as arrays: `time` (datetime64[ns] as int64), and `altitude_m`, `u_m_s`,
    /// `v_m_s`, `temperature_k`, `pressure_pa` over (time, level), NaN where a profile has fewer
    /// levels (the last two `None` without temperature and pressure).
    fn arrays<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let instants = self.series.instants();
        let levels = instants.iter().map(|i| i.profile.altitudes_m().len()).max().unwrap_or(0);
        let thermo = instants.iter().all(|i| i.profile.thermo().is_some());
        let grid = |f: &dyn Fn(&WindProfile) -> &[f64]| {
            let mut rows = vec![vec![f64::NAN; levels]; instants.len()];
            for (row, i) in rows.iter_mut().zip(instants) {
                row[..f(&i.profile).len()].copy_from_slice(f(&i.profile));
            }
            rows
        };
        let out = PyDict::new(py);
        let times: Vec<i64> = instants.iter().map(|i| ns_of(i.time)).collect();
        out.set_item("time", PyArray1::from_vec(py, times))?;
        out.set_item("altitude_m", PyArray2::from_vec2(py, &grid(&|p| p.altitudes_m()))?)?;
        out.set_item("u_m_s", PyArray2::from_vec2(py, &grid(&|p| p.u_m_s()))?)?;
        out.set_item("v_m_s", PyArray2::from_vec2(py, &grid(&|p| p.v_m_s()))?)?;
        if thermo {
            let t = grid(&|p| p.thermo().map_or(&[][..], |t| &t.temperature_k));
            let p = grid(&|p| p.thermo().map_or(&[][..], |t| &t.pressure_pa));
            out.set_item("temperature_k", PyArray2::from_vec2(py, &t)?)?;
            out.set_item("pressure_pa", PyArray2::from_vec2(py, &p)?)?;
        } else {
            out.set_item("temperature_k", py.None())?;
            out.set_item("pressure_pa", py.None())?;
        }
        out.set_item("name", &self.name)?;
        out.set_item("comments", self.comments.clone())?;
        Ok(out)
    }

    /// The number of profiles.
    fn __len__(&self) -> usize {
        self.series.len()
    }

    /// What the provenance calls it.
    #[getter]
    fn name(&self) -> &str {
        &self.name
    }

    /// The notices of the file it came from.
    #[getter(notices)]
    fn py_notices(&self) -> Vec<String> {
        self.notices()
    }
}

impl Wind {
    /// The notices among the comment lines.
    pub fn notices(&self) -> Vec<String> {
        self.comments.iter().filter_map(|c| c.strip_prefix("notice:")).map(|n| n.trim().to_string()).collect()
    }
}

/// The values of `array`, which must be C-contiguous.
fn contiguous<'a>(
    py: Python<'_>,
    array: &'a PyReadonlyArrayDyn<'_, f64>,
    name: &str,
    what: &str,
) -> PyResult<&'a [f64]> {
    array.as_slice().map_err(|_| raise(py, "WindFileError", format!("{name}: `{what}` is not a C-contiguous array")))
}

/// Reads the wind series in `path` (CSV, ERA5 NetCDF or GRIB) as the CLI does; a gridded file is
/// read at `latitude`, `longitude` with levels above `ground_altitude_m`.
#[pyfunction]
#[pyo3(signature = (path, latitude = None, longitude = None, ground_altitude_m = 0.0, member = None, nearest = false, altitude_from_pressure = false))]
#[allow(clippy::too_many_arguments)]
pub fn read_wind(
    py: Python<'_>,
    path: PathBuf,
    latitude: Option<f64>,
    longitude: Option<f64>,
    ground_altitude_m: f64,
    member: Option<i64>,
    nearest: bool,
    altitude_from_pressure: bool,
) -> PyResult<Wind> {
    let site = latitude.zip(longitude).map(|(latitude_deg, longitude_deg)| Era5Site {
        latitude_deg,
        longitude_deg,
        ground_altitude_m,
    });
    let options = Era5Options { nearest, altitude_from_pressure, member, first_member: false };
    let read = py.detach(|| read_wind_file(&path, site.as_ref(), &options)).map_err(|e| wind_error(py, &e))?;
    Ok(Wind { series: read.series, name: path.display().to_string(), comments: read.comments })
}

/// A series from profile arrays over (time, level): a profile's levels are those with a finite
/// altitude; every profile checked as a file's would be.
#[pyfunction]
#[pyo3(signature = (name, time_ns, altitude_m, u_m_s, v_m_s, temperature_k = None, pressure_pa = None, notices = Vec::new()))]
#[allow(clippy::too_many_arguments)]
pub fn wind_from_profiles(
    py: Python<'_>,
    name: String,
    time_ns: PyReadonlyArray1<'_, i64>,
    altitude_m: PyReadonlyArray2<'_, f64>,
    u_m_s: PyReadonlyArray2<'_, f64>,
    v_m_s: PyReadonlyArray2<'_, f64>,
    temperature_k: Option<PyReadonlyArray2<'_, f64>>,
    pressure_pa: Option<PyReadonlyArray2<'_, f64>>,
    notices: Vec<String>,
) -> PyResult<Wind> {
    let (h, u, v) = (altitude_m.as_array(), u_m_s.as_array(), v_m_s.as_array());
    let (t, p) = (temperature_k.as_ref().map(|a| a.as_array()), pressure_pa.as_ref().map(|a| a.as_array()));
    let times = time_ns.as_array();
    let shape = h.shape().to_vec();
    let same = |other: &[usize]| other == shape.as_slice();
    if shape[0] != times.len()
        || !same(u.shape())
        || !same(v.shape())
        || t.is_some_and(|t| !same(t.shape()))
        || p.is_some_and(|p| !same(p.shape()))
    {
        return Err(raise(py, "WindFileError", format!("{name}: altitude, u, v (and temperature, pressure) must share one (time, level) shape, with one time per row")));
    }
    let mut instants = Vec::with_capacity(times.len());
    for (k, &ns) in times.iter().enumerate() {
        let time = time_of(py, ns, &name)?;
        let levels: Vec<usize> = (0..shape[1]).filter(|&l| h[[k, l]].is_finite()).collect();
        let pick = |a: &numpy::ndarray::ArrayView2<'_, f64>| levels.iter().map(|&l| a[[k, l]]).collect::<Vec<f64>>();
        let profile = WindProfile::new(pick(&h), pick(&u), pick(&v)).and_then(|prof| match (&t, &p) {
            (Some(t), Some(p)) => prof.with_thermo(pick(t), pick(p)),
            _ => Ok(prof),
        });
        let profile = profile.map_err(|e| {
            raise(
                py,
                "WindFileError",
                format!("{name}: profile at {}: {}", stratotether::weather::time::utc_text(time), message(&e)),
            )
        })?;
        instants.push(WindInstant { time, profile });
    }
    let series =
        WindSeries::new(instants).map_err(|e| raise(py, "WindFileError", format!("{name}: {}", message(&e))))?;
    Ok(Wind { series, name, comments: notices.into_iter().map(|n| format!("notice: {n}")).collect() })
}

/// A series from ERA5 fields on pressure levels over a grid (each `[time][level][lat][lon]`),
/// read at the site as the NetCDF reader reads a file.
#[pyfunction]
#[pyo3(signature = (name, time_ns, levels_hpa, latitudes_deg, longitudes_deg, u, v, t, z, latitude, longitude, ground_altitude_m, nearest = false, altitude_from_pressure = false))]
#[allow(clippy::too_many_arguments)]
pub fn wind_from_era5_grid(
    py: Python<'_>,
    name: String,
    time_ns: PyReadonlyArray1<'_, i64>,
    levels_hpa: PyReadonlyArray1<'_, f64>,
    latitudes_deg: PyReadonlyArray1<'_, f64>,
    longitudes_deg: PyReadonlyArray1<'_, f64>,
    u: PyReadonlyArrayDyn<'_, f64>,
    v: PyReadonlyArrayDyn<'_, f64>,
    t: Option<PyReadonlyArrayDyn<'_, f64>>,
    z: Option<PyReadonlyArrayDyn<'_, f64>>,
    latitude: f64,
    longitude: f64,
    ground_altitude_m: f64,
    nearest: bool,
    altitude_from_pressure: bool,
) -> PyResult<Wind> {
    let times =
        time_ns.as_array().iter().map(|&ns| time_of(py, ns, &name)).collect::<PyResult<Vec<DateTime<Utc>>>>()?;
    let (u, v) = (contiguous(py, &u, &name, "u")?, contiguous(py, &v, &name, "v")?);
    let t = t.as_ref().map(|a| contiguous(py, a, &name, "t")).transpose()?;
    let z = z.as_ref().map(|a| contiguous(py, a, &name, "z")).transpose()?;
    let (levels, lats, lons) = (levels_hpa.as_slice()?, latitudes_deg.as_slice()?, longitudes_deg.as_slice()?);
    let grid = Era5Grid {
        times: &times,
        levels_hpa: levels,
        latitudes_deg: lats,
        longitudes_deg: lons,
        u_m_s: u,
        v_m_s: v,
        temperature_k: t,
        geopotential_m2_s2: z,
    };
    let site = Era5Site { latitude_deg: latitude, longitude_deg: longitude, ground_altitude_m };
    let options = Era5Options { nearest, altitude_from_pressure, member: None, first_member: false };
    // Read with the GIL released: on a Dask worker its other threads (the transfers) go on meanwhile.
    let read = py.detach(|| read_era5_grid(&grid, &site, &options, &name));
    let (series, notices) = read.map_err(|e| wind_error(py, &e))?;
    Ok(Wind { series, name, comments: notices.into_iter().map(|n| format!("notice: {n}")).collect() })
}
