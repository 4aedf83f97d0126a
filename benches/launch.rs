//! Speed of launch screening: the lift-off of every profile of the bundled month at Δh = 100 m
//! (the library's default; 124 × 305 ≈ 37,800 static solves: 286 coarse steps and about 19 to
//! locate the peak and the join) and at the CLI's default 500 m (124 × 77 ≈ 9,500 solves).

use criterion::{criterion_group, criterion_main, Criterion};
use std::path::Path;
use stratotether::io::wind_csv::read_wind_csv_path;
use stratotether::launch::liftoff::LiftoffSettings;
use stratotether::launch::screen::{screen_launches, Thresholds};
use stratotether::mission::flight::Mission;
use stratotether::physics::environment::DensitySource;
use stratotether::scenario::load::Scenario;

fn bench_launch(c: &mut Criterion) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let scenario = Scenario::load(&root.join("scenarios/t1.toml")).unwrap();
    let flight = scenario.flight.clone().unwrap();
    // Fresh balloons at launch: no leakage.
    let mission = Mission { top_leak_kg_per_day: 0.0, middle_leak_kg_per_day: 0.0, ..scenario.mission().unwrap() };
    let month = read_wind_csv_path(&root.join("scenarios/wind/siziwangqi-2019-07-synthetic.csv")).unwrap().0;
    let thresholds = Thresholds {
        allowable_tension_n: flight.system.tether.breaking_force_n / 3.1,
        safe_factor: 1.0,
        marginal_factor: 1.2,
    };
    let settings = LiftoffSettings::default();
    let mut group = c.benchmark_group("launch");
    group.sample_size(10);
    group.bench_function("screen_month_124_step_100m", |b| {
        b.iter(|| screen_launches(&mission, &month, DensitySource::Standard, &settings, &thresholds, &|| {}).unwrap())
    });
    let default_cli = LiftoffSettings { step_m: 500.0, ..settings };
    group.bench_function("screen_month_124_step_500m", |b| {
        b.iter(|| {
            screen_launches(&mission, &month, DensitySource::Standard, &default_cli, &thresholds, &|| {}).unwrap()
        })
    });
    let quarter = month.between(None, Some(month.instants()[30].time)).unwrap();
    group.bench_function("screen_31_profiles_step_100m", |b| {
        b.iter(|| screen_launches(&mission, &quarter, DensitySource::Standard, &settings, &thresholds, &|| {}).unwrap())
    });
    group.finish();
}

criterion_group!(benches, bench_launch);
criterion_main!(benches);
