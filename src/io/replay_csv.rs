//! The replay as CSV: one row per instant with every scalar of `/mission/state` (empty cells
//! where a value does not exist), for spreadsheets. As a replay observer it flushes itself when
//! the replay finishes.

use super::mission_state::MissionState;
use crate::mission::replay::{InstantRecord, ObserverError, ReplayObserver, ReplaySummary};
use crate::physics::wind::WindProfile;
use std::io::Write;

/// The CSV observer of a replay.
pub struct ReplayCsv<W: Write> {
    writer: csv::Writer<W>,
}

impl<W: Write> ReplayCsv<W> {
    /// A log writing to `writer`; the header comes with the first row.
    pub fn new(writer: W) -> Self {
        Self { writer: csv::Writer::from_writer(writer) }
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

impl<W: Write> ReplayObserver for ReplayCsv<W> {
    fn record(&mut self, record: &InstantRecord, _wind: &WindProfile) -> Result<(), ObserverError> {
        self.writer.serialize(MissionState::new(record))?;
        Ok(())
    }

    /// Flushes every row, whether the replay completed, was stopped or failed.
    fn finish(&mut self, _summary: Option<&ReplaySummary>) -> Result<(), ObserverError> {
        Ok(self.writer.flush()?)
    }
}
