//! Speed of the studies: every sweep behind Figs. 13 and 15–28 at the default (paper-like)
//! resolution, and the Table 4 measurement.

use criterion::{criterion_group, criterion_main, Criterion};
use std::path::Path;
use stratotether::design::sweep::{sweep, Stage, SweepBase, SweepParameter, WindDirection};
use stratotether::design::table4::table4;
use stratotether::io::envelope_csv::read_envelope_path;
use stratotether::physics::tether::Tether;
use stratotether::scenario::load::Scenario;

fn bench_studies(c: &mut Criterion) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let scenario = Scenario::load(&root.join("scenarios/t1.toml")).unwrap();
    let envelope = read_envelope_path(&root.join("scenarios/wind/siziwangqi-2019-07-envelope.csv")).unwrap().envelope;
    let base = SweepBase {
        design: scenario.design,
        ground_altitude_m: scenario.site.ground_altitude_m,
        flight: scenario.flight.as_ref().map(|f| (f.system, f.target_altitude_m)),
        envelope: &envelope,
        direction: WindDirection::Actual,
        density: scenario.density,
        solver: scenario.solver,
        max_ksf_ground_angle_deg: 10.0,
    };
    let all = || {
        use SweepParameter::*;
        let mut points = 0;
        // Figs. 15–16: K_SF × diameter grid, and max K_SF per diameter.
        for d in [6.0, 8.0, 10.0, 12.0, 15.0] {
            let mut spec = base.design.unwrap();
            spec.tether = Tether::from_catalogue(d, 1.17).unwrap();
            let grid = SweepBase { design: Some(spec), ..base };
            points += sweep(&grid, SafetyFactor, Stage::Design, &SafetyFactor.default_values(), &|| {}).unwrap().len();
        }
        for p in [Diameter, TetherDrag, BalloonDrag, BalloonLift] {
            points += sweep(&base, p, Stage::Design, &p.default_values(), &|| {}).unwrap().len();
        }
        // Fig. 13: both directions (each point gives the tandem and the single max K_SF).
        for direction in [WindDirection::Actual, WindDirection::Constant(270.0)] {
            let b = SweepBase { direction, ..base };
            points += sweep(&b, Altitude, Stage::Design, &Altitude.default_values(), &|| {}).unwrap().len();
        }
        for p in [TetherDrag, BalloonDrag, BalloonLift] {
            points += sweep(&base, p, Stage::Flight, &p.default_values(), &|| {}).unwrap().len();
        }
        points
    };
    let mut group = c.benchmark_group("studies");
    group.sample_size(10);
    group.bench_function("all_sweeps_figs_13_15_to_28", |b| b.iter(all));
    group.bench_function("table4", |b| b.iter(|| table4(&base, &|| {}).unwrap().len()));
    group.finish();
}

criterion_group!(benches, bench_studies);
criterion_main!(benches);
