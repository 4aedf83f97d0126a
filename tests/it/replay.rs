//! The mission replay: the bundled T1 month, leakage, a failed instant, determinism across
//! thread counts, the MCAP file read back, the CLI contract, and an interrupted run.

use crate::cli::{json, scratch, stderr, stratotether, succeeded_json};
use crate::common::{envelope, scenario};
use chrono::{TimeDelta, TimeZone, Utc};
use foxglove::messages::SceneUpdate;
use foxglove::Decode;
use serde_json::Value;
use std::collections::BTreeMap;
use std::io::Cursor;
use std::path::Path;
use std::sync::atomic::AtomicBool;
use stratotether::io::wind_csv::read_wind_csv_path;
use stratotether::log::replay::{McapInfo, McapLog};
use stratotether::mission::flight::Mission;
use stratotether::mission::replay::{replay, InstantRecord, Replay, ReplayInstant, ReplaySettings, ReplaySummary};
use stratotether::observe::{Observer, ObserverError, ObserverMode, Observers};
use stratotether::weather::series::{WindInstant, WindSeries};

fn t1_mission() -> (Mission, Option<f64>) {
    let s = scenario("t1");
    (s.mission().unwrap(), s.flight.unwrap().design_safety_factor)
}

fn month() -> WindSeries {
    read_wind_csv_path(&Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/wind/siziwangqi-2019-07-synthetic.csv"))
        .unwrap()
        .0
}

struct Keep(Vec<InstantRecord>);

impl Observer<Replay> for Keep {
    fn record(&mut self, ReplayInstant { record, .. }: &ReplayInstant<'_>) -> Result<(), ObserverError> {
        self.0.push(record.clone());
        Ok(())
    }
}

fn run(
    mission: &Mission,
    series: &WindSeries,
    settings: &ReplaySettings,
) -> (ReplaySummary, Vec<InstantRecord>, Vec<u8>) {
    run_logging_profiles_every(mission, series, settings, 1)
}

fn run_logging_profiles_every(
    mission: &Mission,
    series: &WindSeries,
    settings: &ReplaySettings,
    profile_every: usize,
) -> (ReplaySummary, Vec<InstantRecord>, Vec<u8>) {
    let (_, design) = t1_mission();
    let info = McapInfo {
        provenance: stratotether::output::Provenance {
            scenario_name: "T1".into(),
            scenario_path: "scenarios/t1.toml".into(),
            scenario_toml: "name = \"T1\"".into(),
            wind_path: "month.csv".into(),
            wind_sha256: "00".into(),
            notices: vec![],
        },
        system: mission.system,
        ground_altitude_m: mission.ground_altitude_m,
        design_safety_factor: design,
        events: stratotether::mission::events::EventThresholds { ksf_warning: design, ..Default::default() },
    };
    let mut log = McapLog::new(Cursor::new(Vec::new()), info).unwrap();
    // Thinned, the profile channels are their own observer in the driver's every-N mode.
    let mut profiles = (profile_every > 1).then(|| log.profile_log());
    let mut keep = Keep(Vec::new());
    let summary = {
        let mut observers = Observers::new();
        if let Some(profiles) = profiles.as_mut() {
            observers.push_with(profiles, ObserverMode::Every(profile_every));
        }
        observers.push(&mut log).push(&mut keep);
        replay(mission, series, settings, &mut observers, &AtomicBool::new(false)).unwrap()
    };
    (summary, keep.0, log.finish().unwrap().into_inner())
}

#[test]
fn t1_holds_the_bundled_month() {
    let (mission, _) = t1_mission();
    let (summary, records, _) = run(&mission, &month(), &ReplaySettings::default());
    assert_eq!(summary.delivered, 124);
    assert!(summary.failed.is_empty(), "failed: {:?}", summary.failed);
    assert!(summary.ksf.min >= 3.0, "K_SF down to {}", summary.ksf.min);
    assert!(
        summary.middle_altitude_m.min >= 19_000.0 && summary.middle_altitude_m.max <= 21_000.0,
        "{:?}",
        summary.middle_altitude_m
    );
    // Records come in time order with their index, and the winch pay-out adds up.
    for (k, r) in records.iter().enumerate() {
        assert_eq!(r.index, k);
    }
    let lengths: Vec<f64> = records.iter().map(|r| r.solution().unwrap().tether_length_m).collect();
    let paid: f64 = records.iter().filter_map(|r| r.payout_m).sum();
    assert!((lengths[0] + paid - lengths[123]).abs() < 1e-6);
    assert!((records[1].payout_rate_m_per_h.unwrap() - records[1].payout_m.unwrap() / 6.0).abs() < 1e-9);
}

#[test]
fn leakage_lowers_lift_monotonically_and_no_leak_removes_it() {
    let (mission, _) = t1_mission();
    let (summary, records, _) = run(&mission, &month(), &ReplaySettings::default());
    for pair in records.windows(2) {
        assert!(pair[1].top_helium_kg < pair[0].top_helium_kg);
        assert!(pair[1].top_net_lift_n < pair[0].top_net_lift_n, "net lift must fall as helium leaks");
    }
    let days = 30.75;
    assert!(
        (summary.helium_lost_kg.0 - 0.459 * days).abs() < 1e-9
            && (summary.helium_lost_kg.1 - 0.046 * days).abs() < 1e-9
    );
    let (tight, tight_records, _) =
        run(&mission, &month(), &ReplaySettings { leakage: false, ..ReplaySettings::default() });
    assert_eq!(tight.helium_lost_kg, (0.0, 0.0));
    assert!(tight_records.iter().all(|r| r.top_net_lift_n == tight_records[0].top_net_lift_n));
    // With leakage the tension at the end of the month is lower than without.
    let last = |r: &[InstantRecord]| r.last().unwrap().solution().unwrap().max_tension_n;
    assert!(last(&records) < last(&tight_records));
}

#[test]
fn a_failed_instant_is_logged_and_the_replay_goes_on() {
    let (mission, _) = t1_mission();
    let e = envelope();
    let t0 = Utc.with_ymd_and_hms(2019, 7, 1, 0, 0, 0).unwrap();
    let instants = [0.6, 1.6, 0.6]
        .iter()
        .enumerate()
        .map(|(k, &scale)| WindInstant { time: t0 + TimeDelta::hours(6 * k as i64), profile: e.profile(scale) })
        .collect();
    let series = WindSeries::new(instants).unwrap();
    let (summary, records, bytes) = run(&mission, &series, &ReplaySettings::default());
    assert_eq!(summary.delivered, 3);
    assert_eq!(summary.failed.len(), 1);
    assert!(records[0].solution().is_some() && records[2].solution().is_some());
    let failure = records[1].failure().expect("160 % of the maximum wind cannot be held");
    assert_eq!(failure.reason.code(), "tether_horizontal");
    assert_eq!(records[2].payout_m, None, "no pay-out across a failed instant");
    let messages = read_messages(&bytes);
    // One error where it starts failing, one note where it holds again (an event marks a change).
    let events: Vec<foxglove::messages::Log> = messages
        .iter()
        .filter(|m| m.0 == "/events")
        .map(|m| <foxglove::messages::Log as foxglove::Decode>::decode(&m.3[..]).unwrap())
        .collect();
    let texts: Vec<&str> = events.iter().map(|e| e.message.as_str()).collect();
    assert_eq!(texts.len(), 2, "{texts:?}");
    assert!(texts[0].starts_with("2019-07-01T06:00:00Z: cannot hold: "), "{texts:?}");
    assert_eq!(texts[1], "2019-07-01T12:00:00Z: holds the target altitude again, after 1 instant that could not");
    let levels: Vec<i32> = events.iter().map(|e| e.level).collect();
    use foxglove::messages::log::Level;
    assert_eq!(levels, [Level::Error as i32, Level::Info as i32]);
    let states: Vec<Value> =
        messages.iter().filter(|m| m.0 == "/mission/state").map(|m| serde_json::from_slice(&m.3).unwrap()).collect();
    assert_eq!(states[1]["status"], "failed");
    assert!(states[1]["tether_length_m"].is_null() && states[1]["failure_altitude_m"].as_f64().is_some());
    let scene = SceneUpdate::decode(&messages.iter().filter(|m| m.0 == "/tether/scene").nth(1).unwrap().3[..]).unwrap();
    assert!(scene.entities.iter().any(|e| e.id == "status") && scene.deletions.iter().any(|d| d.id == "tether"));
}

#[test]
fn records_and_mcap_bytes_are_identical_across_thread_counts() {
    let (mission, _) = t1_mission();
    let series = month();
    let in_pool = |threads| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| run(&mission, &series, &ReplaySettings { batch_size: 16, ..ReplaySettings::default() }))
    };
    let (_, one_records, one_bytes) = in_pool(1);
    let (_, two_records, two_bytes) = in_pool(2);
    assert_eq!(one_records, two_records);
    assert_eq!(one_bytes, two_bytes);
}

#[test]
fn a_streamed_series_replays_to_the_same_records_batch_by_batch() {
    let (mission, _) = t1_mission();
    let settings = ReplaySettings { batch_size: 16, ..ReplaySettings::default() };
    let (summary, records, _) = run(&mission, &month(), &settings);
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/wind/siziwangqi-2019-07-synthetic.csv");
    let file = std::io::BufReader::new(std::fs::File::open(&path).unwrap());
    let reader = stratotether::io::wind_csv::WindCsvReader::new(file, "month.csv").unwrap();
    // Profiles read from the file so far: never more than one batch ahead of the records.
    let read = std::cell::Cell::new(0usize);
    let mut stream = reader.map(|i| i.map_err(|e| e.into())).inspect(|_| read.set(read.get() + 1));
    struct Ahead<'a>(&'a std::cell::Cell<usize>, usize);
    impl Observer<Replay> for Ahead<'_> {
        fn record(&mut self, ReplayInstant { record, .. }: &ReplayInstant<'_>) -> Result<(), ObserverError> {
            assert!(self.0.get() <= (record.index / 16 + 1) * 16, "read {} at record {}", self.0.get(), record.index);
            self.1 += 1;
            Ok(())
        }
    }
    let mut keep = Keep(Vec::new());
    let mut ahead = Ahead(&read, 0);
    let streamed = {
        let mut observers = Observers::new();
        observers.push(&mut keep).push(&mut ahead);
        stratotether::mission::replay::replay_stream(
            &mission,
            &mut stream,
            124,
            &settings,
            &mut observers,
            &AtomicBool::new(false),
        )
        .unwrap()
    };
    assert_eq!((read.get(), ahead.1), (124, 124));
    assert_eq!(keep.0, records);
    assert_eq!(streamed, summary);
}

/// A file reader that counts the bytes read from it.
struct Counting(std::fs::File, std::sync::Arc<std::sync::atomic::AtomicUsize>);

impl std::io::Read for Counting {
    fn read(&mut self, buffer: &mut [u8]) -> std::io::Result<usize> {
        let n = self.0.read(buffer)?;
        self.1.fetch_add(n, std::sync::atomic::Ordering::SeqCst);
        Ok(n)
    }
}

#[test]
fn the_replay_commands_surveyed_csv_streams_a_batch_and_a_prefetch_ahead_and_stops_after_the_range() {
    use std::sync::atomic::{AtomicUsize, Ordering};
    use stratotether::io::wind_file::{survey_wind_file, PREFETCH_PROFILES};
    use stratotether::weather::series::{SeriesSurvey, TimeRange};
    // Eight months back to back (992 hourly-spaced profiles, 1.7 MB): long next to what the
    // bounds below allow to be read ahead.
    let month = month().into_instants();
    let instants: Vec<WindInstant> = (0..8)
        .flat_map(|copy| month.iter().map(move |i| (copy, i)))
        .enumerate()
        .map(|(k, (_, i))| WindInstant { time: month[0].time + TimeDelta::hours(k as i64), profile: i.profile.clone() })
        .collect();
    let series = WindSeries::new(instants).unwrap();
    let dir = scratch("stream");
    let path = dir.join("eight-months.csv");
    let mut text = Vec::new();
    stratotether::io::wind_csv::write_wind_csv(&mut text, &series, &["notice: eight months".into()]).unwrap();
    std::fs::write(&path, &text).unwrap();
    // Where each profile's rows end in the file (the header and comment lines before them).
    let mut ends = Vec::new();
    let (mut offset, mut last_time) = (0, "");
    for line in std::str::from_utf8(&text).unwrap().split_inclusive('\n') {
        let time = line.split(',').next().unwrap();
        if time.starts_with("20") && time != last_time && !last_time.is_empty() {
            ends.push(offset);
        }
        if time.starts_with("20") {
            last_time = time;
        }
        offset += line.len();
    }
    ends.push(offset);
    assert_eq!(ends.len(), 992);

    let (mission, _) = t1_mission();
    let settings = ReplaySettings { batch_size: 16, ..ReplaySettings::default() };
    let to = series.instants()[599].time;
    let held = series.between(None, Some(to)).unwrap();
    let (summary, records, _) = run(&mission, &held, &settings);

    let range = TimeRange { from: None, to: Some(to) };
    let mut hashed = 0;
    let options = stratotether::io::era5::Era5Options::default();
    let wind = survey_wind_file(&path, None, &options, SeriesSurvey::new(range, mission.ground_altitude_m), &mut |b| {
        hashed += b.len()
    })
    .unwrap();
    assert_eq!(hashed, text.len(), "the survey shows the whole file to the hasher");
    assert_eq!((wind.survey.profiles, wind.survey.selected), (992, 600));
    assert_eq!(wind.survey.span, Some((series.start(), to)));
    assert_eq!(wind.comments, vec!["notice: eight months".to_string()]);

    let read = std::sync::Arc::new(AtomicUsize::new(0));
    let counter = read.clone();
    let mut stream = wind.instants_with(move |p| std::fs::File::open(p).map(|f| Counting(f, counter))).unwrap();
    // At a record of batch b: the batch's profiles, the prefetch's queue, the one its thread
    // holds and the one whose first row ended the last, and the 64 KiB read buffer.
    struct Ahead<'a>(&'a AtomicUsize, &'a [usize], usize);
    impl Observer<Replay> for Ahead<'_> {
        fn record(&mut self, ReplayInstant { record, .. }: &ReplayInstant<'_>) -> Result<(), ObserverError> {
            let profiles = (record.index / 16 + 1) * 16 + PREFETCH_PROFILES + 2;
            let bound = self.1[profiles.min(self.1.len() - 1)] + (1 << 16);
            let read = self.0.load(Ordering::SeqCst);
            assert!(read <= bound, "read {read} bytes at record {}, bound {bound}", record.index);
            if record.index == 0 {
                self.2 = read;
            }
            Ok(())
        }
    }
    let mut keep = Keep(Vec::new());
    let mut ahead = Ahead(&read, &ends, 0);
    let streamed = {
        let mut observers = Observers::new();
        observers.push(&mut keep).push(&mut ahead);
        stratotether::mission::replay::replay_stream(
            &mission,
            &mut *stream,
            600,
            &settings,
            &mut observers,
            &AtomicBool::new(false),
        )
        .unwrap()
    };
    assert_eq!(keep.0, records);
    assert_eq!(streamed, summary);
    assert!(ahead.2 < text.len() / 4, "at record 0 already {} of {} bytes read", ahead.2, text.len());
    drop(stream);
    let after = read.load(Ordering::SeqCst);
    assert!(
        after <= ends[599 + PREFETCH_PROFILES + 2] + (1 << 16),
        "read {after} bytes for a range that ends at {}",
        ends[599]
    );
    assert!(after < text.len(), "the profiles after the range are not read");
}

#[test]
fn profile_every_n_keeps_every_state_and_every_nth_profile_unchanged() {
    let (mission, _) = t1_mission();
    let series = month();
    let settings = ReplaySettings { batch_size: 16, ..ReplaySettings::default() };
    let (_, records, all) = run(&mission, &series, &settings);
    let (_, _, fifth) = run_logging_profiles_every(&mission, &series, &settings, 5);
    let (all, fifth) = (read_messages(&all), read_messages(&fifth));
    let failed: Vec<u32> = records.iter().filter(|r| r.failure().is_some()).map(|r| r.index as u32).collect();
    let on = |messages: &[Message], topic: &str| -> Vec<(u32, Vec<u8>)> {
        messages.iter().filter(|m| m.0 == topic).map(|m| (m.4, m.3.clone())).collect()
    };
    for topic in ["/mission/state", "/tf", "/events"] {
        assert_eq!(on(&fifth, topic), on(&all, topic), "{topic}: every instant, unchanged");
    }
    assert_eq!(on(&all, "/mission/state").len(), 124);
    for topic in ["/tether/scene", "/tether/profile", "/wind/profile"] {
        let kept: Vec<(u32, Vec<u8>)> =
            on(&all, topic).into_iter().filter(|(k, _)| k % 5 == 0 || failed.contains(k)).collect();
        assert_eq!(kept.len(), 25 + failed.iter().filter(|k| *k % 5 != 0).count(), "{topic}");
        assert_eq!(on(&fifth, topic), kept, "{topic}: instants 0, 5, 10, … and the failed ones, unchanged");
    }
    assert!(fifth.len() < all.len());
}

/// (topic, schema name, log time, data, sequence, schema encoding, message encoding).
pub type Message = (String, String, u64, Vec<u8>, u32, String, String);

pub fn read_messages(bytes: &[u8]) -> Vec<Message> {
    mcap::MessageStream::new(bytes)
        .unwrap()
        .map(|m| {
            let m = m.unwrap();
            let schema = m.channel.schema.as_ref().unwrap();
            (
                m.channel.topic.clone(),
                schema.name.clone(),
                m.log_time,
                m.data.to_vec(),
                m.sequence,
                schema.encoding.clone(),
                m.channel.message_encoding.clone(),
            )
        })
        .collect()
}

/// Checks `value` against the subset of JSON Schema the schemas use: object properties,
/// `required`, `type` (one or several), array `items`, `$ref` into `$defs`.
fn validate(value: &Value, schema: &Value, root: &Value) -> Result<(), String> {
    if let Some(reference) = schema.get("$ref").and_then(Value::as_str) {
        let name = reference.trim_start_matches("#/$defs/");
        return validate(value, &root["$defs"][name], root);
    }
    if let Some(types) = schema.get("type") {
        let allowed: Vec<&str> = match types {
            Value::String(t) => vec![t.as_str()],
            Value::Array(ts) => ts.iter().filter_map(Value::as_str).collect(),
            _ => vec![],
        };
        let actual = match value {
            Value::Null => "null",
            Value::Bool(_) => "boolean",
            Value::Number(n) if n.is_u64() || n.is_i64() => "integer",
            Value::Number(_) => "number",
            Value::String(_) => "string",
            Value::Array(_) => "array",
            Value::Object(_) => "object",
        };
        let integer_as_number = actual == "integer" && allowed.contains(&"number");
        if !(allowed.contains(&actual) || integer_as_number) {
            return Err(format!("{value} is {actual}, schema allows {allowed:?}"));
        }
    }
    if let (Some(props), Value::Object(map)) = (schema.get("properties").and_then(Value::as_object), value) {
        for key in schema.get("required").and_then(Value::as_array).into_iter().flatten().filter_map(Value::as_str) {
            if !map.contains_key(key) {
                return Err(format!("missing required `{key}`"));
            }
        }
        for (key, v) in map {
            let property = props.get(key).ok_or_else(|| format!("`{key}` is not in the schema"))?;
            validate(v, property, root).map_err(|e| format!("{key}: {e}"))?;
        }
    }
    if let (Some(items), Value::Array(values)) = (schema.get("items"), value) {
        for v in values {
            validate(v, items, root)?;
        }
    }
    Ok(())
}

#[test]
fn the_mcap_file_reads_back_as_foxglove_expects() {
    let (mission, _) = t1_mission();
    let series = month();
    let (_, _, bytes) = run(&mission, &series, &ReplaySettings::default());
    let summary = mcap::Summary::read(&bytes).unwrap().expect("a summary section");
    assert!(!summary.chunk_indexes.is_empty(), "chunk indexes for seeking");
    assert!(summary.chunk_indexes.iter().all(|c| c.compression == "zstd"));
    assert_eq!(summary.metadata_indexes.len(), 1);
    let expected: BTreeMap<&str, (&str, &str, &str)> = [
        ("/mission/state", ("stratotether.MissionState", "jsonschema", "json")),
        ("/tether/profile", ("stratotether.TetherProfile", "jsonschema", "json")),
        ("/wind/profile", ("stratotether.WindProfile", "jsonschema", "json")),
        ("/tether/scene", ("foxglove.SceneUpdate", "protobuf", "protobuf")),
        ("/tf", ("foxglove.FrameTransforms", "protobuf", "protobuf")),
        ("/events", ("foxglove.Log", "protobuf", "protobuf")),
        ("/events/list", ("stratotether.EventList", "jsonschema", "json")),
    ]
    .into_iter()
    .collect();
    let channels: BTreeMap<String, (String, String, String)> = summary
        .channels
        .values()
        .map(|c| {
            let s = c.schema.as_ref().unwrap();
            (c.topic.clone(), (s.name.clone(), s.encoding.clone(), c.message_encoding.clone()))
        })
        .collect();
    assert_eq!(channels.len(), expected.len());
    for (topic, (name, encoding, message_encoding)) in &expected {
        assert_eq!(channels[*topic], (name.to_string(), encoding.to_string(), message_encoding.to_string()), "{topic}");
    }

    let messages = read_messages(&bytes);
    let times: Vec<u64> = series.instants().iter().map(|i| i.time.timestamp_nanos_opt().unwrap() as u64).collect();
    for topic in ["/mission/state", "/tether/scene", "/tf", "/tether/profile", "/wind/profile"] {
        let on_topic: Vec<&Message> = messages.iter().filter(|m| m.0 == topic).collect();
        assert_eq!(on_topic.len(), 124, "{topic}: one message per instant");
        let logged: Vec<u64> = on_topic.iter().map(|m| m.2).collect();
        assert_eq!(logged, times, "{topic}: log time = valid time");
        assert!(logged.windows(2).all(|w| w[1] > w[0]), "{topic}: strictly increasing");
        assert!(on_topic.iter().enumerate().all(|(k, m)| m.4 == k as u32), "{topic}: sequence = instant index");
    }
    for topic in ["/mission/state", "/tether/profile", "/wind/profile", "/events/list"] {
        let schema_data = &summary.channels.values().find(|c| c.topic == topic).unwrap().schema.as_ref().unwrap().data;
        let schema: Value = serde_json::from_slice(schema_data).unwrap();
        for m in messages.iter().filter(|m| m.0 == topic) {
            let value: Value = serde_json::from_slice(&m.3).unwrap_or_else(|e| panic!("{topic}: not JSON: {e}"));
            validate(&value, &schema, &schema).unwrap_or_else(|e| panic!("{topic}: {e}"));
        }
    }
    let first_state: Value =
        serde_json::from_slice(&messages.iter().find(|m| m.0 == "/mission/state").unwrap().3).unwrap();
    for key in ["max_tension_kgf", "ksf", "theta_ground_deg", "tether_length_m", "middle_altitude_m", "top_helium_kg"] {
        assert!(first_state[key].as_f64().is_some(), "{key}");
    }

    // The scene: the tether starts at the top balloon and ends on the winch; balloons are sized.
    let scene = SceneUpdate::decode(&messages.iter().find(|m| m.0 == "/tether/scene").unwrap().3[..]).unwrap();
    let tether = scene.entities.iter().find(|e| e.id == "tether").unwrap();
    assert_eq!(tether.frame_id, "site");
    let points = &tether.lines[0].points;
    assert_eq!(tether.lines[0].colors.len(), points.len());
    let last = points.last().unwrap();
    assert!(last.x.abs() < 1e-6 && last.y.abs() < 1e-6 && last.z.abs() < 1e-6);
    assert!((points[0].z - (30_000.0 - 1440.0)).abs() < 1e-6);
    let top = scene.entities.iter().find(|e| e.id == "top_balloon").unwrap();
    assert!((top.spheres[0].size.unwrap().x - 108.5).abs() < 0.1);
    let stamp = tether.timestamp.unwrap();
    assert_eq!(stamp, foxglove::messages::Timestamp::new(times[0].div_euclid(1_000_000_000) as u32, 0));
}

#[test]
fn replay_command_json_contract_and_csv() {
    let dir = scratch("replay");
    let mcap = dir.join("t1.mcap");
    let csv = dir.join("t1.csv");
    let out = stratotether(&[
        "replay",
        "scenarios/t1.toml",
        "-o",
        mcap.to_str().unwrap(),
        "--csv",
        csv.to_str().unwrap(),
        "--format",
        "json",
    ]);
    let v = succeeded_json(&out);
    let s = &v["summary"];
    assert_eq!(s["instants"], 124);
    assert_eq!(s["failed"], 0);
    for key in ["max_tension_kgf", "ksf", "theta_ground_deg", "tether_length_m", "middle_altitude_m"] {
        let (lo, hi) = (s[key]["min"].as_f64().unwrap(), s[key]["max"].as_f64().unwrap());
        assert!(lo <= hi, "{key}");
    }
    assert_eq!(v["instants"].as_array().unwrap().len(), 124);
    assert_eq!(s["wind_sha256"].as_str().unwrap().len(), 64);
    let rows = std::fs::read_to_string(&csv).unwrap();
    assert_eq!(rows.lines().count(), 125);
    assert!(rows.starts_with("time,index,status,"));
    let bytes = std::fs::read(&mcap).unwrap();
    assert_eq!(read_messages(&bytes).iter().filter(|m| m.0 == "/mission/state").count(), 124);

    // --from/--to and --no-leak.
    let v = json(&stratotether(&[
        "replay",
        "scenarios/t1.toml",
        "-o",
        mcap.to_str().unwrap(),
        "--from",
        "2019-07-10T00:00Z",
        "--to",
        "2019-07-11T00:00Z",
        "--no-leak",
        "--format",
        "json",
    ]));
    assert_eq!(v["summary"]["instants"], 5);
    assert_eq!(v["summary"]["top_helium_lost_kg"], 0.0);
    // Bad input: a scenario without a flight system, a missing wind file, a range with nothing.
    let out = stratotether(&["replay", "scenarios/t1-design.toml"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr(&out).contains("this command needs a flight system"), "{}", stderr(&out));
    let out = stratotether(&["replay", "scenarios/t1.toml", "--wind", "no-such.csv", "-o", mcap.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr(&out).contains("no-such.csv: cannot read"));
    let out = stratotether(&["replay", "scenarios/t1.toml", "--from", "2020-01-01", "-o", mcap.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr(&out).contains("no profile between"), "{}", stderr(&out));
}
