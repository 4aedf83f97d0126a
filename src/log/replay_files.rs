//! A replay's files: the MCAP log ([`super::replay`]) and one CSV row per instant
//! ([`super::replay_csv`]), either or both, each written to a temporary beside its target ([`crate::output`]),
//! fed as the replay's observers, and committed whole when the replay ends — also after an
//! interruption, so that every delivered instant stays readable. Dropped uncommitted (the replay
//! failed), they leave the previous files as they were. Every front writes a replay's files
//! through this: the command line and the Python package alike.

use super::replay::{McapInfo, McapLog, ProfileLog};
use super::replay_csv::ReplayCsv;
use crate::mission::replay::Replay;
use crate::observe::{ObserverMode, Observers};
use crate::output::{AtomicFile, OutputError};
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

/// One file being written: its temporary, its name as given and its writer (a launch screen's
/// files too, [`super::launch_files`]).
pub(super) struct Pending<T> {
    pub(super) atomic: AtomicFile,
    pub(super) path: PathBuf,
    pub(super) sink: T,
}

/// The replay's MCAP log and CSV rows, open.
pub struct ReplayFiles {
    mcap: Option<Pending<McapLog<BufWriter<File>>>>,
    /// The log's profile channels when they are thinned, and every how many instants.
    profiles: Option<(ProfileLog, usize)>,
    csv: Option<Pending<ReplayCsv<BufWriter<File>>>>,
}

/// What was committed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct CommittedReplay {
    /// Messages in the MCAP log (`None` without one).
    pub mcap_messages: Option<u64>,
}

fn content(path: &Path, error: impl std::error::Error + 'static) -> OutputError {
    OutputError::content(path, &error)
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
        let mut profiles = None;
        let mcap = match mcap {
            Some(path) => {
                let (atomic, file) = AtomicFile::create(path)?;
                let mut log = McapLog::new(BufWriter::new(file), info).map_err(|e| content(path, e))?;
                if profile_every > 1 {
                    profiles = Some((log.profile_log(), profile_every));
                }
                Some(Pending { atomic, path: path.into(), sink: log })
            }
            None => None,
        };
        let csv = match csv {
            Some(path) => {
                let (atomic, file) = AtomicFile::create(path)?;
                let sink = ReplayCsv::named(BufWriter::new(file), &path.display().to_string());
                Some(Pending { atomic, path: path.into(), sink })
            }
            None => None,
        };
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
        let mcap = match mcap {
            Some(m) => Some((m.sink.finish().map_err(|e| content(&m.path, e))?, m.atomic)),
            None => None,
        };
        if let Some(csv) = csv {
            let csv_writer = csv.sink.into_inner().map_err(|e| OutputError::Io {
                path: csv.path.clone(),
                action: "cannot write",
                error: e,
            })?;
            csv.atomic.commit_buffered(csv_writer)?;
        }
        if let Some((writer, atomic)) = mcap {
            atomic.commit_buffered(writer)?;
        }
        Ok(CommittedReplay { mcap_messages })
    }
}
