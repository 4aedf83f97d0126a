//! Honest limits: a tether pulled past its breaking force is never "held", winds no atmosphere has
//! are refused, and every input that would make a run without a bound is refused before any work,
//! with the file, time, altitude or key and the value and bound named.

use crate::cli::{json, scratch, stderr, stratotether, Scratch};
use crate::weather::fixtures::Era5Fixture;
use std::path::{Path, PathBuf};
use std::process::Output;

const ENVELOPE: &str = "scenarios/wind/siziwangqi-2019-07-envelope.csv";
const MONTH: &str = "scenarios/wind/siziwangqi-2019-07-synthetic.csv";

fn manifest(path: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(path).to_string_lossy().into_owned()
}

/// T1 with `edit` applied to its TOML (paths made absolute), written into `dir`.
fn t1_with(dir: &Scratch, name: &str, edit: impl Fn(String) -> String) -> String {
    let toml = std::fs::read_to_string(manifest("scenarios/t1.toml"))
        .unwrap()
        .replace("\"wind/", &format!("\"{}/", manifest("scenarios/wind")));
    let path = dir.join(name);
    std::fs::write(&path, edit(toml)).unwrap();
    path.to_string_lossy().into_owned()
}

fn six_mm(dir: &Scratch) -> String {
    t1_with(dir, "t1-6mm.toml", |t| t.replace("diameter_mm = 12.0", "diameter_mm = 6.0"))
}

#[track_caller]
fn refused(out: &Output, expected: &[&str]) {
    let err = stderr(out);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(!err.contains("panicked"), "{err}");
    for e in expected {
        assert!(err.contains(e), "`{e}` not in: {err}");
    }
}

fn path_str(p: &Path) -> &str {
    p.to_str().unwrap()
}

#[test]
fn a_tether_past_its_breaking_force_breaks_in_solve_replay_launch_and_the_report() {
    let dir = scratch("bounds-break");
    let t6 = six_mm(&dir);
    let out = stratotether(&["solve", &t6, "--format", "json"]);
    assert_eq!(out.status.code(), Some(1), "{}", stderr(&out));
    let v = json(&out);
    assert_eq!(v["status"], "failed");
    assert_eq!(v["failure"]["reason"], "tether_breaks");
    let message = v["failure"]["message"].as_str().unwrap();
    assert!(message.contains("above its breaking force F_break 40,276 N (4,107.0 kgf)"), "{message}");
    // Where: the largest tension, just below the middle balloon (20,066 m, 10,174 m of tether).
    assert!((v["failure"]["altitude_m"].as_f64().unwrap() - 20_066.0).abs() < 5.0, "{v}");
    let table = stratotether(&["solve", &t6]);
    assert_eq!(table.status.code(), Some(1));
    let text = String::from_utf8_lossy(&table.stdout);
    assert!(
        text.contains("CANNOT HOLD") && text.contains("the tether breaks: tension 57,701 N (5,883.9 kgf)"),
        "{text}"
    );

    let mcap = dir.join("t6.mcap");
    let out = stratotether(&["replay", &t6, "-o", path_str(&mcap), "--format", "json", "--quiet"]);
    assert_eq!(out.status.code(), Some(1), "nothing held: {}", stderr(&out));
    let v = json(&out);
    assert_eq!(v["summary"]["held"], 0);
    assert_eq!(v["summary"]["failed"], 124);
    let failed = v["summary"]["failed_instants"].as_array().unwrap();
    assert!(failed.iter().all(|f| f["reason"] == "tether_breaks"), "{failed:?}");
    assert!(v["summary"]["ksf"].is_null(), "no K_SF below 1 is reported as held");

    let out = stratotether(&["launch", &t6, "--to", "2019-07-01T18:00Z", "--format", "json", "--quiet"]);
    let v = json(&out);
    for i in v["instants"].as_array().unwrap() {
        assert_eq!(i["class"], "dangerous", "{i}");
        assert_eq!(i["class_reason"], "tether_breaks", "{i}");
        assert_eq!(i["failure_reason"], "tether_breaks", "{i}");
        let text = i["class_reason_text"].as_str().unwrap();
        assert!(text.starts_with("the tether breaks: ") && text.contains("> F_break 4,107 kgf"), "{text}");
    }

    let html = dir.join("t6.html");
    let out = stratotether(&["report", &t6, "-o", path_str(&html), "--format", "json"]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let v = json(&out);
    let paragraph = v["sections"][0]["paragraphs"][0].as_str().unwrap();
    assert!(paragraph.starts_with("The system held at 30,000 m in none of the envelope's curves"), "{paragraph}");
    assert!(paragraph.contains("in the maximum wind: the tether breaks"), "{paragraph}");
    assert!(v["sections"][1]["paragraphs"][0].as_str().unwrap().contains("124 could not be held"), "{v}");
}

#[test]
fn a_design_or_sweep_point_below_k_sf_1_breaks_and_max_ksf_no_go_is_exit_1() {
    let dir = scratch("bounds-design");
    let weak = t1_with(&dir, "t1-ksf.toml", |t| t.replace("safety_factor = 3.1\n", "safety_factor = 0.9\n"));
    let out = stratotether(&["design", &weak, "--format", "json"]);
    assert_eq!(out.status.code(), Some(1), "{}", stderr(&out));
    let reason = json(&out)["reason"].as_str().unwrap().to_string();
    assert!(reason.starts_with("the tether breaks: tension 176,0"), "{reason}");
    assert!(reason.contains("above its breaking force F_break 158,446 N (16,157.0 kgf)"), "{reason}");
    // K_SF 1 is the edge, and stays a design.
    let edge = t1_with(&dir, "t1-ksf1.toml", |t| t.replace("safety_factor = 3.1\n", "safety_factor = 1.0\n"));
    let out = stratotether(&["design", &edge, "--format", "json"]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    assert!((json(&out)["ksf"].as_f64().unwrap() - 1.0).abs() < 1e-5);

    // The plain design in 4 × the envelope is infeasible (exit 1); so is its max K_SF.
    for extra in [&[][..], &["--max-ksf"]] {
        let mut args = vec!["design", "scenarios/t1-design.toml", "--envelope", "4", "--format", "json"];
        args.extend(extra);
        let out = stratotether(&args);
        assert_eq!(out.status.code(), Some(1), "{args:?}: {}", stderr(&out));
        assert_eq!(json(&out)["status"], "infeasible", "{args:?}");
    }
    let out = stratotether(&["design", "scenarios/t1-design.toml", "--envelope", "4", "--max-ksf"]);
    assert!(String::from_utf8_lossy(&out.stdout).contains("INFEASIBLE: even K_SF = 1 gives θ(h_gnd) below 10°"));

    // A sweep's flight stage with the 6 mm tether: every point breaks, each with its reason.
    let t6 = six_mm(&dir);
    let out =
        stratotether(&["sweep", &t6, "--param", "cn", "--stage", "flight", "--values", "1.0,1.17", "--format", "json"]);
    let v = json(&out);
    let points = v["points"].as_array().unwrap_or_else(|| panic!("{v}"));
    assert_eq!(points.len(), 2);
    for p in points {
        assert!(p["reason"].as_str().unwrap().starts_with("the tether breaks: "), "{p}");
    }
}

#[test]
fn winds_beyond_the_plausible_bound_are_refused_with_file_time_altitude_and_value() {
    let dir = scratch("bounds-wind");
    // A series CSV with u = 1e300 m/s at one sample.
    let month = std::fs::read_to_string(manifest(MONTH)).unwrap();
    let mut lines: Vec<String> = month.lines().take(60).map(String::from).collect();
    let k = lines.iter().position(|l| l.starts_with("2019-07-01T06:00:00Z,12000")).unwrap();
    let mut cells: Vec<String> = lines[k].split(',').map(String::from).collect();
    cells[2] = "1e300".into();
    lines[k] = cells.join(",");
    let wild = dir.join("wild.csv");
    std::fs::write(&wild, lines.join("\n") + "\n").unwrap();
    for args in [
        vec!["wind", "info", path_str(&wild)],
        vec!["replay", "scenarios/t1.toml", "--wind", path_str(&wild), "-o", "/dev/null"],
        vec!["launch", "scenarios/t1.toml", "--wind", path_str(&wild)],
    ] {
        let out = stratotether(&args);
        refused(
            &out,
            &[
                "wild.csv: line ",
                "profile at 2019-07-01T06:00Z",
                "wind speed 1e300 m/s at altitude 12000 m is beyond the plausible 250 m/s",
            ],
        );
    }

    // An envelope of 1e300 m/s: refused by every reader of it, `wind synth` first.
    let envelope = std::fs::read_to_string(manifest(ENVELOPE)).unwrap().replace("12000,55.0,", "12000,1e300,");
    assert!(envelope.contains("1e300"));
    let wild_envelope = dir.join("wild-envelope.csv");
    std::fs::write(&wild_envelope, &envelope).unwrap();
    let out_csv = dir.join("synth.csv");
    let out =
        stratotether(&["wind", "synth", path_str(&wild_envelope), "--start", "2019-07-01", "-o", path_str(&out_csv)]);
    refused(&out, &["wild-envelope.csv: wind speed 1e300 m/s at altitude 12000 m is beyond the plausible 250 m/s"]);
    assert!(!out_csv.exists());

    // A level factor that would take the envelope past the bound: 250 / 55 = 4.545.
    for level in ["1e300", "1e6", "4.6"] {
        let out = stratotether(&["solve", "scenarios/t1.toml", "--envelope", level]);
        refused(
            &out,
            &[&format!("--envelope {level}"), "must be a number from 0 to 4.545 on this envelope", "55 m/s at 12000 m"],
        );
    }
    for level in ["inf", "NaN"] {
        refused(&stratotether(&["solve", "scenarios/t1.toml", "--envelope", level]), &["--envelope"]);
    }
    let out = stratotether(&["solve", "scenarios/t1.toml", "--envelope", "4.5", "--format", "json"]);
    assert!(matches!(out.status.code(), Some(0 | 1)), "4.5 × is within the bound: {}", stderr(&out));

    // ERA5 NetCDF with u × 1000 (m/s read as mm/s, say).
    let mut fixture = Era5Fixture::new(2, 21_600, true);
    fixture.u.iter_mut().for_each(|u| *u *= 1000.0);
    let nc = dir.join("fast.nc");
    std::fs::write(&nc, fixture.new_cds()).unwrap();
    let out = stratotether(&[
        "wind",
        "info",
        path_str(&nc),
        "--lat",
        "41.78",
        "--lon",
        "111.9",
        "--ground-altitude-m",
        "1440",
    ]);
    refused(&out, &["fast.nc: profile at 2019-07-01T00:00:00+00:00: wind speed ", "is beyond the plausible 250 m/s"]);
}

#[test]
fn a_netcdf_geopotential_that_falls_with_pressure_is_refused() {
    let dir = scratch("bounds-geopotential");
    let mut fixture = Era5Fixture::new(2, 21_600, true);
    // Reverse z along the levels: altitudes then fall as the pressure falls.
    let (nl, cell) = (fixture.levels_hpa.len(), fixture.lats.len() * fixture.lons.len());
    for ti in 0..fixture.times_s.len() {
        for c in 0..cell {
            let at = |li: usize| (ti * nl + li) * cell + c;
            let column: Vec<f64> = (0..nl).map(|li| fixture.z[at(li)]).collect();
            for li in 0..nl {
                fixture.z[at(li)] = column[nl - 1 - li];
            }
        }
    }
    let nc = dir.join("reversed.nc");
    std::fs::write(&nc, fixture.new_cds()).unwrap();
    let out = stratotether(&[
        "wind",
        "info",
        path_str(&nc),
        "--lat",
        "41.78",
        "--lon",
        "111.9",
        "--ground-altitude-m",
        "1440",
    ]);
    refused(
        &out,
        &["reversed.nc: at 2019-07-01T00:00:00+00:00 the geopotential altitude does not rise as the pressure falls: "],
    );
    let out = stratotether(&["replay", "scenarios/t1.toml", "--wind", path_str(&nc), "-o", "/dev/null"]);
    refused(&out, &["does not rise as the pressure falls"]);
}

#[test]
fn a_member_of_a_file_without_members_is_refused_as_all_members_are() {
    let nc = manifest("tests/data/era5/euroc-2022-10-new-cds.nc");
    let csv = manifest(MONTH);
    for (scenario, wind) in [("scenarios/euroc.toml", nc.as_str()), ("scenarios/t1.toml", csv.as_str())] {
        let out = stratotether(&["replay", scenario, "--wind", wind, "--member", "1", "-o", "/dev/null"]);
        refused(&out, &["no ensemble member 1: the file holds no ensemble members (no `number` dimension)"]);
        let out = stratotether(&["replay", scenario, "--wind", wind, "--members", "all", "-o", "/dev/null"]);
        refused(&out, &["holds no ensemble members (no `number` dimension)"]);
        let out = stratotether(&["launch", scenario, "--wind", wind, "--member", "1"]);
        refused(&out, &["no ensemble member 1: the file holds no ensemble members"]);
    }
}

/// A series CSV with one profile of `levels` samples from 1,440 m up to 31 km.
fn tall_profile(dir: &Scratch, levels: usize) -> PathBuf {
    let mut text = String::from("time,altitude_m,u_m_s,v_m_s\n");
    for k in 0..levels {
        let h = 1440.0 + k as f64 * (31_000.0 - 1440.0) / (levels - 1) as f64;
        text.push_str(&format!("2019-07-01T00:00Z,{h},10,0\n"));
    }
    let path = dir.join(format!("tall-{levels}.csv"));
    std::fs::write(&path, text).unwrap();
    path
}

#[test]
fn profiles_are_bounded_in_levels_and_altitude_before_any_work() {
    let dir = scratch("bounds-levels");
    let tall = tall_profile(&dir, 10_001);
    let html = dir.join("r.html");
    for args in [
        vec!["launch", "scenarios/t1.toml", "--wind", path_str(&tall)],
        vec!["report", "scenarios/t1.toml", "--wind", path_str(&tall), "-o", path_str(&html)],
        vec!["replay", "scenarios/t1.toml", "--wind", path_str(&tall), "-o", "/dev/null"],
    ] {
        let out = stratotether(&args);
        refused(&out, &["tall-10001.csv: line 2: profile at 2019-07-01T00:00Z: a wind profile has 10001 altitude samples, more than the 10000 allowed"]);
    }
    assert!(!html.exists());
    // A lift-off takes at most 1,000 (its work grows as the square of the samples).
    let launch_tall = tall_profile(&dir, 1_001);
    for args in [
        vec!["launch", "scenarios/t1.toml", "--wind", path_str(&launch_tall)],
        vec!["report", "scenarios/t1.toml", "--wind", path_str(&launch_tall), "-o", path_str(&html)],
    ] {
        refused(
            &stratotether(&args),
            &["the wind profile at 2019-07-01T00:00Z has 1001 altitude samples: a lift-off takes at most 1000"],
        );
    }
    assert!(!html.exists());
    // At the bound it runs.
    let ok = tall_profile(&dir, 10_000);
    let out = stratotether(&["replay", "scenarios/t1.toml", "--wind", path_str(&ok), "-o", "/dev/null", "--quiet"]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));

    // Envelope altitudes beyond −5 … 100 km (`wind synth` once refined them into 10⁸ levels).
    let text = std::fs::read_to_string(manifest(ENVELOPE)).unwrap();
    for (from, to, shown) in
        [("1440,10.0,", "-1000000,10.0,", "-1000000"), ("32000,20.0,", "10000000,20.0,", "10000000")]
    {
        assert!(text.contains(from));
        let path = dir.join("far.csv");
        std::fs::write(&path, text.replace(from, to)).unwrap();
        let out = stratotether(&[
            "wind",
            "synth",
            path_str(&path),
            "--start",
            "2019-07-01",
            "-o",
            path_str(&dir.join("s.csv")),
        ]);
        refused(&out, &[&format!("far.csv: wind profile altitude {shown} m is outside -5000 … 100000 m")]);
    }
}

#[test]
fn envelope_quantile_scales_are_unique_and_increasing() {
    let dir = scratch("bounds-quantiles");
    let text = std::fs::read_to_string(manifest(ENVELOPE)).unwrap();
    let cases = [
        (
            text.replace("# quantile-scale: p90 = 0.745", "# quantile-scale: p90 = 0.745\n# quantile-scale: p90 = 0.5"),
            "quantile scale `p90` is given twice (0.745 and 0.5)",
        ),
        (
            text.replace("p70 = 0.508", "p70 = 0.8").replace("p90 = 0.745", "p90 = 0.5"),
            "quantile scales must increase with the quantile: `p70` = 0.8 but `p80` = 0.61",
        ),
    ];
    for (body, expected) in cases {
        assert_ne!(body, text);
        let path = dir.join("e.csv");
        std::fs::write(&path, body).unwrap();
        let out = stratotether(&["solve", "scenarios/t1.toml", "--wind-envelope", path_str(&path)]);
        refused(&out, &["e.csv: ", expected]);
    }
}

#[test]
fn a_byte_order_mark_before_a_comment_line_is_read() {
    let dir = scratch("bounds-bom");
    let month = std::fs::read(manifest(MONTH)).unwrap();
    assert!(month.starts_with(b"# SYNTHETIC wind series"));
    let path = dir.join("bom.csv");
    std::fs::write(&path, [&b"\xef\xbb\xbf"[..], &month].concat()).unwrap();
    let plain = stratotether(&["wind", "info", MONTH, "--format", "json"]);
    let bom = stratotether(&["wind", "info", path_str(&path), "--format", "json"]);
    assert_eq!(bom.status.code(), Some(0), "{}", stderr(&bom));
    assert_eq!(json(&bom)["instants"], 124);
    assert_eq!(json(&bom)["instants"], json(&plain)["instants"]);
}
