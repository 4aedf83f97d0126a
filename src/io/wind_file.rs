//! Reading a wind series from whichever file a user has: the long CSV format, or an ERA5
//! NetCDF file (`.nc`) read at the site.

use super::era5::{read_era5_path, Era5Error, Era5Site};
use super::wind_csv::{read_wind_csv_path, WindCsvError};
use crate::weather::series::WindSeries;
use std::path::Path;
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
    /// A NetCDF file but no site to read it at.
    #[error("{0}: a NetCDF file is read at a site: give the site's latitude and longitude")]
    NoSite(String),
}

/// Whether `path` names a NetCDF file (by its extension).
pub fn is_netcdf(path: &Path) -> bool {
    matches!(
        path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase).as_deref(),
        Some("nc" | "nc4" | "netcdf" | "cdf")
    )
}

/// Reads the series in `path` (CSV, or NetCDF at `site`), with the CSV's comment lines.
pub fn read_wind_series(path: &Path, site: Option<&Era5Site>) -> Result<(WindSeries, Vec<String>), WindFileError> {
    if is_netcdf(path) {
        let site = site.ok_or_else(|| WindFileError::NoSite(path.display().to_string()))?;
        Ok((read_era5_path(path, site)?, vec![format!("ERA5 pressure levels from {}", path.display())]))
    } else {
        Ok(read_wind_csv_path(path)?)
    }
}
