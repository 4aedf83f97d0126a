//! The replay as CSV: one row per instant with every scalar of `/mission/state` (empty cells
//! where a value does not exist), for spreadsheets. The per-balloon gas objects of the state are
//! flattened into columns `top_balloon_<field>` and `middle_balloon_<field>`. As a replay observer
//! it flushes itself when the replay finishes.

use super::state::MissionState;
use crate::mission::replay::{Replay, ReplayInstant, ReplaySummary};
use crate::observe::{Observer, ObserverError};
use std::io::Write;

/// The CSV observer of a replay.
pub struct ReplayCsv<W: Write> {
    writer: csv::Writer<W>,
    header_written: bool,
    /// The file's name, which its write errors start with (`None`: bare errors).
    name: Option<String>,
}

impl<W: Write> ReplayCsv<W> {
    /// A log writing to `writer`; the header comes with the first row.
    pub fn new(writer: W) -> Self {
        Self { writer: csv::Writer::from_writer(writer), header_written: false, name: None }
    }

    /// A log writing to `writer` whose write errors name the file `name` (`t1.csv: cannot write:
    /// No space left on device`).
    pub fn named(writer: W, name: &str) -> Self {
        Self { name: Some(name.to_string()), ..Self::new(writer) }
    }

    fn named_error(&self, error: impl Into<ObserverError>) -> ObserverError {
        let error = error.into();
        match &self.name {
            Some(name) => format!("{name}: cannot write: {error}").into(),
            None => error,
        }
    }

    /// Flushes what was written.
    pub fn flush(&mut self) -> std::io::Result<()> {
        self.writer.flush()
    }

    /// Flushes and returns the underlying writer (to sync and rename the file it writes).
    pub fn into_inner(self) -> std::io::Result<W> {
        self.writer.into_inner().map_err(|e| std::io::Error::other(e.error().to_string()))
    }
}

impl<W: Write> Observer<Replay> for ReplayCsv<W> {
    fn record(&mut self, ReplayInstant { record, .. }: &ReplayInstant<'_>) -> Result<(), ObserverError> {
        let mut columns = Vec::new();
        flatten("", &serde_json::to_value(MissionState::new(record))?, &mut columns);
        if !self.header_written {
            self.writer.write_record(columns.iter().map(|(k, _)| k.as_str())).map_err(|e| self.named_error(e))?;
            self.header_written = true;
        }
        self.writer.write_record(columns.iter().map(|(_, v)| v.as_str())).map_err(|e| self.named_error(e))
    }

    /// Flushes every row, whether the replay completed, was stopped or failed.
    fn finish(&mut self, _summary: Option<&ReplaySummary>) -> Result<(), ObserverError> {
        self.writer.flush().map_err(|e| self.named_error(e))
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
