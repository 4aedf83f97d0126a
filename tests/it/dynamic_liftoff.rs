//! The dynamic lift-off an operator can act on: the growing segment's strain rate (mesh
//! convergence), the implicit step against the explicit one, the wind in time, the tether's
//! break, the bounds on its settings, and its observed motion.

use crate::common::{scenario, G};
use stratotether::dynamics::field::{ProfileWind, SeriesWind};
use stratotether::dynamics::integrator::{IntegrationSettings, Scheme};
use stratotether::dynamics::liftoff::{
    dynamic_lift_off, dynamic_lift_off_in, DynamicAscent, DynamicFailure, DynamicLiftoffError, DynamicLiftoffSettings,
    Launch, Liftoff, LiftoffFrame, LiftoffWatch,
};
use stratotether::dynamics::model::DynamicsError;
use stratotether::launch::screen::{screen_launches_with, LaunchClass, ScreenSettings, Thresholds};
use stratotether::mission::flight::Mission;
use stratotether::observe::{Observer, ObserverError};
use stratotether::physics::environment::{DensitySource, Environment};
use stratotether::physics::wind::WindProfile;
use stratotether::weather::series::{WindInstant, WindSeries};

pub(crate) fn t1() -> Mission {
    Mission { top_leak_kg_per_day: 0.0, middle_leak_kg_per_day: 0.0, ..scenario("t1").mission().unwrap() }
}

pub(crate) fn month() -> WindSeries {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/wind/siziwangqi-2019-07-synthetic.csv");
    stratotether::io::wind_csv::read_wind_csv_path(&path).unwrap().0
}

pub(crate) fn profile_at(month: &WindSeries, time: &str) -> WindProfile {
    let i = month.instants().iter().find(|i| i.time.to_rfc3339_opts(chrono::SecondsFormat::Secs, true) == time);
    i.unwrap().profile.clone()
}

pub(crate) fn fly(mission: &Mission, profile: &WindProfile, settings: &DynamicLiftoffSettings) -> DynamicAscent {
    let (ground, target) = (mission.ground_altitude_m, mission.target_altitude_m);
    dynamic_lift_off(&mission.system, ground, target, &Environment::standard(profile), settings).unwrap()
}

/// `f` with T1's launch at the profile of `time` held steady, the mission and the profile.
pub(crate) fn with_launch<R>(
    time: &str,
    f: impl FnOnce(&Launch<'_, ProfileWind<'_>>, &Mission, &WindProfile) -> R,
) -> R {
    let profile = profile_at(&month(), time);
    let environment = Environment::standard(&profile);
    let wind = ProfileWind::new(&environment);
    let m = t1();
    let launch = Launch::new(&m.system, m.ground_altitude_m, m.target_altitude_m, &environment, &wind);
    f(&launch, &m, &profile)
}

pub(crate) fn peak_kgf(a: &DynamicAscent) -> f64 {
    a.peak.unwrap().tension_n / G
}

/// 19 July 06:00 peaked exactly at the mesh's splits while the damping read the payout as
/// stretching (8,602 / 8,604 / 8,573 kgf at segments ≤ 1,000 / 500 / 250 m); with the growing
/// segment's strain rate the peak converges with the mesh, at the top of the tether below the
/// top balloon as the other profiles do. Measured: 8,560.5 / 8,560.4 / 8,560.6 kgf.
#[test]
fn the_19_july_peak_converges_with_the_mesh() {
    let profile = profile_at(&month(), "2019-07-19T06:00:00Z");
    let peaks: Vec<(f64, DynamicAscent)> = [1000.0, 500.0, 250.0]
        .iter()
        .map(|&l| {
            let a = fly(&t1(), &profile, &DynamicLiftoffSettings { max_segment_length_m: l, ..Default::default() });
            (peak_kgf(&a), a)
        })
        .collect();
    println!("19 July 06:00 peaks: {:?} kgf", peaks.iter().map(|p| p.0).collect::<Vec<_>>());
    let (d1, d2) = ((peaks[1].0 - peaks[0].0).abs(), (peaks[2].0 - peaks[1].0).abs());
    // The finest two agree to 0.02 % (1.7 kgf), and every mesh reads the same peak to 0.05 %.
    assert!(d2 <= 2e-4 * peaks[2].0, "500 → 250 m: {d2} kgf");
    assert!(d1 <= 5e-4 * peaks[2].0, "1,000 → 500 m: {d1} kgf");
    for (kgf, a) in &peaks {
        let p = a.peak.unwrap();
        // The top of the tether, as the top balloon crosses the jet's base, not at a split.
        assert!(p.arc_length_m < 1.0 && (7_800.0..8_600.0).contains(&p.top_altitude_m), "{kgf} kgf at {p:?}");
    }
}

/// The implicit step (the default) against the explicit one kept for cross-checks, on the five
/// profiles of the speed target: the peak within 0.2 % (measured ≤ 0.02 %), and the peak once the
/// middle balloon is on (on calm days in the braking at the target) within 0.2 % too (≤ 0.06 %),
/// in ≥ 40 times fewer steps.
#[test]
fn the_implicit_step_agrees_with_the_explicit_one_on_five_profiles() {
    let month = month();
    let explicit =
        DynamicLiftoffSettings { integration: IntegrationSettings::explicit(), ..DynamicLiftoffSettings::default() };
    for time in [
        "2019-07-03T12:00:00Z",
        "2019-07-15T00:00:00Z",
        "2019-07-15T12:00:00Z",
        "2019-07-19T06:00:00Z",
        "2019-07-24T06:00:00Z",
    ] {
        let profile = profile_at(&month, time);
        let (i, e) = (fly(&t1(), &profile, &DynamicLiftoffSettings::default()), fly(&t1(), &profile, &explicit));
        let with_middle = |a: &DynamicAscent| a.peak_with_middle.unwrap().tension_n / G;
        println!(
            "{time}: peak {:.1} / {:.1} kgf, with the middle balloon {:.1} / {:.1} kgf, steps {} / {}",
            peak_kgf(&i),
            peak_kgf(&e),
            with_middle(&i),
            with_middle(&e),
            i.steps,
            e.steps
        );
        assert!(i.failure.is_none() && e.failure.is_none(), "{time}");
        assert!((peak_kgf(&i) / peak_kgf(&e) - 1.0).abs() < 2e-3, "{time}: peak");
        assert!((with_middle(&i) / with_middle(&e) - 1.0).abs() < 2e-3, "{time}: with the middle balloon");
        assert!(40 * i.steps < e.steps, "{time}: {} against {} steps", i.steps, e.steps);
    }
}

fn series_of(profiles: &[(i64, &WindProfile)]) -> WindSeries {
    let t0 = chrono::DateTime::parse_from_rfc3339("2019-07-03T12:00:00Z").unwrap().to_utc();
    let instants = profiles
        .iter()
        .map(|&(hours, p)| WindInstant { time: t0 + chrono::TimeDelta::hours(hours), profile: p.clone() })
        .collect();
    WindSeries::new(instants).unwrap()
}

fn thresholds() -> Thresholds {
    Thresholds { allowable_tension_n: 16_157.0 * G / 3.1, safe_factor: 1.0, marginal_factor: 1.2 }
}

/// The lift-off starting at a profile's valid time sees the wind interpolated in time toward the
/// next profile: with consecutive profiles equal it is the steady lift-off to the bit; toward a
/// calmer profile six hours later its peak falls.
#[test]
fn the_wind_in_time_equals_the_steady_wind_when_the_profiles_are_equal() {
    let month = month();
    let jet = profile_at(&month, "2019-07-03T12:00:00Z");
    let calm = profile_at(&month, "2019-07-15T00:00:00Z");
    let dynamic = DynamicLiftoffSettings::default();
    let screen = |series: &WindSeries, steady_wind: bool| {
        let settings = ScreenSettings {
            dynamic: Some(DynamicLiftoffSettings { steady_wind, ..dynamic }),
            ..ScreenSettings::default()
        };
        let launches = screen_launches_with(&t1(), series, DensitySource::Standard, &settings, &thresholds(), &|| {});
        launches.unwrap()[0].dynamic.unwrap()
    };
    let equal = series_of(&[(0, &jet), (6, &jet), (12, &jet)]);
    let (moving, steady) = (screen(&equal, false), screen(&equal, true));
    assert_eq!(moving, steady);
    assert_eq!(steady, fly(&t1(), &jet, &dynamic));
    // Toward the calm profile: the jet weakens while the balloons cross it (the 1.6 h lift-off
    // passes 27 % of the way to it).
    let calming = series_of(&[(0, &jet), (6, &calm)]);
    let (moving, steady) = (screen(&calming, false), screen(&calming, true));
    println!("toward calm: {:.1} kgf against steady {:.1} kgf", peak_kgf(&moving), peak_kgf(&steady));
    assert!(peak_kgf(&moving) < peak_kgf(&steady) - 50.0);
    // The library call with the series directly gives the same.
    let environments: Vec<Environment> = [&jet, &calm].iter().map(|p| Environment::standard(p)).collect();
    let series = SeriesWind::new(&environments, vec![0.0, 21_600.0]).unwrap();
    let m = t1();
    let launch = Launch::new(&m.system, m.ground_altitude_m, m.target_altitude_m, series.first(), &series);
    let direct = dynamic_lift_off_in(&launch, &dynamic, None).unwrap();
    assert_eq!(direct, moving);
}

/// A tether pulled past its breaking force parts: the lift-off stops there with the reason
/// `tether_breaks` (when, where, how hard) and the screen classes it dangerous for that reason.
#[test]
fn a_thin_tether_breaks_in_the_jet_and_the_launch_is_dangerous() {
    let month = month();
    let jet = profile_at(&month, "2019-07-03T12:00:00Z");
    let mut thin = t1();
    // The 10 mm DM20 (11,309 kgf) derated to 7,000 kgf: the start holds (4,900 kgf), the jet not.
    thin.system.tether = stratotether::physics::tether::Tether::from_catalogue(10.0, 1.17).unwrap();
    thin.system.tether.breaking_force_n = 7_000.0 * G;
    let a = fly(&thin, &jet, &DynamicLiftoffSettings::default());
    let Some(DynamicFailure::TetherBreaks { at, top_altitude_m }) = a.failure else { panic!("{a:?}") };
    println!("{at}; top at {top_altitude_m:.0} m");
    assert_eq!(a.failure.unwrap().code(), "tether_breaks");
    assert!(at.tension_n > at.breaking_force_n && at.tension_n < 1.01 * at.breaking_force_n, "{at:?}");
    assert!(at.time_s > 600.0 && (a.duration_s - at.time_s).abs() < 5.0, "stops at the break: {a:?}");
    assert!(top_altitude_m > 5_000.0 && top_altitude_m < 16_000.0, "{top_altitude_m}");
    assert!(at.altitude_m > 1_440.0 && at.arc_length_m >= 0.0);
    assert!(at.to_string().contains("the tether breaks at t = "), "{at}");
    let settings = ScreenSettings { dynamic: Some(DynamicLiftoffSettings::default()), ..ScreenSettings::default() };
    let thresholds = Thresholds { allowable_tension_n: at.breaking_force_n / 3.1, ..thresholds() };
    let series = series_of(&[(0, &jet)]);
    let launch =
        &screen_launches_with(&thin, &series, DensitySource::Standard, &settings, &thresholds, &|| {}).unwrap()[0];
    assert_eq!(launch.class, LaunchClass::Dangerous);
    assert_eq!(launch.reason.code(), "tether_breaks");
    assert!(launch.reason.to_string().contains("breaks"), "{}", launch.reason);
}

fn refused(settings: &DynamicLiftoffSettings, mission: &Mission) -> DynamicsError {
    let calm = WindProfile::new(vec![0.0, 40_000.0], vec![0.0; 2], vec![0.0; 2]).unwrap();
    let (ground, target) = (mission.ground_altitude_m, mission.target_altitude_m);
    match dynamic_lift_off(&mission.system, ground, target, &Environment::standard(&calm), settings) {
        Err(DynamicLiftoffError::Dynamics(e)) => e,
        other => panic!("expected a refusal, got {other:?}"),
    }
}

/// Every lift-off setting is bounded before any work: a payout so slow the lift-off would take
/// days, an explicit step too short for the work limit, a cable so stiff or so soft that its
/// static strain is absurd; each error names the setting, its value and the bound.
#[test]
fn lift_off_settings_beyond_their_bounds_are_refused_before_any_work() {
    let m = t1();
    for rate in [0.001, 1e-300] {
        let mut slow = DynamicLiftoffSettings::default();
        slow.winch.max_rate_m_s = rate;
        let e = refused(&slow, &m);
        assert!(matches!(e, DynamicsError::LiftoffTooLong { .. }), "{e}");
        let text = e.to_string();
        assert!(text.contains("payout_rate_m_s") && text.contains("172800 s"), "{text}");
    }
    let mut stiff = m;
    stiff.system.tether.axial_stiffness_n = 1e11;
    let explicit = DynamicLiftoffSettings { integration: IntegrationSettings::explicit(), ..Default::default() };
    let e = refused(&explicit, &stiff);
    assert!(matches!(e, DynamicsError::TooMuchWork { setting: "axial_stiffness_n", .. }), "{e}");
    stiff.system.tether.axial_stiffness_n = 1e30;
    assert!(refused(&DynamicLiftoffSettings::default(), &stiff).to_string().contains("axial_stiffness_n"));
    let mut soft = m;
    soft.system.tether.axial_stiffness_n = 1.0;
    let e = refused(&DynamicLiftoffSettings::default(), &soft);
    assert!(matches!(e, DynamicsError::StrainOutOfRange { .. }), "{e}");
    assert!(e.to_string().contains("[tether] axial_stiffness_n"), "{e}");
    let tiny = DynamicLiftoffSettings { max_segment_length_m: 1.0, ..Default::default() };
    assert!(refused(&tiny, &m).to_string().contains("max_segment_length_m"));
    let long = DynamicLiftoffSettings { settle_s: 1e9, ..Default::default() };
    assert!(refused(&long, &m).to_string().contains("settle_s"));
}

/// An observer of the lift-off's motion gets a frame of the whole tether every interval (at most
/// one a step) and changes nothing in the run; an observer's error stops it.
#[test]
fn an_observed_lift_off_gives_frames_and_the_same_result() {
    #[derive(Default)]
    struct Record {
        times: Vec<f64>,
        nodes: Vec<usize>,
        fail_after: Option<usize>,
        started: bool,
        finished: Option<Option<f64>>,
    }
    impl Observer<Liftoff> for Record {
        fn start(&mut self, _: &()) -> Result<(), ObserverError> {
            assert!(self.times.is_empty());
            self.started = true;
            Ok(())
        }
        fn record(&mut self, r: &LiftoffFrame<'_>) -> Result<(), ObserverError> {
            let f = r.frame;
            assert!(self.started && self.finished.is_none());
            assert!(r.wind.air_density_kg_m3(f.snapshot.top_position_m.z) > 0.0);
            self.times.push(f.snapshot.time_s);
            self.nodes.push(f.state.positions_m.len());
            if self.fail_after.is_some_and(|n| self.times.len() >= n) {
                return Err("disk full".into());
            }
            Ok(())
        }
        fn finish(&mut self, ascent: Option<&DynamicAscent>) -> Result<(), ObserverError> {
            self.finished = Some(ascent.map(|a| a.duration_s));
            Ok(())
        }
    }
    let month = month();
    let profile = profile_at(&month, "2019-07-03T12:00:00Z");
    let environment = Environment::standard(&profile);
    let wind = ProfileWind::new(&environment);
    let m = t1();
    let settings = DynamicLiftoffSettings::default();
    let mut record = Record::default();
    let (g, t) = (m.ground_altitude_m, m.target_altitude_m);
    let launch = Launch::new(&m.system, g, t, &environment, &wind);
    let observed = dynamic_lift_off_in(&launch, &settings, Some(LiftoffWatch::new(&mut record, 10.0))).unwrap();
    assert_eq!(observed, fly(&m, &profile, &settings));
    // Started before the first frame, finished with the ascent after the last.
    assert_eq!(record.finished, Some(Some(observed.duration_s)));
    assert_eq!(record.times[0], 0.0);
    let last = *record.times.last().unwrap();
    assert!((last - observed.duration_s).abs() < 5.0, "{last} against {}", observed.duration_s);
    // One frame per 10 s mark (the steps are up to 4 s long).
    assert!(record.times.windows(2).all(|w| w[1] - w[0] > 5.0 && w[1] - w[0] < 15.0), "{:?}", record.times);
    assert!((observed.duration_s / 10.0 - record.times.len() as f64).abs() < 3.0);
    assert_eq!(*record.nodes.last().unwrap(), observed.segments + 1);
    let mut failing = Record { fail_after: Some(3), ..Record::default() };
    let e = dynamic_lift_off_in(&launch, &settings, Some(LiftoffWatch::new(&mut failing, 10.0))).unwrap_err();
    // The observer's error is the lift-off error's source, printed once in the chain.
    let chain: Vec<String> =
        std::iter::successors(Some(&e as &dyn std::error::Error), |e| e.source()).map(|e| e.to_string()).collect();
    assert_eq!(chain, ["an observer of the dynamic lift-off failed", "disk full"]);
    assert_eq!(failing.times.len(), 3);
    // A failed lift-off still finishes its observer, without an ascent.
    assert_eq!(failing.finished, Some(None));
}

/// The explicit scheme is still there for cross-checks, and says so.
#[test]
fn the_scheme_is_a_setting() {
    assert_eq!(DynamicLiftoffSettings::default().integration.scheme, Scheme::Implicit);
    assert_eq!(IntegrationSettings::explicit().scheme.name(), "explicit");
}

/// A payout schedule by top-balloon altitude is followed within the winch's limits: the rate
/// never above the limit, changed at most at the acceleration limit, each band's rate reached
/// within its ramp once the top is in the band; the climb rates are reported per band.
#[test]
fn a_payout_schedule_is_followed_within_the_winch_limits() {
    use stratotether::dynamics::schedule::PayoutSchedule;
    struct Rates(Vec<(f64, f64, f64)>);
    impl Observer<Liftoff> for Rates {
        fn record(&mut self, r: &LiftoffFrame<'_>) -> Result<(), ObserverError> {
            let s = &r.frame.snapshot;
            self.0.push((s.time_s, s.top_position_m.z, s.winch_rate_m_s));
            Ok(())
        }
    }
    let month = month();
    let profile = profile_at(&month, "2019-07-03T12:00:00Z");
    let environment = Environment::standard(&profile);
    let schedule: PayoutSchedule = "8000:3,15000:6,30000:5".parse().unwrap();
    let mut settings = DynamicLiftoffSettings { schedule: Some(schedule), ..Default::default() };
    settings.winch.max_rate_m_s = 6.0;
    let m = t1();
    let mut rates = Rates(Vec::new());
    let wind = ProfileWind::new(&environment);
    let launch = Launch::new(&m.system, m.ground_altitude_m, m.target_altitude_m, &environment, &wind);
    let a = dynamic_lift_off_in(&launch, &settings, Some(LiftoffWatch::new(&mut rates, 1e-3))).unwrap();
    assert!(a.failure.is_none(), "{a:?}");
    let acceleration = settings.winch.max_acceleration_m_s2;
    for w in rates.0.windows(2) {
        let ((t0, _, r0), (t1, _, r1)) = (w[0], w[1]);
        assert!(r1 <= 6.0 + 1e-9, "rate {r1} at {t1} s");
        assert!((r1 - r0).abs() <= acceleration * (t1 - t0) + 1e-9, "{r0} → {r1} m/s in {} s", t1 - t0);
    }
    // Once a band's ramp (≤ 30 s at 0.1 m/s²) is over, its rate; until the target.
    let reached = a.climb_duration_s.unwrap();
    let entered = |z: f64| rates.0.iter().find(|r| r.1 >= z).unwrap().0;
    for (from, to, rate) in [(0.0, 8_000.0, 3.0), (8_000.0, 15_000.0, 6.0), (15_000.0, 30_000.0, 5.0)] {
        let start = if from == 0.0 { 0.0 } else { entered(from) };
        for r in rates.0.iter().filter(|r| r.0 > start + 31.0 && r.1 < to && r.0 < reached) {
            assert!((r.2 - rate).abs() < 1e-9, "band to {to} m: {r:?}");
        }
    }
    // The climb per band: the balloons climb no faster than the cable allows on average.
    assert_eq!(a.climb.bands, 3);
    let bands: Vec<f64> = a.climb.band_mean_m_s[..3].iter().map(|b| b.unwrap()).collect();
    println!("climb by band {bands:?} m/s, mean {:.2}, fastest {:.2} m/s", a.climb.top_mean_m_s, a.climb.top_max_m_s);
    assert!(bands[0] > 2.0 && bands[0] < 3.3 && bands[1] > 3.0 && bands[1] < 6.6, "{bands:?}");
    // A rate above the winch's limit is refused, naming the band.
    settings.winch.max_rate_m_s = 5.5;
    let e = dynamic_lift_off_in(&launch, &settings, None).unwrap_err();
    assert!(e.to_string().contains("band 2 (up to 15000 m) asks 6 m/s"), "{e}");
}

/// The optimiser's schedule, flown again from its text, gives its peak to the bit; it is no worse
/// than the constant default (here, through the jet of 3 July, far better), and its ascent is
/// physical: it reaches the target with the cable off the ground.
#[test]
fn the_optimised_payout_flown_again_reproduces_its_peak() {
    use stratotether::dynamics::optimize::{optimize_payout, PayoutOptimizer};
    use stratotether::dynamics::schedule::PayoutSchedule;
    with_launch("2019-07-03T12:00:00Z", |launch, m, profile| {
        let defaults = DynamicLiftoffSettings::default();
        let optimizer = PayoutOptimizer { bands: 3, max_lift_offs: 24, ..PayoutOptimizer::default() };
        let best = optimize_payout(launch, &defaults, &optimizer).unwrap();
        let default = fly(m, profile, &defaults);
        println!(
            "{}: {:.1} kgf against {:.1} kgf at 5 m/s, climb {:.0} s, {} lift-offs",
            best.schedule,
            peak_kgf(&best.ascent),
            peak_kgf(&default),
            best.ascent.climb_duration_s.unwrap(),
            best.lift_offs
        );
        assert_eq!(best.default_ascent, default);
        assert!(peak_kgf(&best.ascent) <= peak_kgf(&default));
        assert!(peak_kgf(&best.ascent) < 0.95 * peak_kgf(&default), "the jet's peak falls with a faster payout");
        assert!(best.ascent.failure.is_none() && best.ascent.climb_duration_s.is_some());
        assert!(best.lift_offs <= 24);
        // Flown again from the string an operator would type.
        let text = best.schedule.to_string();
        let again = DynamicLiftoffSettings {
            schedule: Some(text.parse::<PayoutSchedule>().unwrap()),
            winch: stratotether::dynamics::winch::Winch { max_rate_m_s: optimizer.max_rate_m_s, ..defaults.winch },
            ..defaults
        };
        assert_eq!(fly(m, profile, &again), best.ascent, "{text}");
        let c = &best.ascent.climb;
        assert!(c.top_mean_m_s > 1.0 && c.top_max_m_s < 15.0, "{c:?}");
        assert!((1..=3).contains(&c.bands));
    });
}

/// Turbulence: a seed gives one lift-off, zero intensity gives the laminar one, the peaks' p50
/// and p95 are ordered, and the screen classes by the stated percentile.
#[test]
fn turbulent_lift_offs_are_reproducible_and_zero_intensity_is_laminar() {
    use stratotether::dynamics::liftoff::turbulent_lift_offs;
    use stratotether::dynamics::turbulence::TurbulenceSettings;
    with_launch("2019-07-03T12:00:00Z", |launch, m, profile| {
        let settings = DynamicLiftoffSettings::default();
        let severe = TurbulenceSettings { seeds: 3, ..TurbulenceSettings::severity("severe").unwrap() };
        let a = turbulent_lift_offs(launch, &settings, &severe).unwrap();
        let b = turbulent_lift_offs(launch, &settings, &severe).unwrap();
        assert_eq!(a, b);
        let laminar = fly(m, profile, &settings);
        let peaks: Vec<f64> = a.sorted_peaks_n.iter().map(|p| p / G).collect();
        println!(
            "severe: {peaks:?} kgf against laminar {:.1}; p50 {:.1}, p95 {:.1}",
            peak_kgf(&laminar),
            a.p50_n() / G,
            a.p95_n() / G
        );
        assert!(a.p50_n() <= a.p95_n() && a.p95_n() <= a.sorted_peaks_n[2]);
        assert!(a.p95_n() > laminar.peak.unwrap().tension_n, "severe gusts raise the peak");
        assert_ne!(a.ascents[0].1, a.ascents[1].1, "two seeds, two lift-offs");
        let calm = TurbulenceSettings { intensity_scale: 0.0, seeds: 2, ..severe };
        let zero = turbulent_lift_offs(launch, &settings, &calm).unwrap();
        assert!(zero.ascents.iter().all(|(_, ascent)| *ascent == laminar));
        // The screen classes by the deciding percentile (here the median of three).
        let median = TurbulenceSettings { percentile: 50.0, ..severe };
        let screen = ScreenSettings {
            dynamic: Some(DynamicLiftoffSettings { turbulence: Some(median), ..settings }),
            ..ScreenSettings::default()
        };
        let series = series_of(&[(0, profile)]);
        let screened =
            &screen_launches_with(m, &series, DensitySource::Standard, &screen, &thresholds(), &|| {}).unwrap()[0];
        let turbulent = screened.turbulence.as_ref().unwrap();
        assert_eq!(turbulent.ascents, a.ascents);
        assert_eq!(screened.max_tension_n(), Some(a.p50_n()));
        assert_eq!(screened.dynamic.unwrap(), laminar);
    });
}
