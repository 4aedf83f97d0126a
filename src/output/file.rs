//! Files written whole or not at all. An [`AtomicFile`] is a hidden temporary file beside its
//! target, flushed, synced and renamed over the target only when complete, so a run that fails,
//! is interrupted or is killed leaves the previous file as it was. Temporary files are removed on
//! error and on drop; a front that handles fatal signals removes the rest with
//! [`remove_temporaries`]; after a SIGKILL the next run that writes the same target removes the
//! dead run's leftover. Temporary names are short (`.stratotether-PID-N.partial`), so that a
//! legal 255-byte name stays legal.
//!
//! Outputs that are not regular files (`/dev/null`, a FIFO, `/dev/stdout` on a pipe) are written
//! in place, neither synced nor renamed: renaming over a device would replace it.

use super::{resolve, OutputError};
use std::fs::{File, OpenOptions};
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Mutex;

/// The temporary files of this run, removed by the signal handler.
static TEMPORARIES: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());
static SERIAL: AtomicU64 = AtomicU64::new(0);

fn register(path: &Path) {
    if let Ok(mut t) = TEMPORARIES.lock() {
        t.push(path.to_path_buf());
    }
}

fn unregister(path: &Path) {
    if let Ok(mut t) = TEMPORARIES.lock() {
        t.retain(|p| p != path);
    }
}

/// Removes every temporary file of this process (for a front's handler of a fatal signal: the
/// targets are left as they were).
pub fn remove_temporaries() {
    if let Ok(t) = TEMPORARIES.lock() {
        for path in t.iter() {
            let _ = std::fs::remove_file(path);
        }
    }
}

/// A file written to a hidden temporary beside its target and renamed into place by
/// [`AtomicFile::commit`]; dropped uncommitted, it removes the temporary and the target is
/// untouched.
#[derive(Debug)]
pub struct AtomicFile {
    shown: PathBuf,
    target: PathBuf,
    temporary: Option<PathBuf>,
}

impl AtomicFile {
    /// Creates the temporary file for `path` (or opens `path` itself when it is a device or FIFO).
    pub fn create(path: &Path) -> Result<(Self, File), OutputError> {
        let target = resolve(path).ok_or_else(|| OutputError::path(path, "its folder does not exist"))?;
        let old = std::fs::metadata(&target).ok();
        if old.as_ref().is_some_and(|m| !m.is_file() && !m.is_dir()) {
            let file = OpenOptions::new()
                .write(true)
                .truncate(true)
                .open(&target)
                .map_err(|e| OutputError::io(path, "cannot open", e))?;
            return Ok((Self { shown: path.into(), target, temporary: None }, file));
        }
        target.file_name().ok_or_else(|| OutputError::path(path, "not a file name"))?;
        remove_dead_temporaries(&target);
        let pid = std::process::id();
        let serial = SERIAL.fetch_add(1, Ordering::SeqCst);
        // Short, whatever the target's name: `.NAME.…` would push a legal 250-byte name past 255.
        let temporary = target.with_file_name(format!("{TEMPORARY_PREFIX}{pid}-{serial}.partial"));
        register(&temporary);
        let file = match OpenOptions::new().write(true).create_new(true).open(&temporary) {
            Ok(f) => f,
            Err(e) => {
                unregister(&temporary);
                return Err(OutputError::io(path, "cannot create a file in its folder", e));
            }
        };
        if let Some(m) = &old {
            let _ = std::fs::set_permissions(&temporary, m.permissions());
        }
        Ok((Self { shown: path.into(), target, temporary: Some(temporary) }, file))
    }

    /// Syncs `file` to disk and renames it over the target (a device or FIFO written in place is
    /// neither synced nor renamed: `fsync` on one fails).
    pub fn commit(mut self, file: File) -> Result<(), OutputError> {
        if self.temporary.is_some() {
            file.sync_all().map_err(|e| OutputError::io(&self.shown, "cannot write", e))?;
        }
        drop(file);
        if let Some(temporary) = self.temporary.take() {
            let renamed = std::fs::rename(&temporary, &self.target);
            unregister(&temporary);
            if let Err(e) = renamed {
                let _ = std::fs::remove_file(&temporary);
                return Err(OutputError::io(&self.shown, "cannot rename the finished file into place", e));
            }
            if let Some(folder) = self.target.parent() {
                if let Ok(dir) = File::open(folder) {
                    let _ = dir.sync_all();
                }
            }
        }
        Ok(())
    }

    /// Flushes `writer`, then [`commit`](Self::commit)s its file.
    pub fn commit_buffered(self, writer: BufWriter<File>) -> Result<(), OutputError> {
        let file = writer.into_inner().map_err(|e| {
            let error = std::io::Error::new(e.error().kind(), e.error().to_string());
            OutputError::io(&self.shown, "cannot write", error)
        })?;
        self.commit(file)
    }
}

impl Drop for AtomicFile {
    fn drop(&mut self) {
        if let Some(temporary) = self.temporary.take() {
            let _ = std::fs::remove_file(&temporary);
            unregister(&temporary);
        }
    }
}

/// The start of every temporary file's name: `.stratotether-PID-N.partial`.
const TEMPORARY_PREFIX: &str = ".stratotether-";

/// Removes `.stratotether-PID-N.partial` files beside `target` left by a run that no longer
/// exists (killed with SIGKILL). Only on Linux, where `/proc/PID` tells whether a process lives.
fn remove_dead_temporaries(target: &Path) {
    if !Path::new("/proc/self").exists() {
        return;
    }
    let Some(folder) = target.parent() else { return };
    let Ok(entries) = std::fs::read_dir(folder) else { return };
    for entry in entries.flatten() {
        let file_name = entry.file_name();
        let Some(rest) = file_name.to_str().and_then(|f| f.strip_prefix(TEMPORARY_PREFIX)) else { continue };
        let Some(pid) = rest.strip_suffix(".partial").and_then(|r| r.split_once('-')).map(|(p, _)| p) else {
            continue;
        };
        if pid.parse::<u32>().is_ok() && !Path::new("/proc").join(pid).exists() {
            let _ = std::fs::remove_file(entry.path());
        }
    }
}

/// Writes `path` whole or not at all through `write` (whose error, named with the file, is the
/// result's).
pub fn write_file<E: Into<Box<dyn std::error::Error + Send + Sync>>>(
    path: &Path,
    write: impl FnOnce(&mut BufWriter<File>) -> Result<(), E>,
) -> Result<(), OutputError> {
    let (atomic, file) = AtomicFile::create(path)?;
    let mut writer = BufWriter::new(file);
    write(&mut writer).map_err(|e| OutputError::content(path, &*e.into()))?;
    writer.flush().map_err(|e| OutputError::io(path, "cannot write", e))?;
    atomic.commit_buffered(writer)
}
