//! Wind at one site: the envelope a system is designed for (the site's maximum-wind statistics),
//! the series a mission replays, its statistics, the synthetic month generated from an envelope,
//! and the one text format of the series' valid times.

pub mod envelope;
pub mod series;
pub mod stats;
pub mod synth;
pub mod time;
