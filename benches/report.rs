//! Speed of the full T1 report on the bundled month: the `report` command as a user runs it
//! (replay, launch screen, envelope solves, design, twelve SVG figures, the HTML file).

use criterion::{criterion_group, criterion_main, Criterion};
use std::process::Command;

fn bench_report(c: &mut Criterion) {
    let out = std::env::temp_dir().join(format!("stratotether-bench-report-{}.html", std::process::id()));
    let run = || {
        let status = Command::new(env!("CARGO_BIN_EXE_stratotether"))
            .args(["report", "scenarios/t1.toml", "--quiet", "-o"])
            .arg(&out)
            .current_dir(env!("CARGO_MANIFEST_DIR"))
            .status()
            .unwrap();
        assert!(status.success());
    };
    let mut group = c.benchmark_group("report");
    group.sample_size(10);
    group.bench_function("t1_full_report_bundled_month", |b| b.iter(run));
    group.finish();
    let _ = std::fs::remove_file(&out);
}

criterion_group!(benches, bench_report);
criterion_main!(benches);
