//! The pure physics core: no file or terminal I/O, SI units, ENU frame (docs/model.md §1–5).

pub mod atmosphere;
pub mod balloon;
pub mod environment;
pub mod equilibrium;
pub mod gas;
pub mod solar;
pub mod tether;
pub mod wind;
