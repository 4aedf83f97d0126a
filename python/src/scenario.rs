//! A validated scenario, as Python holds it: loaded from a file or from TOML text, changed by
//! dotted-key overrides, and carried to other processes as its TOML text and path.

use crate::errors::{message, raise};
use pyo3::prelude::*;
use std::path::PathBuf;
use stratotether::scenario::load::{Scenario as Inner, ScenarioError};

/// A validated scenario (`stratotether._core.Scenario`).
#[pyclass(frozen, module = "stratotether._core")]
pub struct Scenario {
    pub inner: Inner,
}

fn scenario_error(py: Python<'_>, error: ScenarioError) -> PyErr {
    raise(py, "ScenarioError", message(&error))
}

#[pymethods]
impl Scenario {
    /// Reads and validates the scenario file at `path`.
    #[staticmethod]
    fn load(py: Python<'_>, path: PathBuf) -> PyResult<Self> {
        Ok(Self { inner: Inner::load(&path).map_err(|e| scenario_error(py, e))? })
    }

    /// Validates scenario TOML `text`; `path` names it in messages and anchors its relative paths
    /// (default: `scenario.toml` in the current folder).
    #[staticmethod]
    #[pyo3(signature = (text, path = None))]
    fn from_toml(py: Python<'_>, text: &str, path: Option<PathBuf>) -> PyResult<Self> {
        let path = path.unwrap_or_else(|| PathBuf::from("scenario.toml"));
        Ok(Self { inner: Inner::from_toml(text, &path).map_err(|e| scenario_error(py, e))? })
    }

    /// The scenario with `overrides` (pairs of a dotted key and a TOML value as text) set.
    fn with_overrides(&self, py: Python<'_>, overrides: Vec<(String, String)>) -> PyResult<Self> {
        Ok(Self { inner: self.inner.with_overrides(&overrides).map_err(|e| scenario_error(py, e))? })
    }

    /// The TOML text.
    #[getter]
    fn toml(&self) -> &str {
        &self.inner.source_toml
    }

    /// The file it came from.
    #[getter]
    fn path(&self) -> PathBuf {
        self.inner.path.clone()
    }

    /// Its short name.
    #[getter]
    fn name(&self) -> &str {
        &self.inner.name
    }

    /// (latitude °N, longitude °E, ground altitude m) of the winch.
    #[getter]
    fn site(&self) -> (Option<f64>, Option<f64>, f64) {
        let s = &self.inner.site;
        (s.latitude_deg, s.longitude_deg, s.ground_altitude_m)
    }

    /// Its description.
    #[getter]
    fn description(&self) -> Option<&str> {
        self.inner.description.as_deref()
    }
}
