//! File formats read at the edge: envelope CSV, wind-series CSV (and its writer), ERA5 NetCDF,
//! GRIB and Zarr, ERA5 fields handed over as arrays, and the climatology's Parquet tables. The
//! logs and tables a run writes (MCAP, the replay's, launch's, simulate's, sweep's and ensemble's
//! CSV) are in [`crate::log`].

pub mod envelope_csv;
pub mod era5;
pub mod era5_grid;
#[cfg(feature = "era5")]
pub mod grib;
#[cfg(feature = "parquet")]
pub mod parquet;
pub mod wind_csv;
pub mod wind_file;
#[cfg(feature = "zarr")]
pub mod zarr;
