//! Speed of the dynamics: one T1 lift-off through the jet of 3 July 12:00 of the bundled month
//! with the default (implicit) step and with the explicit one kept for cross-checks, a `simulate`
//! run of T1 (600 s on 100 segments, both schemes), and the dynamic launch screen of the month's
//! first eight profiles (the whole month, 124 profiles, is timed with `/usr/bin/time` in
//! docs/guide/dynamics.md: too long for criterion's samples). The lift-off and the screen keep
//! their names from before the implicit step, so that a build before it is measured on the same
//! cases (`tools/time-dynamics-rounds.sh`).

use criterion::{criterion_group, criterion_main, Criterion};
use std::path::Path;
use stratotether::dynamics::field::SteadyWind;
use stratotether::dynamics::integrator::IntegrationSettings;
use stratotether::dynamics::liftoff::{dynamic_lift_off, DynamicLiftoffSettings};
use stratotether::dynamics::run::{elastic_static, run_from_static, RunSettings};
use stratotether::dynamics::winch::Winch;
use stratotether::io::wind_csv::read_wind_csv_path;
use stratotether::launch::screen::{screen_launches_with, ScreenSettings, Thresholds};
use stratotether::mission::flight::Mission;
use stratotether::physics::environment::{DensitySource, Environment};
use stratotether::physics::equilibrium::SolveOutcome;
use stratotether::scenario::load::Scenario;

fn bench_dynamics(c: &mut Criterion) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let scenario = Scenario::load(&root.join("scenarios/t1.toml")).unwrap();
    // Fresh balloons at launch: no leakage.
    let mission = Mission { top_leak_kg_per_day: 0.0, middle_leak_kg_per_day: 0.0, ..scenario.mission().unwrap() };
    let month = read_wind_csv_path(&root.join("scenarios/wind/siziwangqi-2019-07-synthetic.csv")).unwrap().0;
    let jet = month.instants().iter().find(|i| i.time.to_rfc3339() == "2019-07-03T12:00:00+00:00").unwrap();
    let environment = Environment::standard(&jet.profile);
    let settings = DynamicLiftoffSettings::default();
    let explicit = DynamicLiftoffSettings { integration: IntegrationSettings::explicit(), ..settings };
    let (ground_m, target_m) = (mission.ground_altitude_m, mission.target_altitude_m);
    let mut group = c.benchmark_group("dynamics");
    group.sample_size(10);
    group.bench_function("t1_liftoff_2019_07_03T12_segments_1000m", |b| {
        b.iter(|| dynamic_lift_off(&mission.system, ground_m, target_m, &environment, &settings).unwrap())
    });
    group.bench_function("t1_liftoff_2019_07_03T12_explicit", |b| {
        b.iter(|| dynamic_lift_off(&mission.system, ground_m, target_m, &environment, &explicit).unwrap())
    });
    let start = match elastic_static(&mission.system, &environment, target_m, ground_m, &scenario.solver).unwrap() {
        SolveOutcome::Held(s) => s,
        SolveOutcome::CannotHold(f) => panic!("{f}"),
    };
    let wind = SteadyWind { environment: &environment };
    for (name, integration) in [
        ("t1_simulate_600s_100_segments", IntegrationSettings::default()),
        ("t1_simulate_600s_100_segments_explicit", IntegrationSettings::explicit()),
    ] {
        let run = RunSettings {
            segments: 100,
            integration,
            winch: Winch::default(),
            payout_m: 0.0,
            duration_s: 600.0,
            every_s: 1.0,
        };
        group.bench_function(name, |b| {
            b.iter(|| run_from_static(&mission.system, &start, &wind, &run, |_| {}).unwrap())
        });
    }
    let thresholds = Thresholds {
        allowable_tension_n: mission.system.tether.breaking_force_n / 3.1,
        safe_factor: 1.0,
        marginal_factor: 1.2,
    };
    let first = month.between(None, Some(month.instants()[7].time)).unwrap();
    let screen = ScreenSettings { dynamic: Some(settings), ..ScreenSettings::default() };
    group.bench_function("dynamic_screen_8_profiles", |b| {
        b.iter(|| {
            screen_launches_with(&mission, &first, DensitySource::Standard, &screen, &thresholds, &|| {}).unwrap()
        })
    });
    group.finish();
}

criterion_group!(benches, bench_dynamics);
criterion_main!(benches);
