//! Ensemble replays on the ensemble fixture (tests/data/era5/euroc-ensemble.nc: member 0 is real
//! ERA5 data, members 1 and 2 synthetic u ± 1 m/s): `replay --members all`'s per-instant spread
//! equals the min/median/max computed here from three separate `replay --member N` runs.

use crate::cli::{json, scratch, stderr, stratotether};
use serde_json::Value;

const WIND: &str = "tests/data/era5/euroc-ensemble.nc";
const QUANTITIES: [&str; 4] = ["max_tension_kgf", "ksf", "theta_ground_deg", "middle_altitude_m"];

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-9 * a.abs().max(b.abs()).max(1.0)
}

fn min_median_max(mut v: Vec<f64>) -> [f64; 3] {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    let median = if n % 2 == 1 { v[n / 2] } else { 0.5 * (v[n / 2 - 1] + v[n / 2]) };
    [v[0], median, v[n - 1]]
}

#[test]
fn replay_members_all_spread_equals_separate_member_replays() {
    let dir = scratch("ensemble-replay");
    let csv = dir.join("spread.csv");
    let mcap = dir.join("spread.mcap");
    let run = stratotether(&[
        "--format",
        "json",
        "replay",
        "scenarios/euroc.toml",
        "--wind",
        WIND,
        "--members",
        "all",
        "--csv",
        csv.to_str().unwrap(),
        "-o",
        mcap.to_str().unwrap(),
    ]);
    assert_eq!(run.status.code(), Some(0), "{}", stderr(&run));
    let all = json(&run);
    let ensemble = &all["ensemble"];
    assert_eq!(ensemble["members"], serde_json::json!([0, 1, 2]));
    let spread = ensemble["spread"].as_array().unwrap();
    assert_eq!(spread.len(), 3);

    // Three separate replays, one per member.
    let members: Vec<Vec<Value>> = (0..3)
        .map(|m| {
            let out = dir.join(format!("m{m}.mcap"));
            let run = stratotether(&[
                "--format",
                "json",
                "replay",
                "scenarios/euroc.toml",
                "--wind",
                WIND,
                "--member",
                &m.to_string(),
                "-o",
                out.to_str().unwrap(),
            ]);
            assert_eq!(run.status.code(), Some(0), "{}", stderr(&run));
            json(&run)["instants"].as_array().unwrap().clone()
        })
        .collect();
    let csv_text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = csv_text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), 3);
    for (k, instant) in spread.iter().enumerate() {
        assert_eq!(instant["held"], 3);
        assert_eq!(instant["members"], 3);
        for q in QUANTITIES {
            let values: Vec<f64> = members.iter().map(|m| m[k][q].as_f64().unwrap()).collect();
            let expected = min_median_max(values.clone());
            // The members truly differ: a spread that took one member's value would fail.
            assert!(expected[2] > expected[0], "{q} at {k}: {values:?}");
            for (i, stat) in ["min", "median", "max"].iter().enumerate() {
                let got = instant[q][stat].as_f64().unwrap();
                assert!(close(got, expected[i]), "{q} {stat} at instant {k}: {got} vs {expected:?}");
                let column = header.iter().position(|h| *h == format!("{q}_{stat}")).unwrap();
                let in_csv: f64 = rows[k][column].parse().unwrap();
                assert!(close(in_csv, expected[i]), "CSV {q}_{stat} at {k}: {in_csv} vs {expected:?}");
            }
        }
    }
    // A file without members is refused clearly.
    let run = stratotether(&[
        "replay",
        "scenarios/euroc.toml",
        "--wind",
        "tests/data/era5/euroc-sample-decoded.nc",
        "--members",
        "all",
        "--csv",
        dir.join("none.csv").to_str().unwrap(),
    ]);
    assert_eq!(run.status.code(), Some(2), "{}", stderr(&run));
    assert!(stderr(&run).contains("holds no ensemble members"), "{}", stderr(&run));
    assert!(!dir.join("none.csv").exists(), "no CSV from a refused run");
    // The MCAP log holds the same spread, and every member's values, at the valid times.
    assert_eq!(all["mcap"], mcap.to_str().unwrap());
    let bytes = std::fs::read(&mcap).unwrap();
    let mut logged: Vec<(u64, Value)> = Vec::new();
    let mut per_member = 0;
    for message in mcap::MessageStream::new(&bytes).unwrap() {
        let message = message.unwrap();
        let value: Value = serde_json::from_slice(&message.data).unwrap();
        match message.channel.topic.as_str() {
            "/ensemble/spread" => logged.push((message.log_time, value)),
            "/ensemble/member" => {
                let (m, k) = (value["member"].as_u64().unwrap() as usize, per_member / 3);
                assert_eq!(value["max_tension_kgf"], members[m][k]["max_tension_kgf"]);
                per_member += 1;
            }
            other => panic!("unexpected topic {other}"),
        }
    }
    assert_eq!(per_member, 9);
    assert_eq!(logged.len(), 3);
    assert_eq!(all["mcap_messages"], 12);
    for ((log_time, value), instant) in logged.iter().zip(spread) {
        let time = chrono::DateTime::parse_from_rfc3339(instant["time"].as_str().unwrap()).unwrap();
        assert_eq!(*log_time as i64, time.timestamp_nanos_opt().unwrap());
        for q in QUANTITIES {
            assert_eq!(value[q], instant[q], "{q}");
        }
        assert_eq!(value["held"], 3);
    }
}

#[test]
fn launch_members_all_safe_fraction_equals_separate_member_launches() {
    // Factors between the members' peak ratios (about 1.76 … 2.19 of the allowable), so the
    // members disagree at some profiles.
    let factors = ["--safe-factor", "1.97", "--marginal-factor", "2.15"];
    let launch = |extra: &[&str]| {
        let mut a = vec!["--format", "json", "launch", "scenarios/euroc.toml", "--wind", WIND];
        a.extend_from_slice(&factors);
        a.extend_from_slice(extra);
        let run = stratotether(&a);
        assert_eq!(run.status.code(), Some(0), "{}", stderr(&run));
        json(&run)
    };
    // The quasi-static screen, then the dynamic one: each member's classes as its own screen's.
    for mode in [&[][..], &["--dynamic"][..]] {
        let all = launch(&[mode, &["--members", "all"]].concat());
        let classes: Vec<Vec<String>> = (0..3)
            .map(|m| {
                launch(&[mode, &["--member", &m.to_string()]].concat())["instants"]
                    .as_array()
                    .unwrap()
                    .iter()
                    .map(|i| i["class"].as_str().unwrap().to_string())
                    .collect()
            })
            .collect();
        let profiles = all["profiles"].as_array().unwrap();
        assert_eq!(profiles.len(), 3);
        let mut split = false;
        for (k, p) in profiles.iter().enumerate() {
            let count = |c: &str| classes.iter().filter(|m| m[k] == c).count() as u64;
            assert_eq!(p["members"], 3);
            assert_eq!(p["safe"].as_u64().unwrap(), count("safe"), "{mode:?} profile {k}");
            assert_eq!(p["marginal"].as_u64().unwrap(), count("marginal"), "{mode:?} profile {k}");
            assert_eq!(p["dangerous"].as_u64().unwrap(), count("dangerous"), "{mode:?} profile {k}");
            let fraction = p["safe_fraction"].as_f64().unwrap();
            assert!(close(fraction, count("safe") as f64 / 3.0), "{mode:?} profile {k}: {fraction}");
            split |= fraction > 0.0 && fraction < 1.0;
        }
        assert!(split || !mode.is_empty(), "the members should disagree at some profile: {profiles:?}");
    }
}

#[test]
fn launch_members_all_honours_the_scenario_s_launch_wind_limits() {
    // The ensemble screen runs the single-member screen's settings, `[launch]` wind limits
    // included: a surface-wind limit between the members' surface winds makes exactly the
    // member-profiles above it dangerous, in `--members all` as in `--member N`.
    let root = env!("CARGO_MANIFEST_DIR");
    // Factors at which every profile is safe by its tension: only the limit makes one dangerous.
    let launch = |scenario: &str, extra: &[&str]| {
        let base =
            ["--format", "json", "launch", scenario, "--wind", WIND, "--safe-factor", "3", "--marginal-factor", "4"];
        let run = stratotether(&[&base[..], extra].concat());
        assert_eq!(run.status.code(), Some(0), "{}", stderr(&run));
        json(&run)
    };
    let instants = |v: &Value| v["instants"].as_array().unwrap().clone();
    let plain: Vec<Vec<Value>> =
        (0..3).map(|m| instants(&launch("scenarios/euroc.toml", &["--member", &m.to_string()]))).collect();
    let winds: Vec<f64> = plain.iter().flatten().map(|i| i["surface_wind_m_s"].as_f64().unwrap()).collect();
    let limit = min_median_max(winds.clone())[1];
    let above = winds.iter().filter(|&&w| w > limit).count();
    assert!(above > 0 && above < winds.len(), "the limit {limit} m/s splits the surface winds {winds:?}");
    let dir = scratch("ensemble-launch-limits");
    let scenario = dir.join("limited.toml");
    let text = std::fs::read_to_string(format!("{root}/scenarios/euroc.toml")).unwrap();
    let text = text.replace("\"wind/", &format!("\"{root}/scenarios/wind/")).replace("\"../", &format!("\"{root}/"));
    std::fs::write(&scenario, format!("{text}\n[launch]\nmax_surface_wind_m_s = {limit}\n")).unwrap();
    let scenario = scenario.to_str().unwrap();
    let limited: Vec<Vec<Value>> = (0..3).map(|m| instants(&launch(scenario, &["--member", &m.to_string()]))).collect();
    for (member, (with, without)) in limited.iter().zip(&plain).enumerate() {
        for (i, j) in with.iter().zip(without) {
            let wind = j["surface_wind_m_s"].as_f64().unwrap();
            assert_eq!(j["class"], "safe", "member {member} without the limit: {j}");
            let (class, reason) = if wind > limit { ("dangerous", "surface_wind") } else { ("safe", "tension") };
            assert_eq!(
                (&i["class"], &i["class_reason"]),
                (&class.into(), &reason.into()),
                "member {member} at {wind} m/s against {limit}: {i}"
            );
        }
    }
    let (all_plain, all_limited) =
        (launch("scenarios/euroc.toml", &["--members", "all"]), launch(scenario, &["--members", "all"]));
    let dangerous =
        |v: &Value| v["profiles"].as_array().unwrap().iter().map(|p| p["dangerous"].as_u64().unwrap()).sum::<u64>();
    assert_eq!((dangerous(&all_plain), dangerous(&all_limited)), (0, above as u64), "{all_limited}");
    for (k, p) in all_limited["profiles"].as_array().unwrap().iter().enumerate() {
        for class in ["safe", "marginal", "dangerous"] {
            let count = limited.iter().filter(|m| m[k]["class"] == class).count() as u64;
            assert_eq!(p[class].as_u64().unwrap(), count, "profile {k}, {class}: {p}");
        }
    }
}
