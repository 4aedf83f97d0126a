//! The integration tests: one binary, one module per theme.

mod architecture;
mod bounds;
mod cli;
mod climatology;
mod common;
mod docs;
mod dynamic_liftoff;
mod dynamic_study;
mod dynamics;
mod ensemble;
mod era5_real;
mod fuzz;
mod gas;
mod invariants;
mod launch;
mod layouts;
mod limits;
mod logs;
mod observers;
mod plans;
mod reference;
mod replay;
mod report;
mod safety;
mod studies;
mod weather;
