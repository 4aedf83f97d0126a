//! The gas model against independent formulas: helium conserved on every instant of
//! the replay, venting equal to the ideal-gas capacity, overpressure by the ideal-gas law, lift
//! never rising as helium is lost, the venting fixed point, parallel = sequential, and §10 kept
//! under superpressure.

use crate::common::{envelope, held, scenario, G};
use chrono::{TimeDelta, TimeZone, Utc};
use std::path::Path;
use std::sync::atomic::AtomicBool;
use stratotether::io::wind_csv::read_wind_csv_path;
use stratotether::launch::liftoff::{lift_off, Ascent, LiftoffSettings};
use stratotether::mission::flight::Mission;
use stratotether::mission::replay::{replay, InstantRecord, Replay, ReplayInstant, ReplaySettings, ReplaySummary};
use stratotether::observe::{Observer, ObserverError};
use stratotether::physics::atmosphere::{paper_density_kg_m3, us1976_pressure_pa, us1976_temperature_k};
use stratotether::physics::environment::Environment;
use stratotether::physics::equilibrium::solve_equilibrium;
use stratotether::physics::gas::{GasModel, Superheat};
use stratotether::physics::wind::WindProfile;
use stratotether::weather::series::WindSeries;
use stratotether::weather::synth::{synthesize, SynthSettings};

/// M_he/M_air written out.
const HE_AIR: f64 = 4.002602 / 28.9644;
/// R_he, J/(kg·K), from CODATA R* and M_he.
const R_HE: f64 = 8.314_462_618 / 0.004_002_602;

struct Keep(Vec<InstantRecord>);

impl Observer<Replay> for Keep {
    fn record(&mut self, ReplayInstant { record, .. }: &ReplayInstant<'_>) -> Result<(), ObserverError> {
        self.0.push(record.clone());
        Ok(())
    }
}

fn month() -> WindSeries {
    read_wind_csv_path(&Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/wind/siziwangqi-2019-07-synthetic.csv"))
        .unwrap()
        .0
}

fn run(mission: &Mission, series: &WindSeries, batch_size: usize) -> (ReplaySummary, Vec<InstantRecord>) {
    let mut keep = Keep(Vec::new());
    let settings = ReplaySettings { batch_size, ..ReplaySettings::default() };
    let summary = replay(mission, series, &settings, &mut keep, &AtomicBool::new(false)).unwrap();
    (summary, keep.0)
}

/// Independent capacity, kg: helium filling `volume_m3` at ambient pressure, standard atmosphere.
fn capacity_kg(volume_m3: f64, altitude_m: f64, excess_k: f64) -> f64 {
    let t = us1976_temperature_k(altitude_m);
    HE_AIR * paper_density_kg_m3(altitude_m) * t / (t + excess_k) * volume_m3
}

fn assert_conserved(mission: &Mission, records: &[InstantRecord]) {
    let filled_top = mission.system.top.helium_mass_kg;
    let filled_mid = mission.system.middle.unwrap().balloon.helium_mass_kg;
    let mut vented_before = (0.0, 0.0);
    for r in records {
        let m = r.middle_gas.unwrap();
        for (g, filled, rate) in
            [(r.top_gas, filled_top, mission.top_leak_kg_per_day), (m, filled_mid, mission.middle_leak_kg_per_day)]
        {
            assert_eq!(g.filled_kg, filled);
            let sum = g.helium_kg + g.leaked_kg + g.vented_kg;
            assert!((sum - filled).abs() <= 1e-9 * filled, "{}: {sum} ≠ {filled}", r.time);
            assert!((g.leaked_kg - rate * r.elapsed_days).abs() < 1e-9, "{}: leaked {}", r.time, g.leaked_kg);
        }
        assert!(r.top_gas.vented_kg >= vented_before.0 && m.vented_kg >= vented_before.1, "venting is irreversible");
        vented_before = (r.top_gas.vented_kg, m.vented_kg);
        assert_eq!(r.top_helium_kg, r.top_gas.helium_kg);
        assert_eq!(r.middle_helium_kg, Some(m.helium_kg));
    }
}

#[test]
fn zero_pressure_month_conserves_helium_and_vents_to_the_ideal_gas_capacity() {
    let mission = scenario("t1-zero-pressure").mission().unwrap();
    assert_eq!(mission.system.top.gas, GasModel::ZeroPressure);
    let (summary, records) = run(&mission, &month(), 64);
    assert_eq!(records.len(), 124);
    assert_conserved(&mission, &records);
    let v_mid = mission.system.middle.unwrap().balloon.volume_m3;
    let mut highest = 20_000.0;
    let mut vents = 0;
    for r in &records {
        let m = r.middle_gas.unwrap();
        let h = m.altitude_m.unwrap();
        let cap = capacity_kg(v_mid, h, 0.0);
        // Never more helium than fits at ambient pressure where the balloon flies.
        assert!(m.helium_kg <= cap * (1.0 + 1e-9), "{}: {} kg above capacity {cap} kg at {h} m", r.time, m.helium_kg);
        if m.vented_now_kg > 0.0 {
            // It vents only to a new highest altitude, and exactly to the capacity there.
            assert!(h > highest, "{}: vented at {h} m below the highest {highest} m", r.time);
            highest = h;
            vents += 1;
            assert!((m.helium_kg - cap).abs() < 1e-6 * cap, "{}: {} vs {cap}", r.time, m.helium_kg);
            let s = m.state.unwrap();
            assert_eq!(s.fill_fraction, 1.0);
            assert_eq!(s.superpressure_pa, 0.0);
        }
    }
    assert!(vents >= 2, "{vents}");
    // The top balloon stays at the altitude it was filled for: leaking, it never vents.
    assert_eq!(summary.helium_vented_kg.0, 0.0);
    // The middle balloon vents more than it leaks (README: 2.65 kg vs 1.41 kg).
    assert!((summary.helium_vented_kg.1 - 2.646).abs() < 0.01, "{}", summary.helium_vented_kg.1);
    assert!((summary.helium_lost_kg.1 - 1.41 - summary.helium_vented_kg.1).abs() < 0.01);
    // The re-solve after a venting instant cost extra solves, and only those.
    assert!(summary.solves > 124 && summary.solves < 124 * 3, "{}", summary.solves);
}

#[test]
fn parallel_replay_with_venting_equals_the_sequential_one() {
    let mission = scenario("t1-zero-pressure").mission().unwrap();
    let (_, parallel) = run(&mission, &month(), 64);
    let (summary, sequential) = run(&mission, &month(), 1);
    assert_eq!(summary.solves, 124);
    assert_eq!(parallel, sequential);
}

#[test]
fn venting_to_capacity_and_solving_again_is_a_fixed_point() {
    let mission = scenario("t1-zero-pressure").mission().unwrap();
    let series = month();
    let (_, records) = run(&mission, &series, 64);
    let r = records.iter().find(|r| r.middle_gas.unwrap().vented_now_kg > 0.0).unwrap();
    let instant = &series.instants()[r.index];
    let env = Environment::standard(&instant.profile);
    let mut system = mission.system;
    system.top.helium_mass_kg = r.top_gas.helium_kg;
    system.middle.as_mut().unwrap().balloon.helium_mass_kg = r.middle_gas.unwrap().helium_kg;
    let again = held(solve_equilibrium(&system, &env, 30_000.0, 1440.0, &Default::default()).unwrap());
    let first = r.solution().unwrap();
    assert!((again.max_tension_n - first.max_tension_n).abs() < 1e-6 * first.max_tension_n);
    assert!((again.middle.unwrap().altitude_m - first.middle.unwrap().altitude_m).abs() < 1e-3);
    // And nothing more to vent there.
    let (_, more) = system.middle.unwrap().balloon.vented(&env.air(again.middle.unwrap().altitude_m));
    assert!(more < 1e-9, "{more}");
}

#[test]
fn superpressure_month_overpressure_by_the_ideal_gas_law() {
    let mission = scenario("t1").mission().unwrap();
    assert!(
        matches!(mission.system.middle.unwrap().balloon.gas, GasModel::Superpressure { max_superpressure_pa } if max_superpressure_pa == 180.0)
    );
    let (summary, records) = run(&mission, &month(), 64);
    assert_conserved(&mission, &records);
    assert_eq!(summary.helium_vented_kg, (0.0, 0.0));
    let v_mid = mission.system.middle.unwrap().balloon.volume_m3;
    let mut full = 0;
    for r in &records {
        let m = r.middle_gas.unwrap();
        let h = m.altitude_m.unwrap();
        let s = m.state.unwrap();
        let cap = capacity_kg(v_mid, h, 0.0);
        let p = us1976_pressure_pa(h);
        if m.helium_kg > cap {
            full += 1;
            // The ideal-gas law m·R_he·T/V − p (never below zero) …
            let dp = (m.helium_kg * R_HE * us1976_temperature_k(h) / v_mid - p).max(0.0);
            assert!((s.superpressure_pa - dp).abs() < 1e-4 * p, "{}: {} vs {dp}", r.time, s.superpressure_pa);
            // … within 6 Pa of the §2 law solved for Δp (the paper's density fit departs by 0.09 %).
            let by_density = p * (m.helium_kg / cap - 1.0);
            assert!(
                (s.superpressure_pa - by_density).abs() < 6.0,
                "{}: {} vs {by_density}",
                r.time,
                s.superpressure_pa
            );
            assert_eq!(s.fill_fraction, 1.0);
            assert_eq!(s.superpressure_margin_pa.unwrap(), 180.0 - s.superpressure_pa);
        } else {
            assert_eq!(s.superpressure_pa, 0.0);
            assert!((s.fill_fraction - m.helium_kg / cap).abs() < 1e-9);
        }
    }
    assert!(full > 0);
    let range = summary.middle_superpressure_pa.get().unwrap();
    assert!(range.min == 0.0 && range.max > 50.0 && range.max < 180.0, "{range:?}");
    assert!(summary.over_rating.is_empty());
}

#[test]
fn zero_pressure_lift_never_rises_as_helium_is_lost() {
    // Over the month at the fixed target altitude, the top balloon's lift only falls.
    let mission = scenario("t1-zero-pressure").mission().unwrap();
    let (_, records) = run(&mission, &month(), 64);
    assert!(records.windows(2).all(|w| w[1].top_net_lift_n <= w[0].top_net_lift_n));
    // And for any helium charge at any altitude, less helium never lifts more.
    let b = mission.system.middle.unwrap().balloon;
    for h in [15_000.0, 19_000.0, 20_000.0, 20_113.0, 22_000.0] {
        let air = stratotether::physics::atmosphere::standard_air(h);
        let lift = |m: f64| {
            stratotether::physics::balloon::Balloon { helium_mass_kg: m, ..b }
                .load(&air, &Default::default())
                .net_lift_n
        };
        let mut previous = f64::INFINITY;
        for k in 0..=40 {
            let m = b.helium_mass_kg * (1.05 - 0.01 * k as f64);
            let l = lift(m);
            assert!(l <= previous + 1e-9, "{h} m, {m} kg: {l} > {previous}");
            previous = l;
        }
    }
}

#[test]
fn max_wind_t1_under_zero_pressure() {
    // docs/model.md §10's T1 at the maximum wind: the middle balloon sits at 20,113 m, above its
    // 20 km fill; as zero-pressure it holds only what fits there, and settles lower.
    let profile = envelope().max_profile().clone();
    let env = Environment::standard(&profile);
    let solve = |name: &str| {
        let s = scenario(name);
        held(solve_equilibrium(&s.flight.unwrap().system, &env, 30_000.0, 1440.0, &s.solver).unwrap())
    };
    let sp = solve("t1");
    let zp = solve("t1-zero-pressure");
    let (h_sp, h_zp) = (sp.middle.unwrap().altitude_m, zp.middle.unwrap().altitude_m);
    println!(
        "max wind: middle {h_sp:.1} → {h_zp:.1} m, max tension {:.1} → {:.1} kgf, θ {:.2} → {:.2}°, length {:.1} → {:.1} m",
        sp.max_tension_n / G,
        zp.max_tension_n / G,
        sp.ground_angle_deg(),
        zp.ground_angle_deg(),
        sp.tether_length_m,
        zp.tether_length_m
    );
    assert!((h_sp - 20_113.0).abs() < 5.0);
    // The upper tether hangs from the top balloon alone, so the middle balloon stays where it was…
    assert!((h_zp - h_sp).abs() < 1e-6);
    // … full either way, but the zero-pressure envelope no longer carries the compressed helium
    // that does not fit at ambient pressure: its lift is higher by that helium's weight.
    let m = scenario("t1").flight.unwrap().system.middle.unwrap().balloon;
    let excess = m.helium_mass_kg - capacity_kg(m.volume_m3, h_sp, 0.0);
    let gained = zp.middle.unwrap().load.net_lift_n - sp.middle.unwrap().load.net_lift_n;
    assert!(excess > 2.0, "{excess}");
    assert!((gained - excess * G).abs() < 1e-6 * excess * G, "{gained} N vs {excess} kg");
    assert!((zp.max_tension_n - sp.max_tension_n).abs() / G < 1.0);
    assert!(zp.ground_angle_deg() > sp.ground_angle_deg());
}

#[test]
fn hourly_superheat_vents_by_day_and_loses_lift_at_night() {
    // Two days hourly, zero-pressure, +15 K by day / −4.5 K by night (the
    // balloon-learning-environment figures): the top balloon vents each morning and holds less at
    // night; as superpressure the overpressure peaks by day.
    let start = Utc.with_ymd_and_hms(2019, 7, 1, 0, 0, 0).unwrap();
    let series = synthesize(&envelope(), &SynthSettings::new(start, 48, TimeDelta::hours(1), 7)).unwrap();
    let superheat = Superheat { day_k: 15.0, night_k: -4.5 };
    let base = scenario("t1-zero-pressure").mission().unwrap();
    let mission = Mission { top_superheat: superheat, middle_superheat: superheat, ..base };
    let (summary, records) = run(&mission, &series, 64);
    assert_conserved(&mission, &records);
    // Siziwangqi (UTC+7.5 solar): the sun is up from ≈ 21 UTC to ≈ 12 UTC.
    let day: Vec<&InstantRecord> = records.iter().filter(|r| r.sun_elevation_deg.unwrap() > 10.0).collect();
    let night: Vec<&InstantRecord> = records.iter().filter(|r| r.sun_elevation_deg.unwrap() < -10.0).collect();
    assert!(!day.is_empty() && !night.is_empty());
    for r in &day {
        assert!(
            (r.top_gas.state.unwrap().gas_temperature_k - r.top_gas.state.unwrap().air_temperature_k - 15.0).abs()
                < 1e-9
        );
    }
    // By day the top balloon at 30 km holds ρ_he(T_air + 15 K)·V: the 15/226.5 = 6.6 % it
    // vented on the first morning is gone.
    let v = mission.system.top.volume_m3;
    let cap_day = capacity_kg(v, 30_000.0, 15.0);
    let filled = mission.system.top.helium_mass_kg;
    assert!(summary.helium_vented_kg.0 > 0.06 * filled, "{}", summary.helium_vented_kg.0);
    for r in &day {
        assert!(r.top_gas.helium_kg <= cap_day * (1.0 + 1e-9));
    }
    // At night the vented balloon shrinks to (T − 4.5)/(T + 15) of its volume: it lifts far less
    // than the same balloon with the gas at the air's temperature (≈ 0.077·ρ_air·V·g less).
    let (_, plain) = run(&base, &series, 64);
    let rho_v_g = paper_density_kg_m3(30_000.0) * v * G;
    for r in &night {
        let without = &plain[r.index];
        assert!(r.top_net_lift_n < without.top_net_lift_n - 0.07 * rho_v_g, "{}", r.time);
        assert!(r.top_gas.state.unwrap().fill_fraction < 0.92);
    }
    let sp_mission =
        Mission { top_superheat: superheat, middle_superheat: superheat, ..scenario("t1").mission().unwrap() };
    let (sp_summary, sp_records) = run(&sp_mission, &series, 64);
    assert_eq!(sp_summary.helium_vented_kg, (0.0, 0.0));
    let top_dp = |r: &&InstantRecord| r.top_gas.state.unwrap().superpressure_pa;
    let day_dp =
        sp_records.iter().filter(|r| r.sun_elevation_deg.unwrap() > 10.0).map(|r| top_dp(&r)).fold(0.0, f64::max);
    let night_dp =
        sp_records.iter().filter(|r| r.sun_elevation_deg.unwrap() < -10.0).map(|r| top_dp(&r)).fold(0.0, f64::max);
    // Δp by day = m·R_he·(T_air + 15)/V − p ≈ 79 Pa less the 14 Pa the fill lacks by the ideal-gas
    // law in the paper's air (docs/model.md, gas state) ≈ 64 Pa at 30 km; slack at night.
    assert!((day_dp - 64.0).abs() < 3.0, "{day_dp}");
    assert_eq!(night_dp, 0.0);
}

#[test]
fn scenario_gas_keys_are_checked() {
    use stratotether::scenario::load::Scenario;
    let path = crate::common::scenario_path("t1");
    let t1 = std::fs::read_to_string(&path).unwrap();
    let with = |old: &str, new: &str| Scenario::from_toml(&t1.replacen(old, new, 1), &path);
    let rating = "payload_mass_kg = 500.0\n";
    let s = with(rating, "payload_mass_kg = 500.0\nmax_superpressure_pa = 250.0\nsuperheat_day_k = 15\n").unwrap();
    let m = s.mission().unwrap();
    assert_eq!(m.system.top.gas, GasModel::Superpressure { max_superpressure_pa: 250.0 });
    assert_eq!(m.top_superheat, Superheat { day_k: 15.0, night_k: 0.0 });
    assert_eq!(m.site.unwrap().latitude_deg, 41.78);
    let e =
        with(rating, "payload_mass_kg = 500.0\ngas = \"zero-pressure\"\nmax_superpressure_pa = 250.0\n").unwrap_err();
    assert!(e.to_string().contains("top_balloon.max_superpressure_pa"), "{e}");
    let e = with(rating, "payload_mass_kg = 500.0\ngas = \"helium\"\n").unwrap_err();
    assert!(e.to_string().contains("zero-pressure"), "{e}");
    let e = with(rating, "payload_mass_kg = 500.0\nsuperheat_night_k = -500\n").unwrap_err();
    assert!(e.to_string().contains("superheat_night_k"), "{e}");
    let no_site = t1.replacen("latitude_deg = 41.78\n", "", 1).replacen(
        rating,
        "payload_mass_kg = 500.0\nsuperheat_day_k = 10\n",
        1,
    );
    let e = Scenario::from_toml(&no_site, &path).unwrap_err();
    assert!(e.to_string().contains("latitude_deg"), "{e}");
}

/// `mission` with a tether that never breaks (the march does not use F_break): these tests are
/// about the gas over the whole ascent, and the 12 mm tether parts in the jet on the maximum
/// envelope and on 22 ascents of the month (`tests/it/launch.rs`).
fn unbreakable(mut mission: Mission) -> Mission {
    mission.system.tether.breaking_force_n = f64::MAX;
    mission
}

/// The lift-off of `mission` through `profile`, every step's tether kept.
fn ascent(mission: &Mission, profile: &WindProfile) -> Ascent {
    let settings = LiftoffSettings { keep_solutions: true, ..LiftoffSettings::default() };
    lift_off(mission, &Environment::new(profile, ReplaySettings::default().density).unwrap(), &settings).unwrap()
}

#[test]
fn zero_pressure_ascent_past_its_fill_altitude_vents_to_the_capacity_at_the_top() {
    // T1 as zero-pressure raised to 30.5 km: the top balloon (full at 30 km) passes its fill
    // altitude and holds only what fits at 30.5 km; the middle one (full at 20 km) climbs past
    // 20 km and holds what fits at the highest altitude it reached on the way up.
    let mut mission = unbreakable(scenario("t1-zero-pressure").mission().unwrap());
    mission.target_altitude_m = 30_500.0;
    let top = mission.system.top;
    let mid = mission.system.middle.unwrap().balloon;
    let a = ascent(&mission, envelope().max_profile());
    assert!(a.failure.is_none(), "{:?}", a.failure);
    let last = a.steps.last().unwrap();
    assert_eq!(last.top_altitude_m, 30_500.0);
    let top_cap = capacity_kg(top.volume_m3, 30_500.0, 0.0);
    assert!(top.helium_mass_kg - top_cap > 0.01 * top.helium_mass_kg, "{} vs {top_cap}", top.helium_mass_kg);
    assert!(
        (last.top_gas.helium_held_kg - top_cap).abs() < 1e-4 * top_cap,
        "{} vs {top_cap}",
        last.top_gas.helium_held_kg
    );
    assert_eq!(last.top_gas.superpressure_pa, 0.0);
    // Below 30 km nothing of the top balloon has vented yet.
    let below = a.steps.iter().find(|s| s.top_altitude_m == 29_840.0).unwrap();
    assert_eq!(below.top_gas.helium_held_kg, top.helium_mass_kg);
    // The middle balloon: min(filled, capacity at the highest altitude it reached).
    let highest_m =
        a.steps.iter().filter_map(|s| s.solution.as_ref()?.middle.map(|m| m.altitude_m)).fold(0.0, f64::max);
    assert!(highest_m > 20_100.0, "{highest_m}");
    let mid_expected = mid.helium_mass_kg.min(capacity_kg(mid.volume_m3, highest_m, 0.0));
    assert!(mid_expected < mid.helium_mass_kg - 1.0);
    let mid_held = last.middle_gas.unwrap().helium_held_kg;
    assert!((mid_held - mid_expected).abs() < 1e-4 * mid_expected, "{mid_held} vs {mid_expected}");
    // As superpressure the same ascent keeps all its helium and reports the overpressure at the
    // top: Δp = m·R_he·T/V − p by the ideal-gas law.
    let mut sp = unbreakable(scenario("t1").mission().unwrap());
    sp.target_altitude_m = 30_500.0;
    let last = ascent(&sp, envelope().max_profile()).steps.pop().unwrap();
    let dp = top.helium_mass_kg * R_HE * us1976_temperature_k(30_500.0) / top.volume_m3 - us1976_pressure_pa(30_500.0);
    assert!(top.helium_mass_kg > top_cap && dp > 0.0);
    assert_eq!(last.top_gas.helium_held_kg, top.helium_mass_kg);
    assert!((last.top_gas.superpressure_pa - dp).abs() < 1e-3 * dp, "{} vs {dp}", last.top_gas.superpressure_pa);
    assert_eq!(last.top_gas.superpressure_margin_pa, Some(180.0 - last.top_gas.superpressure_pa));
}

#[test]
fn middle_balloon_altitude_rises_with_the_top() {
    // The assumption under which the lift-off carries venting exactly (src/launch/liftoff.rs):
    // over every coarse step of every ascent of the bundled month, wherever the middle balloon is
    // high enough to vent (its capacity below its fill) it only climbs as the top balloon climbs.
    // (Lower down it is not monotone: it sinks by about a metre near 7 km on 1 July, harmless
    // there because it is slack and vents nothing.)
    // At T1's 30 km target it can vent on only a few steps of the month; raised to 30.5 km, on
    // many more.
    let mut mission = unbreakable(scenario("t1-zero-pressure").mission().unwrap());
    let filled = mission.system.middle.unwrap().balloon.helium_mass_kg;
    let mut venting_steps = 0;
    let series = month();
    for (target_m, instant) in
        [30_000.0, 30_500.0].into_iter().flat_map(|t| series.instants().iter().map(move |i| (t, i)))
    {
        mission.target_altitude_m = target_m;
        let a = ascent(&mission, &instant.profile);
        let heights: Vec<(f64, f64)> = a
            .steps
            .iter()
            .filter_map(|s| Some((s.solution.as_ref()?.middle?.altitude_m, s.middle_gas?.capacity_kg)))
            .collect();
        assert!(heights.len() > 50, "{}", instant.time);
        for w in heights.windows(2) {
            if w[1].1 < filled {
                venting_steps += 1;
                assert!(w[1].0 >= w[0].0, "{}: middle balloon {} → {} m", instant.time, w[0].0, w[1].0);
            }
        }
    }
    println!("{venting_steps} coarse steps where the middle balloon can vent");
    assert!(venting_steps > 124, "{venting_steps}");
}

#[test]
fn launch_screen_and_replay_agree_at_the_target() {
    // The same profile, fresh balloons: the ascent's step at the target altitude and the replay's
    // first instant hold the same helium and the same tension, zero-pressure and superpressure.
    let series = month();
    for name in ["t1-zero-pressure", "t1"] {
        let mission = unbreakable(scenario(name).mission().unwrap());
        for instant in &series.instants()[..8] {
            let last = ascent(&mission, &instant.profile).steps.pop().unwrap();
            assert_eq!(last.top_altitude_m, mission.target_altitude_m);
            let one = WindSeries::new(vec![instant.clone()]).unwrap();
            let r = run(&mission, &one, 1).1.pop().unwrap();
            let (top, mid) = (r.top_gas.state.unwrap(), r.middle_gas.unwrap().state.unwrap());
            assert!((last.top_gas.helium_held_kg - top.helium_held_kg).abs() < 1e-9 * top.helium_held_kg);
            let m = last.middle_gas.unwrap();
            assert!(
                (m.helium_held_kg - mid.helium_held_kg).abs() < 1e-6 * mid.helium_held_kg,
                "{name} {}",
                instant.time
            );
            assert_eq!(m.superpressure_pa == 0.0, mid.superpressure_pa == 0.0);
            let t = r.outcome.solution().unwrap().max_tension_n;
            assert!(
                (last.max_tension_n - t).abs() < 1e-6 * t,
                "{name} {}: {} vs {t} N",
                instant.time,
                last.max_tension_n
            );
        }
    }
}
