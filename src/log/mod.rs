//! The logs a run writes: one MCAP sink (`sink`: the file, its channels, sequence numbers,
//! metadata, `/tf` and a writer thread), one mapper per kind of run that turns its records into
//! messages ([`replay`], [`launch`], [`motion`], [`ensemble`]), the drawing helpers of the 3D
//! scenes (`draw`), the events as the viewer shows them (`events`: the operator's events are
//! decided in [`crate::mission::events`]), the viewer-safe JSON ([`json`]) and the flat view of a
//! replay instant ([`state`]), the CSV tables ([`replay_csv`], [`profile_csv`], [`simulate_csv`],
//! [`sweep_csv`], [`ensemble_csv`]), and a replay's and a launch screen's files written whole ([`replay_files`], [`launch_files`]). What
//! each log holds for the real viewer, and why: docs/guide/foxglove.md.

#[cfg(feature = "mcap")]
pub(crate) mod draw;
#[cfg(feature = "mcap")]
pub mod ensemble;
pub mod ensemble_csv;
#[cfg(feature = "mcap")]
pub(crate) mod events;
pub mod json;
#[cfg(feature = "mcap")]
pub mod launch;
#[cfg(feature = "mcap")]
pub mod launch_files;
#[cfg(feature = "mcap")]
pub mod motion;
#[cfg(feature = "mcap")]
mod pending;
pub mod profile_csv;
#[cfg(feature = "mcap")]
pub mod replay;
pub mod replay_csv;
#[cfg(feature = "mcap")]
pub mod replay_files;
pub mod simulate_csv;
#[cfg(feature = "mcap")]
pub(crate) mod sink;
pub mod state;
pub mod sweep_csv;

#[cfg(feature = "mcap")]
pub use sink::McapLogError;
