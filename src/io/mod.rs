//! File formats at the edge: the wind-envelope CSV reader and the tether-profile CSV writer.

pub mod envelope_csv;
pub mod profile_csv;
