//! Safety of outputs: no input ever changes, no previous output is ever left corrupt,
//! signals finish the replay's files, a closed stdout is a quiet end and a full one an error.
//!
//! Each test works on copies of the bundled scenario and wind files in its own scratch folder,
//! so a regression cannot damage the repository's files.

use crate::cli::{scratch, stderr, Scratch};
#[cfg(feature = "test-hooks")]
use crate::replay::read_messages;
#[cfg(feature = "test-hooks")]
use std::io::{BufRead, BufReader};
use std::path::Path;
#[cfg(feature = "test-hooks")]
use std::process::Child;
use std::process::{Command, Output, Stdio};

/// A scratch folder with `t1.toml`, its envelope and its month (absolute paths in the scenario).
fn workspace(name: &str) -> Scratch {
    let dir = scratch(&format!("safety-{name}"));
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios");
    for file in ["siziwangqi-2019-07-envelope.csv", "siziwangqi-2019-07-synthetic.csv"] {
        std::fs::copy(root.join("wind").join(file), dir.join(file)).unwrap();
    }
    let toml = std::fs::read_to_string(root.join("t1.toml")).unwrap().replace("wind/", "");
    std::fs::write(dir.join("t1.toml"), toml).unwrap();
    dir
}

fn run_in(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_stratotether")).args(args).current_dir(dir).output().expect("the binary runs")
}

fn read(path: &Path) -> Vec<u8> {
    std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// The hidden temporary files left in `dir`.
fn litter(dir: &Path) -> Vec<String> {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".partial") || n.starts_with(".stratotether-probe"))
        .collect()
}

const ENVELOPE: &str = "siziwangqi-2019-07-envelope.csv";
const MONTH: &str = "siziwangqi-2019-07-synthetic.csv";

#[test]
fn an_output_onto_an_input_or_another_output_is_refused_and_nothing_changes() {
    let dir = workspace("same");
    std::os::unix::fs::symlink(dir.join(MONTH), dir.join("link.csv")).unwrap();
    std::fs::create_dir(dir.join("sub")).unwrap();
    let before: Vec<(&str, Vec<u8>)> = ["t1.toml", ENVELOPE, MONTH].iter().map(|f| (*f, read(&dir.join(f)))).collect();
    let cases: &[(&[&str], &str)] = &[
        (&["replay", "t1.toml", "-o", "t1.toml"], "output -o is the same file as input SCENARIO"),
        (
            &["replay", "t1.toml", "-o", "x.mcap", "--csv", "link.csv"],
            "output --csv is the same file as input wind.series",
        ),
        (
            &["replay", "t1.toml", "-o", "x.mcap", "--csv", "sub/../x.mcap"],
            "output --csv is the same file as output -o",
        ),
        (&["replay", "t1.toml", "--wind", MONTH, "-o", "./siziwangqi-2019-07-synthetic.csv"], "as input"),
        (
            &["wind", "synth", ENVELOPE, "--start", "2019-07-01", "-o", ENVELOPE],
            "output -o is the same file as input ENVELOPE",
        ),
        (
            &["solve", "t1.toml", "--profile-csv", ENVELOPE],
            "output --profile-csv is the same file as input wind.envelope",
        ),
        (&["report", "t1.toml", "-o", "t1.toml"], "output -o is the same file as input SCENARIO"),
        (&["launch", "t1.toml", "--csv", MONTH], "output --csv is the same file as input wind.series"),
        (&["launch", "t1.toml", "--csv", "a.csv", "--mcap", "a.csv"], "output --mcap is the same file as output --csv"),
        (&["sweep", "t1.toml", "--param", "cn", "--csv", "t1.toml"], "output --csv is the same file as input SCENARIO"),
        (
            &["wind", "convert", MONTH, "--lat", "41", "--lon", "111", "--ground-altitude-m", "1000", "-o", MONTH],
            "INPUT",
        ),
    ];
    for (args, expected) in cases {
        let out = run_in(&dir, args);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {}", stderr(&out));
        assert!(stderr(&out).contains(expected), "{args:?}: {}", stderr(&out));
        for (file, bytes) in &before {
            assert!(read(&dir.join(file)) == *bytes, "{args:?} changed {file}");
        }
        assert!(!dir.join("x.mcap").exists() && !dir.join("a.csv").exists(), "{args:?} wrote an output");
    }
    assert_eq!(litter(&dir), Vec::<String>::new());
}

#[test]
fn a_missing_folder_is_refused_before_any_file_is_touched() {
    let dir = workspace("missing");
    std::fs::write(dir.join("good.mcap"), "the previous log").unwrap();
    let out = run_in(&dir, &["replay", "t1.toml", "-o", "good.mcap", "--csv", "nodir/x.csv"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr(&out).contains("output --csv nodir/x.csv: the folder `nodir` does not exist"), "{}", stderr(&out));
    assert_eq!(read(&dir.join("good.mcap")), b"the previous log");
    for args in [
        &["report", "t1.toml", "-o", "nodir/r.html"][..],
        &["report", "t1.toml", "-o", "r.html", "--svg-dir", "no/such/dir"],
        &["solve", "t1.toml", "--profile-csv", "nodir/p.csv"],
        &["wind", "synth", ENVELOPE, "--start", "2019-07-01", "-o", "nodir/s.csv"],
    ] {
        let out = run_in(&dir, args);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        assert!(stderr(&out).contains("does not exist"), "{args:?}: {}", stderr(&out));
    }
    let out = run_in(&dir, &["replay", "t1.toml", "-o", "."]);
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr(&out).contains("is a folder"), "{}", stderr(&out));
    assert!(!dir.join("r.html").exists());
    assert_eq!(litter(&dir), Vec::<String>::new());
}

#[cfg(feature = "test-hooks")]
/// Starts a replay of the bundled month that pauses after `after` instants; returns once paused.
fn paused_replay(dir: &Path, after: usize) -> Child {
    let mut child = Command::new(env!("CARGO_BIN_EXE_stratotether"))
        .args(["replay", "t1.toml", "-o", "t1.mcap", "--csv", "t1.csv", "--quiet"])
        .env("STRATOTETHER_TEST_PAUSE_AFTER", after.to_string())
        .current_dir(dir)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut stderr = BufReader::new(child.stderr.take().unwrap());
    let mut line = String::new();
    stderr.read_line(&mut line).unwrap();
    assert!(line.starts_with("test: paused after"), "{line}");
    child.stderr = None;
    // Keep draining stderr so the child never blocks on it.
    std::thread::spawn(move || std::io::copy(&mut stderr, &mut std::io::sink()));
    child
}

#[cfg(feature = "test-hooks")]
fn signal(child: &Child, name: &str) {
    let status = Command::new("kill").args([&format!("-{name}"), &child.id().to_string()]).status().unwrap();
    assert!(status.success());
}

#[cfg(feature = "test-hooks")]
#[test]
fn sigterm_sighup_and_sigint_finish_a_readable_mcap_and_whole_csv_rows() {
    for name in ["TERM", "HUP", "INT"] {
        let dir = workspace(&format!("signal-{name}"));
        let child = paused_replay(&dir, 10);
        signal(&child, name);
        let out = child.wait_with_output().unwrap();
        assert_eq!(out.status.code(), Some(130), "SIG{name}");
        assert!(String::from_utf8_lossy(&out.stdout).contains("INTERRUPTED after 64 of 124"), "SIG{name}");
        let bytes = read(&dir.join("t1.mcap"));
        assert!(mcap::Summary::read(&bytes).unwrap().is_some(), "SIG{name}: the file was finished");
        let states = read_messages(&bytes).iter().filter(|m| m.0 == "/mission/state").count();
        // The signal arrives inside the first batch of 64 instants: that batch is delivered.
        assert_eq!(states, 64, "SIG{name}");
        let csv = String::from_utf8(read(&dir.join("t1.csv"))).unwrap();
        assert!(csv.ends_with('\n'), "SIG{name}: the last row is whole");
        let columns = csv.lines().next().unwrap().split(',').count();
        assert_eq!(csv.lines().count(), 65, "SIG{name}");
        assert!(csv.lines().all(|l| l.split(',').count() == columns), "SIG{name}: every row whole");
        assert_eq!(litter(&dir), Vec::<String>::new(), "SIG{name}");
    }
}

#[cfg(feature = "test-hooks")]
#[test]
fn sigkill_mid_replay_leaves_the_previous_files_intact_and_the_next_run_cleans_up() {
    let dir = workspace("kill");
    let out = run_in(&dir, &["replay", "t1.toml", "-o", "t1.mcap", "--csv", "t1.csv", "--quiet"]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let (mcap, csv) = (read(&dir.join("t1.mcap")), read(&dir.join("t1.csv")));
    let mut child = paused_replay(&dir, 10);
    child.kill().unwrap();
    child.wait().unwrap();
    assert!(read(&dir.join("t1.mcap")) == mcap, "the previous MCAP is untouched");
    assert!(read(&dir.join("t1.csv")) == csv, "the previous CSV is untouched");
    assert_eq!(litter(&dir).len(), 2, "the killed run's two temporary files");
    let out = run_in(&dir, &["replay", "t1.toml", "-o", "t1.mcap", "--csv", "t1.csv", "--quiet"]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    assert_eq!(litter(&dir), Vec::<String>::new(), "the next run removes a dead run's leftovers");
    assert!(read(&dir.join("t1.csv")) == csv, "the same replay gives the same CSV");
}

/// A short run of every subcommand that prints to stdout (`report` prints its JSON).
const EVERY_PRINTER: &[&[&str]] = &[
    &["solve", "t1.toml"],
    &["replay", "t1.toml", "-o", "t1.mcap", "--format", "json", "--quiet", "--to", "2019-07-01T18:00Z"],
    &["wind", "info", MONTH],
    &["simulate", "t1.toml", "--duration-s", "2", "--quiet"],
    &["sweep", "t1.toml", "--param", "cn", "--stage", "flight", "--values", "1.0,1.2"],
    &["design", "t1.toml"],
    &["compare"],
    &["table4", "t1.toml"],
    &["report", "t1.toml", "-o", "r.html", "--format", "json", "--quiet"],
    &["launch", "t1.toml", "--to", "2019-07-01T00:00Z", "--quiet"],
    &["launch", "t1.toml", "--dynamic", "--to", "2019-07-01T00:00Z", "--quiet"],
    &["--help"],
];

#[test]
fn a_closed_stdout_is_a_quiet_end_and_a_full_one_an_error_for_every_subcommand() {
    let workspace = workspace("pipe");
    for args in EVERY_PRINTER {
        // `compare` reads the bundled scenarios by their paths in the repository.
        let dir = if args[0] == "compare" { Path::new(env!("CARGO_MANIFEST_DIR")) } else { &workspace };
        let mut child = Command::new(env!("CARGO_BIN_EXE_stratotether"))
            .args(*args)
            .current_dir(dir)
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        drop(child.stdout.take()); // the reader is gone before the first line is written
        let out = child.wait_with_output().unwrap();
        assert_eq!(out.status.code(), Some(0), "{args:?}: {}", stderr(&out));
        assert_eq!(stderr(&out), "", "{args:?}: no panic, no message");

        let full = std::fs::OpenOptions::new().write(true).open("/dev/full").unwrap();
        let out = Command::new(env!("CARGO_BIN_EXE_stratotether"))
            .args(*args)
            .current_dir(dir)
            .stdout(full)
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(2), "{args:?}: {}", stderr(&out));
        assert!(!stderr(&out).contains("panicked"), "{args:?}: {}", stderr(&out));
        if args[0] != "--help" {
            assert!(
                stderr(&out).contains("cannot write to stdout: No space left on device"),
                "{args:?}: {}",
                stderr(&out)
            );
        }
    }
}

#[test]
fn a_full_stderr_is_exit_2_without_a_panic() {
    let dir = workspace("stderr");
    for (args, code) in [
        (&["solve", "t1.toml", "--envelope", "x"][..], 2),
        (&["solve", "t1.toml", "--no-such-flag"], 2),
        (&["wind", "synth", ENVELOPE, "--start", "2019-07-01", "--count", "2", "-o", "s.csv"], 2),
        (&["solve", "t1.toml"], 0),
    ] {
        let full = std::fs::OpenOptions::new().write(true).open("/dev/full").unwrap();
        let out = Command::new(env!("CARGO_BIN_EXE_stratotether"))
            .args(args)
            .current_dir(&dir)
            .stdout(Stdio::null())
            .stderr(full)
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(code), "{args:?}");
    }
}

/// Every writer of the program, with `X` where its output goes (short runs).
const EVERY_WRITER: &[&[&str]] = &[
    &["replay", "t1.toml", "--quiet", "--to", "2019-07-01T18:00Z", "-o", "X"],
    &["replay", "t1.toml", "--quiet", "--to", "2019-07-01T18:00Z", "-o", "other.mcap", "--csv", "X"],
    &["launch", "t1.toml", "--quiet", "--to", "2019-07-01T06:00Z", "--csv", "X"],
    &["launch", "t1.toml", "--quiet", "--to", "2019-07-01T06:00Z", "--mcap", "X"],
    &["solve", "t1.toml", "--profile-csv", "X"],
    &["report", "t1.toml", "--quiet", "-o", "X"],
    &["sweep", "t1.toml", "--param", "cn", "--stage", "flight", "--values", "1.0", "--csv", "X"],
    &["simulate", "t1.toml", "--quiet", "--duration-s", "2", "--csv", "X"],
    &["simulate", "t1.toml", "--quiet", "--duration-s", "2", "--mcap", "X"],
    &["wind", "synth", ENVELOPE, "--start", "2019-07-01", "--count", "2", "-o", "X"],
    &["wind", "convert", "nc", "--lat", "39.389", "--lon", "-8.288", "--ground-altitude-m", "100", "-o", "X"],
    &["replay", "euroc.toml", "--quiet", "--wind", "ens", "--members", "all", "-o", "X"],
    &["replay", "euroc.toml", "--quiet", "--wind", "ens", "--members", "all", "-o", "other.mcap", "--csv", "X"],
];

/// `args` with `X` replaced by `target` and the ERA5 files' short names by their paths.
fn with_target<'a>(args: &[&'a str], target: &'a str, era5: &'a [String; 2]) -> Vec<&'a str> {
    args.iter()
        .map(|&a| match a {
            "X" => target,
            "nc" => era5[0].as_str(),
            "ens" => era5[1].as_str(),
            a => a,
        })
        .collect()
}

/// The workspace with the EuRoC scenario beside T1 (its ERA5 files by absolute path).
fn workspace_with_era5(name: &str) -> (Scratch, [String; 2]) {
    let dir = workspace(name);
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let era5 = root.join("tests/data/era5");
    let toml = std::fs::read_to_string(root.join("scenarios/euroc.toml"))
        .unwrap()
        .replace("\"wind/", &format!("\"{}/", root.join("scenarios/wind").display()))
        .replace("\"../tests/data/era5/", &format!("\"{}/", era5.display()));
    std::fs::write(dir.join("euroc.toml"), toml).unwrap();
    let files = ["euroc-2022-10-new-cds.nc", "euroc-ensemble.nc"].map(|f| era5.join(f).display().to_string());
    (dir, files)
}

fn is_mcap(args: &[&str]) -> bool {
    let k = args.iter().position(|a| *a == "X").unwrap();
    args[k - 1] == "--mcap" || args[k - 1] == "-o" && (args[0] == "replay")
}

#[test]
fn every_writer_writes_to_dev_null_and_a_fifo_and_names_the_file_on_a_full_disk() {
    let (dir, era5) = workspace_with_era5("devices");
    let fifo = dir.join("fifo");
    assert!(Command::new("mkfifo").arg(&fifo).status().unwrap().success());
    for args in EVERY_WRITER {
        let out = run_in(&dir, &with_target(args, "/dev/null", &era5));
        assert_eq!(out.status.code(), Some(0), "{args:?} to /dev/null: {}", stderr(&out));

        let out = run_in(&dir, &with_target(args, "/dev/full", &era5));
        assert_eq!(out.status.code(), Some(2), "{args:?} to /dev/full: {}", stderr(&out));
        let err = stderr(&out);
        assert!(err.contains("/dev/full") && err.contains("No space left on device"), "{args:?}: {err}");
        // Each cause once: an error whose message repeats its source would print it twice.
        assert_eq!(err.matches("No space left on device").count(), 1, "{args:?}: {err}");

        // A FIFO: written in place while a reader drains it; an MCAP log is refused up front.
        let reader = std::thread::spawn({
            let fifo = fifo.clone();
            move || std::fs::read(&fifo).unwrap().len()
        });
        let out = run_in(&dir, &with_target(args, path_str(&fifo), &era5));
        if !reader.is_finished() {
            // Nothing opened the FIFO: a writer of our own lets the reader see its end.
            drop(std::fs::OpenOptions::new().write(true).open(&fifo).unwrap());
        }
        let read = reader.join().unwrap();
        if is_mcap(args) {
            assert_eq!(out.status.code(), Some(2), "{args:?} to a FIFO: {}", stderr(&out));
            assert!(stderr(&out).contains("an MCAP log must seek back"), "{args:?}: {}", stderr(&out));
            assert_eq!(read, 0, "{args:?}: refused before writing");
        } else {
            assert_eq!(out.status.code(), Some(0), "{args:?} to a FIFO: {}", stderr(&out));
            assert!(read > 0, "{args:?}: the FIFO got the output");
        }
    }
    assert_eq!(litter(&dir), Vec::<String>::new());
}

fn path_str(p: &Path) -> &str {
    p.to_str().unwrap()
}

#[cfg(feature = "test-hooks")]
#[test]
fn a_signal_before_the_first_instant_leaves_the_previous_outputs_untouched() {
    let dir = workspace("early");
    let out = run_in(&dir, &["replay", "t1.toml", "-o", "t1.mcap", "--csv", "t1.csv", "--quiet"]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let (mcap, csv) = (read(&dir.join("t1.mcap")), read(&dir.join("t1.csv")));
    for name in ["INT", "TERM"] {
        // Paused after the survey, its files open, before the first instant.
        let child = paused_replay(&dir, 0);
        signal(&child, name);
        let out = child.wait_with_output().unwrap();
        assert_eq!(out.status.code(), Some(130), "SIG{name}");
        assert!(read(&dir.join("t1.mcap")) == mcap, "SIG{name}: the previous MCAP is untouched");
        assert!(read(&dir.join("t1.csv")) == csv, "SIG{name}: the previous CSV is untouched");
        assert_eq!(litter(&dir), Vec::<String>::new(), "SIG{name}");
    }
}

#[test]
fn a_legal_250_byte_output_name_is_written() {
    let dir = workspace("long-name");
    let name = format!("{}.csv", "a".repeat(246));
    assert_eq!(name.len(), 250);
    for args in [
        &["solve", "t1.toml", "--profile-csv", &name][..],
        &["replay", "t1.toml", "--quiet", "--to", "2019-07-01T00:00Z", "-o", &name],
    ] {
        let out = run_in(&dir, args);
        assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
        assert!(!read(&dir.join(&name)).is_empty());
    }
    assert_eq!(litter(&dir), Vec::<String>::new());
}

#[test]
fn report_figures_over_an_input_are_refused_before_any_work() {
    let dir = workspace("figures");
    std::fs::create_dir(dir.join("figs")).unwrap();
    std::fs::copy(dir.join("t1.toml"), dir.join("figs/fig-plan.svg")).unwrap();
    let before = read(&dir.join("figs/fig-plan.svg"));
    let started = std::time::Instant::now();
    let out = run_in(&dir, &["report", "figs/fig-plan.svg", "-o", "r.html", "--svg-dir", "figs"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        stderr(&out).contains("output --svg-dir would write figs/fig-plan.svg over input SCENARIO"),
        "{}",
        stderr(&out)
    );
    assert!(read(&dir.join("figs/fig-plan.svg")) == before);
    assert!(!dir.join("r.html").exists(), "refused before the report was written");
    assert_eq!(std::fs::read_dir(dir.join("figs")).unwrap().count(), 1, "no figure written");
    // Before any work: the report itself takes seconds.
    assert!(started.elapsed().as_secs_f64() < 5.0);
}

/// Runs the binary in `dir` as the unprivileged user `nobody` (uid 65534), as `cp` would be run.
fn run_as_nobody(dir: &Path, args: &[&str]) -> Option<Output> {
    let setpriv = ["/usr/bin/setpriv", "/bin/setpriv"].into_iter().find(|p| Path::new(p).exists())?;
    let command = |args: &[&str]| {
        let mut command = Command::new(setpriv);
        command.args(["--reuid=65534", "--regid=65534", "--clear-groups", env!("CARGO_BIN_EXE_stratotether")]);
        command.args(args).current_dir(dir).output().unwrap()
    };
    // The binary must be reachable by that user (a checkout under a private home is not).
    if !command(&["--version"]).status.success() {
        return None;
    }
    Some(command(args))
}

#[test]
fn a_file_the_user_may_not_replace_is_refused_before_any_work() {
    use std::os::unix::fs::PermissionsExt;
    let dir = workspace("permissions");
    let chown = |path: &Path| assert!(Command::new("chown").arg("65534").arg(path).status().unwrap().success());
    let mode = |path: &Path, mode: u32| std::fs::set_permissions(path, std::fs::Permissions::from_mode(mode)).unwrap();
    mode(&dir, 0o755);
    // A read-only file of the user's own in a folder the user may write, and one in a folder the
    // user may not write: neither is replaced (the rename would bypass the file's mode).
    for (folder, owner_of_folder) in [("mine", true), ("theirs", false)] {
        let sub = dir.join(folder);
        std::fs::create_dir(&sub).unwrap();
        std::fs::write(sub.join("ro.csv"), "old").unwrap();
        mode(&sub.join("ro.csv"), 0o444);
        chown(&sub.join("ro.csv"));
        if owner_of_folder {
            chown(&sub);
        }
        let target = format!("{folder}/ro.csv");
        let Some(out) = run_as_nobody(&dir, &["solve", "t1.toml", "--profile-csv", &target]) else {
            eprintln!("setpriv is missing, or `nobody` cannot run the binary: the unprivileged case is not run");
            return;
        };
        assert_eq!(out.status.code(), Some(2), "{folder}: {}", stderr(&out));
        let expected = if owner_of_folder {
            "the file exists and you may not write it (mode 444)"
        } else {
            "cannot write in the folder"
        };
        assert!(stderr(&out).contains(&format!("output --profile-csv {target}: {expected}")), "{}", stderr(&out));
        assert_eq!(read(&sub.join("ro.csv")), b"old");
    }
    // Another user's file in a sticky folder: the rename would fail after the run.
    let sticky = dir.join("sticky");
    std::fs::create_dir(&sticky).unwrap();
    mode(&sticky, 0o1777);
    std::fs::write(sticky.join("o.csv"), "root's").unwrap();
    mode(&sticky.join("o.csv"), 0o666);
    let Some(out) = run_as_nobody(&dir, &["replay", "t1.toml", "-o", "sticky/x.mcap", "--csv", "sticky/o.csv"]) else {
        return;
    };
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert!(
        stderr(&out).contains(
            "output --csv sticky/o.csv: the file belongs to another user (uid 0, you are 65534) in the sticky folder"
        ),
        "{}",
        stderr(&out)
    );
    assert_eq!(read(&sticky.join("o.csv")), b"root's");
    assert!(!sticky.join("x.mcap").exists(), "refused before any output was written");
}

#[test]
fn every_writer_refuses_a_read_only_target_before_any_work() {
    let (dir, era5) = workspace_with_era5("read-only");
    assert!(Command::new("chown").arg("65534").arg(&*dir).status().unwrap().success());
    let target = dir.join("ro.out");
    std::fs::write(&target, "old").unwrap();
    assert!(Command::new("chown").arg("65534").arg(&target).status().unwrap().success());
    std::fs::set_permissions(&target, std::os::unix::fs::PermissionsExt::from_mode(0o444)).unwrap();
    for args in EVERY_WRITER {
        let Some(out) = run_as_nobody(&dir, &with_target(args, "ro.out", &era5)) else {
            eprintln!("setpriv is missing, or `nobody` cannot run the binary: the unprivileged case is not run");
            return;
        };
        assert_eq!(out.status.code(), Some(2), "{args:?}: {}", stderr(&out));
        assert!(
            stderr(&out).contains("ro.out: the file exists and you may not write it (mode 444)"),
            "{args:?}: {}",
            stderr(&out)
        );
        assert_eq!(read(&target), b"old", "{args:?}");
        assert!(!dir.join("other.mcap").exists(), "{args:?}: refused before any output was written");
    }
    assert_eq!(litter(&dir), Vec::<String>::new());
}
