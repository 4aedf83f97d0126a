//! Lift-off and launch screening: physical monotonicity, the middle balloon's join, a failing
//! ascent, the CLI contract and bad input.

use crate::cli::{json, scratch, stderr, stratotether};
use crate::common::{envelope, scenario, G};
use chrono::{TimeDelta, TimeZone, Utc};
use stratotether::launch::liftoff::{lift_off, Ascent, LiftoffSettings};
use stratotether::launch::screen::{launch_windows, screen_launches, LaunchClass, Thresholds};
use stratotether::mission::flight::Mission;
use stratotether::physics::environment::{DensitySource, Environment};
use stratotether::physics::wind::WindProfile;
use stratotether::weather::series::{WindInstant, WindSeries};

fn t1() -> Mission {
    Mission { top_leak_kg_per_day: 0.0, middle_leak_kg_per_day: 0.0, ..scenario("t1").mission().unwrap() }
}

fn ascent(profile: &WindProfile) -> Ascent {
    lift_off(&t1(), &Environment::standard(profile), &LiftoffSettings::default()).unwrap()
}

fn thresholds() -> Thresholds {
    Thresholds { allowable_tension_n: 16_157.0 * G / 3.1, safe_factor: 1.0, marginal_factor: 1.2 }
}

#[test]
fn a_calm_launch_is_safe_and_the_middle_balloon_joins_at_l12() {
    let calm = WindProfile::new(vec![0.0, 40_000.0], vec![0.0; 2], vec![0.0; 2]).unwrap();
    let a = ascent(&calm);
    assert!(a.failure.is_none(), "{:?} after {} steps", a.failure, a.steps.len());
    assert_eq!(a.steps.len(), 286);
    assert_eq!(a.steps.last().unwrap().top_altitude_m, 30_000.0);
    assert_eq!(thresholds().classify(&a), LaunchClass::Safe);
    // In calm air the tether is vertical: the middle balloon joins once the top is L₁₂ up.
    let l12 = t1().system.middle.unwrap().tether_length_below_top_m;
    let join = a.middle_join_altitude_m().unwrap();
    // Located by bisection to 0.05 m: the first altitude found with it on the tether.
    assert!(join > 1440.0 + l12 && join - 0.05 <= 1440.0 + l12, "joins at {join} m");
    assert!(a.steps.iter().all(|s| s.middle_attached == (s.tether_length_m > l12)));
}

#[test]
fn more_wind_never_lowers_the_peak_and_a_strong_jet_peaks_in_the_jet() {
    let e = envelope();
    let peaks: Vec<f64> =
        [0.2, 0.4, 0.6, 0.8, 1.0].iter().map(|&k| ascent(&e.profile(k)).peak().unwrap().max_tension_n).collect();
    assert!(peaks.windows(2).all(|w| w[1] >= w[0]), "peaks {peaks:?}");
    let strong = ascent(&e.max_profile().clone());
    let peak = strong.peak().unwrap();
    assert!(
        (8_000.0..=15_000.0).contains(&peak.top_altitude_m),
        "peak with the top balloon at {} m",
        peak.top_altitude_m
    );
    assert_eq!(thresholds().classify(&strong), LaunchClass::Dangerous);
}

#[test]
fn a_failing_ascent_is_dangerous_and_the_screen_goes_on() {
    let e = envelope();
    let t0 = Utc.with_ymd_and_hms(2019, 7, 1, 0, 0, 0).unwrap();
    let profiles = [0.1, 2.5, 0.1, 0.12];
    let instants = profiles
        .iter()
        .enumerate()
        .map(|(k, &s)| WindInstant { time: t0 + TimeDelta::hours(6 * k as i64), profile: e.profile(s) })
        .collect();
    let series = WindSeries::new(instants).unwrap();
    let launches =
        screen_launches(&t1(), &series, DensitySource::Standard, &LiftoffSettings::default(), &thresholds(), &|| {})
            .unwrap();
    assert_eq!(launches.len(), 4);
    let (top, failure) = launches[1].ascent.failure.expect("2.5 × the maximum wind fails during the ascent");
    assert_eq!(failure.reason.code(), "tether_horizontal");
    assert!(top < 30_000.0);
    assert_eq!(launches[1].class, LaunchClass::Dangerous);
    assert_eq!(
        launches.iter().map(|l| l.class).collect::<Vec<_>>(),
        [LaunchClass::Safe, LaunchClass::Dangerous, LaunchClass::Safe, LaunchClass::Safe]
    );
    let windows = launch_windows(&launches);
    assert_eq!(windows.len(), 2);
    assert_eq!((windows[0].instants, windows[0].start), (2, t0 + TimeDelta::hours(12)));
}

#[test]
fn launch_command_json_contract_csv_mcap_and_detail() {
    let dir = scratch("launch");
    let csv = dir.join("launch.csv");
    let mcap = dir.join("launch.mcap");
    let out = stratotether(&[
        "launch",
        "scenarios/t1.toml",
        "--from",
        "2019-07-14T00:00Z",
        "--to",
        "2019-07-16T00:00Z",
        "--csv",
        csv.to_str().unwrap(),
        "--mcap",
        mcap.to_str().unwrap(),
        "--format",
        "json",
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let v = json(&out);
    let instants = v["instants"].as_array().unwrap();
    assert_eq!(instants.len(), 9);
    for i in instants {
        assert!(
            i["time"].is_string()
                && i["max_tension_kgf"].as_f64().unwrap() > 0.0
                && i["max_tension_top_altitude_m"].as_f64().is_some()
        );
        assert!(["safe", "marginal", "dangerous"].contains(&i["class"].as_str().unwrap()));
    }
    let s = &v["summary"];
    let total = s["safe"].as_u64().unwrap() + s["marginal"].as_u64().unwrap() + s["dangerous"].as_u64().unwrap();
    assert_eq!(total, 9);
    assert!(s["windows"].is_array());
    assert_eq!(std::fs::read_to_string(&csv).unwrap().lines().count(), 10);
    let bytes = std::fs::read(&mcap).unwrap();
    let summary = mcap::Summary::read(&bytes).unwrap().unwrap();
    let steps = summary.stats.unwrap().channel_message_counts.values().copied().max().unwrap();
    // The default coarse scan of 500 m: 58 steps per ascent.
    assert!(steps >= 9 * 58, "every step of every ascent logged: {steps}");

    let out = stratotether(&[
        "launch",
        "scenarios/t1.toml",
        "--detail",
        "2019-07-15T00:00Z",
        "--from",
        "2019-07-15T00:00Z",
        "--to",
        "2019-07-15T00:00Z",
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("ascent through the profile of 2019-07-15T00:00Z") && text.contains("← peak"), "{text}");
}

#[test]
fn launch_bad_input() {
    let out = stratotether(&["launch", "scenarios/t1.toml", "--step-m", "0"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr(&out).contains("--step-m 0: must be a positive number of metres"), "{}", stderr(&out));
    let out = stratotether(&["launch", "scenarios/t1.toml", "--detail", "2019-08-01T00:00Z"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr(&out).contains("no profile at that valid time"));
    let out = stratotether(&["launch", "scenarios/t1.toml", "--marginal-factor", "0.5"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr(&out).contains("--marginal-factor 0.5 is below --safe-factor 1"));
}

/// The classes of the bundled month's hardest profiles (those whose class changed with the step
/// before the peak was located: near a threshold, or peaking on a wind seam between steps) at a
/// coarse step of 100 m and of 1000 m equal those of a plain 10 m scan.
#[test]
fn launch_classes_do_not_depend_on_the_step() {
    let month = stratotether::io::wind_csv::read_wind_csv_path(std::path::Path::new(
        "scenarios/wind/siziwangqi-2019-07-synthetic.csv",
    ))
    .unwrap()
    .0;
    let hard = ["2019-07-01T18:00:00Z", "2019-07-06T00:00:00Z", "2019-07-07T06:00:00Z", "2019-07-09T12:00:00Z"];
    let mut classes_seen = Vec::new();
    for time in hard {
        let instant =
            month.instants().iter().find(|i| i.time.to_rfc3339_opts(chrono::SecondsFormat::Secs, true) == time);
        let environment = Environment::standard(&instant.unwrap().profile);
        let at =
            |step_m| lift_off(&t1(), &environment, &LiftoffSettings { step_m, ..LiftoffSettings::default() }).unwrap();
        // The reference: the largest of the 10 m steps alone, without the located peak.
        let fine = at(10.0);
        let scan = Ascent { located_peak: None, ..fine.clone() };
        let reference = thresholds().classify(&scan);
        let scan_peak = scan.peak().unwrap().max_tension_n;
        for step_m in [100.0, 1000.0] {
            let coarse = at(step_m);
            assert_eq!(thresholds().classify(&coarse), reference, "{time} at {step_m} m");
            // The located peak is at least the 10 m scan's and within 0.1 % of it.
            let peak = coarse.peak().unwrap().max_tension_n;
            assert!(
                peak >= scan_peak * (1.0 - 1e-9) && peak <= scan_peak * (1.0 + 1e-3),
                "{time}: {peak} vs {scan_peak}"
            );
            assert!(coarse.solves < fine.solves / 5, "{} solves", coarse.solves);
        }
        classes_seen.push(reference);
    }
    // The battery covers all three classes.
    for class in [LaunchClass::Safe, LaunchClass::Marginal, LaunchClass::Dangerous] {
        assert!(classes_seen.contains(&class), "{class:?} missing from {classes_seen:?}");
    }
}
