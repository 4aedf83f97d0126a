//! The outputs of a run, at the edge: checked before any work ([`OutputPlan`]) and written whole
//! or not at all ([`AtomicFile`], [`write_file`]), never onto an input. Every front (the command
//! line, the Python package, the climatology's parts) writes through these.

mod file;
mod plan;
mod provenance;

pub use file::{remove_temporaries, write_file, AtomicFile};
pub use plan::{resolve, OutputPlan};
pub use provenance::Provenance;

use std::path::{Path, PathBuf};
use thiserror::Error;

/// Why an output is refused or could not be written; each names the file.
#[derive(Debug, Error)]
pub enum OutputError {
    /// An output that is an input or another output.
    #[error("{role} is the same file as {other}: {detail}; choose another output")]
    SameFile {
        /// `output --csv`.
        role: String,
        /// `input --wind`, `output -o`.
        other: String,
        /// The two paths as given and the file they are.
        detail: String,
    },
    /// A file inside an output folder that is one of the inputs.
    #[error("{role} would write {} over {input}", path.display())]
    OverInput {
        /// `output --svg-dir`.
        role: String,
        /// The file.
        path: PathBuf,
        /// The input's role and path.
        input: String,
    },
    /// An output refused before any work: its folder missing or read-only, a folder, a file the
    /// user may not replace, a pipe for a seeking writer.
    #[error("{role} {}: {reason}", path.display())]
    Refused {
        /// `output --csv`.
        role: String,
        /// The path as given.
        path: PathBuf,
        /// Why.
        reason: String,
    },
    /// A path that cannot be an output (its folder missing, no file name).
    #[error("{}: {reason}", path.display())]
    Path {
        /// The path as given.
        path: PathBuf,
        /// Why.
        reason: &'static str,
    },
    /// Creating, writing, syncing or renaming the file failed.
    #[error("{}: {action}: {error}", path.display())]
    Io {
        /// The path as given.
        path: PathBuf,
        /// What failed (`cannot write`).
        action: &'static str,
        /// The system's error (in the message, so not also a source: printed once).
        error: std::io::Error,
    },
    /// The content could not be produced or encoded.
    #[error("{}: not written: {error}", path.display())]
    Content {
        /// The path as given.
        path: PathBuf,
        /// The writer's error with its causes, `: `-separated (in the message, so printed once).
        error: String,
    },
}

impl OutputError {
    /// The content of `path` could not be produced: `error` and every cause under it.
    pub fn content(path: &Path, error: &(dyn std::error::Error + 'static)) -> Self {
        let mut text = error.to_string();
        let mut cause = error.source();
        while let Some(c) = cause {
            text = format!("{text}: {c}");
            cause = c.source();
        }
        Self::Content { path: path.into(), error: text }
    }

    fn path(path: &Path, reason: &'static str) -> Self {
        Self::Path { path: path.into(), reason }
    }

    fn io(path: &Path, action: &'static str, source: std::io::Error) -> Self {
        Self::Io { path: path.into(), action, error: source }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::io::Write;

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
        let message = plan.check().unwrap_err().to_string();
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
        let message = plan.check().unwrap_err().to_string();
        assert!(message.contains("output --csv is the same file as output -o"), "{message}");
        let mut plan = OutputPlan::new();
        plan.output("--csv", &dir.join("nodir/x.csv"));
        let message = plan.check().unwrap_err().to_string();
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
            Err::<(), _>(std::io::Error::other("stopped"))
        });
        assert!(result.is_err());
        assert_eq!(std::fs::read_to_string(&target).unwrap(), "old");
        write_file(&target, |w| w.write_all(b"new")).unwrap();
        assert_eq!(std::fs::read_to_string(&target).unwrap(), "new");
        assert_eq!(std::fs::read_dir(&*dir).unwrap().count(), 1, "no temporary left");
    }

    #[test]
    fn a_dead_runs_temporary_is_removed() {
        let dir = folder("dead");
        // PID 4,000,000,000 exceeds Linux's pid_max, so no such process exists.
        let stale = dir.join(".stratotether-4000000000-0.partial");
        std::fs::write(&stale, "x").unwrap();
        write_file(&dir.join("out.csv"), |w| w.write_all(b"new")).unwrap();
        assert!(!stale.exists());
    }
}
