//! The climatology: each profile's class and hold check against `launch` and the static solve,
//! the aggregate recomputed by hand from the per-profile rows, resume, shards and merge, the Zarr
//! stores against the NetCDF files they were written from, ERA5 files over a region, the HTML
//! page, Parquet as pyarrow reads it, and bad input.

use crate::cli::{scratch, stderr, stratotether, succeeded_json};
use crate::common::scenario;
use chrono::{Datelike, Timelike};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use stratotether::climatology::aggregate::merge;
use stratotether::climatology::evaluate::evaluate_unit;
use stratotether::climatology::parts::read_aggregate;
use stratotether::climatology::plan::{ClimatologyPlan, ClimatologySettings};
use stratotether::climatology::units::Site;
use stratotether::io::era5::{read_era5_path_with, Era5Options, Era5Site};
use stratotether::io::parquet::{read_table, ColumnData, Table};
use stratotether::io::wind_file::read_wind_series;
use stratotether::io::zarr::ZarrStore;
use stratotether::physics::environment::Environment;
use stratotether::physics::equilibrium::{solve_equilibrium, SolveOutcome};

const MONTH: &str = "scenarios/wind/siziwangqi-2019-07-synthetic.csv";

fn data(path: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data").join(path)
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

fn table(path: &Path) -> Table {
    read_table(std::fs::File::open(path).unwrap(), &path.display().to_string()).unwrap()
}

fn f64s<'a>(t: &'a Table, name: &str) -> &'a [Option<f64>] {
    match t.column(name) {
        Some(ColumnData::F64(v)) => v,
        other => panic!("column {name}: {other:?}"),
    }
}

fn texts<'a>(t: &'a Table, name: &str) -> &'a [Option<String>] {
    match t.column(name) {
        Some(ColumnData::Text(v)) => v,
        other => panic!("column {name}: {other:?}"),
    }
}

fn i32s<'a>(t: &'a Table, name: &str) -> &'a [i32] {
    match t.column(name) {
        Some(ColumnData::I32(v)) => v,
        other => panic!("column {name}: {other:?}"),
    }
}

fn t1_site() -> Site {
    Site { name: "Siziwangqi".into(), latitude_deg: 41.78, longitude_deg: 111.9, ground_altitude_m: 1440.0 }
}

/// A synthetic series from `wind synth` (SYNTHETIC), written into `dir`.
fn synth(dir: &Path, name: &str, start: &str, count: usize, every: &str, seed: u64) -> PathBuf {
    let path = dir.join(format!("{name}.csv"));
    let out = stratotether(&[
        "wind",
        "synth",
        "scenarios/wind/siziwangqi-2019-07-envelope.csv",
        "--start",
        start,
        "--count",
        &count.to_string(),
        "--every",
        every,
        "--seed",
        &seed.to_string(),
        "-o",
        s(&path),
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    path
}

#[test]
fn each_profile_is_classed_as_launch_classes_it_and_held_as_the_static_solve_holds_it() {
    let out = stratotether(&[
        "launch",
        "scenarios/t1.toml",
        "--from",
        "2019-07-14T00:00Z",
        "--to",
        "2019-07-17T00:00Z",
        "--format",
        "json",
    ]);
    let launch = succeeded_json(&out);
    let t1 = scenario("t1");
    let plan = ClimatologyPlan::new(&t1, ClimatologySettings::default()).unwrap();
    let (month, _) = read_wind_series(Path::new(env!("CARGO_MANIFEST_DIR")).join(MONTH).as_path(), None).unwrap();
    let days =
        month.between(Some("2019-07-14T00:00:00Z".parse().unwrap()), Some("2019-07-17T00:00:00Z".parse().unwrap()));
    let days = days.unwrap();
    let result = evaluate_unit(&plan, &t1_site(), days.instants().iter().cloned()).unwrap();
    let instants = launch["instants"].as_array().unwrap();
    assert_eq!(result.rows.len(), 13);
    assert_eq!(instants.len(), 13);
    let mission = t1.mission().unwrap();
    for ((row, json), instant) in result.rows.iter().zip(instants).zip(days.instants()) {
        assert_eq!(stratotether::weather::time::utc_text(row.time), json["time"].as_str().unwrap());
        assert_eq!(row.class.name(), json["class"].as_str().unwrap());
        assert_eq!(row.reason, json["class_reason"].as_str().unwrap());
        let ratio = json["ratio_to_allowable"].as_f64().unwrap();
        assert!((row.ratio_to_allowable.unwrap() - ratio).abs() < 1e-12, "{} {ratio}", row.ratio_to_allowable.unwrap());
        // The hold check: the fresh-filled system solved in the same profile.
        let environment = Environment::new(&instant.profile, t1.density).unwrap();
        let outcome = solve_equilibrium(&mission.system, &environment, 30_000.0, 1440.0, &t1.solver).unwrap();
        match outcome {
            SolveOutcome::Held(solution) => {
                assert!(row.held);
                assert_eq!(row.ksf, Some(solution.safety_factor()));
                assert_eq!(row.theta_ground_deg, Some(solution.ground_angle_deg()));
                assert_eq!(row.middle_altitude_m, solution.middle.map(|m| m.altitude_m));
            }
            SolveOutcome::CannotHold(f) => {
                assert!(!row.held);
                assert_eq!(row.hold_failure.as_deref(), Some(f.reason.code()));
            }
        }
    }
    // The classes are not all one: the check can fail.
    let classes: std::collections::BTreeSet<&str> = result.rows.iter().map(|r| r.class.name()).collect();
    assert!(classes.len() >= 2, "{classes:?}");
}

#[test]
fn the_aggregate_is_the_per_profile_rows_counted_by_hand() {
    let dir = scratch("clim-agg");
    let (agg, rows, html) = (dir.join("agg.parquet"), dir.join("rows.parquet"), dir.join("page.html"));
    let out = stratotether(&[
        "climatology",
        "scenarios/t1.toml",
        "--wind",
        MONTH,
        "-o",
        s(&agg),
        "--per-profile",
        s(&rows),
        "--html",
        s(&html),
        "--window-h",
        "12",
        "--format",
        "json",
    ]);
    let v = succeeded_json(&out);
    assert_eq!((v["units"].as_u64(), v["computed"].as_u64(), v["profiles"].as_u64()), (Some(1), Some(1), Some(124)));
    let (a, p) = (table(&agg), table(&rows));
    assert_eq!(p.rows(), 124);
    assert_eq!(a.rows(), 4, "July at 00, 06, 12 and 18 UTC");
    for key in ["stratotether.plan", "stratotether.scenario", "stratotether.window_h", "stratotether.inputs_text"] {
        assert!(a.meta(key).is_some_and(|v| !v.is_empty()), "{key}");
    }
    // By hand: group the per-profile rows by hour and count.
    let Some(ColumnData::TimeMs(times)) = p.column("time") else { panic!() };
    let Some(ColumnData::Bool(held)) = p.column("held") else { panic!() };
    let (class, ksf) = (texts(&p, "class"), f64s(&p, "ksf"));
    let mut by_hour: BTreeMap<u32, (usize, usize, usize, Vec<f64>)> = BTreeMap::new();
    for k in 0..p.rows() {
        let t = chrono::DateTime::from_timestamp_millis(times[k]).unwrap();
        let e = by_hour.entry(t.hour()).or_default();
        e.0 += 1;
        e.1 += usize::from(class[k].as_deref() == Some("safe"));
        e.2 += usize::from(held[k]);
        if held[k] {
            e.3.push(ksf[k].unwrap());
        }
    }
    let hours = i32s(&a, "hour_utc");
    for (k, &hour) in hours.iter().enumerate() {
        let (n, safe, held_n, mut ksfs) = by_hour[&(hour as u32)].clone();
        assert_eq!(n, 31);
        assert_eq!(f64s(&a, "safe_launch_fraction")[k], Some(safe as f64 / n as f64));
        assert_eq!(f64s(&a, "hold_fraction")[k], Some(held_n as f64 / n as f64));
        ksfs.sort_by(f64::total_cmp);
        // The median of an odd count is the middle value.
        if ksfs.len() % 2 == 1 {
            assert_eq!(f64s(&a, "ksf_p50")[k], Some(ksfs[ksfs.len() / 2]));
        }
        assert_eq!(i32s(&a, "month")[k], 7);
    }
    // Windows by hand: 6-hourly profiles, so a 12 h window is two consecutive safe profiles
    // starting on the day.
    let safe: Vec<bool> = class.iter().map(|c| c.as_deref() == Some("safe")).collect();
    let mut days = std::collections::BTreeSet::new();
    let mut longest = 0usize;
    let mut run = 0usize;
    for k in (0..safe.len()).rev() {
        run = if safe[k] { run + 1 } else { 0 };
        longest = longest.max(run);
        if run >= 2 {
            days.insert(chrono::DateTime::from_timestamp_millis(times[k]).unwrap().day());
        }
    }
    assert_eq!(f64s(&a, "days_with_window")[0], Some(days.len() as f64));
    assert_eq!(f64s(&a, "longest_window_h")[0], Some(6.0 * longest as f64));
    let page = std::fs::read_to_string(&html).unwrap();
    let options = roxmltree::ParsingOptions { allow_dtd: true, ..roxmltree::ParsingOptions::default() };
    let doc = roxmltree::Document::parse_with_options(&page, options).unwrap();
    assert!(doc.descendants().any(|n| n.attribute("id") == Some("heatmap-Siziwangqi Scientific Balloon Station")));
    assert!(page.contains("SYNTHETIC"), "the synthetic input is marked");
    // The Rust reader of the aggregate gives the same numbers.
    let back = read_aggregate(&agg).unwrap();
    assert_eq!(back.rows.len(), 4);
    assert_eq!(Some(back.rows[0].safe_launch_fraction), f64s(&a, "safe_launch_fraction")[0]);
}

/// Runs the climatology and returns its JSON.
fn climatology(args: &[&str]) -> serde_json::Value {
    let mut all = vec!["climatology", "scenarios/t1.toml", "--format", "json", "--quiet"];
    all.extend(args);
    succeeded_json(&stratotether(&all))
}

#[test]
fn a_run_resumes_from_its_parts_shards_merge_and_a_stale_part_is_refused() {
    let dir = scratch("clim-resume");
    // 2019-12-30 … 2020-01-01: two units (2019, 2020).
    let wind = synth(&dir, "newyear-synthetic", "2019-12-30T00:00Z", 12, "6h", 7);
    let (agg, parts) = (dir.join("agg.parquet"), dir.join("parts"));
    let first = climatology(&["--wind", s(&wind), "-o", s(&agg), "--parts", s(&parts)]);
    assert_eq!((first["units"].as_u64(), first["computed"].as_u64()), (Some(2), Some(2)));
    let bytes = std::fs::read(&agg).unwrap();
    let again = climatology(&["--wind", s(&wind), "-o", s(&agg), "--parts", s(&parts)]);
    assert_eq!((again["computed"].as_u64(), again["skipped"].as_u64()), (Some(0), Some(2)));
    assert_eq!(std::fs::read(&agg).unwrap(), bytes, "the same aggregate from the kept parts");
    // A lost part (a killed run) is computed again, the other kept.
    std::fs::remove_file(parts.join("Siziwangqi_Scientific_Balloon_Station-2020.parquet")).unwrap();
    let resumed = climatology(&["--wind", s(&wind), "-o", s(&agg), "--parts", s(&parts)]);
    assert_eq!((resumed["computed"].as_u64(), resumed["skipped"].as_u64()), (Some(1), Some(1)));
    assert_eq!(std::fs::read(&agg).unwrap(), bytes);
    // Shards into another folder, then merge: the same aggregate.
    let sharded = dir.join("sharded");
    for k in ["1/2", "2/2"] {
        let v = climatology(&["--wind", s(&wind), "--parts", s(&sharded), "--shard", k]);
        assert_eq!(v["units"].as_u64(), Some(1));
    }
    let merged = dir.join("merged.parquet");
    let out = stratotether(&["climatology", "merge", s(&sharded), "-o", s(&merged)]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let (a, b) = (table(&agg), table(&merged));
    assert_eq!(a.columns, b.columns, "a sharded run merges to the single run's values");
    // Another plan over the same parts is refused, naming the part.
    let out = stratotether(&[
        "climatology",
        "scenarios/t1.toml",
        "--wind",
        s(&wind),
        "--parts",
        s(&parts),
        "--window-h",
        "3",
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        stderr(&out).contains("a part of another run") && stderr(&out).contains("-2019.parquet"),
        "{}",
        stderr(&out)
    );
}

#[test]
fn merging_is_exact_whatever_the_chunking() {
    let t1 = scenario("t1");
    let plan = ClimatologyPlan::new(&t1, ClimatologySettings::default()).unwrap();
    let (month, _) = read_wind_series(Path::new(env!("CARGO_MANIFEST_DIR")).join(MONTH).as_path(), None).unwrap();
    let week: Vec<_> = month.instants()[..28].to_vec();
    let whole = evaluate_unit(&plan, &t1_site(), week.clone()).unwrap();
    let parts: Vec<_> = week.chunks(5).rev().map(|c| evaluate_unit(&plan, &t1_site(), c.to_vec()).unwrap()).collect();
    let one = merge(vec![whole], &plan.settings).unwrap();
    assert_eq!(merge(parts, &plan.settings).unwrap(), one);
}

const EUROC: (f64, f64) = (39.389, -8.288);

#[test]
fn the_zarr_stores_read_as_the_netcdf_files_they_were_written_from() {
    let site = Era5Site { latitude_deg: EUROC.0, longitude_deg: EUROC.1, ground_altitude_m: 100.0 };
    let options = Era5Options::default();
    let mut netcdf = Vec::new();
    for file in ["era5/euroc-2022-10-new-cds.nc", "era5/euroc-2023-10-legacy-cds.nc"] {
        netcdf.extend(read_era5_path_with(&data(file), &site, &options).unwrap().series.into_instants());
    }
    for store in ["zarr/euroc-era5-v2.zarr", "zarr/euroc-era5-v3.zarr"] {
        let zarr = ZarrStore::open(&data(store)).unwrap();
        assert_eq!(zarr.times().len(), 84, "{store}");
        assert_eq!(zarr.time_chunk(), 8, "{store}: time-chunked");
        let (instants, _) = zarr.read_site(&site, &options, 0..84).unwrap();
        assert_eq!(instants.len(), netcdf.len());
        for (z, n) in instants.iter().zip(&netcdf) {
            assert_eq!(z.time, n.time);
            let (zp, np) = (&z.profile, &n.profile);
            assert_eq!(zp.altitudes_m().len(), np.altitudes_m().len(), "{store} {}", z.time);
            for k in 0..zp.altitudes_m().len() {
                assert!((zp.altitudes_m()[k] - np.altitudes_m()[k]).abs() < 0.05, "{store} altitude");
                assert!((zp.u_m_s()[k] - np.u_m_s()[k]).abs() < 1e-4, "{store} u {} {}", zp.u_m_s()[k], np.u_m_s()[k]);
                assert!((zp.v_m_s()[k] - np.v_m_s()[k]).abs() < 1e-4, "{store} v");
            }
        }
    }
}

#[test]
fn a_zarr_store_and_the_cds_files_give_the_same_climatology_over_a_region() {
    let dir = scratch("clim-region");
    let region = "39.25:39.5,-8.5:-8.25";
    let (from_zarr, from_files) = (dir.join("zarr.parquet"), dir.join("files.parquet"));
    let v = climatology(&["--wind", s(&data("zarr/euroc-era5-v3.zarr")), "--region", region, "-o", s(&from_zarr)]);
    assert_eq!((v["sites"].as_u64(), v["units"].as_u64(), v["profiles"].as_u64()), (Some(4), Some(8), Some(336)));
    let glob = data("era5/euroc-20*-cds.nc");
    let w = climatology(&["--wind", s(&glob), "--region", region, "-o", s(&from_files), "--parts", s(&dir.join("fp"))]);
    assert_eq!((w["sites"].as_u64(), w["profiles"].as_u64()), (Some(4), Some(336)));
    let (a, b) = (table(&from_zarr), table(&from_files));
    assert_eq!(texts(&a, "site"), texts(&b, "site"));
    assert_eq!(texts(&a, "site")[0].as_deref(), Some("39.500N_8.500W"));
    for column in ["safe_launch_fraction", "hold_fraction", "ksf_p50", "theta_ground_deg_p5"] {
        for (x, y) in f64s(&a, column).iter().zip(f64s(&b, column)) {
            let (x, y) = (x.unwrap_or(0.0), y.unwrap_or(0.0));
            assert!((x - y).abs() < 1e-4 * (1.0 + y.abs()), "{column}: {x} {y}");
        }
    }
}

#[test]
fn the_synthetic_zarr_store_gives_the_climatology_of_its_series() {
    let dir = scratch("clim-synth");
    let store = data("zarr/synthetic-v3.zarr");
    // Grid point 42.0° N, 111.75° E is seed 100's series; the winch just below its lowest level.
    let sites = dir.join("sites.csv");
    std::fs::write(&sites, "name,latitude_deg,longitude_deg,ground_altitude_m\np0-synthetic,42.0,111.75,1439\n")
        .unwrap();
    let csv = synth(&dir, "p0-synthetic", "2019-12-29T00:00Z", 1484, "6h", 100);
    let (a, b) = (dir.join("zarr.parquet"), dir.join("csv.parquet"));
    let v = climatology(&[
        "--wind",
        s(&store),
        "--sites",
        s(&sites),
        "-o",
        s(&a),
        "--per-profile",
        s(&dir.join("z.parquet")),
    ]);
    assert_eq!((v["units"].as_u64(), v["profiles"].as_u64()), (Some(3), Some(1484)), "2019, 2020, 2021");
    climatology(&["--wind", s(&csv), "--sites", s(&sites), "-o", s(&b), "--per-profile", s(&dir.join("c.parquet"))]);
    let (z, c) = (table(&dir.join("z.parquet")), table(&dir.join("c.parquet")));
    assert_eq!(texts(&z, "class"), texts(&c, "class"));
    for (x, y) in f64s(&z, "ksf").iter().zip(f64s(&c, "ksf")) {
        assert!((x.unwrap_or(0.0) - y.unwrap_or(0.0)).abs() < 1e-9, "{x:?} {y:?}");
    }
    assert_eq!(i32s(&table(&a), "month"), i32s(&table(&b), "month"));
}

#[test]
fn parquet_as_pyarrow_reads_it() {
    // tools/check_climatology_parquet.py wrote the file's schema and values as pyarrow reads them.
    let recorded = std::fs::read_to_string(data("climatology/pyarrow-readback.json")).unwrap();
    let recorded: serde_json::Value = serde_json::from_str(&recorded).unwrap();
    let dir = scratch("clim-pyarrow");
    let agg = dir.join("agg.parquet");
    climatology(&["--wind", MONTH, "-o", s(&agg)]);
    let t = table(&agg);
    let names: Vec<&str> = t.columns.iter().map(|(n, _)| n.as_str()).collect();
    let pyarrow_names: Vec<&str> =
        recorded["columns"].as_array().unwrap().iter().map(|c| c["name"].as_str().unwrap()).collect();
    assert_eq!(names, pyarrow_names);
    for column in recorded["columns"].as_array().unwrap() {
        let name = column["name"].as_str().unwrap();
        let values = column["values"].as_array().unwrap();
        for (k, value) in values.iter().enumerate() {
            match t.column(name).unwrap() {
                ColumnData::F64(v) => assert_eq!(v[k], value.as_f64(), "{name}[{k}]"),
                ColumnData::I32(v) => assert_eq!(Some(i64::from(v[k])), value.as_i64(), "{name}[{k}]"),
                ColumnData::I64(v) => assert_eq!(Some(v[k]), value.as_i64(), "{name}[{k}]"),
                ColumnData::Text(v) => assert_eq!(v[k].as_deref(), value.as_str(), "{name}[{k}]"),
                other => panic!("{name}: {other:?}"),
            }
        }
    }
}

#[test]
fn bad_climatology_input_names_what_is_wrong() {
    let dir = scratch("clim-bad");
    let cases: Vec<(Vec<String>, &str)> = vec![
        (
            vec![
                "--wind".into(),
                MONTH.into(),
                "-o".into(),
                s(&dir.join("a.parquet")).into(),
                "--shard".into(),
                "3/2".into(),
            ],
            "shard `3/2`",
        ),
        (
            vec![
                "--wind".into(),
                s(&data("era5/euroc-2022-10-new-cds.nc")).into(),
                "--region".into(),
                "50:51,0:1".into(),
                "-o".into(),
                s(&dir.join("b.parquet")).into(),
            ],
            "no grid point inside the region",
        ),
        (
            vec![
                "--wind".into(),
                MONTH.into(),
                "--region".into(),
                "39:40,-9:-8".into(),
                "-o".into(),
                s(&dir.join("c.parquet")).into(),
            ],
            "--region needs gridded input",
        ),
        (
            vec![
                "--wind".into(),
                MONTH.into(),
                s(&data("era5/euroc-2022-10-new-cds.nc")).into(),
                "-o".into(),
                s(&dir.join("d.parquet")).into(),
            ],
            "among gridded files",
        ),
        (
            vec![
                "--wind".into(),
                MONTH.into(),
                "-o".into(),
                s(&dir.join("e.parquet")).into(),
                "--window-h".into(),
                "0".into(),
            ],
            "window_h",
        ),
        (
            vec!["--wind".into(), s(&dir.join("none-*.nc")).into(), "-o".into(), s(&dir.join("f.parquet")).into()],
            "no file matches",
        ),
    ];
    for (args, expected) in cases {
        let mut all = vec!["climatology", "scenarios/t1.toml"];
        all.extend(args.iter().map(String::as_str));
        let out = stratotether(&all);
        assert_eq!(out.status.code(), Some(2), "{all:?}: {}", stderr(&out));
        assert!(stderr(&out).contains(expected), "{all:?}: {}", stderr(&out));
        assert!(!stderr(&out).contains("panicked"));
    }
    // A store without the wind variables; a sites file with a bad latitude.
    let empty = dir.join("empty.zarr");
    std::fs::create_dir_all(&empty).unwrap();
    std::fs::write(empty.join("zarr.json"), r#"{"zarr_format":3,"node_type":"group","attributes":{}}"#).unwrap();
    let out = stratotether(&["climatology", "scenarios/t1.toml", "--wind", s(&empty), "-o", s(&dir.join("g.parquet"))]);
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr(&out).contains("missing variable `u_component_of_wind`"), "{}", stderr(&out));
    let sites = dir.join("sites.csv");
    std::fs::write(&sites, "name,latitude_deg,longitude_deg\na,95,0\n").unwrap();
    let out = stratotether(&[
        "climatology",
        "scenarios/t1.toml",
        "--wind",
        MONTH,
        "--sites",
        s(&sites),
        "-o",
        s(&dir.join("h.parquet")),
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr(&out).contains("line 2: `latitude_deg` = `95`"), "{}", stderr(&out));
}

#[test]
fn the_dynamic_climatology_classes_each_profile_as_launch_dynamic_does() {
    let dir = scratch("clim-dynamic");
    let wind = synth(&dir, "two-synthetic", "2019-07-10T00:00Z", 2, "6h", 3);
    let out = stratotether(&[
        "launch",
        "scenarios/t1.toml",
        "--wind",
        s(&wind),
        "--dynamic",
        "--steady-wind",
        "--format",
        "json",
    ]);
    let launch = succeeded_json(&out);
    let rows = dir.join("rows.parquet");
    climatology(&["--wind", s(&wind), "--dynamic", "-o", s(&dir.join("agg.parquet")), "--per-profile", s(&rows)]);
    let p = table(&rows);
    let instants = launch["instants"].as_array().unwrap();
    assert_eq!(p.rows(), instants.len());
    for (k, i) in instants.iter().enumerate() {
        assert_eq!(texts(&p, "class")[k].as_deref(), i["class"].as_str());
        let kgf = f64s(&p, "max_tension_n")[k].unwrap() / crate::common::G;
        assert!((kgf - i["max_tension_kgf"].as_f64().unwrap()).abs() < 1e-9, "the dynamic peak");
    }
}
