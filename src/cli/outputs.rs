//! Safe outputs: every file a command writes is checked before any work and written whole or not
//! at all.
//!
//! A command first lists its inputs and outputs in an [`OutputPlan`]; [`OutputPlan::check`] then
//! refuses, before anything is computed or touched, an output that resolves (symlinks and
//! relative paths followed; for a file not yet there, its folder) to an input or to another
//! output, an output whose folder is missing or not writable, and an output that is a folder.
//! Each output is then written through an [`AtomicFile`]: a hidden temporary file beside the
//! target, flushed, synced and renamed over the target only when complete, so a run that fails,
//! is interrupted or is killed leaves the previous file as it was. Temporary files are removed on
//! error, on drop and on SIGINT/SIGTERM/SIGHUP ([`install_signal_handler`]); after a SIGKILL the
//! next run that writes the same target removes the dead run's leftover.
//!
//! Outputs that are not regular files (`/dev/null`, a FIFO, `/dev/stdout` on a pipe) are written
//! in place, neither synced nor renamed: renaming over a device would replace it. An MCAP log
//! needs to seek back; an output listed with [`OutputPlan::seekable_output`] that cannot seek (a
//! FIFO, a pipe, a terminal) is refused by the check. A file the user could not write is not
//! replaced (the rename would bypass its mode), nor another user's file in a sticky folder (the
//! rename would fail after the run): both are refused by the check too, as `cp` would.
//! Temporary names are short (`.stratotether-PID-N.partial`), so that a legal 255-byte name
//! stays legal.

use anyhow::{anyhow, bail, Context, Result};
use std::fs::{File, OpenOptions};
use std::io::{BufWriter, Write};
use std::os::unix::fs::FileTypeExt;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::Mutex;

/// What a command reads and writes, to be checked before it starts.
#[derive(Debug, Default)]
pub struct OutputPlan {
    inputs: Vec<Entry>,
    outputs: Vec<Entry>,
}

#[derive(Debug)]
struct Entry {
    /// `input --wind`, `output --csv`.
    role: String,
    /// As the user gave it.
    shown: PathBuf,
    /// Resolved: canonical, or the canonical folder joined with the file name.
    resolved: Option<PathBuf>,
    /// A folder of outputs (`--svg-dir`) rather than one file.
    folder: bool,
    /// Written by a writer that seeks (an MCAP log): a pipe or FIFO cannot take it.
    seekable: bool,
}

/// `path` with symlinks and `.`/`..` resolved; for a path that does not exist yet, its canonical
/// folder joined with its file name. `None` when the folder does not exist either.
pub fn resolve(path: &Path) -> Option<PathBuf> {
    if let Ok(p) = std::fs::canonicalize(path) {
        return Some(p);
    }
    let name = path.file_name()?;
    let parent = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    std::fs::canonicalize(parent).ok().map(|p| p.join(name))
}

impl OutputPlan {
    /// An empty plan.
    pub fn new() -> Self {
        Self::default()
    }

    /// A file the command reads, under `role` (`SCENARIO`, `--wind`, `wind.series`).
    pub fn input(&mut self, role: &str, path: &Path) -> &mut Self {
        self.inputs.push(Entry {
            role: format!("input {role}"),
            shown: path.into(),
            resolved: resolve(path),
            folder: false,
            seekable: false,
        });
        self
    }

    /// A file the command writes, under `role` (`-o`, `--csv`).
    pub fn output(&mut self, role: &str, path: &Path) -> &mut Self {
        self.outputs.push(Entry {
            role: format!("output {role}"),
            shown: path.into(),
            resolved: resolve(path),
            folder: false,
            seekable: false,
        });
        self
    }

    /// A file the command writes by seeking in it (an MCAP log), under `role`: like
    /// [`output`](Self::output), and refused when it is a FIFO, a pipe or another device that
    /// cannot seek.
    pub fn seekable_output(&mut self, role: &str, path: &Path) -> &mut Self {
        self.output(role, path);
        if let Some(entry) = self.outputs.last_mut() {
            entry.seekable = true;
        }
        self
    }

    /// A folder the command writes files into (created if missing, its parent must exist).
    pub fn output_folder(&mut self, role: &str, path: &Path) -> &mut Self {
        self.outputs.push(Entry {
            role: format!("output {role}"),
            shown: path.into(),
            resolved: resolve(path),
            folder: true,
            seekable: false,
        });
        self
    }

    /// Refuses any output that is an input or another output, lies in a missing or read-only
    /// folder, or is a folder; touches no file.
    pub fn check(&self) -> Result<()> {
        for (k, out) in self.outputs.iter().enumerate() {
            let shown = out.shown.display();
            let Some(resolved) = &out.resolved else {
                let parent = out.shown.parent().map_or(".".into(), |p| p.display().to_string());
                bail!("{} {shown}: the folder `{parent}` does not exist; create it first", out.role);
            };
            // Two outputs on one character device (`/dev/null`) do not clash.
            let device = std::fs::metadata(resolved).is_ok_and(|m| m.file_type().is_char_device());
            for other in self.inputs.iter().chain(&self.outputs[..k]) {
                if other.resolved.as_ref() == Some(resolved) && !(device && other.role.starts_with("output")) {
                    let same = if other.shown == out.shown {
                        format!("{shown}")
                    } else {
                        format!("{shown} and {} are one file ({})", other.shown.display(), resolved.display())
                    };
                    bail!("{} is the same file as {}: {same}; choose another output", out.role, other.role);
                }
            }
            let meta = std::fs::metadata(resolved).ok();
            if out.folder {
                match &meta {
                    Some(m) if !m.is_dir() => bail!("{} {shown}: exists and is not a folder", out.role),
                    Some(_) => writable(resolved).with_context(|| format!("{} {shown}", out.role))?,
                    None => {
                        let parent = resolved.parent().unwrap_or(Path::new("/"));
                        writable(parent).with_context(|| format!("{} {shown}", out.role))?
                    }
                }
                continue;
            }
            if meta.as_ref().is_some_and(|m| m.is_dir()) {
                bail!("{} {shown}: is a folder; give a file name", out.role);
            }
            let parent = resolved.parent().unwrap_or(Path::new("/"));
            if !std::fs::metadata(parent).is_ok_and(|m| m.is_dir()) {
                bail!("{} {shown}: `{}` is not a folder", out.role, parent.display());
            }
            match &meta {
                // A device or FIFO is written in place, so its folder need not be writable.
                Some(m) if !m.is_file() => {
                    if out.seekable {
                        seekable(resolved, m).with_context(|| format!("{} {shown}", out.role))?;
                    }
                }
                _ => {
                    writable(parent).with_context(|| format!("{} {shown}", out.role))?;
                    replaceable(resolved, meta.as_ref()).with_context(|| format!("{} {shown}", out.role))?;
                }
            }
        }
        Ok(())
    }

    /// Refuses `path` (a file inside an output folder) when it is one of the inputs, or a file
    /// the user could not replace (see [`check`](Self::check)); touches no file.
    pub fn check_inside(&self, role: &str, path: &Path) -> Result<()> {
        let resolved = resolve(path);
        for input in &self.inputs {
            if resolved.is_some() && input.resolved == resolved {
                bail!("output {role} would write {} over {} {}", path.display(), input.role, input.shown.display());
            }
        }
        if let Some(resolved) = &resolved {
            let meta = std::fs::metadata(resolved).ok();
            if meta.as_ref().is_none_or(|m| m.is_file()) {
                replaceable(resolved, meta.as_ref()).with_context(|| format!("output {role} {}", path.display()))?;
            }
        }
        Ok(())
    }
}

/// The effective user of this process (the owner of `/proc/self` on Linux), if known.
fn effective_uid() -> Option<u32> {
    use std::os::unix::fs::MetadataExt;
    std::fs::metadata("/proc/self").ok().map(|m| m.uid())
}

/// Refuses to replace an existing regular file `target` that the user could not write (its mode
/// forbids it: the rename would bypass that, where `cp` refuses), or another user's file in a
/// sticky folder (`/tmp`: the rename would fail, after the work). Root may do both. Opening the
/// file for writing without truncating it is the probe: it changes nothing.
fn replaceable(target: &Path, meta: Option<&std::fs::Metadata>) -> Result<()> {
    use std::os::unix::fs::{MetadataExt, PermissionsExt};
    let Some(meta) = meta else { return Ok(()) };
    if let Err(e) = OpenOptions::new().write(true).open(target) {
        if e.kind() == std::io::ErrorKind::PermissionDenied {
            bail!(
                "the file exists and you may not write it (mode {:o}): it is not replaced; make it writable or \
                 choose another output",
                meta.permissions().mode() & 0o7777
            );
        }
    }
    let folder = target.parent().unwrap_or(Path::new("/"));
    let sticky = std::fs::metadata(folder).is_ok_and(|f| f.permissions().mode() & 0o1000 != 0);
    if let Some(uid) = effective_uid().filter(|&uid| sticky && uid != 0 && uid != meta.uid()) {
        bail!(
            "the file belongs to another user (uid {}, you are {uid}) in the sticky folder `{}`: it cannot be \
             replaced; choose another output",
            meta.uid(),
            folder.display()
        );
    }
    Ok(())
}

/// Refuses a non-regular `target` (`meta`) that cannot seek: a FIFO or socket, or a device whose
/// `lseek` fails (a terminal). `/dev/null` seeks.
fn seekable(target: &Path, meta: &std::fs::Metadata) -> Result<()> {
    use std::io::Seek;
    let kind = meta.file_type();
    let refuse = || {
        anyhow!("an MCAP log must seek back to finish its file, and a pipe, FIFO or terminal cannot; write it to a regular file")
    };
    if kind.is_fifo() || kind.is_socket() {
        return Err(refuse());
    }
    let mut file = OpenOptions::new().write(true).open(target).with_context(|| "cannot open".to_string())?;
    file.stream_position().map_err(|_| refuse())?;
    Ok(())
}

/// Whether a file can be created in `folder`: tried with a hidden probe, removed at once.
fn writable(folder: &Path) -> Result<()> {
    let probe = folder.join(format!(".stratotether-probe-{}", std::process::id()));
    match OpenOptions::new().write(true).create_new(true).open(&probe) {
        Ok(_) => {
            let _ = std::fs::remove_file(&probe);
            Ok(())
        }
        Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => Ok(()),
        Err(e) => Err(anyhow!("cannot write in the folder `{}`: {e}", folder.display())),
    }
}

/// The temporary files of this run, removed by the signal handler.
static TEMPORARIES: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());
/// Set when a command stops gracefully on a signal (the replay); otherwise a signal exits.
static GRACEFUL: AtomicBool = AtomicBool::new(false);
/// Set by the first SIGINT/SIGTERM/SIGHUP.
pub static STOP: AtomicBool = AtomicBool::new(false);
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

/// Removes every temporary file of this run (on a fatal signal).
pub fn remove_temporaries() {
    if let Ok(t) = TEMPORARIES.lock() {
        for path in t.iter() {
            let _ = std::fs::remove_file(path);
        }
    }
}

/// Treats SIGINT, SIGTERM and SIGHUP alike: a command that stops gracefully (see
/// [`stop_gracefully`]) is asked to stop at the next instant and still finishes its files; any
/// other command (or a second signal) removes its temporary files, leaves the old outputs as they
/// were and exits with status 130.
pub fn install_signal_handler() {
    let _ = ctrlc::set_handler(|| {
        if GRACEFUL.load(Ordering::SeqCst) && !STOP.swap(true, Ordering::SeqCst) {
            return;
        }
        remove_temporaries();
        // A full or closed stderr must not turn the exit into a panic.
        let _ = writeln!(std::io::stderr(), "interrupted: no output was changed");
        std::process::exit(130);
    });
}

/// From now on a signal sets [`STOP`] instead of ending the process; returns the flag.
pub fn stop_gracefully() -> &'static AtomicBool {
    GRACEFUL.store(true, Ordering::SeqCst);
    &STOP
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
    pub fn create(path: &Path) -> Result<(Self, File)> {
        let target = resolve(path).ok_or_else(|| anyhow!("{}: its folder does not exist", path.display()))?;
        let old = std::fs::metadata(&target).ok();
        if old.as_ref().is_some_and(|m| !m.is_file() && !m.is_dir()) {
            let file = OpenOptions::new()
                .write(true)
                .truncate(true)
                .open(&target)
                .with_context(|| format!("{}: cannot open", path.display()))?;
            return Ok((Self { shown: path.into(), target, temporary: None }, file));
        }
        target.file_name().ok_or_else(|| anyhow!("{}: not a file name", path.display()))?;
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
                return Err(anyhow!("{}: cannot create a file in its folder: {e}", path.display()));
            }
        };
        if let Some(m) = &old {
            let _ = std::fs::set_permissions(&temporary, m.permissions());
        }
        Ok((Self { shown: path.into(), target, temporary: Some(temporary) }, file))
    }

    /// Syncs `file` to disk and renames it over the target (a device or FIFO written in place is
    /// neither synced nor renamed: `fsync` on one fails).
    pub fn commit(mut self, file: File) -> Result<()> {
        let shown = self.shown.display().to_string();
        if self.temporary.is_some() {
            file.sync_all().with_context(|| format!("{shown}: cannot write"))?;
        }
        drop(file);
        if let Some(temporary) = self.temporary.take() {
            let renamed = std::fs::rename(&temporary, &self.target);
            unregister(&temporary);
            if let Err(e) = renamed {
                let _ = std::fs::remove_file(&temporary);
                return Err(anyhow!("{shown}: cannot rename the finished file into place: {e}"));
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
    pub fn commit_buffered(self, writer: BufWriter<File>) -> Result<()> {
        let shown = self.shown.display().to_string();
        let file = writer.into_inner().map_err(|e| anyhow!("{shown}: cannot write: {}", e.error()))?;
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

/// Writes `path` whole or not at all through `write`.
pub fn write_file(path: &Path, write: impl FnOnce(&mut BufWriter<File>) -> Result<()>) -> Result<()> {
    let (atomic, file) = AtomicFile::create(path)?;
    let mut writer = BufWriter::new(file);
    write(&mut writer).with_context(|| format!("{}: not written", path.display()))?;
    writer.flush().with_context(|| format!("{}: cannot write", path.display()))?;
    atomic.commit_buffered(writer)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A scratch folder removed when dropped.
    struct Folder(PathBuf);

    impl std::ops::Deref for Folder {
        type Target = Path;
        fn deref(&self) -> &Path {
            &self.0
        }
    }

    impl Drop for Folder {
        fn drop(&mut self) {
            let _ = std::fs::remove_dir_all(&self.0);
        }
    }

    fn folder(name: &str) -> Folder {
        let dir = std::env::temp_dir().join(format!("stratotether-outputs-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        Folder(dir)
    }

    #[test]
    fn an_output_equal_to_an_input_through_a_symlink_is_refused() {
        let dir = folder("symlink");
        let input = dir.join("wind.csv");
        std::fs::write(&input, "x").unwrap();
        std::os::unix::fs::symlink(&input, dir.join("link.csv")).unwrap();
        let mut plan = OutputPlan::new();
        plan.input("--wind", &input).output("--csv", &dir.join("link.csv"));
        let message = format!("{:#}", plan.check().unwrap_err());
        assert!(message.contains("output --csv is the same file as input --wind"), "{message}");
        let mut plan = OutputPlan::new();
        plan.input("--wind", &input).output("--csv", &dir.join("sub/../wind.csv"));
        assert!(plan.check().is_err(), "a relative detour is the same file");
        std::fs::create_dir(dir.join("sub")).unwrap();
        assert!(plan.check().is_err(), "a relative detour is the same file");
    }

    #[test]
    fn two_outputs_on_one_new_file_and_a_missing_folder_are_refused() {
        let dir = folder("pair");
        let mut plan = OutputPlan::new();
        plan.output("-o", &dir.join("x")).output("--csv", &dir.join("x"));
        let message = format!("{:#}", plan.check().unwrap_err());
        assert!(message.contains("output --csv is the same file as output -o"), "{message}");
        let mut plan = OutputPlan::new();
        plan.output("--csv", &dir.join("nodir/x.csv"));
        let message = format!("{:#}", plan.check().unwrap_err());
        assert!(message.contains("does not exist"), "{message}");
        let mut plan = OutputPlan::new();
        plan.output("-o", &dir.join("a.mcap")).output("--csv", &dir.join("a.csv"));
        plan.check().unwrap();
        assert_eq!(std::fs::read_dir(&*dir).unwrap().count(), 0, "checking touches no file");
    }

    #[test]
    fn a_failed_write_leaves_the_old_file_and_no_temporary() {
        let dir = folder("atomic");
        let target = dir.join("out.csv");
        std::fs::write(&target, "old").unwrap();
        let result = write_file(&target, |w| {
            w.write_all(b"half")?;
            bail!("stopped")
        });
        assert!(result.is_err());
        assert_eq!(std::fs::read_to_string(&target).unwrap(), "old");
        write_file(&target, |w| Ok(w.write_all(b"new")?)).unwrap();
        assert_eq!(std::fs::read_to_string(&target).unwrap(), "new");
        assert_eq!(std::fs::read_dir(&*dir).unwrap().count(), 1, "no temporary left");
    }

    #[test]
    fn a_dead_runs_temporary_is_removed() {
        let dir = folder("dead");
        // PID 4,000,000,000 exceeds Linux's pid_max, so no such process exists.
        let stale = dir.join(".stratotether-4000000000-0.partial");
        std::fs::write(&stale, "x").unwrap();
        write_file(&dir.join("out.csv"), |w| Ok(w.write_all(b"new")?)).unwrap();
        assert!(!stale.exists());
    }
}
