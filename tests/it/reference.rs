//! docs/model.md §10: what this model gives on the paper's cases, row by row
//! (θ within 0.1°, volumes within 0.05 %, lengths within 5 m, tensions within 1 kgf).

use crate::common::{envelope, held, scenario, G};
use stratotether::design::method::{design_system, Design, DesignOutcome};
use stratotether::physics::environment::Environment;
use stratotether::physics::equilibrium::{solve_equilibrium, FailureReason, Solution, SolveOutcome};

const LEVELS: [f64; 4] = [0.508, 0.610, 0.745, 1.0];

fn solve_system(name: &str, scale: f64) -> SolveOutcome {
    let s = scenario(name);
    let flight = s.flight.unwrap();
    let profile = envelope().profile(scale);
    solve_equilibrium(
        &flight.system,
        &Environment::standard(&profile),
        flight.target_altitude_m,
        s.site.ground_altitude_m,
        &s.solver,
    )
    .unwrap()
}

fn design(name: &str) -> Design {
    let s = scenario(name);
    let e = envelope();
    match design_system(&s.design.unwrap(), &Environment::standard(e.max_profile()), &s.solver).unwrap() {
        DesignOutcome::Feasible(d) => d,
        DesignOutcome::Infeasible(why) => panic!("{name}: {why}"),
    }
}

fn assert_within(what: &str, value: f64, expected: f64, tolerance: f64) {
    assert!((value - expected).abs() <= tolerance, "{what}: {value} differs from {expected} by more than {tolerance}");
}

fn assert_volume(what: &str, value: f64, expected: f64) {
    assert_within(what, value, expected, 5e-4 * expected);
}

#[test]
fn t1_design() {
    let d = design("t1-design");
    assert_volume("V1", d.system.top.volume_m3, 452_199.0);
    assert_within("top mass with payload kg", d.system.top.structural_mass_kg(), 2195.1, 0.05);
    let m = d.system.middle.unwrap();
    assert_volume("V2", m.balloon.volume_m3, 14_140.0);
    assert_within("middle mass kg", m.balloon.envelope_mass_kg, 172.8, 0.05);
    assert_within("L12 m", m.tether_length_below_top_m, 10_291.0, 5.0);
    assert_within("θ at max wind", d.solution.ground_angle_deg(), 29.0, 0.1);
    assert_within("tether length m", d.solution.tether_length_m, 33_450.0, 5.0);
    // Constant K_SF: the tension is T_max at the top and just below the middle balloon.
    assert_within("max tension kgf", d.solution.max_tension_n / G, 16_157.0 / 3.1, 1e-3);
}

#[test]
fn t2_design() {
    let d = design("t2-design");
    assert_volume("V1", d.system.top.volume_m3, 408_028.0);
    let m = d.system.middle.unwrap();
    assert_volume("V2", m.balloon.volume_m3, 14_194.0);
    assert_within("L12 m", m.tether_length_below_top_m, 10_336.0, 5.0);
    assert_within("θ at max wind", d.solution.ground_angle_deg(), 13.5, 0.1);
}

#[test]
fn s1_design() {
    let d = design("s1-design");
    assert_volume("V1", d.system.top.volume_m3, 57_605.0);
    assert!(d.system.middle.is_none());
}

fn thetas(name: &str, levels: &[f64]) -> Vec<f64> {
    levels.iter().map(|&k| held(solve_system(name, k)).ground_angle_deg()).collect()
}

fn assert_thetas(name: &str, levels: &[f64], expected: &[f64]) {
    for ((theta, want), level) in thetas(name, levels).iter().zip(expected).zip(levels) {
        assert_within(&format!("{name} θ at {level}"), *theta, *want, 0.1);
    }
}

#[test]
fn t1_system_ground_angles() {
    assert_thetas("t1", &LEVELS, &[71.4, 63.7, 52.3, 28.7]);
}

#[test]
fn t1_system_tension_and_middle_altitude_range() {
    let solutions: Vec<Solution> = LEVELS.iter().map(|&k| held(solve_system("t1", k))).collect();
    let tensions: Vec<f64> = solutions.iter().map(|s| s.max_tension_n / G).collect();
    let middles: Vec<f64> = solutions.iter().map(|s| s.middle.unwrap().altitude_m).collect();
    assert_within("max tension at 70 %", tensions[0], 4952.0, 1.0);
    assert_within("max tension at 100 %", tensions[3], 5210.0, 1.0);
    assert_within("middle altitude at 70 %", middles[0], 19_847.0, 5.0);
    assert_within("middle altitude at 100 %", middles[3], 20_113.0, 5.0);
    // Both grow monotonically with the wind.
    assert!(tensions.windows(2).all(|w| w[1] > w[0]));
    assert!(middles.windows(2).all(|w| w[1] > w[0]));
}

#[test]
fn t1_system_at_max_wind() {
    let s = held(solve_system("t1", 1.0));
    assert_within("ground tension east kgf", s.ground_tension_n.x / G, 3087.0, 1.0);
    assert_within("ground tension up kgf", s.ground_tension_n.z / G, 1692.0, 1.0);
    assert_within("tether length m", s.tether_length_m, 33_503.0, 5.0);
}

#[test]
fn t2_system_ground_angles() {
    assert_thetas("t2", &LEVELS, &[67.1, 57.7, 43.9, 12.6]);
}

#[test]
fn s2_system_holds_to_90_percent_and_fails_at_max_near_2000_m() {
    assert_thetas("s2", &LEVELS[..3], &[64.3, 53.9, 38.5]);
    match solve_system("s2", 1.0) {
        SolveOutcome::CannotHold(f) => {
            assert_eq!(f.reason, FailureReason::TetherHorizontal);
            assert_within("failure altitude m", f.altitude_m, 2000.0, 100.0);
        }
        SolveOutcome::Held(s) => panic!("S2 should not hold the max wind, got θ = {}", s.ground_angle_deg()),
    }
}

#[test]
fn s1_system_ground_angles() {
    assert_thetas("s1", &LEVELS, &[66.9, 57.2, 42.7, 4.4]);
}

#[test]
fn t1_leakage_over_31_days_at_max_wind() {
    let s = scenario("t1");
    let flight = s.flight.unwrap();
    let mut leaked = flight.system;
    leaked.top = leaked.top.leaked(flight.top_leak_kg_per_day, 31.0);
    let middle = leaked.middle.as_mut().unwrap();
    middle.balloon = middle.balloon.leaked(flight.middle_leak_kg_per_day, 31.0);
    let profile = envelope().max_profile().clone();
    let env = Environment::standard(&profile);
    let before = held(solve_system("t1", 1.0));
    let after = held(solve_equilibrium(&leaked, &env, 30_000.0, 1440.0, &s.solver).unwrap());
    assert_within("drop of max tension kgf", (before.max_tension_n - after.max_tension_n) / G, 90.0, 1.0);
    assert_within("drop of θ", before.ground_angle_deg() - after.ground_angle_deg(), 1.7, 0.1);
}
