//! A replay's files: the MCAP log ([`super::replay`]) and one CSV row per instant
//! ([`super::replay_csv`]), either or both, each written to a temporary beside its target ([`crate::output`]),
//! fed as the replay's observers, and committed whole when the replay ends — also after an
//! interruption, so that every delivered instant stays readable. Dropped uncommitted (the replay
//! failed), they leave the previous files as they were. Every front writes a replay's files
//! through this: the command line and the Python package alike.

use super::pending::{commit_log_and_csv, PendingFile};
use super::replay::{McapInfo, McapLog, ProfileLog};
use super::replay_csv::ReplayCsv;
use crate::mission::replay::Replay;
use crate::observe::{ObserverMode, Observers};
use crate::output::OutputError;
use std::fs::File;
use std::io::BufWriter;
use std::path::Path;

/// The replay's MCAP log and CSV rows, open.
pub struct ReplayFiles {
    mcap: Option<PendingFile<McapLog<BufWriter<File>>>>,
    /// The log's profile channels when they are thinned, and every how many instants.
    profiles: Option<(ProfileLog, usize)>,
    csv: Option<PendingFile<ReplayCsv<BufWriter<File>>>>,
}

/// What was committed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct CommittedReplay {
    /// Messages in the MCAP log (`None` without one).
    pub mcap_messages: Option<u64>,
}

impl ReplayFiles {
    /// Opens the MCAP log at `mcap` (the scene and profiles at every `profile_every`-th instant
    /// and at every instant that cannot hold) and the CSV at `csv`, as temporaries.
    pub fn create(
        info: McapInfo,
        profile_every: usize,
        mcap: Option<&Path>,
        csv: Option<&Path>,
    ) -> Result<Self, OutputError> {
        let mut mcap = mcap.map(|path| PendingFile::open_log(path, |w| McapLog::new(w, info))).transpose()?;
        let profiles = match mcap.as_mut() {
            Some(log) if profile_every > 1 => Some((log.sink.profile_log(), profile_every)),
            _ => None,
        };
        let csv = csv
            .map(|path| PendingFile::open(path, |w| ReplayCsv::named(w, &path.display().to_string())))
            .transpose()?;
        Ok(Self { mcap, profiles, csv })
    }

    /// Adds the files' writers to the replay's `observers`: the log's profile channels first,
    /// shown every `profile_every`-th instant (and every one that cannot hold) by the driver.
    pub fn observe<'o>(&'o mut self, observers: &mut Observers<'o, Replay>) {
        if let Some((profiles, n)) = self.profiles.as_mut() {
            observers.push_with(profiles, ObserverMode::Every(*n));
        }
        if let Some(mcap) = self.mcap.as_mut() {
            observers.push(&mut mcap.sink);
        }
        if let Some(csv) = self.csv.as_mut() {
            observers.push(&mut csv.sink);
        }
    }

    /// Finishes both files (the replay's finish hook has flushed them) and renames them into
    /// place: the CSV first, so that a failure leaves the log as it was too.
    pub fn commit(self) -> Result<CommittedReplay, OutputError> {
        let Self { mcap, csv, .. } = self;
        let mcap_messages = mcap.as_ref().map(|m| m.sink.messages());
        commit_log_and_csv(mcap, McapLog::finish, csv, ReplayCsv::into_inner)?;
        Ok(CommittedReplay { mcap_messages })
    }
}
