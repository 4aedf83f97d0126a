//! Speed of the ERA5 reader: a month (124 × 37 levels × 2 × 2) and a year of hourly data
//! (8,760 × 37 × 2 × 2), written once with the test fixtures' writer in both CDS layouts.

#[path = "../tests/fixtures/era5.rs"]
mod fixtures;

use criterion::{criterion_group, criterion_main, Criterion};
use fixtures::Era5Fixture;
use std::hint::black_box;
use stratotether::io::era5::{read_era5_path, Era5Site};

fn bench_era5(c: &mut Criterion) {
    let site = Era5Site { latitude_deg: 41.78, longitude_deg: 111.9, ground_altitude_m: 1440.0 };
    let dir = std::env::temp_dir().join(format!("stratotether-bench-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let month = Era5Fixture::new(124, 21_600, true);
    let year = Era5Fixture::new(8_760, 3_600, true);
    let files = [
        ("era5_month_new_cds", dir.join("month.nc"), month.new_cds()),
        ("era5_month_legacy", dir.join("month-legacy.nc"), Era5Fixture::new(124, 21_600, false).legacy(false)),
        ("era5_year_hourly_new_cds", dir.join("year.nc"), year.new_cds()),
    ];
    let mut group = c.benchmark_group("era5");
    group.sample_size(10);
    for (name, path, bytes) in &files {
        std::fs::write(path, bytes).unwrap();
        group.bench_function(*name, |b| b.iter(|| read_era5_path(black_box(path), &site).unwrap()));
    }
    group.finish();
    let _ = std::fs::remove_dir_all(&dir);
}

criterion_group!(benches, bench_era5);
criterion_main!(benches);
