//! The launch and operability climatology: over decades of wind profiles at many sites, how often
//! a lift-off is safe and how often the system holds its target, per site × month × hour of day.
//!
//! Every profile is screened as `launch` screens it (the quasi-static lift-off against the
//! allowable tension F_break/K_SF_design and the `[launch]` wind limits, docs/model.md §8; or the
//! dynamic lift-off) and checked for a hold at the target with a fresh fill (the static solve of
//! docs/model.md §5, as the first instant of a replay). The work is split into deterministic
//! units (site × year) whose results merge exactly in any order and chunking; each unit's rows are
//! written atomically as a part file so that a run resumes and shards. The statistics and their
//! limits: docs/guide/climatology.md.

pub mod aggregate;
pub mod evaluate;
#[cfg(feature = "report")]
pub mod page;
#[cfg(feature = "parquet")]
pub mod parts;
pub mod plan;
#[cfg(feature = "parquet")]
pub mod run;
pub mod source;
pub mod units;
