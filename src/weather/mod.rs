//! Wind over time at one site: the series a mission replays, its statistics, and the synthetic
//! month generated from an envelope.

pub mod envelope;
pub mod series;
pub mod stats;
pub mod synth;
