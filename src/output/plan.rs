//! The outputs of a run checked before any work: an [`OutputPlan`] lists what a run reads and
//! writes and refuses, touching no file, an output that resolves (symlinks and relative paths
//! followed; for a file not yet there, its folder) to an input or to another output, an output
//! whose folder is missing or not writable, an output that is a folder, a file the user could not
//! replace (its mode, or another user's file in a sticky folder: a rename would bypass the first
//! and fail on the second, after the work), and a seeking output (an MCAP log) on a pipe, FIFO or
//! terminal.

use super::OutputError;
use crate::scenario::load::Scenario;
use std::fs::OpenOptions;
use std::os::unix::fs::FileTypeExt;
use std::path::{Path, PathBuf};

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

impl Entry {
    /// This output refused for `reason`.
    fn refused(&self, reason: String) -> OutputError {
        OutputError::Refused { role: self.role.clone(), path: self.shown.clone(), reason }
    }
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

    /// The files `scenario` reads: the scenario itself and the wind files it names.
    pub fn scenario_inputs(&mut self, scenario: &Scenario) -> &mut Self {
        self.input("SCENARIO", &scenario.path);
        if let Some(p) = &scenario.series_path {
            self.input("wind.series", p);
        }
        if let Some(p) = &scenario.envelope_path {
            self.input("wind.envelope", p);
        }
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
    pub fn check(&self) -> Result<(), OutputError> {
        for (k, out) in self.outputs.iter().enumerate() {
            let Some(resolved) = &out.resolved else {
                let parent = out.shown.parent().map_or(".".into(), |p| p.display().to_string());
                return Err(out.refused(format!("the folder `{parent}` does not exist; create it first")));
            };
            // Two outputs on one character device (`/dev/null`) do not clash.
            let device = std::fs::metadata(resolved).is_ok_and(|m| m.file_type().is_char_device());
            for other in self.inputs.iter().chain(&self.outputs[..k]) {
                if other.resolved.as_ref() == Some(resolved) && !(device && other.role.starts_with("output")) {
                    let same = if other.shown == out.shown {
                        format!("{}", out.shown.display())
                    } else {
                        format!(
                            "{} and {} are one file ({})",
                            out.shown.display(),
                            other.shown.display(),
                            resolved.display()
                        )
                    };
                    return Err(OutputError::SameFile {
                        role: out.role.clone(),
                        other: other.role.clone(),
                        detail: same,
                    });
                }
            }
            let meta = std::fs::metadata(resolved).ok();
            if out.folder {
                match &meta {
                    Some(m) if !m.is_dir() => return Err(out.refused("exists and is not a folder".into())),
                    Some(_) => writable(resolved).map_err(|e| out.refused(e))?,
                    None => {
                        let parent = resolved.parent().unwrap_or(Path::new("/"));
                        writable(parent).map_err(|e| out.refused(e))?
                    }
                }
                continue;
            }
            if meta.as_ref().is_some_and(|m| m.is_dir()) {
                return Err(out.refused("is a folder; give a file name".into()));
            }
            let parent = resolved.parent().unwrap_or(Path::new("/"));
            if !std::fs::metadata(parent).is_ok_and(|m| m.is_dir()) {
                return Err(out.refused(format!("`{}` is not a folder", parent.display())));
            }
            match &meta {
                // A device or FIFO is written in place, so its folder need not be writable.
                Some(m) if !m.is_file() => {
                    if out.seekable {
                        seekable(resolved, m).map_err(|e| out.refused(e))?;
                    }
                }
                _ => {
                    writable(parent).map_err(|e| out.refused(e))?;
                    replaceable(resolved, meta.as_ref()).map_err(|e| out.refused(e))?;
                }
            }
        }
        Ok(())
    }

    /// Refuses `path` (a file inside an output folder) when it is one of the inputs, or a file
    /// the user could not replace (see [`check`](Self::check)); touches no file.
    pub fn check_inside(&self, role: &str, path: &Path) -> Result<(), OutputError> {
        let resolved = resolve(path);
        for input in &self.inputs {
            if resolved.is_some() && input.resolved == resolved {
                return Err(OutputError::OverInput {
                    role: format!("output {role}"),
                    path: path.into(),
                    input: format!("{} {}", input.role, input.shown.display()),
                });
            }
        }
        if let Some(resolved) = &resolved {
            let meta = std::fs::metadata(resolved).ok();
            if meta.as_ref().is_none_or(|m| m.is_file()) {
                replaceable(resolved, meta.as_ref()).map_err(|reason| OutputError::Refused {
                    role: format!("output {role}"),
                    path: path.into(),
                    reason,
                })?;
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
fn replaceable(target: &Path, meta: Option<&std::fs::Metadata>) -> Result<(), String> {
    use std::os::unix::fs::{MetadataExt, PermissionsExt};
    let Some(meta) = meta else { return Ok(()) };
    if let Err(e) = OpenOptions::new().write(true).open(target) {
        if e.kind() == std::io::ErrorKind::PermissionDenied {
            return Err(format!(
                "the file exists and you may not write it (mode {:o}): it is not replaced; make it writable or \
                 choose another output",
                meta.permissions().mode() & 0o7777
            ));
        }
    }
    let folder = target.parent().unwrap_or(Path::new("/"));
    let sticky = std::fs::metadata(folder).is_ok_and(|f| f.permissions().mode() & 0o1000 != 0);
    if let Some(uid) = effective_uid().filter(|&uid| sticky && uid != 0 && uid != meta.uid()) {
        return Err(format!(
            "the file belongs to another user (uid {}, you are {uid}) in the sticky folder `{}`: it cannot be \
             replaced; choose another output",
            meta.uid(),
            folder.display()
        ));
    }
    Ok(())
}

/// Refuses a non-regular `target` (`meta`) that cannot seek: a FIFO or socket, or a device whose
/// `lseek` fails (a terminal). `/dev/null` seeks.
fn seekable(target: &Path, meta: &std::fs::Metadata) -> Result<(), String> {
    use std::io::Seek;
    let kind = meta.file_type();
    let refuse = || {
        "an MCAP log must seek back to finish its file, and a pipe, FIFO or terminal cannot; write it to a regular \
         file"
            .to_string()
    };
    if kind.is_fifo() || kind.is_socket() {
        return Err(refuse());
    }
    let mut file = OpenOptions::new().write(true).open(target).map_err(|e| format!("cannot open: {e}"))?;
    file.stream_position().map_err(|_| refuse())?;
    Ok(())
}

/// Whether a file can be created in `folder`: tried with a hidden probe, removed at once.
fn writable(folder: &Path) -> Result<(), String> {
    let probe = folder.join(format!(".stratotether-probe-{}", std::process::id()));
    match OpenOptions::new().write(true).create_new(true).open(&probe) {
        Ok(_) => {
            let _ = std::fs::remove_file(&probe);
            Ok(())
        }
        Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => Ok(()),
        Err(e) => Err(format!("cannot write in the folder `{}`: {e}", folder.display())),
    }
}
