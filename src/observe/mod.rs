//! Observing a run from outside (argmin's observer seam): one [`Observer`] trait with start /
//! record / finish hooks for every kind of run (replay, launch screen, simulate, the dynamic
//! lift-off, ensemble replay; a climatology's units observe their replays and screens), and
//! [`Observers`], a composite that is itself an observer and that gives each of its members a mode
//! ([`ObserverMode`]: always, every N-th record, never) — so "log the tether only every 24 hours"
//! is the driver's business, not the sink's.

mod composite;
mod observer;

pub use composite::{ObserverMode, Observers};
pub use observer::{Observer, ObserverError, RunKind};
