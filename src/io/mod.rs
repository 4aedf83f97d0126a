//! File formats at the edge: envelope CSV, wind-series CSV, ERA5 NetCDF / GRIB and Zarr readers,
//! profile CSV, Parquet tables.

pub mod ensemble_csv;
pub mod envelope_csv;
pub mod era5;
pub mod era5_grid;
pub mod grib;
pub mod mcap_ensemble;
pub mod mcap_launch;
pub mod mcap_log;
pub mod mcap_motion;
pub mod mission_state;
#[cfg(feature = "parquet")]
pub mod parquet;
pub mod profile_csv;
pub mod replay_csv;
pub mod simulate_csv;
pub mod sweep_csv;
pub mod wind_csv;
pub mod wind_file;
#[cfg(feature = "zarr")]
pub mod zarr;
