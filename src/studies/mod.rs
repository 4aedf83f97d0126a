//! Studies: what the command line's tables and reports show, computed as typed results that a
//! Rust user (and the tests) can read directly, without scraping a table or an HTML page.
//!
//! Each study takes validated domain values (a scenario, an envelope's wind profiles) and returns
//! plain serialisable structs; printing and file formats stay in the binary.

pub mod compare;
pub mod report;
pub mod solve;
