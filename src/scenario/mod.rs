//! Scenario files: TOML with unit-suffixed keys, validated into domain values.

pub mod events;
pub mod launch;
pub mod load;
pub mod schema;
