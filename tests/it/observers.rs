//! The observers' start / record / finish hooks (replay, launch screen, ensemble): the order of the calls, a
//! finish after a stop and after an observer failure, and sinks that complete their files
//! themselves (the MCAP file readable and the CSV complete without closing them by hand).

use crate::common::scenario;
use chrono::{TimeDelta, TimeZone, Utc};
use std::io::{Cursor, Seek, SeekFrom, Write};
use std::path::Path;
use std::sync::atomic::AtomicBool;
use std::sync::{Arc, Mutex};
use stratotether::io::wind_csv::read_wind_csv_path;
use stratotether::log::replay::{McapInfo, McapLog};
use stratotether::log::replay_csv::ReplayCsv;
use stratotether::mission::ensemble::{replay_ensemble, Ensemble, EnsembleInstant, EnsembleReplay};
use stratotether::mission::replay::ReplayError;
use stratotether::observe::{Observer, ObserverError, Observers};
use stratotether::prelude::*;
use stratotether::weather::series::WindInstant;

fn first_day() -> WindSeries {
    let (month, _) = read_wind_csv_path(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/wind/siziwangqi-2019-07-synthetic.csv"),
    )
    .unwrap();
    month.between(None, Some(Utc.with_ymd_and_hms(2019, 7, 1, 18, 0, 0).unwrap())).unwrap()
}

/// An in-memory file that the test reads while the MCAP log's writer thread owns a handle on it
/// (the log's writer must be `Send + 'static`, so it cannot borrow the test's buffer).
#[derive(Clone, Default)]
struct SharedFile(Arc<Mutex<Cursor<Vec<u8>>>>);

impl SharedFile {
    fn bytes(&self) -> Vec<u8> {
        self.0.lock().unwrap().get_ref().clone()
    }
}

impl Write for SharedFile {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        self.0.lock().unwrap().write(buf)
    }
    fn flush(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}

impl Seek for SharedFile {
    fn seek(&mut self, pos: SeekFrom) -> std::io::Result<u64> {
        self.0.lock().unwrap().seek(pos)
    }
}

/// A file that takes `room` bytes and then fails every write as a full disk would.
struct FullAfter {
    file: SharedFile,
    room: usize,
}

impl Write for FullAfter {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        if self.room < buf.len() {
            return Err(std::io::Error::new(std::io::ErrorKind::StorageFull, "the disk is full"));
        }
        self.room -= buf.len();
        self.file.write(buf)
    }
    fn flush(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}

impl Seek for FullAfter {
    fn seek(&mut self, pos: SeekFrom) -> std::io::Result<u64> {
        self.file.seek(pos)
    }
}

/// Writes down every hook call; fails on the record `fail_at` if set.
#[derive(Default)]
struct Journal {
    calls: Vec<String>,
    fail_at: Option<usize>,
}

impl Observer<Replay> for Journal {
    fn start(&mut self, series: &WindSeries) -> Result<(), ObserverError> {
        self.calls.push(format!("start {}", series.len()));
        Ok(())
    }

    fn record(&mut self, ReplayInstant { record, .. }: &ReplayInstant<'_>) -> Result<(), ObserverError> {
        if self.fail_at == Some(record.index) {
            return Err("disk full".into());
        }
        self.calls.push(format!("record {}", record.index));
        Ok(())
    }

    fn finish(&mut self, summary: Option<&ReplaySummary>) -> Result<(), ObserverError> {
        self.calls.push(match summary {
            Some(s) => format!("finish {} of {}, interrupted {}", s.delivered, s.instants, s.interrupted),
            None => "finish failed".into(),
        });
        Ok(())
    }
}

fn mission() -> Mission {
    scenario("t1").mission().unwrap()
}

#[test]
fn hooks_run_start_then_each_record_then_finish() {
    let series = first_day();
    assert_eq!(series.len(), 4);
    let mut journal = Journal::default();
    replay(&mission(), &series, &ReplaySettings::default(), &mut journal, &AtomicBool::new(false)).unwrap();
    let expected = ["start 4", "record 0", "record 1", "record 2", "record 3", "finish 4 of 4, interrupted false"];
    assert_eq!(journal.calls, expected);
}

#[test]
fn a_stopped_replay_still_finishes_its_observers() {
    let mut journal = Journal::default();
    let summary =
        replay(&mission(), &first_day(), &ReplaySettings::default(), &mut journal, &AtomicBool::new(true)).unwrap();
    assert!(summary.interrupted);
    assert_eq!(journal.calls, ["start 4", "finish 0 of 4, interrupted true"]);
}

#[test]
fn when_one_observer_fails_every_observer_is_finished_and_the_error_names_the_delivered_count() {
    let mut failing = Journal { fail_at: Some(2), ..Journal::default() };
    let mut other = Journal::default();
    let settings = ReplaySettings { batch_size: 1, ..ReplaySettings::default() };
    let error = replay(
        &mission(),
        &first_day(),
        &settings,
        &mut Observers::of(vec![&mut other, &mut failing]),
        &AtomicBool::new(false),
    )
    .unwrap_err();
    assert_eq!(error.to_string(), "after 2 instants: disk full");
    // `other` saw record 2 before `failing` refused it; both are finished.
    assert_eq!(other.calls, ["start 4", "record 0", "record 1", "record 2", "finish failed"]);
    assert_eq!(failing.calls, ["start 4", "record 0", "record 1", "finish failed"]);
}

fn mcap_info(mission: &Mission) -> McapInfo {
    McapInfo {
        provenance: stratotether::output::Provenance {
            scenario_name: "T1".into(),
            scenario_path: "scenarios/t1.toml".into(),
            scenario_toml: String::new(),
            wind_path: "month.csv".into(),
            wind_sha256: "00".into(),
            notices: vec![],
        },
        system: mission.system,
        ground_altitude_m: mission.ground_altitude_m,
        design_safety_factor: Some(3.1),
        events: stratotether::mission::events::EventThresholds::default(),
    }
}

#[test]
fn sinks_complete_their_files_in_the_finish_hook() {
    let mission = mission();
    let info = mcap_info(&mission);
    let mcap_file = SharedFile::default();
    let mut csv_bytes = Vec::new();
    let written;
    {
        let mut log = McapLog::new(mcap_file.clone(), info).unwrap();
        let mut csv = ReplayCsv::new(&mut csv_bytes);
        let series = first_day();
        let settings = ReplaySettings::default();
        replay(&mission, &series, &settings, &mut Observers::of(vec![&mut log, &mut csv]), &AtomicBool::new(false))
            .unwrap();
        // Neither is closed here, nor even dropped (a drop would finish or flush them too): the
        // bytes read below are the ones the finish hooks wrote (the MCAP's writer thread joined).
        written = log.messages();
        std::mem::forget(log);
        std::mem::forget(csv);
    }
    let mcap_bytes = mcap_file.bytes();
    let summary = mcap::Summary::read(&mcap_bytes).unwrap().expect("a summary section");
    let stats = summary.stats.expect("statistics");
    assert_eq!(stats.message_count, written, "the summary counts every message written");
    assert_eq!(
        stats.message_end_time - stats.message_start_time,
        TimeDelta::hours(18).num_nanoseconds().unwrap() as u64
    );
    let text = String::from_utf8(csv_bytes).unwrap();
    assert_eq!(text.lines().count(), 1 + 4, "header and one row per instant");
    assert!(text.lines().nth(4).unwrap().starts_with("2019-07-01T18:00:00"), "{text}");
}

/// Writes down every launch-screen hook call; fails on the record at `fail_at` if set.
#[derive(Default)]
struct LaunchJournal {
    calls: Vec<String>,
    fail_at: Option<usize>,
    solutions: bool,
}

impl Observer<stratotether::launch::observer::LaunchScreen> for LaunchJournal {
    fn start(&mut self, series: &WindSeries) -> Result<(), ObserverError> {
        self.calls.push(format!("start {}", series.len()));
        Ok(())
    }

    fn wants_detail(&self) -> bool {
        self.solutions
    }

    fn record(&mut self, launch: &stratotether::launch::screen::ScreenedLaunch) -> Result<(), ObserverError> {
        if self.fail_at == Some(self.calls.len() - 1) {
            return Err("disk full".into());
        }
        let kept = launch.ascent.steps.iter().all(|s| s.solution.is_some());
        self.calls.push(format!("record {} {}", launch.time.format("%dT%H"), if kept { "with" } else { "without" }));
        Ok(())
    }

    fn finish(
        &mut self,
        launches: Option<&[stratotether::launch::screen::ScreenedLaunch]>,
    ) -> Result<(), ObserverError> {
        self.calls.push(match launches {
            Some(l) => format!("finish {}", l.len()),
            None => "finish failed".into(),
        });
        Ok(())
    }
}

#[test]
fn launch_screen_hooks_run_in_time_order_and_finish_after_a_failure() {
    use stratotether::launch::observer::screen_launches_observed;
    use stratotether::launch::screen::{screen_launches_with, ScreenSettings};
    let (mission, series) = (mission(), first_day());
    let thresholds = Thresholds { allowable_tension_n: 5_000.0 * 9.806_65, safe_factor: 1.0, marginal_factor: 1.2 };
    let settings = ScreenSettings::default();
    let density = stratotether::physics::environment::DensitySource::Standard;
    let mut drawing = LaunchJournal { solutions: true, ..LaunchJournal::default() };
    let mut counting = LaunchJournal::default();
    let launches = screen_launches_observed(
        &mission,
        &series,
        density,
        &settings,
        &thresholds,
        &mut Observers::of(vec![&mut drawing, &mut counting]),
    )
    .unwrap();
    let records = |with: &str| -> Vec<String> {
        ["01T00", "01T06", "01T12", "01T18"].iter().map(|t| format!("record {t} {with}")).collect()
    };
    let expected = |with| [vec!["start 4".to_string()], records(with), vec!["finish 4".to_string()]].concat();
    // The drawing sink sees every step's tether; so does the other, in the same batch.
    assert_eq!(drawing.calls, expected("with"));
    assert_eq!(counting.calls, expected("with"));
    // The result is the plain screen's, without the solutions kept for the sinks.
    assert!(launches.iter().all(|l| l.ascent.steps.iter().all(|s| s.solution.is_none())));
    let plain = screen_launches_with(&mission, &series, density, &settings, &thresholds, &|| {}).unwrap();
    assert!(launches == plain, "the observed screen differs from the plain one");
    // A sink that fails stops the screen; every sink is finished, and the error is the sink's.
    let mut failing = LaunchJournal { fail_at: Some(2), ..LaunchJournal::default() };
    let mut other = LaunchJournal::default();
    let error = screen_launches_observed(
        &mission,
        &series,
        density,
        &settings,
        &thresholds,
        &mut Observers::of(vec![&mut other, &mut failing]),
    )
    .unwrap_err();
    assert_eq!(error.to_string(), "disk full");
    assert_eq!(failing.calls, ["start 4", "record 01T00 without", "record 01T06 without", "finish failed"]);
    assert_eq!(other.calls.last().unwrap(), "finish failed");
}

#[test]
fn a_full_disk_under_the_mcap_writer_thread_ends_the_replay_with_its_error() {
    // The month's MCAP is about 1.1 MB in two chunks; 200 kB hold the header and the schemas,
    // not the first chunk, which is written (on the writer thread) some 70 instants in.
    let mission = mission();
    let (month, _) = read_wind_csv_path(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/wind/siziwangqi-2019-07-synthetic.csv"),
    )
    .unwrap();
    let file = SharedFile::default();
    let mut log = McapLog::new(FullAfter { file: file.clone(), room: 200_000 }, mcap_info(&mission)).unwrap();
    let mut journal = Journal::default();
    let settings = ReplaySettings { batch_size: 16, ..ReplaySettings::default() };
    let result =
        replay(&mission, &month, &settings, &mut Observers::of(vec![&mut log, &mut journal]), &AtomicBool::new(false));
    let Err(ReplayError::Observer { delivered, error }) = result else { panic!("{result:?}") };
    let mut chain = error.to_string();
    let mut source = error.source();
    while let Some(cause) = source {
        chain += &format!(": {cause}");
        source = cause.source();
    }
    assert!(chain.contains("the disk is full"), "{chain}");
    // The error came back from the writer thread while the replay went on (the next hand-over
    // found it gone), not only at the end, and every observer was still finished.
    assert!((48..124).contains(&delivered), "stopped after {delivered} instants");
    assert_eq!(journal.calls.last().map(String::as_str), Some("finish failed"), "{:?}", journal.calls);
    assert!(log.finish().is_err(), "a failed log has no file to hand back");
    assert!(file.bytes().len() <= 200_000);
}

/// Writes down every ensemble hook call; fails on the instant `fail_at` if set.
#[derive(Default)]
struct EnsembleJournal {
    calls: Vec<String>,
    fail_at: Option<usize>,
}

impl Observer<Ensemble> for EnsembleJournal {
    fn start(&mut self, members: &[i64]) -> Result<(), ObserverError> {
        self.calls.push(format!("start {members:?}"));
        Ok(())
    }

    fn record(&mut self, instant: &EnsembleInstant<'_>) -> Result<(), ObserverError> {
        if self.fail_at == Some(self.calls.len() - 1) {
            return Err("disk full".into());
        }
        let held = instant.members.iter().filter(|(_, v)| v.is_some()).count();
        assert_eq!(held, instant.spread.held, "the members' values are the spread's");
        self.calls.push(format!("record {} held {held}", instant.spread.time.format("%H")));
        Ok(())
    }

    fn finish(&mut self, summary: Option<&EnsembleReplay>) -> Result<(), ObserverError> {
        self.calls.push(summary.map_or("finish failed".into(), |e| format!("finish {}", e.spread.len())));
        Ok(())
    }
}

#[test]
fn ensemble_hooks_run_after_the_members_in_time_order_and_finish_after_a_failure() {
    // Two members: the first day, and the same day 40 % windier (members share valid times).
    let calm = first_day();
    let windy = WindSeries::new(
        calm.instants().iter().map(|i| WindInstant { time: i.time, profile: i.profile.scaled(1.4) }).collect(),
    )
    .unwrap();
    let members = [(0, calm), (5, windy)];
    let run = |observer: &mut EnsembleJournal| {
        replay_ensemble(&mission(), &members, &ReplaySettings::default(), observer, &AtomicBool::new(false))
    };
    let mut journal = EnsembleJournal::default();
    let ensemble = run(&mut journal).unwrap();
    let held: Vec<usize> = ensemble.spread.iter().map(|s| s.held).collect();
    let expected: Vec<String> = std::iter::once("start [0, 5]".to_string())
        .chain(["00", "06", "12", "18"].iter().zip(&held).map(|(h, n)| format!("record {h} held {n}")))
        .chain(["finish 4".to_string()])
        .collect();
    assert_eq!(journal.calls, expected);
    let mut failing = EnsembleJournal { fail_at: Some(2), ..EnsembleJournal::default() };
    let error = run(&mut failing).unwrap_err();
    assert_eq!(error.to_string(), "after 2 instants of the spread");
    assert_eq!(std::error::Error::source(&error).unwrap().to_string(), "disk full");
    assert_eq!(failing.calls, [&expected[..3], &["finish failed".to_string()]].concat());
}
