//! File formats read at the edge: envelope CSV, wind-series CSV (and its writer), ERA5 NetCDF,
//! GRIB and Zarr, ERA5 fields handed over as arrays; the tables written for other tools (sweep,
//! motion and ensemble CSV, Parquet). The logs a run writes are in [`crate::log`].

pub mod ensemble_csv;
pub mod envelope_csv;
pub mod era5;
pub mod era5_grid;
pub mod grib;
#[cfg(feature = "parquet")]
pub mod parquet;
pub mod simulate_csv;
pub mod sweep_csv;
pub mod wind_csv;
pub mod wind_file;
#[cfg(feature = "zarr")]
pub mod zarr;
