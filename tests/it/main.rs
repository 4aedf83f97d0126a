//! The integration tests: one binary, one module per theme.

mod cli;
mod common;
mod gas;
mod invariants;
mod launch;
mod limits;
mod reference;
mod replay;
mod report;
mod studies;
mod weather;
