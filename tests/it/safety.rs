//! Safety of outputs (issue #11): no input ever changes, no previous output is ever left corrupt,
//! signals finish the replay's files, a closed stdout is a quiet end and a full one an error.
//!
//! Each test works on copies of the bundled scenario and wind files in its own scratch folder,
//! so a regression cannot damage the repository's files.

use crate::cli::{scratch, stderr};
use crate::replay::read_messages;
use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};

/// A scratch folder with `t1.toml`, its envelope and its month (absolute paths in the scenario).
fn workspace(name: &str) -> PathBuf {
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

fn signal(child: &Child, name: &str) {
    let status = Command::new("kill").args([&format!("-{name}"), &child.id().to_string()]).status().unwrap();
    assert!(status.success());
}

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

#[test]
fn a_closed_stdout_is_a_quiet_end_and_a_full_one_an_error() {
    let dir = workspace("pipe");
    for args in [
        &["solve", "t1.toml"][..],
        &["replay", "t1.toml", "-o", "t1.mcap", "--format", "json", "--quiet"],
        &["wind", "info", MONTH],
    ] {
        let mut child = Command::new(env!("CARGO_BIN_EXE_stratotether"))
            .args(args)
            .current_dir(&dir)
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
            .args(args)
            .current_dir(&dir)
            .stdout(full)
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(2), "{args:?}: {}", stderr(&out));
        assert!(stderr(&out).contains("cannot write to stdout: No space left on device"), "{args:?}: {}", stderr(&out));
    }
}
