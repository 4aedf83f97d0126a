//! File formats at the edge: wind envelope CSV.

pub mod envelope_csv;
