//! The run layer: one plan per job, built from a [`Scenario`](crate::scenario::load::Scenario)
//! and explicit overrides, validated there, then run with one call.
//!
//! Every front — the command line, the Python package, the climatology's workers — asks the
//! library the same way: `XxxPlan::new(&scenario, overrides)?` reads the inputs once and makes
//! every check (a bad option, a wind file that cannot be flown, a series that ends below the
//! target), then `plan.run(observer, stop)` runs the job and returns its report, the values a
//! user sees (serialisable: the CLI's `--format json` is the report as JSON). Sinks (MCAP, CSV,
//! progress) observe the run from outside ([`crate::observe`]). Errors name the option as the
//! command line spells it (`--step-m`), the scenario key (`launch.payout_rate_m_s`) or the file,
//! with the value.

pub mod compare;
pub mod design;
#[cfg(feature = "report")]
mod document;
pub mod envelope;
mod error;
pub mod flight;
pub mod replay;
#[cfg(feature = "report")]
pub mod report;
pub mod screen;
pub mod simulate;
pub mod solve;
pub mod sweep;
pub mod wind;

pub use error::{PlanError, PlanErrorKind};

/// A number with thousands separators and `decimals` decimals (`33,502.7`), as the plans' messages
/// and reports write them: a front's tables format with it to match.
pub use crate::numerics::text::grouped;
