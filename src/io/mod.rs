//! File formats read at the edge: envelope CSV, wind-series CSV (and its writer), ERA5 NetCDF and
//! GRIB. The logs a run writes are in [`crate::log`].

pub mod envelope_csv;
pub mod era5;
pub mod grib;
pub mod wind_csv;
pub mod wind_file;
