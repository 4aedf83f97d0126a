//! The logs a run writes: one MCAP sink ([`sink`]: the file, its channels, sequence numbers,
//! metadata, `/tf` and a writer thread), one mapper per kind of run that turns its records into
//! messages ([`replay`], [`launch`], [`motion`], [`ensemble`]), the drawing helpers of the 3D
//! scenes ([`draw`]), the viewer-safe JSON ([`json`]) and the flat view of a replay instant
//! ([`state`]), and the CSV writers ([`replay_csv`], [`profile_csv`]).

pub mod draw;
pub mod ensemble;
pub mod json;
pub mod launch;
pub mod motion;
pub mod profile_csv;
pub mod replay;
pub mod replay_csv;
pub mod sink;
pub mod state;
