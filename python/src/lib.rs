//! `stratotether._core`: the Rust engine as a Python extension module, built on the library's run
//! layer (`stratotether::plan`). Every job is one function that builds the plan from a scenario
//! and keyword overrides — the same plan, checks and messages as the command line — runs it with
//! the GIL released, and hands back the report as the CLI's JSON text and, for the replay, its
//! instants as numpy columns. The Python layer (`python/stratotether/`) turns those into xarray
//! and pandas objects. Nothing here is physics: a new option is a plan override first.

mod climatology;
mod columns;
mod errors;
mod jobs;
mod scenario;
mod studies;
mod wind;

use pyo3::prelude::*;

/// The extension module.
#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_class::<scenario::Scenario>()?;
    m.add_class::<wind::Wind>()?;
    m.add_function(wrap_pyfunction!(wind::read_wind, m)?)?;
    m.add_function(wrap_pyfunction!(wind::wind_from_profiles, m)?)?;
    m.add_function(wrap_pyfunction!(wind::wind_from_era5_grid, m)?)?;
    m.add_function(wrap_pyfunction!(jobs::replay, m)?)?;
    m.add_function(wrap_pyfunction!(jobs::launch, m)?)?;
    m.add_function(wrap_pyfunction!(jobs::replay_fields, m)?)?;
    m.add_function(wrap_pyfunction!(studies::solve, m)?)?;
    m.add_function(wrap_pyfunction!(studies::design, m)?)?;
    m.add_function(wrap_pyfunction!(studies::sweep, m)?)?;
    m.add_function(wrap_pyfunction!(studies::simulate, m)?)?;
    m.add_class::<climatology::Plan>()?;
    m.add_class::<climatology::Part>()?;
    m.add_class::<climatology::Source>()?;
    m.add_function(wrap_pyfunction!(climatology::_climatology_part, m)?)?;
    m.add_function(wrap_pyfunction!(climatology::climatology_units, m)?)?;
    m.add_function(wrap_pyfunction!(climatology::climatology_region_sites, m)?)?;
    m.add_function(wrap_pyfunction!(climatology::climatology_read_sites, m)?)?;
    Ok(())
}
