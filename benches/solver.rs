//! Speed of the core: one T1 flight solve at the envelope maximum, and one T1 design.

use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;
use std::path::Path;
use stratotether::design::method::design_system;
use stratotether::io::envelope_csv::read_envelope_path;
use stratotether::physics::environment::Environment;
use stratotether::physics::equilibrium::{solve_equilibrium, SolverSettings};
use stratotether::scenario::load::Scenario;

fn bench_solver(c: &mut Criterion) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let envelope = read_envelope_path(&root.join("scenarios/wind/siziwangqi-2019-07-envelope.csv")).unwrap().envelope;
    let flight = Scenario::load(&root.join("scenarios/t1.toml")).unwrap();
    let design = Scenario::load(&root.join("scenarios/t1-design.toml")).unwrap();
    let system = flight.flight.as_ref().unwrap().system;
    let spec = design.design.unwrap();
    let environment = Environment::standard(envelope.max_profile());
    let settings = SolverSettings::default();

    c.bench_function("t1_flight_solve_max_wind", |b| {
        b.iter(|| solve_equilibrium(black_box(&system), &environment, 30_000.0, 1440.0, &settings).unwrap())
    });
    let quiet = SolverSettings { record_profile: false, ..settings };
    c.bench_function("t1_flight_solve_max_wind_no_profile", |b| {
        b.iter(|| solve_equilibrium(black_box(&system), &environment, 30_000.0, 1440.0, &quiet).unwrap())
    });
    c.bench_function("t1_design", |b| b.iter(|| design_system(black_box(&spec), &environment, &settings).unwrap()));
}

criterion_group!(benches, bench_solver);
criterion_main!(benches);
