//! stratotether: static-equilibrium simulation of tandem ultra-high-altitude tethered balloons.
//!
//! A top balloon is held at about 30 km by a ground winch through a 30–40 km tether; a small
//! middle balloon on the same tether sits in the weak-wind layer near 20 km. The crate follows
//! Zhang et al., *Tandem, long-duration, ultra-high-altitude tethered balloon and its system
//! characteristics*, as specified in `docs/model.md`: [`physics`] is the pure model (atmosphere,
//! wind, balloons, tether, static solve), [`design`] the constant-K_SF design method, and the
//! scenario and file formats sit at the edges. [`prelude`] re-exports the common types and entry
//! points; `examples/` shows them at work.
#![warn(missing_docs)]

pub mod climatology;
pub mod design;
pub mod dynamics;
pub mod io;
pub mod launch;
pub mod log;
pub mod mission;
pub mod numerics;
pub mod observe;
pub mod output;
pub mod physics;
pub mod plan;
pub mod prelude;
#[cfg(feature = "report")]
pub mod report;
pub mod scenario;
pub mod studies;
pub mod weather;
