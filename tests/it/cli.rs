//! The command line as a user meets it: exit codes, the JSON contract, errors on bad input.

use crate::common::scenario_path;
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

pub fn stratotether(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_stratotether"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("the binary runs")
}

pub fn json(output: &Output) -> Value {
    serde_json::from_slice(&output.stdout)
        .unwrap_or_else(|e| panic!("stdout is not JSON ({e}): {}", String::from_utf8_lossy(&output.stdout)))
}

/// The JSON on stdout of a run that must succeed (exit 0, else its stderr is shown).
#[track_caller]
pub fn succeeded_json(output: &Output) -> Value {
    assert_eq!(output.status.code(), Some(0), "{}", stderr(output));
    json(output)
}

pub fn stderr(output: &Output) -> String {
    String::from_utf8_lossy(&output.stderr).into_owned()
}

/// A scratch folder for one test, removed with everything in it when the guard is dropped (at
/// the end of the test, passed or failed), so the suite leaves no `stratotether-test-*` folders.
#[derive(Debug)]
pub struct Scratch(PathBuf);

impl std::ops::Deref for Scratch {
    type Target = Path;
    fn deref(&self) -> &Path {
        &self.0
    }
}

impl AsRef<Path> for Scratch {
    fn as_ref(&self) -> &Path {
        &self.0
    }
}

impl AsRef<std::ffi::OsStr> for Scratch {
    fn as_ref(&self) -> &std::ffi::OsStr {
        self.0.as_os_str()
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        // A test may have made a file read-only or handed the folder to another user: as root (or
        // its owner) the removal still succeeds.
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// A fresh scratch folder for one test (see [`Scratch`]).
pub fn scratch(name: &str) -> Scratch {
    let dir = std::env::temp_dir().join(format!("stratotether-test-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    Scratch(dir)
}

fn path(p: &Path) -> &str {
    p.to_str().unwrap()
}

#[test]
fn solve_json_contract() {
    let out = stratotether(&["solve", "scenarios/t1.toml", "--format", "json"]);
    let v = succeeded_json(&out);
    assert_eq!(v["status"], "ok");
    assert!(v["failure"].is_null());
    let theta = v["theta_ground_deg"].as_f64().unwrap();
    assert!((theta - 28.7).abs() < 0.1, "θ {theta}");
    assert!((v["tether_length_m"].as_f64().unwrap() - 33_503.0).abs() < 5.0);
    assert!((v["max_tension_kgf"].as_f64().unwrap() - 5210.0).abs() < 1.0);
    assert!((v["ksf"].as_f64().unwrap() - 16_157.0 / 5210.0).abs() < 1e-3);
    assert!((v["middle_altitude_m"].as_f64().unwrap() - 20_113.0).abs() < 5.0);
    assert_eq!(v["ground_tension_n"].as_array().unwrap().len(), 3);
    assert_eq!(v["top_offset_m"].as_array().unwrap().len(), 2);
    assert!(v["notices"][0].as_str().unwrap().contains("not ECMWF data"));
}

#[test]
fn solve_levels_and_cannot_hold_exit_code() {
    let out = stratotether(&["solve", "scenarios/t1.toml", "--envelope", "p70", "--format", "json"]);
    assert!((json(&out)["theta_ground_deg"].as_f64().unwrap() - 71.4).abs() < 0.1);
    let out = stratotether(&["solve", "scenarios/t1.toml", "--envelope", "0.745", "--format", "json"]);
    assert!((json(&out)["theta_ground_deg"].as_f64().unwrap() - 52.3).abs() < 0.1);

    let out = stratotether(&["solve", "scenarios/s2.toml", "--format", "json"]);
    assert_eq!(out.status.code(), Some(1));
    let v = json(&out);
    assert_eq!(v["status"], "failed");
    assert_eq!(v["failure"]["reason"], "tether_horizontal");
    assert!((v["failure"]["altitude_m"].as_f64().unwrap() - 2000.0).abs() < 100.0);
    assert!(v["theta_ground_deg"].is_null());
    let table = stratotether(&["solve", "scenarios/s2.toml"]);
    assert_eq!(table.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&table.stdout).contains("CANNOT HOLD"));
}

#[test]
fn a_balloon_that_cannot_lift_is_a_clean_no_go() {
    let dir = scratch("nolift");
    let envelope = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/wind/siziwangqi-2019-07-envelope.csv");
    let text = std::fs::read_to_string(scenario_path("s2"))
        .unwrap()
        .replace("wind/siziwangqi-2019-07-envelope.csv", path(&envelope))
        .replace("volume_m3 = 452062.0", "volume_m3 = 50000.0");
    let file = write(&dir, "small.toml", &text);
    let out = stratotether(&["solve", path(&file), "--format", "json"]);
    assert_eq!(out.status.code(), Some(1), "{}", stderr(&out));
    let v = json(&out);
    assert_eq!(v["failure"]["reason"], "no_net_lift");
    assert_eq!(v["failure"]["altitude_m"], 30_000.0);
    // Density from the profile, which the envelope does not carry, is bad input.
    let t1 = std::fs::read_to_string(scenario_path("t1")).unwrap();
    let density_text = t1
        .replace("wind/siziwangqi-2019-07-envelope.csv", path(&envelope))
        .replace("series = ", "density = \"profile\"\nseries = ");
    let density = write(&dir, "density.toml", &density_text);
    let out = stratotether(&["solve", path(&density)]);
    assert_eq!(out.status.code(), Some(2));
    let message = stderr(&out);
    assert!(message.contains("density.toml: `wind.density = \"profile\"`"), "names the file and key: {message}");
    assert!(message.contains("siziwangqi-2019-07-envelope.csv has none"), "names the envelope: {message}");
}

#[test]
fn solve_writes_the_profile_csv() {
    let dir = scratch("profile");
    let file = dir.join("profile.csv");
    let out = stratotether(&["solve", "scenarios/t1.toml", "--profile-csv", path(&file), "--quiet"]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let text = std::fs::read_to_string(&file).unwrap();
    let mut lines = text.lines();
    assert!(lines.next().unwrap().starts_with("arc_length_m,east_m,north_m,altitude_m,tension_n"));
    let rows: Vec<Vec<f64>> = lines.map(|l| l.split(',').map(|x| x.parse().unwrap()).collect()).collect();
    assert!(rows.len() > 20);
    assert_eq!(rows[0][3], 30_000.0);
    let last = rows.last().unwrap();
    assert!((last[3] - 1440.0).abs() < 1e-6 && last[1].abs() < 1e-9 && last[2].abs() < 1e-9, "ends on the winch");
}

#[test]
fn design_json_contract_and_max_ksf() {
    let out = stratotether(&["design", "scenarios/t1-design.toml", "--format", "json"]);
    let v = succeeded_json(&out);
    for key in [
        "top_volume_m3",
        "top_mass_kg",
        "middle_volume_m3",
        "middle_mass_kg",
        "middle_tether_length_m",
        "tether_length_m",
        "theta_ground_deg",
        "max_tension_kgf",
        "ksf",
    ] {
        assert!(v[key].as_f64().is_some_and(f64::is_finite), "{key} missing: {v}");
    }
    assert!((v["top_volume_m3"].as_f64().unwrap() - 452_199.0).abs() < 0.0005 * 452_199.0);
    assert!((v["ksf"].as_f64().unwrap() - 3.1).abs() < 1e-6);

    let max = json(&stratotether(&["design", "scenarios/t1-design.toml", "--max-ksf", "--format", "json"]));
    assert!((max["theta_ground_deg"].as_f64().unwrap() - 10.0).abs() < 1e-4);
    let k = max["max_ksf"].as_f64().unwrap();
    assert!(k > 3.1 && k < 4.0, "max K_SF {k}");

    // A K_SF far beyond max K_SF is a clean no-go.
    let out = stratotether(&["design", "scenarios/t1-design.toml", "--ksf", "6", "--format", "json"]);
    assert_eq!(out.status.code(), Some(1));
    let v = json(&out);
    assert_eq!(v["status"], "infeasible");
    assert!(v["reason"].as_str().unwrap().contains("T_z fell to zero"));
}

#[test]
fn compare_reproduces_the_reference_rows() {
    let out = stratotether(&["compare", "--format", "json"]);
    let v = succeeded_json(&out);
    let t1 = v["table_3"].as_array().unwrap().iter().find(|r| r["system"] == "T1").unwrap();
    let thetas: Vec<f64> =
        t1["theta_ground_deg"].as_array().unwrap().iter().map(|p| p[1]["model"].as_f64().unwrap()).collect();
    for (theta, want) in thetas.iter().zip([71.4, 63.7, 52.3, 28.7]) {
        assert!((theta - want).abs() < 0.1, "{theta} vs {want}");
    }
    let s2 = v["table_3"].as_array().unwrap().iter().find(|r| r["system"] == "S2").unwrap();
    assert!(s2["theta_ground_deg"][3][1]["model"].is_null());
    let t2 = v["table_2"].as_array().unwrap().iter().find(|r| r["design"] == "T2 design").unwrap();
    assert!((t2["middle_tether_length_m"]["model"].as_f64().unwrap() - 10_336.0).abs() < 5.0);
    let table = String::from_utf8_lossy(&stratotether(&["compare"]).stdout).into_owned();
    assert!(table.contains("Table 3") && table.contains("71.4 | 71.4") && table.contains("not ECMWF data"), "{table}");
}

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

#[test]
fn bad_scenarios_get_clear_errors_and_exit_2() {
    let dir = scratch("bad");
    let good = std::fs::read_to_string(scenario_path("t1")).unwrap();
    let envelope = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/wind/siziwangqi-2019-07-envelope.csv");
    let good = good.replace("wind/siziwangqi-2019-07-envelope.csv", path(&envelope));
    let cases = [
        ("unknown.toml", good.replace("payload_mass_kg", "payload_kg"), "unknown field `payload_kg`"),
        (
            "negative.toml",
            good.replace("volume_m3 = 14147.0", "volume_m3 = -5.0"),
            "`middle_balloon.volume_m3` = -5 is not valid",
        ),
        ("syntax.toml", good.replace("[mission]", "[mission"), "unclosed table"),
        ("cable.toml", good.replace("diameter_mm = 12.0", "diameter_mm = 9.0"), "no DM20 cable of diameter 9 mm"),
        ("noenv.toml", good.replace(path(&envelope), "missing.csv"), "missing.csv: cannot read"),
    ];
    for (name, text, message) in cases {
        let file = write(&dir, name, &text);
        let out = stratotether(&["solve", path(&file)]);
        assert_eq!(out.status.code(), Some(2), "{name}");
        let err = stderr(&out);
        assert!(err.contains(message), "{name}: {err}");
        assert!(err.contains(name), "{name}: the error names the file: {err}");
        assert!(!err.contains("panicked"), "{err}");
    }
    let out = stratotether(&["solve", "scenarios/nonexistent.toml"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr(&out).contains("scenarios/nonexistent.toml: cannot read"));
}

#[test]
fn bad_envelopes_and_levels_get_clear_errors() {
    let dir = scratch("envelope");
    let unsorted =
        write(&dir, "unsorted.csv", "altitude_m,max_speed_m_s,direction_deg\n0,1,270\n40000,2,270\n30000,2,270\n");
    let out = stratotether(&["solve", "scenarios/t1.toml", "--wind-envelope", path(&unsorted)]);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        stderr(&out)
            .contains("unsorted.csv: wind profile altitudes must increase strictly: 40000 m is followed by 30000 m"),
        "{}",
        stderr(&out)
    );

    let nan = write(&dir, "nan.csv", "altitude_m,max_speed_m_s,direction_deg\n0,1,270\n40000,nan,270\n");
    let err = stderr(&stratotether(&["solve", "scenarios/t1.toml", "--wind-envelope", path(&nan)]));
    assert!(err.contains("nan.csv: line 3: `max_speed_m_s` = `nan` is not a finite number"), "{err}");

    let low = write(&dir, "low.csv", "altitude_m,max_speed_m_s,direction_deg\n0,1,270\n25000,2,270\n");
    let out = stratotether(&["solve", "scenarios/t1.toml", "--wind-envelope", path(&low)]);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        stderr(&out).contains("low.csv: the envelope ends at 25,000 m, below the top balloon's 30,000 m"),
        "{}",
        stderr(&out)
    );

    let out = stratotether(&["solve", "scenarios/t1.toml", "--envelope", "p95"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr(&out).contains("defines no quantile `p95` (it has: max, p70, p80, p90)"), "{}", stderr(&out));
    let out = stratotether(&["solve", "scenarios/t1.toml", "--envelope", "strong"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr(&out).contains("envelope level `strong` is not"));
}

#[test]
fn help_teaches() {
    let out = stratotether(&["--help"]);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("Exit status") && text.contains("stratotether solve scenarios/t1.toml"), "{text}");
    let out = stratotether(&["solve", "--help"]);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("--envelope") && text.contains("p90") && text.contains("--format"), "{text}");
}
