//! Lift-off and launch screening: physical monotonicity, the middle balloon's join, a failing
//! ascent, the CLI contract and bad input.

use crate::cli::{json, scratch, stderr, stratotether, succeeded_json};
use crate::common::{envelope, scenario, G};
use chrono::{TimeDelta, TimeZone, Utc};
use stratotether::dynamics::liftoff::{dynamic_lift_off, DynamicAscent, DynamicLiftoffSettings};
use stratotether::launch::liftoff::{lift_off, Ascent, LiftoffSettings};
use stratotether::launch::screen::{
    launch_windows, screen_launches, screen_launches_with, ClassReason, LaunchClass, LaunchCriteria, LowWinds,
    ScreenSettings, Thresholds,
};
use stratotether::mission::flight::Mission;
use stratotether::physics::environment::{DensitySource, Environment};
use stratotether::physics::equilibrium::{solve_equilibrium, SolveOutcome};
use stratotether::physics::wind::WindProfile;
use stratotether::weather::series::{WindInstant, WindSeries};

fn t1() -> Mission {
    Mission { top_leak_kg_per_day: 0.0, middle_leak_kg_per_day: 0.0, ..scenario("t1").mission().unwrap() }
}

/// T1 with a tether that never breaks (the march does not use F_break): for what the peak search
/// does on the whole ascent; 22 of the bundled month's ascents break the 12 mm tether in the jet.
fn t1_unbreakable() -> Mission {
    let mut m = t1();
    m.system.tether.breaking_force_n = f64::MAX;
    m
}

/// T1's 12 mm DM20 tether's breaking force, N (Table 1: 16,157 kgf).
const F_BREAK_N: f64 = 16_157.0 * G;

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
    // An ascent that breaks the tether peaks where it breaks, at F_break (to the 0.05 m of top
    // altitude its break is located to): 0.8 and 1.0 of the envelope both break it.
    let capped: Vec<f64> = peaks.iter().map(|p| p.min(F_BREAK_N)).collect();
    assert!(capped.windows(2).all(|w| w[1] >= w[0]), "peaks {peaks:?}");
    assert!(peaks[3..].iter().all(|p| *p > F_BREAK_N && *p < F_BREAK_N * (1.0 + 2e-5)), "peaks {peaks:?}");
    let strong = ascent(&e.max_profile().clone());
    let peak = strong.peak().unwrap();
    assert!(
        (8_000.0..=15_000.0).contains(&peak.top_altitude_m),
        "peak with the top balloon at {} m",
        peak.top_altitude_m
    );
    let (break_m, failure) = strong.failure.unwrap();
    assert_eq!(failure.reason.code(), "tether_breaks");
    assert_eq!(break_m, peak.top_altitude_m, "it breaks at its peak, in the jet");
    assert_eq!(thresholds().classify(&strong), LaunchClass::Dangerous);
    // Without breaking, the peak still grows with the wind, in the jet.
    let whole = |k: f64| {
        lift_off(&t1_unbreakable(), &Environment::standard(&e.profile(k)), &LiftoffSettings::default()).unwrap()
    };
    let (at_08, at_10) = (whole(0.8), whole(1.0));
    assert!(at_08.failure.is_none() && at_10.failure.is_none());
    assert!(at_10.peak().unwrap().max_tension_n > at_08.peak().unwrap().max_tension_n);
    assert!((8_000.0..=15_000.0).contains(&at_10.peak().unwrap().top_altitude_m));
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
    // The tether parts in the jet before it could turn horizontal.
    assert_eq!(failure.reason.code(), "tether_breaks");
    assert!(top < 30_000.0);
    assert_eq!(launches[1].class, LaunchClass::Dangerous);
    assert_eq!(launches[1].reason.code(), "tether_breaks");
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
    let v = succeeded_json(&out);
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

/// Over every profile of the bundled month, the classes at a coarse step of 100 m, 500 m (the
/// CLI's default) and 1000 m equal those of a plain 10 m scan (its largest step, no located
/// peak); the located peak is at least the 10 m scan's largest step, within 0.1 % of it, and the
/// same at every step (to 2e-6: a peak on a seam is the same solve; one between seams, at a kink
/// of the curve on 17 July 18:00 and 22 July 06:00, is located to 0.05 m of top altitude, where
/// the tension changes by under 0.5 kgf/m, 0.025 kgf in 19,094). Before the peak was located, the classes of 2019-07-01T18:00,
/// 07-06T00:00, 07-07T06:00 and 07-09T12:00 changed with the step. About 360,000 solves.
#[test]
fn launch_classes_do_not_depend_on_the_step() {
    let month = month();
    let screen = |step_m| {
        let settings = LiftoffSettings { step_m, ..LiftoffSettings::default() };
        screen_launches(&t1(), &month, DensitySource::Standard, &settings, &thresholds(), &|| {}).unwrap()
    };
    let fine = screen(10.0);
    let coarse: Vec<_> = [100.0, 500.0, 1000.0].into_iter().map(|step_m| (step_m, screen(step_m))).collect();
    let mut classes_seen = Vec::new();
    let mut broken = 0;
    for (k, f) in fine.iter().enumerate() {
        // An ascent that breaks the tether: dangerous at every step, broken at the same top
        // altitude (located to 0.05 m between the last held step and the first broken one), at
        // a tension just past F_break.
        if let Some((fine_m, failure)) = f.ascent.failure.filter(|(_, f)| f.reason.code() == "tether_breaks") {
            broken += 1;
            assert_eq!(f.class, LaunchClass::Dangerous);
            for (step_m, launches) in &coarse {
                let c = &launches[k];
                assert_eq!(c.class, LaunchClass::Dangerous, "{} at {step_m} m", f.time);
                let (at_m, at) = c.ascent.failure.unwrap_or_else(|| panic!("{} at {step_m} m: no break", f.time));
                assert_eq!(at.reason.code(), failure.reason.code(), "{} at {step_m} m", f.time);
                assert!((at_m - fine_m).abs() < 0.1, "{} at {step_m} m: breaks at {at_m} vs {fine_m} m", f.time);
                let peak = c.ascent.peak().unwrap().max_tension_n;
                assert!(peak > F_BREAK_N && peak < F_BREAK_N * (1.0 + 2e-5), "{} at {step_m} m: {peak}", f.time);
            }
            classes_seen.push(f.class);
            continue;
        }
        // The reference: the largest of the 10 m steps alone, without the located peak.
        let scan = Ascent { located_peak: None, ..f.ascent.clone() };
        let reference = thresholds().classify(&scan);
        let scan_peak = scan.peak().unwrap().max_tension_n;
        let located = f.ascent.peak().unwrap().max_tension_n;
        for (step_m, launches) in &coarse {
            let c = &launches[k];
            assert_eq!(c.class, reference, "{} at {step_m} m", f.time);
            let peak = c.ascent.peak().unwrap().max_tension_n;
            assert!(
                peak >= scan_peak * (1.0 - 1e-9) && peak <= scan_peak * (1.0 + 1e-3),
                "{} at {step_m} m: {peak} vs {scan_peak}",
                f.time
            );
            assert!((peak / located - 1.0).abs() < 2e-6, "{} at {step_m} m: {peak} vs {located} at 10 m", f.time);
            assert!(c.ascent.solves < f.ascent.solves / 5, "{} solves", c.ascent.solves);
        }
        classes_seen.push(reference);
    }
    assert_eq!(broken, 22, "ascents of the month that break the tether");
    // The month covers all three classes.
    for class in [LaunchClass::Safe, LaunchClass::Marginal, LaunchClass::Dangerous] {
        assert!(classes_seen.contains(&class), "{class:?} missing");
    }
}

/// The located peak, the middle balloon's join and the solves a 500 m scan takes per ascent on
/// the bundled month: a peak on a seam (121 of the 124) costs two solves besides the scan's and
/// the seams near the largest tension, the join about four (bisection took fourteen).
#[test]
fn the_located_peak_costs_a_few_solves_per_ascent() {
    let settings = LiftoffSettings { step_m: 500.0, ..LiftoffSettings::default() };
    let launches =
        screen_launches(&t1_unbreakable(), &month(), DensitySource::Standard, &settings, &thresholds(), &|| {})
            .unwrap();
    let steps: usize = launches.iter().map(|l| l.ascent.steps.len()).sum();
    let solves: usize = launches.iter().map(|l| l.ascent.solves).sum();
    assert_eq!(steps, 124 * 58);
    let search = (solves - steps) as f64 / 124.0;
    // 172 solves per ascent before (114 of them searching); now about 19.
    assert!(search < 25.0, "{search} search solves per ascent");
    // The join is located to 0.05 m: the middle balloon is on the tether there, not 0.05 m lower.
    let m = t1();
    let month = month();
    let solver = LiftoffSettings::default().solver;
    for (l, instant) in launches.iter().zip(month.instants()) {
        let join_m = l.ascent.middle_join_altitude_m().unwrap();
        let environment = Environment::standard(&instant.profile);
        let attached = |top_m| match solve_equilibrium(&m.system, &environment, top_m, m.ground_altitude_m, &solver) {
            Ok(SolveOutcome::Held(s)) => s.middle.is_some(),
            other => panic!("{}: {other:?}", l.time),
        };
        assert!(attached(join_m) && !attached(join_m - 0.05), "{}: joins at {join_m} m", l.time);
    }
}

fn month() -> WindSeries {
    stratotether::io::wind_csv::read_wind_csv_path(std::path::Path::new(
        "scenarios/wind/siziwangqi-2019-07-synthetic.csv",
    ))
    .unwrap()
    .0
}

fn month_profile(time: &str) -> WindProfile {
    let m = month();
    let i = m.instants().iter().find(|i| i.time.to_rfc3339_opts(chrono::SecondsFormat::Secs, true) == time);
    i.unwrap().profile.clone()
}

/// A T1 lift-off through `profile` with segments up to `max_segment_length_m` and the default
/// implicit step scaled by `step_factor` (its transverse Courant number times the factor).
fn dynamic(profile: &WindProfile, max_segment_length_m: f64, step_factor: f64) -> DynamicAscent {
    let mut settings = DynamicLiftoffSettings { max_segment_length_m, ..Default::default() };
    settings.integration.transverse_courant_number *= step_factor;
    let m = t1();
    dynamic_lift_off(&m.system, m.ground_altitude_m, m.target_altitude_m, &Environment::standard(profile), &settings)
        .unwrap()
}

/// Convergence of one T1 lift-off through the jet of 3 July 12:00 (its peak with both balloons
/// on comes as the top crosses the jet): the peak changes by under 1 % from segments of 1,000 m to
/// 500 m (N to 2N) and from Δt to Δt/2 (the implicit step's Courant number halved).
#[test]
fn dynamic_lift_off_peak_converges_in_segments_and_time_step() {
    let profile = month_profile("2019-07-03T12:00:00Z");
    let base = dynamic(&profile, 1000.0, 1.0);
    let fine = dynamic(&profile, 500.0, 1.0);
    let short = dynamic(&profile, 1000.0, 0.5);
    assert!(base.failure.is_none() && fine.segments == 2 * base.segments, "{base:?} / {fine:?}");
    let peak = |a: &DynamicAscent| a.peak_with_middle.unwrap().tension_n;
    println!(
        "peak with both balloons: {:.1} kgf; 2N {:.1}; Δt/2 {:.1}",
        peak(&base) / G,
        peak(&fine) / G,
        peak(&short) / G
    );
    for (what, other) in [("N → 2N", &fine), ("Δt → Δt/2", &short)] {
        let change = (peak(other) / peak(&base) - 1.0).abs();
        assert!(change < 0.01, "{what}: {} → {} kgf", peak(&base) / G, peak(other) / G);
        let overall = (other.peak.unwrap().tension_n / base.peak.unwrap().tension_n - 1.0).abs();
        assert!(overall < 0.01, "{what}: overall peak changes by {overall}");
    }
    // The peak is in the jet with both balloons on, and well below the quasi-static one (the
    // tether is carried along by the jet while the balloons cross it at 5 m/s).
    let p = base.peak_with_middle.unwrap();
    assert!((10_000.0..=16_000.0).contains(&p.top_altitude_m), "{p:?}");
    let quasi = ascent(&profile).peak().unwrap().max_tension_n;
    assert!(p.tension_n < 0.9 * quasi && p.tension_n > 0.6 * quasi, "{} vs {} kgf", p.tension_n / G, quasi / G);
    assert!(base.highest_top_altitude_m >= 30_000.0 && base.duration_s > 5_000.0);
}

/// In calm air the dynamic lift-off climbs at the payout rate: the largest tension is the start's
/// (the top balloon's free lift less 200 m of cable, as the quasi-static first step) or, as here,
/// the braking at the target, where the balloons stop climbing and their drag no longer holds
/// back their lift (0.5 % above it), the middle balloon joins when L₁₂ is paid out, and a slower
/// payout takes proportionally longer.
#[test]
fn a_calm_dynamic_lift_off_climbs_at_the_payout_rate() {
    let calm = WindProfile::new(vec![0.0, 40_000.0], vec![0.0; 2], vec![0.0; 2]).unwrap();
    let a = dynamic(&calm, 1000.0, 1.0);
    assert!(a.failure.is_none(), "{a:?}");
    let l12 = t1().system.middle.unwrap().tether_length_below_top_m;
    let join = a.middle_join_top_altitude_m.unwrap();
    // Vertical, and stretched by T/EA ≈ 0.9 % at 4,900 kgf: the top is L₁₂ (plus 2–7 m) above the
    // winch, stretched.
    assert!(join > 1440.0 + l12 && join < 1440.0 + l12 * 1.01 + 10.0, "joins at {join} m, L12 {l12}");
    let start = lift_off(
        &t1(),
        &Environment::standard(&calm),
        &LiftoffSettings { step_m: 200.0, ..LiftoffSettings::default() },
    )
    .unwrap();
    let first = start.steps[0].max_tension_n;
    let peak = a.peak.unwrap();
    println!("peak {peak:?}; quasi-static first step {} kgf", first / G);
    let ratio = peak.tension_n / first;
    assert!((0.998..1.01).contains(&ratio), "{} vs {} kgf", peak.tension_n / G, first / G);
    assert!(peak.time_s == 0.0 || peak.top_altitude_m >= 30_000.0, "{peak:?}");
    // 28.6 km of climb at 5 m/s (≈ 5,700 s) plus acceleration, braking and 120 s of settling.
    assert!((5_700.0..6_300.0).contains(&a.duration_s), "{} s", a.duration_s);
}

#[test]
fn wind_limits_make_a_launch_dangerous_whatever_its_tension() {
    let calm = WindProfile::new(vec![1440.0, 1800.0, 40_000.0], vec![3.0, 6.0, 0.0], vec![0.0; 3]).unwrap();
    let environment = Environment::standard(&calm);
    let criteria = LaunchCriteria { max_surface_wind_m_s: Some(4.0), ..LaunchCriteria::default() };
    let winds = LowWinds::of(&environment, 1440.0, &criteria);
    assert_eq!(winds.surface_m_s, 3.0);
    // 300 m up the linear profile: 3 + 3·300/360 = 5.5 m/s.
    assert!((winds.low_level_m_s - 5.5).abs() < 1e-9, "{winds:?}");
    let t = thresholds();
    let peak = Some(0.5 * t.allowable_tension_n);
    assert_eq!(t.classify_launch(peak, false, &winds, &criteria).0, LaunchClass::Safe);
    let low = LaunchCriteria { max_low_level_wind_m_s: Some(5.0), ..criteria };
    let (class, reason) = t.classify_launch(peak, false, &winds, &low);
    assert_eq!(class, LaunchClass::Dangerous);
    assert_eq!(reason, ClassReason::LowLevelWind { wind_m_s: winds.low_level_m_s, limit_m_s: 5.0, height_m: 300.0 });
    let strict = LaunchCriteria { max_surface_wind_m_s: Some(2.5), ..low };
    assert_eq!(t.classify_launch(peak, false, &winds, &strict).1.code(), "surface_wind");
    // The screen honours them: a window of safe instants breaks where a wind limit is broken.
    let month = month();
    let days: Vec<WindInstant> = month.instants()[56..60].to_vec();
    let series = WindSeries::new(days).unwrap();
    let mut settings = ScreenSettings::default();
    let tension_only = screen_launches_with(&t1(), &series, DensitySource::Standard, &settings, &t, &|| {}).unwrap();
    assert!(tension_only.iter().all(|l| l.class == LaunchClass::Safe && l.reason.code() == "tension"));
    let surface: Vec<f64> = tension_only.iter().map(|l| l.winds.surface_m_s).collect();
    let limit = surface.iter().cloned().fold(f64::INFINITY, f64::min) + 1e-6;
    settings.criteria.max_surface_wind_m_s = Some(limit);
    let held = screen_launches_with(&t1(), &series, DensitySource::Standard, &settings, &t, &|| {}).unwrap();
    for (l, w) in held.iter().zip(&surface) {
        let broken = *w > limit;
        assert_eq!(l.class == LaunchClass::Dangerous, broken, "{l:?}");
        assert_eq!(l.reason.code() == "surface_wind", broken);
    }
    assert!(launch_windows(&held).iter().all(|w| w.instants < 4));
}

#[test]
fn launch_dynamic_command_json_csv_and_bad_input() {
    let dir = scratch("launch-dynamic");
    let csv = dir.join("dynamic.csv");
    let args = ["launch", "scenarios/t1.toml", "--dynamic", "--from", "2019-07-16T06:00Z", "--to", "2019-07-16T12:00Z"];
    let out = stratotether(&[&args[..], &["--format", "json", "--csv", csv.to_str().unwrap()]].concat());
    assert!(out.status.success(), "{}", stderr(&out));
    let v = json(&out);
    let instants = v["instants"].as_array().unwrap();
    assert_eq!(instants.len(), 2);
    for i in instants {
        let (dynamic, quasi) =
            (i["max_tension_kgf"].as_f64().unwrap(), i["quasi_static_max_tension_kgf"].as_f64().unwrap());
        assert!(dynamic > 4_000.0 && dynamic < quasi, "{i}");
        assert_eq!(i["class_reason"], "tension");
        assert!(i["dynamic_segments"].as_u64().unwrap() >= 33);
    }
    assert_eq!(v["summary"]["dynamic"]["payout_rate_m_s"], 5.0);
    let rows = std::fs::read_to_string(&csv).unwrap();
    assert!(rows.lines().next().unwrap().contains("quasi_static_max_tension_kgf,class,class_reason"), "{rows}");
    assert_eq!(rows.lines().count(), 3);
    // Bad input names the key and exits 2.
    for (flag, value, message) in [
        ("--payout-rate-m-s", "-1", "--payout-rate-m-s -1: must be a positive number of m/s"),
        ("--payout-rate-m-s", "NaN", "--payout-rate-m-s NaN"),
        ("--max-segment-m", "0", "max_segment_length_m"),
    ] {
        let out = stratotether(&[&args[..], &[flag, value]].concat());
        assert_eq!(out.status.code(), Some(2), "{flag} {value}");
        assert!(stderr(&out).contains(message), "{}", stderr(&out));
    }
    let bad = dir.join("bad.toml");
    let t1 = std::fs::read_to_string("scenarios/t1.toml").unwrap();
    let wind_dir = format!("\"{}/scenarios/wind/", env!("CARGO_MANIFEST_DIR"));
    let t1 = t1.replace("\"wind/", &wind_dir).replace("[site]", "[launch]\npayout_acceleration_m_s2 = -0.1\n\n[site]");
    std::fs::write(&bad, t1).unwrap();
    let out = stratotether(&["launch", bad.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr(&out).contains("launch.payout_acceleration_m_s2"), "{}", stderr(&out));
}

/// The operator's options of the dynamic screen from the command line: the optimiser's schedule
/// flown again with `--payout-schedule` gives its peak; turbulence reports its spread and classes
/// by its percentile; the held profile differs from the wind changing in time; the detail prints
/// the motion and logs it.
#[test]
fn launch_dynamic_operator_options() {
    let dir = scratch("launch-dynamic-options");
    let from = ["launch", "scenarios/t1.toml", "--dynamic", "--from", "2019-07-03T12:00Z"];
    let one = [&from[..], &["--to", "2019-07-03T12:00Z"]].concat();
    let run_to = |to: &str, extra: &[&str]| {
        let v = succeeded_json(&stratotether(&[&from[..], &["--to", to], extra, &["--format", "json"]].concat()));
        v["instants"][0].clone()
    };
    let run = |extra: &[&str]| run_to("2019-07-03T12:00Z", extra);
    let optimized = run(&["--optimize-payout"]);
    let schedule = optimized["payout_schedule"].as_str().unwrap().to_string();
    let (best, given) = (
        optimized["optimized_max_tension_kgf"].as_f64().unwrap(),
        optimized["dynamic_laminar_max_tension_kgf"].as_f64().unwrap(),
    );
    assert_eq!(optimized["max_tension_kgf"].as_f64().unwrap(), best);
    assert!(best < 0.9 * given, "the optimum {best} kgf against {given} kgf at 5 m/s");
    assert!(optimized["top_climb_mean_m_s"].as_f64().unwrap() > 0.0);
    // The schedule's top rate is within the optimiser's 10 m/s, which the winch must allow.
    let again = run(&["--payout-schedule", &schedule, "--payout-rate-m-s", "10"]);
    assert_eq!(again["max_tension_kgf"].as_f64().unwrap(), best, "{schedule}");

    let turbulent = run(&["--turbulence", "moderate", "--turbulence-seeds", "4", "--turbulence-percentile", "50"]);
    let (p50, p95) =
        (turbulent["turbulent_p50_kgf"].as_f64().unwrap(), turbulent["turbulent_p95_kgf"].as_f64().unwrap());
    assert!(p50 <= p95 && p50 > 0.9 * given, "{p50} {p95} {given}");
    assert_eq!(turbulent["max_tension_kgf"].as_f64().unwrap(), p50);
    assert_eq!(turbulent["dynamic_laminar_max_tension_kgf"].as_f64().unwrap(), given);

    // One profile alone is held either way; with the next one the wind changes during the climb.
    let changing = run_to("2019-07-03T18:00Z", &[]);
    let steady = run_to("2019-07-03T18:00Z", &["--steady-wind"]);
    assert_eq!(steady["max_tension_kgf"].as_f64().unwrap(), given);
    assert_ne!(changing["max_tension_kgf"].as_f64().unwrap(), given);

    let mcap = dir.join("liftoff.mcap");
    let out = stratotether(&[&one[..], &["--detail", "2019-07-03T12:00Z", "--mcap", mcap.to_str().unwrap()]].concat());
    assert!(out.status.success(), "{}", stderr(&out));
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("dynamic lift-off from 2019-07-03T12:00Z") && text.contains("peak "), "{text}");
    let bytes = std::fs::read(&mcap).unwrap();
    let topics: std::collections::BTreeSet<String> =
        mcap::MessageStream::new(&bytes).unwrap().map(|m| m.unwrap().channel.topic.clone()).collect();
    assert!(topics.contains("/tether/scene") && topics.contains("/mission/state"), "{topics:?}");

    for (extra, message) in [
        (&["--turbulence", "gusty"][..], "--turbulence gusty"),
        (&["--payout-schedule", "8000:7,30000:5"][..], "--payout-schedule"),
        (&["--mcap", "x.mcap"][..], "--detail TIME"),
    ] {
        let out = stratotether(&[&one[..], extra].concat());
        assert_eq!(out.status.code(), Some(2), "{extra:?}");
        assert!(stderr(&out).contains(message), "{}", stderr(&out));
    }
}
