//! The climatology's engine for a distributed caller (the Python layer maps it over Dask): the
//! validated plan (`stratotether::climatology::plan`), the units of work (site × year, the
//! engine's fixed order), one unit's profiles evaluated into a part — the rows a part file holds,
//! in memory and pickled as that file's table — and a site's parts merged into its aggregate rows
//! (the columns of the command line's Parquet aggregate). The screen, the hold check and the
//! statistics are the library's; nothing here computes a result. Each evaluation runs with the
//! GIL released, on `threads` threads, and checks for Ctrl-C between batches of profiles.

use crate::errors::{message, raise};
use crate::jobs::detached;
use crate::scenario::Scenario;
use crate::wind::Wind;
use chrono::Datelike;
use numpy::{PyArray1, PyArrayMethods, PyReadonlyArray1};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyTuple};
use std::path::{Path, PathBuf};
use stratotether::climatology::aggregate::merge;
use stratotether::climatology::evaluate::{evaluate_unit, BATCH_PROFILES};
use stratotether::climatology::parts::{aggregate_table, part_from_table, part_table, provenance};
use stratotether::climatology::plan::{ClimatologyError, ClimatologyPlan, ClimatologySettings};
use stratotether::climatology::source::{read_sites, region_sites, scenario_site, SiteSelection, WindSource};
use stratotether::climatology::units::{all_units, Site, Unit};
use stratotether::io::era5::Era5Options;
use stratotether::io::parquet::{ColumnData, Table};
use stratotether::plan::flight::ReadOverrides;
use stratotether::weather::series::{WindInstant, WindSeries};

/// A site as Python passes it: (name, latitude °N, longitude °E, ground altitude m).
type SiteTuple = (String, f64, f64, f64);

fn site_of((name, latitude_deg, longitude_deg, ground_altitude_m): SiteTuple) -> Site {
    Site { name, latitude_deg, longitude_deg, ground_altitude_m }
}

fn tuple_of(site: &Site) -> SiteTuple {
    (site.name.clone(), site.latitude_deg, site.longitude_deg, site.ground_altitude_m)
}

/// A climatology error as its Python exception, with the message the command line prints.
fn climatology_error(py: Python<'_>, error: ClimatologyError) -> PyErr {
    let class = match &error {
        ClimatologyError::Scenario(_) => "ScenarioError",
        ClimatologyError::Setup(plan) => crate::errors::class_of(plan),
        ClimatologyError::Setting { .. } => "OptionError",
        ClimatologyError::Input(_) | ClimatologyError::Series { .. } => "WindFileError",
        ClimatologyError::Output(_) => "OutputError",
        ClimatologyError::Screen { .. } | ClimatologyError::Hold { .. } | ClimatologyError::DuplicateTime { .. } => {
            "RunError"
        }
    };
    raise(py, class, message(&error))
}

/// A validated climatology (`stratotether._core.ClimatologyPlan`): the scenario's mission, the
/// screen's and the hold check's settings, the statistics' settings and how gridded wind is read.
#[pyclass(frozen, module = "stratotether._core", name = "ClimatologyPlan")]
pub struct Plan {
    plan: ClimatologyPlan,
    options: Era5Options,
    /// The scenario's site (`None` without coordinates).
    site: Option<Site>,
    /// The scenario's winch altitude, m (the default of sites given without one).
    ground_altitude_m: f64,
}

#[pymethods]
impl Plan {
    /// The plan of `scenario` with the settings of `stratotether climatology` (same defaults,
    /// checks and messages); `nearest`, `altitude_from_pressure`, `member` over the scenario's
    /// `[wind]` keys.
    #[new]
    #[pyo3(signature = (scenario, window_h = 6.0, percentiles = vec![5.0, 50.0, 95.0], dynamic = false, step_m = 500.0, design_ksf = None, safe_factor = 1.0, marginal_factor = 1.2, payout_rate_m_s = None, max_segment_m = 1000.0, nearest = false, altitude_from_pressure = false, member = None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        py: Python<'_>,
        scenario: &Scenario,
        window_h: f64,
        percentiles: Vec<f64>,
        dynamic: bool,
        step_m: f64,
        design_ksf: Option<f64>,
        safe_factor: f64,
        marginal_factor: f64,
        payout_rate_m_s: Option<f64>,
        max_segment_m: f64,
        nearest: bool,
        altitude_from_pressure: bool,
        member: Option<i64>,
    ) -> PyResult<Self> {
        let settings = ClimatologySettings {
            window_h,
            percentiles,
            dynamic,
            step_m,
            design_ksf,
            safe_factor,
            marginal_factor,
            payout_rate_m_s,
            max_segment_m,
        };
        let scenario = &scenario.inner;
        let plan = ClimatologyPlan::new(scenario, settings).map_err(|e| climatology_error(py, e))?;
        let options = ReadOverrides { nearest, altitude_from_pressure, member }.options(scenario.wind_reading);
        Ok(Self { plan, options, site: scenario_site(scenario), ground_altitude_m: scenario.site.ground_altitude_m })
    }

    /// The plan's fingerprint (16 hex digits): equal plans, equal fingerprints.
    #[getter]
    fn fingerprint(&self) -> String {
        self.plan.fingerprint()
    }

    /// The scenario's name.
    #[getter]
    fn scenario_name(&self) -> &str {
        &self.plan.scenario_name
    }

    /// The scenario's site (name, latitude, longitude, ground altitude), `None` without one.
    #[getter]
    fn scenario_site(&self) -> Option<SiteTuple> {
        self.site.as_ref().map(tuple_of)
    }

    /// The scenario's winch altitude, m.
    #[getter]
    fn ground_altitude_m(&self) -> f64 {
        self.ground_altitude_m
    }

    /// How gridded wind is read: (nearest, altitude_from_pressure, member).
    #[getter]
    fn reading(&self) -> (bool, bool, Option<i64>) {
        (self.options.nearest, self.options.altitude_from_pressure, self.options.member)
    }

    /// The provenance of an aggregate of this plan over `inputs` (the aggregate file's key-value
    /// metadata, keys `stratotether.…`), with `extra` pairs.
    fn provenance(&self, inputs: &str, extra: Vec<(String, String)>) -> Vec<(String, String)> {
        let extra: Vec<(&str, String)> = extra.iter().map(|(k, v)| (k.as_str(), v.clone())).collect();
        provenance(&self.plan.fingerprint(), &self.plan.scenario_name, &self.plan.settings, inputs, &extra)
    }

    /// Evaluates the profiles of `wind` in `year` at `site` (one unit; `None`: a year without
    /// profiles): the part. `inputs` describes where the profiles came from (recorded in the part).
    #[pyo3(signature = (site, wind, year, inputs, threads = None))]
    fn evaluate(
        &self,
        py: Python<'_>,
        site: SiteTuple,
        wind: Option<PyRef<'_, Wind>>,
        year: i32,
        inputs: String,
        threads: Option<usize>,
    ) -> PyResult<Part> {
        let instants: Vec<&WindInstant> = match &wind {
            Some(w) => w.series.instants().iter().filter(|i| i.time.year() == year).collect(),
            None => Vec::new(),
        };
        self.evaluate_instants(py, site_of(site), &instants, year, inputs, threads)
    }

    /// Evaluates the unit (site `site` of `source`, `year`) from the wind source: the part.
    #[pyo3(signature = (source, site, year, threads = None))]
    fn evaluate_source(
        &self,
        py: Python<'_>,
        source: &Source,
        site: usize,
        year: i32,
        threads: Option<usize>,
    ) -> PyResult<Part> {
        let sites = source.inner.sites();
        let Some(at) = sites.get(site).cloned() else {
            return Err(raise(py, "OptionError", format!("site {site}: the source has {} sites", sites.len())));
        };
        let inputs = source.inner.unit_inputs(Unit { site, year }).map_err(|e| climatology_error(py, e))?;
        let read = py.detach(|| -> Result<WindSeries, ClimatologyError> {
            let profiles = source.inner.profiles(site, year..=year)?.collect::<Result<Vec<WindInstant>, _>>()?;
            WindSeries::new(profiles).map_err(|source| ClimatologyError::Series { site: at.name.clone(), source })
        });
        let series = read.map_err(|e| climatology_error(py, e))?;
        let instants: Vec<&WindInstant> = series.instants().iter().collect();
        self.evaluate_instants(py, at, &instants, year, inputs, threads)
    }

    /// Merges the parts of one site (any order and chunking) into its aggregate rows: the
    /// aggregate file's columns (numpy arrays; text as lists) in its row order.
    fn merge<'py>(&self, py: Python<'py>, parts: Vec<PyRef<'py, Part>>) -> PyResult<Bound<'py, PyDict>> {
        let fingerprint = self.plan.fingerprint();
        let mut results = Vec::with_capacity(parts.len());
        for part in &parts {
            let (info, result) =
                part_from_table(&part.table, Path::new("part")).map_err(|e| climatology_error(py, e))?;
            if info.plan != fingerprint {
                return Err(raise(
                    py,
                    "RunError",
                    format!(
                        "site {}, year {}: a part of plan {}, not of this plan {fingerprint}",
                        info.site.name, info.year, info.plan
                    ),
                ));
            }
            results.push(result);
        }
        let aggregate = py.detach(|| merge(results, &self.plan.settings)).map_err(|e| climatology_error(py, e))?;
        columns(py, &aggregate_table(&aggregate, Vec::new()), false)
    }
}

impl Plan {
    /// `instants` (one unit, in time order) evaluated in batches with the GIL released; Ctrl-C
    /// is checked between batches (with the GIL, on this thread) and raised as KeyboardInterrupt.
    fn evaluate_instants(
        &self,
        py: Python<'_>,
        site: Site,
        instants: &[&WindInstant],
        year: i32,
        inputs: String,
        threads: Option<usize>,
    ) -> PyResult<Part> {
        let mut rows = Vec::with_capacity(instants.len());
        for batch in instants.chunks(BATCH_PROFILES) {
            let part = detached(py, threads, || evaluate_unit(&self.plan, &site, batch.iter().map(|&i| i.clone())))?
                .map_err(|e| climatology_error(py, e))?;
            rows.extend(part.rows);
            py.check_signals()?;
        }
        let result = stratotether::climatology::evaluate::UnitResult { site, rows };
        let plan = &self.plan;
        let table = part_table(&result, year, &plan.fingerprint(), &plan.scenario_name, &plan.settings, &inputs);
        Ok(Part { table, site: result.site, year, profiles: result.rows.len() })
    }
}

/// One unit's evaluated profiles (`stratotether._core.ClimatologyPart`): the table its part file
/// would hold (rows and metadata). It pickles as that table, so it travels between processes.
#[pyclass(frozen, module = "stratotether._core", name = "ClimatologyPart")]
pub struct Part {
    table: Table,
    site: Site,
    year: i32,
    profiles: usize,
}

#[pymethods]
impl Part {
    /// The site (name, latitude, longitude, ground altitude).
    #[getter]
    fn site(&self) -> SiteTuple {
        tuple_of(&self.site)
    }

    /// The year.
    #[getter]
    fn year(&self) -> i32 {
        self.year
    }

    /// The number of profiles.
    fn __len__(&self) -> usize {
        self.profiles
    }

    /// The per-profile rows: the `--per-profile` file's columns (times as int64 ms since 1970).
    fn columns<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        columns(py, &self.table, false)
    }

    /// The key-value metadata of its part file.
    #[getter]
    fn metadata(&self) -> Vec<(String, String)> {
        self.table.metadata.clone()
    }

    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let state = columns(py, &self.table, true)?;
        let constructor = py.import("stratotether._core")?.getattr("_climatology_part")?;
        Ok((
            constructor,
            PyTuple::new(py, [state.into_any(), self.table.metadata.clone().into_pyobject(py)?.into_any()])?,
        ))
    }
}

/// A part rebuilt from its pickled state (`ClimatologyPart.__reduce__`).
#[pyfunction]
pub fn _climatology_part(py: Python<'_>, state: &Bound<'_, PyDict>, metadata: Vec<(String, String)>) -> PyResult<Part> {
    let mut table = Table { columns: Vec::new(), metadata };
    for (name, value) in state.iter() {
        table.columns.push((name.extract()?, column_from(&value)?));
    }
    let (info, result) = part_from_table(&table, Path::new("pickled part")).map_err(|e| climatology_error(py, e))?;
    Ok(Part { profiles: result.rows.len(), table, site: info.site, year: info.year })
}

/// A table's columns as a dict: numbers as numpy arrays (nulls NaN, or with `exact` a
/// `(values, valid)` pair of arrays, so that a pickled part reads back as it was), text as lists.
fn columns<'py>(py: Python<'py>, table: &Table, exact: bool) -> PyResult<Bound<'py, PyDict>> {
    let out = PyDict::new(py);
    for (name, data) in &table.columns {
        let value: Bound<'py, PyAny> = match data {
            ColumnData::F64(v) => {
                let values = PyArray1::from_iter(py, v.iter().map(|x| x.unwrap_or(f64::NAN))).into_any();
                if exact {
                    let valid = PyArray1::from_iter(py, v.iter().map(Option::is_some));
                    PyTuple::new(py, [values, valid.into_any()])?.into_any()
                } else {
                    values
                }
            }
            ColumnData::I64(v) => PyArray1::from_slice(py, v).into_any(),
            ColumnData::TimeMs(v) => {
                let values = PyArray1::from_slice(py, v).into_any();
                if exact {
                    PyTuple::new(py, [values, "time_ms".into_pyobject(py)?.into_any()])?.into_any()
                } else {
                    values
                }
            }
            ColumnData::I32(v) => PyArray1::from_slice(py, v).into_any(),
            ColumnData::Bool(v) => PyArray1::from_slice(py, v).into_any(),
            ColumnData::Text(v) => PyList::new(py, v)?.into_any(),
        };
        out.set_item(name, value)?;
    }
    Ok(out)
}

/// A column back from [`columns`] with `exact`.
fn column_from(value: &Bound<'_, PyAny>) -> PyResult<ColumnData> {
    if let Ok((values, valid)) = value.extract::<(PyReadonlyArray1<'_, f64>, PyReadonlyArray1<'_, bool>)>() {
        let (values, valid) = (values.as_array(), valid.as_array());
        return Ok(ColumnData::F64(values.iter().zip(valid.iter()).map(|(&x, &ok)| ok.then_some(x)).collect()));
    }
    if let Ok((values, _)) = value.extract::<(PyReadonlyArray1<'_, i64>, String)>() {
        return Ok(ColumnData::TimeMs(values.as_array().to_vec()));
    }
    if let Ok(values) = value.cast::<PyArray1<i64>>() {
        return Ok(ColumnData::I64(values.readonly().as_array().to_vec()));
    }
    if let Ok(values) = value.cast::<PyArray1<i32>>() {
        return Ok(ColumnData::I32(values.readonly().as_array().to_vec()));
    }
    if let Ok(values) = value.cast::<PyArray1<bool>>() {
        return Ok(ColumnData::Bool(values.readonly().as_array().to_vec()));
    }
    Ok(ColumnData::Text(value.extract::<Vec<Option<String>>>()?))
}

/// The climatology's wind input opened from paths as the command line opens `--wind`
/// (`stratotether._core.ClimatologySource`): one Zarr store, ERA5 files or CSV series, the sites
/// (the scenario's, a region's grid points, or listed) and the years. Every file is checked here.
#[pyclass(frozen, module = "stratotether._core", name = "ClimatologySource")]
pub struct Source {
    inner: WindSource,
}

#[pymethods]
impl Source {
    /// Opens `paths` for `plan`: `region` as `--region` (`LAT0:LAT1,LON0:LON1`), or `sites`, or
    /// the scenario's site.
    #[new]
    #[pyo3(signature = (paths, plan, region = None, sites = None))]
    fn new(
        py: Python<'_>,
        paths: Vec<PathBuf>,
        plan: &Plan,
        region: Option<String>,
        sites: Option<Vec<SiteTuple>>,
    ) -> PyResult<Self> {
        let selection = selection(py, region.as_deref(), sites)?;
        let default = match (&plan.site, &selection) {
            (Some(site), _) => site.clone(),
            (None, SiteSelection::Sites(_) | SiteSelection::Region { .. }) => Site {
                name: plan.plan.scenario_name.clone(),
                latitude_deg: 0.0,
                longitude_deg: 0.0,
                ground_altitude_m: plan.ground_altitude_m,
            },
            (None, SiteSelection::Scenario) => return Err(no_site(py, plan)),
        };
        let inner = py
            .detach(|| WindSource::open(&paths, &selection, &default, plan.options))
            .map_err(|e| climatology_error(py, e))?;
        Ok(Self { inner })
    }

    /// The sites, in the run's order.
    #[getter]
    fn sites(&self) -> Vec<SiteTuple> {
        self.inner.sites().iter().map(tuple_of).collect()
    }

    /// The first and last calendar year of the input.
    #[getter]
    fn years(&self) -> (i32, i32) {
        let years = self.inner.years();
        (*years.start(), *years.end())
    }
}

fn no_site(py: Python<'_>, plan: &Plan) -> PyErr {
    raise(
        py,
        "ScenarioError",
        format!(
            "{}: `site.latitude_deg` and `site.longitude_deg` are needed (or pass sites=)",
            plan.plan.scenario_name
        ),
    )
}

fn selection(py: Python<'_>, region: Option<&str>, sites: Option<Vec<SiteTuple>>) -> PyResult<SiteSelection> {
    Ok(match (region, sites) {
        (Some(_), Some(_)) => return Err(raise(py, "OptionError", "region=, sites=: give one of them".into())),
        (Some(text), None) => text.parse::<SiteSelection>().map_err(|e| climatology_error(py, e))?,
        (None, Some(list)) => SiteSelection::Sites(list.into_iter().map(site_of).collect()),
        (None, None) => SiteSelection::Scenario,
    })
}

/// The units of `sites` sites over the years `first_year` … `last_year`, in the engine's fixed
/// order (site-major, then year): (site index, year) pairs.
#[pyfunction]
pub fn climatology_units(sites: usize, first_year: i32, last_year: i32) -> Vec<(usize, i32)> {
    all_units(sites, first_year..=last_year).into_iter().map(|u| (u.site, u.year)).collect()
}

/// The grid points of `latitudes_deg` × `longitudes_deg` inside `region` (`LAT0:LAT1,LON0:LON1`),
/// named and ordered as the command line's `--region`; winch at `ground_altitude_m`.
#[pyfunction]
pub fn climatology_region_sites(
    py: Python<'_>,
    latitudes_deg: Vec<f64>,
    longitudes_deg: Vec<f64>,
    region: &str,
    ground_altitude_m: f64,
    source: PathBuf,
) -> PyResult<Vec<SiteTuple>> {
    let SiteSelection::Region { lat_deg, lon_deg } =
        region.parse::<SiteSelection>().map_err(|e| climatology_error(py, e))?
    else {
        return Err(raise(py, "OptionError", format!("region `{region}`: expected LAT0:LAT1,LON0:LON1")));
    };
    let sites = region_sites(&latitudes_deg, &longitudes_deg, lat_deg, lon_deg, ground_altitude_m, &source)
        .map_err(|e| climatology_error(py, e))?;
    Ok(sites.iter().map(tuple_of).collect())
}

/// The sites of a sites file (`name,latitude_deg,longitude_deg[,ground_altitude_m]`), as
/// `--sites` reads it; `ground_altitude_m` where the file gives none.
#[pyfunction]
pub fn climatology_read_sites(py: Python<'_>, path: PathBuf, ground_altitude_m: f64) -> PyResult<Vec<SiteTuple>> {
    let sites = read_sites(&path, ground_altitude_m).map_err(|e| climatology_error(py, e))?;
    Ok(sites.iter().map(tuple_of).collect())
}
