//! A launch screen's files: the ascents' MCAP log ([`super::launch`]) and one CSV row per
//! screened profile ([`LaunchCsv`], the row chosen by the caller: the plan's report row), either or
//! both, each written to a temporary beside its target ([`crate::output`]), fed as the screen's
//! observers and committed whole when the screen ends. Dropped uncommitted (the screen failed),
//! they leave the previous files as they were. The command line writes a screen's files through
//! this, as it writes a replay's through [`super::replay_files`].

use super::launch::LaunchLog;
use super::pending::{commit_log_and_csv, PendingFile};
use crate::launch::observer::LaunchScreen;
use crate::launch::screen::ScreenedLaunch;
use crate::observe::{Observer, ObserverError, Observers};
use crate::output::{OutputError, Provenance};
use crate::physics::equilibrium::TetherSystem;
use serde::Serialize;
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::Path;

/// One CSV row per screened profile, in time order: `row` maps a screened lift-off to a
/// serialisable row (its fields are the columns). As an observer of the screen it flushes itself
/// when the screen finishes; its errors name the file.
pub struct LaunchCsv<W: Write, F> {
    writer: csv::Writer<W>,
    name: String,
    row: F,
}

impl<W: Write, F> LaunchCsv<W, F> {
    /// Rows to `writer`, whose errors say `name: cannot write: …`.
    pub fn new(writer: W, name: &str, row: F) -> Self {
        Self { writer: csv::Writer::from_writer(writer), name: name.to_string(), row }
    }

    fn named_error(&self, error: impl std::fmt::Display) -> ObserverError {
        format!("{}: cannot write: {error}", self.name).into()
    }

    /// The writer back, flushed.
    pub fn into_inner(self) -> std::io::Result<W> {
        self.writer.into_inner().map_err(|e| std::io::Error::other(e.error().to_string()))
    }
}

impl<W: Write, F, R> Observer<LaunchScreen> for LaunchCsv<W, F>
where
    F: Fn(&ScreenedLaunch) -> R,
    R: Serialize,
{
    fn record(&mut self, launch: &ScreenedLaunch) -> Result<(), ObserverError> {
        self.writer.serialize((self.row)(launch)).map_err(|e| self.named_error(e))
    }

    fn finish(&mut self, _launches: Option<&[ScreenedLaunch]>) -> Result<(), ObserverError> {
        self.writer.flush().map_err(|e| self.named_error(e))
    }
}

/// What the ascents' log records of the flight.
#[derive(Debug, Clone)]
pub struct LaunchLogInfo {
    /// The run's provenance (the file's metadata).
    pub provenance: Provenance,
    /// The system screened.
    pub system: TetherSystem,
    /// The ground's altitude, m.
    pub ground_altitude_m: f64,
    /// K_SF_design of the allowable tension.
    pub design_safety_factor: f64,
}

/// The screen's MCAP log and CSV rows, open.
pub struct LaunchFiles<F> {
    mcap: Option<PendingFile<LaunchLog<BufWriter<File>>>>,
    csv: Option<PendingFile<LaunchCsv<BufWriter<File>, F>>>,
}

impl<F, R> LaunchFiles<F>
where
    F: Fn(&ScreenedLaunch) -> R,
    R: Serialize,
{
    /// Opens the ascents' log at `mcap` and the CSV rows (`row` of each lift-off) at `csv`, as
    /// temporaries.
    pub fn create(info: LaunchLogInfo, mcap: Option<&Path>, csv: Option<&Path>, row: F) -> Result<Self, OutputError> {
        let LaunchLogInfo { provenance, system, ground_altitude_m, design_safety_factor } = info;
        let log = |w| LaunchLog::new(w, provenance, system, ground_altitude_m, design_safety_factor);
        let mcap = mcap.map(|path| PendingFile::open_log(path, log)).transpose()?;
        let csv = csv
            .map(|path| PendingFile::open(path, |w| LaunchCsv::new(w, &path.display().to_string(), row)))
            .transpose()?;
        Ok(Self { mcap, csv })
    }

    /// Adds the files' writers to the screen's `observers`.
    pub fn observe<'o>(&'o mut self, observers: &mut Observers<'o, LaunchScreen>) {
        if let Some(mcap) = self.mcap.as_mut() {
            observers.push(&mut mcap.sink);
        }
        if let Some(csv) = self.csv.as_mut() {
            observers.push(&mut csv.sink);
        }
    }

    /// Finishes both files (the screen's finish hook has flushed them) and renames them into
    /// place: the CSV first, so that a failure leaves the log as it was too.
    pub fn commit(self) -> Result<(), OutputError> {
        let Self { mcap, csv } = self;
        commit_log_and_csv(mcap, LaunchLog::finish, csv, LaunchCsv::into_inner)
    }
}
