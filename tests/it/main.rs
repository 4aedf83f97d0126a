//! The integration tests: one binary, one module per theme.

mod cli;
mod common;
mod era5_real;
mod invariants;
mod launch;
mod limits;
mod reference;
mod replay;
mod report;
mod studies;
mod weather;
