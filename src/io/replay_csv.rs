//! The replay as CSV: one row per instant with every scalar of `/mission/state` (empty cells
//! where a value does not exist), for spreadsheets. The per-balloon gas objects of the state are
//! flattened into columns `top_balloon_<field>` and `middle_balloon_<field>`.

use super::mission_state::MissionState;
use crate::mission::replay::{InstantRecord, ObserverError, ReplayObserver};
use crate::physics::wind::WindProfile;
use std::io::Write;

/// The CSV observer of a replay.
pub struct ReplayCsv<W: Write> {
    writer: csv::Writer<W>,
    header_written: bool,
}

impl<W: Write> ReplayCsv<W> {
    /// A log writing to `writer`; the header comes with the first row.
    pub fn new(writer: W) -> Self {
        Self { writer: csv::Writer::from_writer(writer), header_written: false }
    }

    /// Flushes what was written.
    pub fn flush(&mut self) -> std::io::Result<()> {
        self.writer.flush()
    }
}

impl<W: Write> ReplayObserver for ReplayCsv<W> {
    fn record(&mut self, record: &InstantRecord, _wind: &WindProfile) -> Result<(), ObserverError> {
        let mut columns = Vec::new();
        flatten("", &serde_json::to_value(MissionState::new(record))?, &mut columns);
        if !self.header_written {
            self.writer.write_record(columns.iter().map(|(k, _)| k.as_str()))?;
            self.header_written = true;
        }
        self.writer.write_record(columns.iter().map(|(_, v)| v.as_str()))?;
        Ok(())
    }
}

/// The leaves of `value` as (column, cell): nested objects join their keys with `_`; null is an
/// empty cell. A null object (the middle balloon of a single-balloon system) has no columns, the
/// same for every row of a replay.
fn flatten(prefix: &str, value: &serde_json::Value, out: &mut Vec<(String, String)>) {
    match value {
        serde_json::Value::Object(map) => {
            for (key, v) in map {
                let name = if prefix.is_empty() { key.clone() } else { format!("{prefix}_{key}") };
                if v.is_object() {
                    flatten(&name, v, out);
                } else {
                    let cell = match v {
                        serde_json::Value::Null => String::new(),
                        serde_json::Value::String(s) => s.clone(),
                        other => other.to_string(),
                    };
                    out.push((name, cell));
                }
            }
        }
        other => out.push((prefix.to_string(), other.to_string())),
    }
}
