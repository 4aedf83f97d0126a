//! Missions over time: the long-duration replay of a fixed system over a wind series.

pub mod ensemble;
pub mod events;
pub mod flight;
pub mod replay;
