//! One file a run writes, open: its temporary beside the target ([`crate::output`]), its name as
//! given and the writer on it, fed as the run's observer; finished and renamed into place when the
//! run ends, or dropped to leave the previous file as it was. A replay's, a launch screen's and an
//! ensemble's files are written through it.

use super::McapLogError;
use crate::output::{AtomicFile, OutputError};
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

/// One file being written: its temporary, its name as given and its writer.
pub(super) struct PendingFile<T> {
    atomic: AtomicFile,
    pub(super) path: PathBuf,
    pub(super) sink: T,
}

impl<T> PendingFile<T> {
    /// `path` opened as a temporary with `sink` writing it.
    pub(super) fn open(path: &Path, sink: impl FnOnce(BufWriter<File>) -> T) -> Result<Self, OutputError> {
        let (atomic, file) = AtomicFile::create(path)?;
        Ok(Self { atomic, path: path.into(), sink: sink(BufWriter::new(file)) })
    }

    /// `path` opened as a temporary with the MCAP log `log` writing it; its error names the file.
    pub(super) fn open_log(
        path: &Path,
        log: impl FnOnce(BufWriter<File>) -> Result<T, McapLogError>,
    ) -> Result<Self, OutputError> {
        let (atomic, file) = AtomicFile::create(path)?;
        let sink = log(BufWriter::new(file)).map_err(|e| OutputError::content(path, &e))?;
        Ok(Self { atomic, path: path.into(), sink })
    }

    /// The MCAP log finished (`finish`: its summary, indexes and footer) and its temporary, ready
    /// to be renamed into place; its error names the file.
    pub(super) fn finish_log(
        self,
        finish: impl FnOnce(T) -> Result<BufWriter<File>, McapLogError>,
    ) -> Result<(BufWriter<File>, AtomicFile), OutputError> {
        let writer = finish(self.sink).map_err(|e| OutputError::content(&self.path, &e))?;
        Ok((writer, self.atomic))
    }
}

/// Finishes a run's MCAP log and CSV file (either may be absent) and renames them into place: the
/// CSV first, so that a failure leaves the log as it was too.
pub(super) fn commit_log_and_csv<L, C>(
    log: Option<PendingFile<L>>,
    finish: impl FnOnce(L) -> Result<BufWriter<File>, McapLogError>,
    csv: Option<PendingFile<C>>,
    into_inner: impl FnOnce(C) -> std::io::Result<BufWriter<File>>,
) -> Result<(), OutputError> {
    let log = log.map(|l| l.finish_log(finish)).transpose()?;
    if let Some(csv) = csv {
        let writer =
            into_inner(csv.sink).map_err(|error| OutputError::Io { path: csv.path, action: "cannot write", error })?;
        csv.atomic.commit_buffered(writer)?;
    }
    log.map_or(Ok(()), |(writer, atomic)| atomic.commit_buffered(writer))
}
