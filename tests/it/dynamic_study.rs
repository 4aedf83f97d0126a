//! The numbers of docs/guide/dynamics.md, measured on the bundled month and printed, each with the
//! physics it shows asserted. Ignored by default (about a minute of lift-offs):
//! `cargo test --release --test it dynamic_study -- --ignored --nocapture --test-threads 1`.

use crate::common::G;
use crate::dynamic_liftoff::{month, t1, with_launch};
use stratotether::dynamics::field::SeriesWind;
use stratotether::dynamics::integrator::IntegrationSettings;
use stratotether::dynamics::liftoff::{
    dynamic_lift_off, dynamic_lift_off_in, turbulent_lift_offs, DynamicLiftoffSettings, Launch, Liftoff, LiftoffFrame,
    LiftoffWatch,
};
use stratotether::dynamics::optimize::{optimize_payout, PayoutOptimizer};
use stratotether::dynamics::turbulence::TurbulenceSettings;
use stratotether::launch::liftoff::{lift_off, LiftoffSettings};
use stratotether::observe::{Observer, ObserverError};
use stratotether::physics::environment::Environment;
use stratotether::weather::series::WindSeries;

fn index(month: &WindSeries, time: &str) -> usize {
    month.instants().iter().position(|i| i.time.to_rfc3339().starts_with(time)).unwrap()
}

/// The top balloon every 5 s: time, altitude, climb, payout rate, relative wind, wind.
struct Track(Vec<[f64; 6]>);

impl Observer<Liftoff> for Track {
    fn record(&mut self, r: &LiftoffFrame<'_>) -> Result<(), ObserverError> {
        let (s, w) = (&r.frame.snapshot, r.wind);
        let (top, v) = (s.top_position_m, s.top_velocity_m_s);
        let wind = w.wind_m_s(top.z, s.time_s);
        self.0.push([s.time_s, top.z, v.z, s.winch_rate_m_s, (wind - v).norm(), wind.norm()]);
        Ok(())
    }
}

/// Why the dynamic peak is below the quasi-static one on 3 July 12:00: the top balloon climbs far
/// slower than the winch pays out while it crosses the jet, and the extra cable lets it drift
/// downwind, so its relative wind is below the wind.
#[test]
#[ignore = "the guide's numbers (docs/guide/dynamics.md), a few seconds"]
fn study_the_mechanism_of_3_july_12_00() {
    with_launch("2019-07-03T12:00:00Z", |launch, m, _| {
        let environment = launch.start;
        let quasi = lift_off(m, environment, &LiftoffSettings::default()).unwrap();
        let q = quasi.peak().unwrap().clone();
        let mut track = Track(Vec::new());
        let a =
            dynamic_lift_off_in(launch, &DynamicLiftoffSettings::default(), Some(LiftoffWatch::new(&mut track, 5.0)))
                .unwrap();
        let p = a.peak.unwrap();
        println!(
        "quasi-static peak {:.1} kgf, top at {:.0} m, wind there {:.1} m/s; dynamic {:.1} kgf ({:.3} of it), top at {:.0} m, \
         t = {:.0} s, climbing {:.2} m/s, payout {:.2} m/s, relative wind {:.1} m/s",
        q.max_tension_n / G,
        q.top_altitude_m,
        environment.wind_m_s(q.top_altitude_m).norm(),
        p.tension_n / G,
        p.tension_n / q.max_tension_n,
        p.top_altitude_m,
        p.time_s,
        p.top_climb_rate_m_s,
        p.payout_rate_m_s,
        p.top_relative_wind_m_s
    );
        for (low, high) in [(8e3, 10e3), (10e3, 12e3), (12e3, 13e3), (13e3, 15e3), (15e3, 20e3), (20e3, 30e3)] {
            let w: Vec<&[f64; 6]> = track.0.iter().filter(|r| r[1] >= low && r[1] < high).collect();
            let mean = |k: usize| w.iter().map(|r| r[k]).sum::<f64>() / w.len() as f64;
            let (lo, hi) = w.iter().fold((f64::MAX, f64::MIN), |(l, h), r| (l.min(r[2]), h.max(r[2])));
            println!(
            "  top {low:.0}–{high:.0} m for {:.0} s: climbing {:.2} m/s ({lo:.2}–{hi:.2}), payout {:.2} m/s, relative wind {:.1} m/s, wind {:.1} m/s",
            w.last().unwrap()[0] - w[0][0],
            mean(2),
            mean(3),
            mean(4),
            mean(5)
        );
            if low == 12e3 {
                assert!(hi < 2.0 && mean(3) > 4.9, "the top lags the payout in the jet");
                assert!(mean(4) < mean(5) - 3.0, "the drift cuts the relative wind");
            }
        }
        assert!((12_500.0..13_500.0).contains(&p.top_altitude_m) && p.tension_n < 0.8 * q.max_tension_n);
    });
}

/// The dynamic peak of 3 July 12:00 against the quasi-static one by payout rate, and the wind in
/// time toward 18:00.
#[test]
#[ignore = "the guide's numbers (docs/guide/dynamics.md), half a minute"]
fn study_the_payout_rate_and_the_wind_in_time() {
    let month = month();
    let k = index(&month, "2019-07-03T12");
    let environment = Environment::standard(&month.instants()[k].profile);
    let m = t1();
    let (g, t) = (m.ground_altitude_m, m.target_altitude_m);
    let quasi = lift_off(&m, &environment, &LiftoffSettings::default()).unwrap().peak().unwrap().max_tension_n;
    let mut ratios = Vec::new();
    for rate in [10.0, 5.0, 2.0, 1.0, 0.5] {
        let mut s = DynamicLiftoffSettings::default();
        s.winch.max_rate_m_s = rate;
        let a = dynamic_lift_off(&m.system, g, t, &environment, &s).unwrap();
        let p = a.peak.unwrap();
        ratios.push(p.tension_n / quasi);
        println!(
            "{rate} m/s: {:.1} kgf = {:.3} × the quasi-static {:.1} kgf, top at {:.0} m, climb {:.0} s, {} steps",
            p.tension_n / G,
            p.tension_n / quasi,
            quasi / G,
            p.top_altitude_m,
            a.climb_duration_s.unwrap(),
            a.steps
        );
    }
    assert!(ratios.windows(2).all(|w| w[0] < w[1]) && ratios[4] < 1.0, "{ratios:?}");
    let environments: Vec<Environment> =
        month.instants()[k..k + 3].iter().map(|i| Environment::standard(&i.profile)).collect();
    let t0 = month.instants()[k].time;
    let times = month.instants()[k..k + 3].iter().map(|i| (i.time - t0).num_seconds() as f64).collect();
    let series = SeriesWind::new(&environments, times).unwrap();
    let s = DynamicLiftoffSettings::default();
    let moving = dynamic_lift_off_in(&Launch::new(&m.system, g, t, series.first(), &series), &s, None).unwrap();
    let steady = dynamic_lift_off(&m.system, g, t, &environment, &s).unwrap();
    println!(
        "toward 18:00: {:.1} kgf, steady {:.1} kgf",
        moving.peak.unwrap().tension_n / G,
        steady.peak.unwrap().tension_n / G
    );
    assert_ne!(moving.peak, steady.peak);
}

/// The peak of 3 July 12:00 through MIL-F-8785C turbulence, 20 seeds.
#[test]
#[ignore = "the guide's numbers (docs/guide/dynamics.md), about 10 s"]
fn study_turbulence_on_3_july_12_00() {
    with_launch("2019-07-03T12:00:00Z", |launch, _, _| {
        let s = DynamicLiftoffSettings::default();
        let laminar = dynamic_lift_off_in(launch, &s, None).unwrap().peak.unwrap().tension_n;
        let mut p95 = Vec::new();
        for severity in ["light", "moderate", "severe"] {
            let turbulence = TurbulenceSettings::severity(severity).unwrap();
            let r = turbulent_lift_offs(launch, &s, &turbulence).unwrap();
            println!(
                "{severity}: p50 {:.1} kgf, p95 {:.1} kgf (seeds from {:.1} to {:.1}; laminar {:.1}), {} failed",
                r.p50_n() / G,
                r.p95_n() / G,
                r.sorted_peaks_n[0] / G,
                r.sorted_peaks_n.last().unwrap() / G,
                laminar / G,
                r.failed()
            );
            p95.push(r.p95_n());
        }
        assert!(p95[0] < p95[1] && p95[1] < p95[2] && p95[0] > laminar);
    });
}

/// The payout optimiser (4 bands, 1–10 m/s) on the two windiest of the five profiles and a calm one.
#[test]
#[ignore = "the guide's numbers (docs/guide/dynamics.md), about a minute"]
fn study_the_payout_optimiser() {
    for time in ["2019-07-03T12:00:00Z", "2019-07-19T06:00:00Z", "2019-07-15T00:00:00Z"] {
        with_launch(time, |launch, _, _| {
            let r = optimize_payout(launch, &DynamicLiftoffSettings::default(), &PayoutOptimizer::default()).unwrap();
            let c = &r.ascent.climb;
            let bands: Vec<String> =
                c.band_mean_m_s[..c.bands].iter().map(|b| format!("{:.2}", b.unwrap_or(f64::NAN))).collect();
            println!(
            "{time}: 5 m/s {:.1} kgf, climb {:.0} s; optimum `{}` {:.1} kgf, climb {:.0} s, the top climbing {:.2} m/s on \
             average ({} by band), at most {:.2} m/s; the middle balloon {:.2} m/s; {} lift-offs",
            r.default_ascent.peak.unwrap().tension_n / G,
            r.default_ascent.climb_duration_s.unwrap(),
            r.schedule,
            r.ascent.peak.unwrap().tension_n / G,
            r.ascent.climb_duration_s.unwrap(),
            c.top_mean_m_s,
            bands.join(" / "),
            c.top_max_m_s,
            c.middle_mean_m_s.unwrap(),
            r.lift_offs
        );
            assert!(r.ascent.peak.unwrap().tension_n <= r.default_ascent.peak.unwrap().tension_n);
        });
    }
}

/// 19 July 06:00 on segments of 1,000, 500 and 250 m, both schemes.
#[test]
#[ignore = "the guide's numbers (docs/guide/dynamics.md), about 40 s (the explicit runs)"]
fn study_the_mesh_convergence_of_19_july_06_00() {
    let month = month();
    let environment = Environment::standard(&month.instants()[index(&month, "2019-07-19T06")].profile);
    let m = t1();
    let (g, t) = (m.ground_altitude_m, m.target_altitude_m);
    for l in [1000.0, 500.0, 250.0] {
        for (name, integration) in
            [("implicit", DynamicLiftoffSettings::default().integration), ("explicit", IntegrationSettings::explicit())]
        {
            let s = DynamicLiftoffSettings { max_segment_length_m: l, integration, ..Default::default() };
            let a = dynamic_lift_off(&m.system, g, t, &environment, &s).unwrap();
            let p = a.peak.unwrap();
            println!(
                "{l} m, {name}: {:.1} kgf at {:.0} m below the top, top at {:.0} m, {} steps",
                p.tension_n / G,
                p.arc_length_m,
                p.top_altitude_m,
                a.steps
            );
            assert!(p.arc_length_m < 1.0);
        }
    }
}
