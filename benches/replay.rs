//! Speed of the main job: the T1 replay of the bundled month with MCAP output (in memory), and
//! of a synthetic year of hourly profiles, from memory and streamed from its CSV text as the
//! `replay` command reads a long file; the month again with zero-pressure balloons
//! (venting).

use chrono::{TimeDelta, TimeZone, Utc};
use criterion::{criterion_group, criterion_main, Criterion};
use std::io::Cursor;
use std::path::Path;
use std::sync::atomic::AtomicBool;
use stratotether::io::envelope_csv::read_envelope_path;
use stratotether::io::wind_csv::{read_wind_csv_path, write_wind_csv, WindCsvReader};
use stratotether::log::replay::{McapInfo, McapLog};
use stratotether::mission::flight::Mission;
use stratotether::mission::replay::{replay, replay_stream, ReplaySettings};
use stratotether::scenario::load::Scenario;
use stratotether::weather::series::WindSeries;
use stratotether::weather::synth::{synthesize, SynthSettings};

fn run(mission: &Mission, series: &WindSeries, info: &McapInfo) -> usize {
    let mut log = McapLog::new(Cursor::new(Vec::new()), info.clone()).unwrap();
    let summary = replay(mission, series, &ReplaySettings::default(), &mut log, &AtomicBool::new(false)).unwrap();
    log.finish().unwrap().into_inner().len() + summary.delivered
}

/// The replay of `csv` read one profile at a time (one batch held), as the command streams a file.
fn run_streamed(mission: &Mission, csv: &[u8], count: usize, info: &McapInfo) -> usize {
    let mut log = McapLog::new(Cursor::new(Vec::new()), info.clone()).unwrap();
    let mut instants = WindCsvReader::new(csv, "year.csv").unwrap().map(|i| i.map_err(|e| e.into()));

    let stop = AtomicBool::new(false);
    let summary = replay_stream(mission, &mut instants, count, &ReplaySettings::default(), &mut log, &stop).unwrap();
    log.finish().unwrap().into_inner().len() + summary.delivered
}

fn bench_replay(c: &mut Criterion) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let scenario = Scenario::load(&root.join("scenarios/t1.toml")).unwrap();
    let flight = scenario.flight.clone().unwrap();
    let mission = scenario.mission().unwrap();
    let info = McapInfo {
        provenance: stratotether::output::Provenance {
            scenario_name: scenario.name.clone(),
            scenario_path: "scenarios/t1.toml".into(),
            scenario_toml: String::new(),
            wind_path: String::new(),
            wind_sha256: String::new(),
            notices: vec![],
        },
        system: flight.system,
        ground_altitude_m: scenario.site.ground_altitude_m,
        design_safety_factor: flight.design_safety_factor,
        events: scenario.events,
    };
    let month = read_wind_csv_path(&root.join("scenarios/wind/siziwangqi-2019-07-synthetic.csv")).unwrap().0;
    let envelope = read_envelope_path(&root.join("scenarios/wind/siziwangqi-2019-07-envelope.csv")).unwrap().envelope;
    let start = Utc.with_ymd_and_hms(2019, 1, 1, 0, 0, 0).unwrap();
    let year = synthesize(&envelope, &SynthSettings::new(start, 8_760, TimeDelta::hours(1), 1)).unwrap();
    let mut year_csv = Vec::new();
    write_wind_csv(&mut year_csv, &year, &[]).unwrap();

    // The same month with zero-pressure balloons: every new highest altitude vents, and the batch
    // after a venting instant is solved again (the gas state's cost).
    let zero_pressure = Scenario::load(&root.join("scenarios/t1-zero-pressure.toml")).unwrap().mission().unwrap();

    let mut group = c.benchmark_group("replay");
    group.sample_size(10);
    group.bench_function("t1_month_124_with_mcap", |b| b.iter(|| run(&mission, &month, &info)));
    group.bench_function("t1_zero_pressure_month_124_with_mcap", |b| b.iter(|| run(&zero_pressure, &month, &info)));
    group.bench_function("t1_year_8760_hourly_with_mcap", |b| b.iter(|| run(&mission, &year, &info)));
    group.bench_function("t1_year_8760_hourly_streamed_from_csv_with_mcap", |b| {
        b.iter(|| run_streamed(&mission, &year_csv, year.len(), &info))
    });
    group.finish();
}

criterion_group!(benches, bench_replay);
criterion_main!(benches);
