//! The plans of the envelope jobs, the sweeps, the report, the dynamics and the wind files:
//! every check made before any work, errors that name the option and the value, the results the
//! command line prints, and the motion observed (sinks that fail, rows at their interval).

use crate::cli::scratch;
use crate::common::{scenario, G};
use stratotether::design::sweep::SweepParameter;
use stratotether::log::simulate_csv::SimulateCsv;
use stratotether::observe::{Observer, ObserverError};
use stratotether::plan::design::{DesignOverrides, DesignPlan};
use stratotether::plan::envelope::EnvelopeScenario;
use stratotether::plan::report::{ReportOverrides, ReportPlan};
use stratotether::plan::simulate::{Motion, MotionFrame, MotionWind, SimulateOverrides, SimulatePlan};
use stratotether::plan::solve::{SolveOverrides, SolvePlan};
use stratotether::plan::sweep::{SweepOverrides, SweepPlan, SweepValues, Table4Overrides, Table4Plan};
use stratotether::plan::wind::{SiteOverrides, SynthOverrides, SynthPlan, WindConvertPlan, WindInfoPlan};
use stratotether::plan::PlanError;

fn message<T>(result: Result<T, PlanError>) -> String {
    match result {
        Ok(_) => panic!("expected an error"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn an_envelope_level_resolves_by_name_and_an_unknown_one_names_what_the_file_has() {
    let envelope = EnvelopeScenario::load(&scenario("t1"), None).unwrap();
    let p80 = envelope.level("p80").unwrap();
    let max = envelope.level("max").unwrap();
    assert_eq!((p80.scale, max.scale), (0.61, 1.0));
    // The level's profile is the maximum curve scaled.
    let top = |p: &stratotether::physics::wind::WindProfile| p.u_m_s().last().copied().unwrap();
    assert!((top(&p80.profile) - 0.61 * top(&max.profile)).abs() < 1e-12);
    let e = message(envelope.level("p42"));
    assert!(
        e.starts_with("--envelope p42: ") && e.ends_with("defines no quantile `p42` (it has: max, p70, p80, p90)"),
        "{e}"
    );
    assert_eq!(
        message(envelope.level("0")),
        "--envelope 0: the wind scale must be a positive number (1 is the maximum curve)"
    );
}

#[test]
fn a_solve_refuses_an_envelope_below_the_top_before_solving_and_reports_in_kgf() {
    let dir = scratch("plans-low");
    let low = dir.join("low.csv");
    std::fs::write(&low, "altitude_m,max_speed_m_s,direction_deg\n0,1,270\n25000,2,270\n").unwrap();
    let overrides = SolveOverrides { envelope_file: Some(low.clone()), ..SolveOverrides::default() };
    let e = message(SolvePlan::new(&scenario("t1"), overrides));
    assert_eq!(e, format!("{}: the envelope ends at 25,000 m, below the top balloon's 30,000 m", low.display()));

    let overrides = SolveOverrides { level: "p90".into(), elastic: true, ..SolveOverrides::default() };
    let report = SolvePlan::new(&scenario("t1"), overrides).unwrap().run().unwrap().report();
    assert_eq!((report.status, report.elastic_tether), ("ok", true));
    assert!(report.stretched_tether_length_m.unwrap() > report.tether_length_m.unwrap());
    let [_, _, up_kgf] = report.ground_tension_kgf().unwrap();
    assert!((up_kgf * G - report.ground_tension_n.unwrap()[2]).abs() < 1e-9);
}

#[test]
fn a_design_refuses_a_ksf_at_or_below_one_and_an_infeasible_one_is_a_result() {
    for k in [1.0, 0.5, f64::NAN] {
        let overrides = DesignOverrides { ksf: Some(k), ..DesignOverrides::default() };
        let e = message(DesignPlan::new(&scenario("t1-design"), overrides));
        assert!(e.starts_with(&format!("--ksf {k}: K_SF must be a number above 1")), "{e}");
    }
    let overrides = DesignOverrides { ksf: Some(8.0), ..DesignOverrides::default() };
    let done = DesignPlan::new(&scenario("t1-design"), overrides).unwrap().run().unwrap();
    let report = done.report();
    assert!(done.design.is_none());
    assert_eq!(report.status, "infeasible");
    assert!(report.reason.is_some() && report.top_volume_m3.is_none());
    // The allowed tension is F_break / K_SF whatever the outcome: 16,157 kgf / 8.
    assert!((report.allowed_tension_kgf - 16_157.0 / 8.0).abs() < 1.0, "{}", report.allowed_tension_kgf);
}

#[test]
fn a_sweep_checks_its_values_and_grid_before_any_point() {
    let t1 = scenario("t1");
    let sweep = |overrides: SweepOverrides| SweepPlan::new(&t1, overrides);
    let range = SweepValues::Range { lo: 3.0, hi: 2.0, step: 1.0 };
    let e = message(sweep(SweepOverrides { values: range, ..SweepOverrides::default() }));
    assert_eq!(e, "--range 3:2:1: needs HI ≥ LO and a positive STEP giving at most 10,000 points");
    let e = message(sweep(SweepOverrides { values: SweepValues::List(vec![3.0, 1.0]), ..SweepOverrides::default() }));
    assert_eq!(e, "--param ksf_design: the value 1 is outside (excluded) 1 … 100");
    let cn =
        SweepOverrides { parameter: SweepParameter::TetherDrag, diameters_mm: vec![6.0], ..SweepOverrides::default() };
    assert_eq!(message(sweep(cn)), "--diameters goes with --param ksf (a K_SF × diameter grid)");
    let cable = SweepOverrides { diameters_mm: vec![6.0, 7.0], ..SweepOverrides::default() };
    let e = match sweep(cable) {
        Err(e @ PlanError::Cable { .. }) => format!("{e}: {}", std::error::Error::source(&e).unwrap()),
        other => panic!("{other:?}"),
    };
    assert!(e.starts_with("--diameters 7: no DM20 cable of diameter 7 mm"), "{e}");

    // A range includes its end; the grid runs diameter after diameter.
    let grid = SweepOverrides {
        values: SweepValues::Range { lo: 3.0, hi: 3.5, step: 0.25 },
        diameters_mm: vec![8.0, 12.0],
        ..SweepOverrides::default()
    };
    let plan = sweep(grid).unwrap();
    assert_eq!(plan.points(), 6);
    let counted = std::sync::atomic::AtomicUsize::new(0);
    let report = plan
        .run(&|| {
            counted.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        })
        .unwrap()
        .report();
    assert_eq!(counted.into_inner(), 6);
    let cells: Vec<(f64, f64)> = report.points.iter().map(|p| (p.tether_diameter_mm, p.value)).collect();
    assert_eq!(cells, [(8.0, 3.0), (8.0, 3.25), (8.0, 3.5), (12.0, 3.0), (12.0, 3.25), (12.0, 3.5)]);
    assert_eq!((report.parameter, report.stage, report.direction.as_str()), ("ksf", "design", "actual"));
}

#[test]
fn a_sweep_names_the_section_its_stage_needs_and_table4_needs_both() {
    let flight = SweepOverrides { parameter: SweepParameter::TetherDrag, ..SweepOverrides::default() };
    let flight = SweepOverrides { stage: stratotether::design::sweep::Stage::Flight, ..flight };
    let e = message(SweepPlan::new(&scenario("t1-design"), flight).unwrap().run(&|| ()));
    assert_eq!(e, "the flight stage needs a flight system ([mission] and [top_balloon])");
    let e = message(Table4Plan::new(&scenario("t1-design"), Table4Overrides::default()));
    assert!(e.ends_with("t1-design.toml: table4 needs both a flight system and a [design] section"), "{e}");
}

#[test]
fn a_report_refuses_an_ascent_time_the_series_lacks_before_the_study() {
    let overrides = ReportOverrides { ascent: Some("2019-08-01T00:00:00Z".parse().unwrap()), ..Default::default() };
    let e = message(ReportPlan::new(&scenario("t1"), overrides));
    assert_eq!(e, "--ascent 2019-08-01 00:00:00 UTC: no profile at that valid time");
}

/// Records what a motion observer sees; fails at the `fail_at`-th frame.
#[derive(Default)]
struct Frames {
    started: bool,
    times_s: Vec<f64>,
    finished: Option<bool>,
    fail_at: Option<usize>,
}

impl Observer<Motion> for Frames {
    fn start(&mut self, _start: &()) -> Result<(), ObserverError> {
        self.started = true;
        Ok(())
    }

    fn record(&mut self, frame: &MotionFrame<'_>) -> Result<(), ObserverError> {
        if self.fail_at == Some(self.times_s.len()) {
            return Err("disk full".into());
        }
        self.times_s.push(frame.time_s());
        Ok(())
    }

    fn finish(&mut self, result: Option<&stratotether::dynamics::run::RunResult>) -> Result<(), ObserverError> {
        self.finished = Some(result.is_some());
        Ok(())
    }
}

fn short_run() -> SimulateOverrides {
    SimulateOverrides { duration_s: 4.0, segments: 20, every_s: 1.0, ..SimulateOverrides::default() }
}

#[test]
fn a_run_is_observed_at_its_interval_and_an_observers_error_comes_back_after_the_run() {
    let t1 = scenario("t1");
    let mut frames = Frames::default();
    let done = SimulatePlan::new(&t1, short_run()).unwrap().run(&mut frames).unwrap();
    assert!(frames.started && frames.finished == Some(true));
    // t = 0, 1, 2, 3, 4 (each within a time step of its mark).
    let dt = done.report().unwrap().time_step_s;
    assert_eq!(frames.times_s.len(), 5, "{:?}", frames.times_s);
    for (k, t) in frames.times_s.iter().enumerate() {
        assert!((t - k as f64).abs() <= dt, "{t} s against {k} s");
    }

    let mut failing = Frames { fail_at: Some(2), ..Frames::default() };
    let e = message(SimulatePlan::new(&t1, short_run()).unwrap().run(&mut failing));
    assert_eq!(e, "disk full");
    assert_eq!(failing.times_s.len(), 2, "no frame after the failing one");
    assert_eq!(failing.finished, Some(false), "finished without a summary");

    // The CSV sink writes a row every --every-s from frames observed more often (the log's rate).
    let observed = SimulateOverrides { every_s: 2.0, mcap: true, mcap_rate_hz: 4.0, ..short_run() };
    let plan = SimulatePlan::new(&t1, observed).unwrap();
    assert_eq!(plan.observe_every_s(), 0.25);
    let mut csv = SimulateCsv::new(Vec::new(), 2.0, plan.observe_every_s());
    plan.run(&mut csv).unwrap();
    let text = String::from_utf8(csv.into_inner()).unwrap();
    let times: Vec<f64> = text.lines().skip(1).map(|l| l.split(',').next().unwrap().parse().unwrap()).collect();
    assert_eq!(text.lines().next().unwrap().split(',').count(), 11);
    assert_eq!(times.len(), 3, "t = 0, 2, 4: {text}");
    assert!(times.iter().zip([0.0, 2.0, 4.0]).all(|(t, mark)| (t - mark).abs() < 0.05), "{times:?}");
}

#[test]
fn a_runs_options_are_checked_first_and_the_dynamics_checks_keep_their_flags() {
    let t1 = scenario("t1");
    let e = message(SimulatePlan::new(&t1, SimulateOverrides { every_s: 0.0, ..short_run() }));
    assert_eq!(e, "--every-s = 0 must be a finite number > 0");
    let e = message(SimulatePlan::new(&t1, SimulateOverrides { change_over_s: f64::NAN, ..short_run() }));
    assert_eq!(e, "--change-over-s = NaN must be a finite number >= 0");
    let e = message(SimulatePlan::new(&t1, SimulateOverrides { gust: Some("10,0,12000,14000".into()), ..short_run() }));
    assert!(e.starts_with("--gust `10,0,12000,14000`: the amplitude must be finite, the duration > 0"), "{e}");
    // The simulated time is the dynamics' own check, made when the run starts.
    let plan = SimulatePlan::new(&t1, SimulateOverrides { duration_s: 0.0, ..short_run() }).unwrap();
    let mut frames = Frames::default();
    assert_eq!(message(plan.run(&mut frames)), "--duration-s = 0 must be a finite number > 0");
    assert!(frames.times_s.is_empty() && frames.finished == Some(false));
}

#[test]
fn a_run_from_a_series_names_the_missing_valid_time_and_the_series_span() {
    let wind = MotionWind::Series {
        file: "scenarios/wind/siziwangqi-2019-07-synthetic.csv".into(),
        at: "2019-07-10T03:00:00Z".parse().unwrap(),
        to_at: None,
        read: Default::default(),
    };
    let e = message(SimulatePlan::new(&scenario("t1"), SimulateOverrides { wind, ..short_run() }));
    assert_eq!(
        e,
        "--at 2019-07-10T03:00Z: scenarios/wind/siziwangqi-2019-07-synthetic.csv has no profile at that valid time \
         (its 124 profiles run from 2019-07-01T00:00Z to 2019-07-31T18:00Z)"
    );
}

#[test]
fn the_wind_plans_check_the_site_and_the_series_size() {
    let nc = std::path::Path::new("tests/data/era5/euroc-2022-10-new-cds.nc");
    assert!(matches!(WindInfoPlan::new(nc, SiteOverrides::default()), Err(PlanError::NoSite)));
    let far = SiteOverrides {
        latitude_deg: Some(100.0),
        longitude_deg: Some(0.0),
        ground_altitude_m: Some(0.0),
        ..SiteOverrides::default()
    };
    assert_eq!(message(WindInfoPlan::new(nc, far)), "--lat 100: out of range");
    let csv = std::path::Path::new("scenarios/wind/siziwangqi-2019-07-synthetic.csv");
    let site = SiteOverrides { scenario: Some(scenario("euroc")), ..SiteOverrides::default() };
    assert!(message(WindConvertPlan::new(csv, site.clone()))
        .ends_with("not a NetCDF or GRIB file (by its first bytes); `wind convert` reads ERA5 NetCDF or GRIB"));
    let converted = WindConvertPlan::new(nc, site).unwrap().run();
    assert_eq!(converted.series().len(), 40);
    assert!(converted.comments()[2].starts_with("Contains modified Copernicus"));

    let envelope = std::path::Path::new("scenarios/wind/siziwangqi-2019-07-envelope.csv");
    let e = message(SynthPlan::new(envelope, SynthOverrides { count: 1, ..SynthOverrides::default() }));
    assert_eq!(e, "--count 1: a synthetic series has from 2 to 200,000 profiles");
    let late = SynthOverrides {
        start: "9999-12-01T00:00:00Z".parse().unwrap(),
        count: 1000,
        every: chrono::TimeDelta::days(1),
        ..SynthOverrides::default()
    };
    assert_eq!(
        message(SynthPlan::new(envelope, late)),
        "--start 9999-12-01T00:00Z --count 1000 --every 1d: the last profile would fall after the year 9999"
    );
    let done =
        SynthPlan::new(envelope, SynthOverrides { count: 3, ..SynthOverrides::default() }).unwrap().run().unwrap();
    let mut out = Vec::new();
    done.write_csv(&mut out, "stratotether wind synth …").unwrap();
    let text = String::from_utf8(out).unwrap();
    assert!(text.starts_with("# SYNTHETIC wind series") && text.contains("#   stratotether wind synth …"));
    assert_eq!(done.series.len(), 3);
}
