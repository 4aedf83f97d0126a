//! Criterion benchmarks of the climatology: the engine on profiles in memory (a launch screen
//! and a hold check per profile), the aggregation of a 40-year hourly site's rows, and reading a
//! site's series from the synthetic Zarr store. The end-to-end 40-year run is timed by
//! `tools/time-climatology-40y.sh` (wall time and memory with /usr/bin/time -v).

use chrono::TimeDelta;
use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;
use std::path::Path;
use stratotether::climatology::aggregate::aggregate_site;
use stratotether::climatology::evaluate::{evaluate_unit, ProfileRow};
use stratotether::climatology::plan::{ClimatologyPlan, ClimatologySettings};
use stratotether::climatology::units::Site;
use stratotether::io::era5::{Era5Options, Era5Site};
use stratotether::io::wind_file::read_wind_series;
use stratotether::io::zarr::ZarrStore;
use stratotether::launch::screen::LaunchClass;
use stratotether::scenario::load::Scenario;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn site() -> Site {
    Site { name: "Siziwangqi".into(), latitude_deg: 41.78, longitude_deg: 111.9, ground_altitude_m: 1440.0 }
}

fn engine(c: &mut Criterion) {
    let scenario = Scenario::load(&root().join("scenarios/t1.toml")).unwrap();
    let plan = ClimatologyPlan::new(&scenario, ClimatologySettings::default()).unwrap();
    let (month, _) = read_wind_series(&root().join("scenarios/wind/siziwangqi-2019-07-synthetic.csv"), None).unwrap();
    let profiles: Vec<_> = month.instants()[..32].to_vec();
    let mut group = c.benchmark_group("climatology");
    group.sample_size(10);
    group.bench_function("evaluate 32 profiles (screen + hold)", |b| {
        b.iter(|| evaluate_unit(&plan, &site(), black_box(profiles.clone())).unwrap())
    });
    // A 40-year hourly site's rows (classes and K_SF varying) aggregated per month × hour.
    let result = evaluate_unit(&plan, &site(), profiles).unwrap();
    let start = month.start();
    let rows: Vec<ProfileRow> = (0..350_640)
        .map(|k| {
            let mut row = result.rows[k % result.rows.len()].clone();
            row.time = start + TimeDelta::hours(k as i64);
            if k % 7 == 0 {
                row.class = LaunchClass::Safe;
            }
            row
        })
        .collect();
    group.bench_function("aggregate 350,640 hourly rows of one site", |b| {
        b.iter(|| aggregate_site(&site(), black_box(rows.clone()), &plan.settings).unwrap())
    });
    group.finish();
}

fn zarr(c: &mut Criterion) {
    let store = ZarrStore::open(&root().join("tests/data/zarr/synthetic-v3.zarr")).unwrap();
    let at = Era5Site { latitude_deg: 42.0, longitude_deg: 111.75, ground_altitude_m: 1439.0 };
    let n = store.times().len();
    let mut group = c.benchmark_group("climatology");
    group.sample_size(10);
    group.bench_function(format!("read one site's {n} profiles from the synthetic Zarr store"), |b| {
        b.iter(|| {
            store
                .site_stream(&at, &Era5Options::default(), 2019..=2021)
                .unwrap()
                .try_fold(0usize, |n, r| r.map(|_| n + 1))
                .unwrap()
        })
    });
    // A 40-year hourly store (not committed: tools/time-climatology-40y.sh writes it) when named.
    if let Ok(path) = std::env::var("STRATOTETHER_ZARR_40Y") {
        let long = ZarrStore::open(Path::new(&path)).unwrap();
        let at = Era5Site { latitude_deg: 41.78, longitude_deg: 111.9, ground_altitude_m: 1439.0 };
        let n = long.times().len();
        group.bench_function(format!("read one site's {n} profiles from a 40-year Zarr store"), |b| {
            b.iter(|| {
                long.site_stream(&at, &Era5Options::default(), 1980..=2019)
                    .unwrap()
                    .try_fold(0usize, |n, r| r.map(|_| n + 1))
                    .unwrap()
            })
        });
    }
    group.finish();
}

criterion_group!(benches, engine, zarr);
criterion_main!(benches);
