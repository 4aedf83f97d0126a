//! Missions over time: the fixed system flown (`flight::Mission`), the operator's event
//! thresholds (`events`), the long-duration replay of the system over a wind series, and the
//! replay of every member of an ensemble.

pub mod ensemble;
pub mod events;
pub mod flight;
pub mod replay;
