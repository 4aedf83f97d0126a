//! The sensitivity studies: the paper's qualitative findings where the model shows them, the
//! Fig. 15 range, infeasible points with reasons, and the sweep/table4 commands.

use crate::cli::{json, scratch, stderr, stratotether, succeeded_json};
use crate::common::{envelope, scenario};
use stratotether::design::sweep::{sweep, Stage, SweepBase, SweepParameter, SweepPoint, WindDirection};
use stratotether::design::table4::{table4, table4_points, Trend};
use stratotether::weather::envelope::WindEnvelope;

fn t1_base(envelope: &WindEnvelope, direction: WindDirection) -> SweepBase<'_> {
    let s = scenario("t1");
    SweepBase {
        design: s.design,
        ground_altitude_m: 1440.0,
        flight: s.flight.as_ref().map(|f| (f.system, f.target_altitude_m)),
        envelope,
        direction,
        density: s.density,
        solver: s.solver,
        max_ksf_ground_angle_deg: 10.0,
    }
}

fn run(
    envelope: &WindEnvelope,
    parameter: SweepParameter,
    stage: Stage,
    direction: WindDirection,
    values: &[f64],
) -> Vec<SweepPoint> {
    sweep(&t1_base(envelope, direction), parameter, stage, values, &|| {}).unwrap()
}

fn max_ksf(points: &[SweepPoint]) -> Vec<f64> {
    points
        .iter()
        .map(|p| p.max_ksf.unwrap_or_else(|| panic!("no max K_SF at {}: {:?}", p.value, p.max_ksf_reason)))
        .collect()
}

fn increasing(x: &[f64]) -> bool {
    x.windows(2).all(|w| w[1] > w[0])
}

fn decreasing(x: &[f64]) -> bool {
    x.windows(2).all(|w| w[1] < w[0])
}

#[test]
fn max_ksf_grows_with_tether_diameter_over_the_fig_15_range() {
    let e = envelope();
    let points = run(&e, SweepParameter::Diameter, Stage::Design, WindDirection::Actual, &[6.0, 8.0, 10.0, 12.0, 15.0]);
    let k = max_ksf(&points);
    assert!(increasing(&k), "{k:?}");
    assert!((k[0] - 2.5).abs() < 0.1, "max K_SF at 6 mm: {}", k[0]);
    assert!((k[4] - 3.8).abs() < 0.1, "max K_SF at 15 mm: {}", k[4]);
    // A 6 mm tether cannot be designed for K_SF 3.1: an infeasible point with its reason.
    assert_eq!(points[0].status, "infeasible");
    assert!(points[0].reason.as_deref().unwrap().contains("T_z fell to zero"));
    assert!(points[0].top_volume_m3.is_none() && points[0].theta_ground_deg.is_none());
    // The top balloon grows with the diameter; the middle balloon stays an order of magnitude smaller.
    let top: Vec<f64> = points.iter().filter_map(|p| p.max_ksf_top_volume_m3).collect();
    assert!(increasing(&top));
    assert!(points
        .iter()
        .filter_map(|p| Some(p.max_ksf_top_volume_m3? / p.max_ksf_middle_volume_m3?))
        .all(|r| r > 10.0));
}

#[test]
fn design_stage_coefficients_act_as_the_paper_says() {
    let e = envelope();
    let cn = max_ksf(&run(
        &e,
        SweepParameter::TetherDrag,
        Stage::Design,
        WindDirection::Actual,
        &[0.8, 1.0, 1.17, 1.4, 1.6],
    ));
    assert!(decreasing(&cn), "max K_SF falls with C_n: {cn:?}");
    let cbd = max_ksf(&run(
        &e,
        SweepParameter::BalloonDrag,
        Stage::Design,
        WindDirection::Actual,
        &[0.2, 0.4, 0.53, 0.8, 1.2],
    ));
    assert!(increasing(&cbd), "max K_SF grows with C_bd: {cbd:?}");
    let cbl_points = run(&e, SweepParameter::BalloonLift, Stage::Design, WindDirection::Actual, &[0.0, 0.1, 0.2, 0.3]);
    let cbl = max_ksf(&cbl_points);
    let spread = (cbl.iter().copied().fold(f64::MIN, f64::max) - cbl.iter().copied().fold(f64::MAX, f64::min)) / cbl[0];
    assert!(spread < 0.02, "C_bl hardly changes max K_SF: {cbl:?}");
    // … and a smaller C_bl is made up by a larger top balloon (Fig. 26).
    let top: Vec<f64> = cbl_points.iter().map(|p| p.top_volume_m3.unwrap()).collect();
    assert!(decreasing(&top));
}

#[test]
fn fig_13_tandem_beats_single_and_opposite_winds_beat_a_constant_direction() {
    let e = envelope();
    let altitudes: Vec<f64> = (0..=8).map(|k| 22_000.0 + 1000.0 * k as f64).collect();
    let actual = run(&e, SweepParameter::Altitude, Stage::Design, WindDirection::Actual, &altitudes);
    let constant = run(&e, SweepParameter::Altitude, Stage::Design, WindDirection::Constant(270.0), &altitudes);
    for (a, c) in actual.iter().zip(&constant) {
        let (tandem, single) = (a.max_ksf.unwrap(), a.max_ksf_single.unwrap());
        let (tandem_c, single_c) = (c.max_ksf.unwrap(), c.max_ksf_single.unwrap());
        assert!(tandem > single && tandem_c > single_c, "tandem beats single at {} m", a.value);
        assert!(tandem > tandem_c && single > single_c, "opposite winds beat a constant direction at {} m", a.value);
    }
    let single_constant: Vec<f64> = constant.iter().map(|p| p.max_ksf_single.unwrap()).collect();
    assert!(decreasing(&single_constant), "single, constant direction: falls with altitude {single_constant:?}");
    // Below the middle balloon's altitude the tandem is infeasible, with its reason; the single still counts.
    let low = run(&e, SweepParameter::Altitude, Stage::Design, WindDirection::Actual, &[19_000.0]);
    assert_eq!(low[0].status, "infeasible");
    assert!(low[0].max_ksf_single.is_some());
}

#[test]
fn flight_stage_coefficients_act_as_the_paper_says() {
    let e = envelope();
    let cn = run(&e, SweepParameter::TetherDrag, Stage::Flight, WindDirection::Actual, &[0.9, 1.17, 1.4]);
    let tension: Vec<f64> = cn.iter().map(|p| p.max_tension_kgf.unwrap()).collect();
    assert!(
        (tension[0] - tension[2]).abs() < 1e-6 * tension[0],
        "C_n leaves the maximum tension (at the top balloon) alone"
    );
    let theta: Vec<f64> = cn.iter().map(|p| p.theta_ground_deg.unwrap()).collect();
    let length: Vec<f64> = cn.iter().map(|p| p.tether_length_m.unwrap()).collect();
    assert!(decreasing(&theta) && increasing(&length), "less tether drag: steeper, shorter tether");
    assert_eq!(cn[1].profile_east_m.as_ref().unwrap().len(), cn[1].profile_altitude_m.as_ref().unwrap().len());
    for parameter in [SweepParameter::BalloonDrag, SweepParameter::BalloonLift] {
        let points = run(&e, parameter, Stage::Flight, WindDirection::Actual, &[0.05, 0.1, 0.3, 0.6]);
        let tension: Vec<f64> = points.iter().map(|p| p.max_tension_kgf.unwrap()).collect();
        let theta: Vec<f64> = points.iter().map(|p| p.theta_ground_deg.unwrap()).collect();
        assert!(increasing(&tension) && increasing(&theta), "{parameter:?}: tension {tension:?}, θ {theta:?}");
    }
}

#[test]
fn table4_measures_every_row_and_reports_the_disagreement() {
    let e = envelope();
    let calls = std::sync::atomic::AtomicUsize::new(0);
    let count = || {
        calls.fetch_add(1, std::sync::atomic::Ordering::SeqCst);
    };
    let rows = table4(&t1_base(&e, WindDirection::Actual), &count).unwrap();
    assert_eq!(rows.len(), 15);
    // The progress bar's length (it once showed 1/0 … 19/0) is the number of points solved.
    assert_eq!(calls.into_inner(), table4_points());
    let tandem = rows.iter().find(|r| r.output == "tandem max K_SF").unwrap();
    // With the reconstructed envelope the tandem's max K_SF peaks near 26 km instead of growing to 30 km.
    assert_eq!(tandem.model_trend, Trend::NonMonotonic);
    assert!(!tandem.agrees);
    assert!(
        rows.iter().filter(|r| r.output != "tandem max K_SF").all(|r| r.agrees),
        "{:?}",
        rows.iter().filter(|r| !r.agrees).map(|r| r.output).collect::<Vec<_>>()
    );
}

#[test]
fn sweep_and_table4_commands() {
    let dir = scratch("sweep");
    let csv = dir.join("cn.csv");
    let out = stratotether(&[
        "sweep",
        "scenarios/t1.toml",
        "--param",
        "cn",
        "--range",
        "0.8:1.6:0.2",
        "--csv",
        csv.to_str().unwrap(),
        "--format",
        "json",
    ]);
    let v = succeeded_json(&out);
    assert_eq!(v["value_column"], "cn");
    let points = v["points"].as_array().unwrap();
    assert_eq!(points.len(), 5);
    assert!(points.iter().all(|p| p["max_ksf"].as_f64().is_some() && p["value"].as_f64().is_some()));
    assert!(points[..4].iter().all(|p| p["top_volume_m3"].as_f64().is_some()));
    // C_n = 1.6 cannot be designed for K_SF 3.1: listed with its reason, no number made up.
    assert_eq!(points[4]["status"], "infeasible");
    assert!(points[4]["reason"].as_str().unwrap().contains("T_z fell to zero"));
    assert!(points[4]["top_volume_m3"].is_null());
    let text = std::fs::read_to_string(&csv).unwrap();
    assert!(text.starts_with("cn,tether_diameter_mm,ksf_design,status,"), "{}", text.lines().next().unwrap());
    assert_eq!(text.lines().count(), 6);
    assert!(!text.contains("NaN"));

    let grid = json(&stratotether(&[
        "sweep",
        "scenarios/t1.toml",
        "--param",
        "ksf",
        "--values",
        "3.0,3.5",
        "--diameters",
        "10,12",
        "--format",
        "json",
    ]));
    assert_eq!(grid["points"].as_array().unwrap().len(), 4);
    let flight_args = [
        "sweep",
        "scenarios/t1.toml",
        "--param",
        "cbd",
        "--values",
        "0.3,0.9",
        "--stage",
        "flight",
        "--format",
        "json",
    ];
    let flight = json(&stratotether(&flight_args));
    assert!(flight["points"][0]["profile_altitude_m"].as_array().unwrap().len() > 10);
    // Same command, same output.
    let again = json(&stratotether(&flight_args));
    assert_eq!(flight, again);

    let t4 = json(&stratotether(&["table4", "--format", "json"]));
    assert_eq!(t4["rows"].as_array().unwrap().len(), 15);
    let table = String::from_utf8_lossy(&stratotether(&["table4"]).stdout).into_owned();
    assert!(table.contains("tandem max K_SF") && table.contains("NO"), "{table}");

    for (args, message) in [
        (
            vec!["sweep", "scenarios/t1.toml", "--param", "altitude", "--stage", "flight"],
            "cannot be swept at the flight stage",
        ),
        (vec!["sweep", "scenarios/t1.toml", "--param", "cn", "--range", "1:0:0.1"], "--range 1:0:0.1: needs HI ≥ LO"),
        (
            vec!["sweep", "scenarios/t1.toml", "--param", "diameter", "--values", "7"],
            "diameter = 7 is not a valid value",
        ),
        (
            vec!["sweep", "scenarios/t1.toml", "--param", "cn", "--direction", "sideways"],
            "use `actual` or `constant:DEG`",
        ),
        (vec!["sweep", "scenarios/s2.toml", "--param", "cn"], "the design stage needs a [design] section"),
    ] {
        let out = stratotether(&args);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        assert!(stderr(&out).contains(message), "{args:?}: {}", stderr(&out));
    }
}

/// The report's numbers read from the typed study, checked against independent computations: the
/// same solve made directly, the replay's own summary, and the launch screen's classes.
#[test]
fn the_report_study_agrees_with_the_solve_the_replay_and_the_screen() {
    use chrono::{TimeZone, Utc};
    use stratotether::launch::screen::LaunchClass;
    use stratotether::mission::replay::{replay, ReplaySettings};
    use stratotether::physics::environment::Environment;
    use stratotether::physics::equilibrium::solve_equilibrium;
    use stratotether::studies::report::{report_study, MonthQuantity, ReportInput, REPORT_LEVELS};
    use stratotether::weather::envelope::EnvelopeLevel;

    let s = scenario("t1");
    let envelope = envelope();
    let mission = s.mission().unwrap();
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/wind/siziwangqi-2019-07-synthetic.csv");
    let month = stratotether::io::wind_csv::read_wind_csv_path(&path).unwrap().0;
    let from = Utc.with_ymd_and_hms(2019, 7, 10, 0, 0, 0).unwrap();
    let series = month.between(Some(from), Some(from + chrono::TimeDelta::days(2))).unwrap();
    let scale = |level: &str| envelope.scale_of(&level.parse::<EnvelopeLevel>().unwrap()).unwrap();
    let design_ksf = s.flight.as_ref().unwrap().design_safety_factor.unwrap();
    let input = ReportInput {
        mission: &mission,
        series: &series,
        envelope: &envelope,
        level_scales: REPORT_LEVELS.map(scale),
        density: s.density,
        solver: s.solver,
        design: s.design,
        design_safety_factor: design_ksf,
        ascent_at: None,
    };
    let calls = std::sync::atomic::AtomicUsize::new(0);
    let study = report_study(&input, &|| {
        calls.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    })
    .unwrap();
    assert_eq!(calls.into_inner(), 4);

    // The levels: the same numbers as a direct solve; θ(h_gnd) falls as the wind grows, and the
    // middle balloon holds the tether steeper than the top balloon alone (Table 3).
    let p90 = &study.levels[2];
    let direct = solve_equilibrium(
        &mission.system,
        &Environment::new(&envelope.profile(scale("p90")), s.density).unwrap(),
        mission.target_altitude_m,
        mission.ground_altitude_m,
        &s.solver,
    )
    .unwrap();
    assert_eq!(p90.tandem, direct);
    let theta: Vec<f64> = study.levels.iter().map(|l| l.tandem.solution().unwrap().ground_angle_deg()).collect();
    assert!(theta.windows(2).all(|w| w[0] > w[1]), "{theta:?}");
    for level in &study.levels {
        if let Some(single) = level.single.solution() {
            assert!(level.tandem.solution().unwrap().ground_angle_deg() > single.ground_angle_deg(), "{}", level.level);
        }
    }
    assert_eq!(study.max_level().level, "max");

    // The month: the study's ranges are the replay summary's own.
    let settings = ReplaySettings { density: s.density, solver: s.solver, ..ReplaySettings::default() };
    let summary = replay(&mission, &series, &settings, &mut (), &std::sync::atomic::AtomicBool::new(false)).unwrap();
    assert_eq!(study.records.len(), series.len());
    assert_eq!(study.failed_instants(), summary.failed.len());
    let ksf = study.month_range(MonthQuantity::SafetyFactor).unwrap();
    assert_eq!((ksf.min, ksf.max), (summary.ksf.min, summary.ksf.max));
    let theta_month = study.month_range(MonthQuantity::GroundAngleDeg).unwrap();
    assert_eq!((theta_month.min, theta_month.max), (summary.theta_ground_deg.min, summary.theta_ground_deg.max));
    let length = study.month_range(MonthQuantity::TetherLengthM).unwrap();
    assert_eq!((length.min, length.max), (summary.tether_length_m.min, summary.tether_length_m.max));
    assert_eq!(
        study.month_series(MonthQuantity::SafetyFactor, series.start()).len(),
        series.len() - summary.failed.len()
    );

    // The launch screen: every profile classed once, the allowable tension F_break / K_SF, and the
    // ascent in detail the one with the lowest peak.
    assert_eq!(study.allowable_tension_n, mission.system.tether.breaking_force_n / design_ksf);
    let classes = [LaunchClass::Safe, LaunchClass::Marginal, LaunchClass::Dangerous];
    assert_eq!(classes.map(|c| study.launch_count(c)).iter().sum::<usize>(), series.len());
    let peak = |p: Option<f64>| p.unwrap_or(f64::INFINITY);
    let lowest =
        study.launches.iter().map(|l| peak(l.ascent.peak().map(|p| p.max_tension_n))).fold(f64::INFINITY, f64::min);
    assert_eq!(peak(study.ascent.peak().map(|p| p.max_tension_n)), lowest);
    assert!(study.design.is_some());
}

/// A design-only scenario flies its design at the envelope's maximum wind, a flight scenario its
/// own system; neither is an error, a scenario with neither is.
#[test]
fn the_flown_system_is_the_flight_or_the_design_at_the_maximum_wind() {
    use stratotether::design::method::{design_system, DesignOutcome};
    use stratotether::physics::environment::Environment;
    use stratotether::studies::solve::{flown_system, FlownSystemError};

    let envelope = envelope();
    let max = envelope.max_profile();
    let d = scenario("t1-design");
    let spec = d.design.as_ref().unwrap();
    let (system, top_m) = flown_system(None, Some(spec), max, d.density, &d.solver).unwrap();
    let DesignOutcome::Feasible(design) =
        design_system(spec, &Environment::new(max, d.density).unwrap(), &d.solver).unwrap()
    else {
        panic!("t1-design is feasible at the maximum wind")
    };
    assert_eq!((system, top_m), (design.system, spec.target_altitude_m));
    // The paper's T1 design (Table 2): V₁ ≈ 452,062 m³, L₁₂ ≈ 10,174 m.
    assert!((system.top.volume_m3 / 452_062.0 - 1.0).abs() < 0.05, "{}", system.top.volume_m3);
    let l12 = system.middle.unwrap().tether_length_below_top_m;
    assert!((l12 / 10_174.0 - 1.0).abs() < 0.05, "{l12}");

    let t1 = scenario("t1");
    let flight = t1.flight.as_ref().map(|f| (f.system, f.target_altitude_m));
    assert_eq!(flown_system(flight, t1.design.as_ref(), max, t1.density, &t1.solver).unwrap(), flight.unwrap());
    assert_eq!(flown_system(None, None, max, t1.density, &t1.solver), Err(FlownSystemError::Nothing));
}
