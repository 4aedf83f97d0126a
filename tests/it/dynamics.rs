//! The elastic static solve and the lumped-mass dynamic model, checked against the
//! elastic static solution, closed forms and their own convergence.

use crate::common::{envelope, held, scenario, G};
use approx::assert_relative_eq;
use nalgebra::Vector3;
use stratotether::dynamics::field::{SteadyWind, WindField};
use stratotether::dynamics::integrator::{IntegrationSettings, Simulation};
use stratotether::dynamics::line::LineProperties;
use stratotether::dynamics::model::{DynamicState, DynamicSystem, TopEnd};
use stratotether::dynamics::winch::Winch;
use stratotether::physics::environment::Environment;
use stratotether::physics::equilibrium::{solve_equilibrium, Solution, SolverSettings, TetherSystem};
use stratotether::physics::tether::Tether;
use stratotether::physics::wind::WindProfile;

fn elastic() -> SolverSettings {
    SolverSettings { elastic_tether: true, max_step_m: 50.0, ..SolverSettings::default() }
}

fn t1_system() -> TetherSystem {
    scenario("t1").flight.unwrap().system
}

fn solve(system: &TetherSystem, profile: &WindProfile, settings: &SolverSettings) -> Solution {
    held(solve_equilibrium(system, &Environment::standard(profile), 30_000.0, 1440.0, settings).unwrap())
}

#[test]
fn elastic_vertical_tether_matches_the_closed_form() {
    // Calm air, one balloon: |T| = T₀ − λ·g·s and dz/ds = 1 + |T|/EA, so the height H and the
    // unstretched length L obey H = L + (T₀·L − λ·g·L²/2)/EA.
    let calm = WindProfile::new(vec![0.0, 31_000.0], vec![0.0; 2], vec![0.0; 2]).unwrap();
    let mut system = t1_system();
    system.middle = None;
    let ea = system.tether.axial_stiffness_n;
    let s = solve(&system, &calm, &elastic());
    let (t0, w) = (s.top_load.force_n.z, system.tether.weight_per_length_n_m());
    let h = 30_000.0 - 1440.0;
    // w/2·L² − (EA + T₀)·L + EA·H = 0, smaller root.
    let (a, b, c) = (0.5 * w, -(ea + t0), ea * h);
    let l = (-b - (b * b - 4.0 * a * c).sqrt()) / (2.0 * a);
    assert_relative_eq!(s.tether_length_m, l, max_relative = 1e-9);
    assert_relative_eq!(s.stretched_tether_length_m, h, max_relative = 1e-9);
    // The inextensible solve: both lengths equal the height.
    let rigid = solve(&system, &calm, &SolverSettings::default());
    assert_eq!(rigid.stretched_tether_length_m, rigid.tether_length_m);
    assert_relative_eq!(rigid.tether_length_m, h, max_relative = 1e-12);
}

#[test]
fn t1_stretches_by_about_one_percent_at_the_maximum_wind() {
    let system = t1_system();
    let max = envelope().max_profile().clone();
    let rigid = solve(&system, &max, &SolverSettings::default());
    let s = solve(&system, &max, &elastic());
    let stretch = s.stretched_tether_length_m / s.tether_length_m - 1.0;
    // Mean |T| ≈ 4,200 kgf over EA = 5.57 MN: 0.74 %.
    assert!((0.006..0.009).contains(&stretch), "stretch {stretch}");
    // Less cable for nearly the same geometry and tensions.
    assert!(s.tether_length_m < rigid.tether_length_m);
    assert_relative_eq!(s.stretched_tether_length_m, rigid.tether_length_m, max_relative = 0.01);
    assert_relative_eq!(s.max_tension_n, rigid.max_tension_n, max_relative = 0.01);
    // The stretched tether stands 1.1° steeper at the winch (28.7° rigid, 29.8° elastic).
    let steeper = s.ground_angle_deg() - rigid.ground_angle_deg();
    assert!((0.5..1.5).contains(&steeper), "θ changes by {steeper}°");
    assert!(s.max_tension_n / G > 5_200.0 && s.max_tension_n / G < 5_230.0);
}

/// |T| of the static solution at unstretched arc length `s_m` (linear between profile nodes).
fn static_at(solution: &Solution, s_m: f64) -> (Vector3<f64>, f64) {
    let nodes = &solution.nodes;
    let k = nodes.partition_point(|n| n.arc_length_m < s_m).clamp(1, nodes.len() - 1);
    let (a, b) = (&nodes[k - 1], &nodes[k]);
    let span = b.arc_length_m - a.arc_length_m;
    let f = if span > 0.0 { (s_m - a.arc_length_m) / span } else { 1.0 };
    let r = a.position_enu_m + (b.position_enu_m - a.position_enu_m) * f;
    let t = a.tension_n.norm() + (b.tension_n.norm() - a.tension_n.norm()) * f;
    (r, t)
}

/// Largest relative differences (positions over distance from the winch, tensions) between the
/// simulation and a static solution.
fn static_errors<W: WindField>(sim: &Simulation<'_, W>, solution: &Solution) -> (f64, f64) {
    let system = sim.system();
    let state = sim.state();
    let length = state.winch.length_m;
    let mut position: f64 = 0.0;
    for (i, r) in state.positions_m.iter().enumerate().take(system.segments) {
        let (expected, _) = static_at(solution, system.node_arc_length_m(i, length));
        position = position.max((r - expected).norm() / expected.coords_dist());
    }
    let mut tension: f64 = 0.0;
    for (j, seg) in sim.segment_states().iter().enumerate() {
        let mid = 0.5 * (system.node_arc_length_m(j, length) + system.node_arc_length_m(j + 1, length));
        let (_, expected) = static_at(solution, mid);
        tension = tension.max((seg.tension_n - expected).abs() / expected);
    }
    (position, tension)
}

trait Distance {
    fn coords_dist(&self) -> f64;
}
impl Distance for Vector3<f64> {
    /// Distance from the winch at (0, 0, 1440 m).
    fn coords_dist(&self) -> f64 {
        (self - Vector3::new(0.0, 0.0, 1440.0)).norm()
    }
}

#[test]
fn t1_settles_to_the_elastic_static_solution_after_a_wind_change() {
    // Start at rest on the static solution at the 80 % wind; the wind becomes the maximum and the
    // winch pays out to the static length of the maximum wind; the motion settles on it.
    let system = t1_system();
    let max = envelope().max_profile().clone();
    let start = solve(&system, &max.scaled(0.610), &elastic());
    let target = solve(&system, &max, &elastic());
    let winch = Winch { max_rate_m_s: 5.0, max_acceleration_m_s2: 0.2 };
    let model = DynamicSystem::from_tether_system(&system, 50, start.tether_length_m, winch).unwrap();
    let state = model.state_from_static(&start).unwrap();
    let environment = Environment::standard(&max);
    let wind = SteadyWind { environment: &environment };
    let mut sim = Simulation::new(model, state, &wind, &IntegrationSettings::default()).unwrap();
    sim.set_winch_target_m(target.tether_length_m);
    // The slowest mode, the whole tether creeping against its drag, decays over ~1,000 s.
    sim.run_until(6000.0, 1e9, |_| {}).unwrap();
    let (position, tension) = static_errors(&sim, &target);
    assert!(position < 0.005, "node positions differ by {:.3} %", 100.0 * position);
    assert!(tension < 0.005, "tensions differ by {:.3} %", 100.0 * tension);
}

#[test]
fn t1_at_rest_on_its_static_solution_stays_there() {
    // The discrete equilibrium: released on the elastic static solution at the 90 % wind.
    let system = t1_system();
    let profile = envelope().max_profile().scaled(0.745);
    let start = solve(&system, &profile, &elastic());
    for segments in [50, 100] {
        let model =
            DynamicSystem::from_tether_system(&system, segments, start.tether_length_m, Winch::default()).unwrap();
        let state = model.state_from_static(&start).unwrap();
        let environment = Environment::standard(&profile);
        let wind = SteadyWind { environment: &environment };
        let mut sim = Simulation::new(model, state, &wind, &IntegrationSettings::default()).unwrap();
        let (p0, t0) = static_errors(&sim, &start);
        sim.run_until(600.0, 1e9, |_| {}).unwrap();
        let (p, t) = static_errors(&sim, &start);
        // The interpolated start is off by up to 1.8 % in tension (N = 50); the motion removes it.
        assert!(p0 < 0.001 && t0 < 0.02, "N {segments}: start {p0}, {t0}");
        assert!(sim.snapshot().max_node_speed_m_s < 0.05);
        assert!(p < 0.005 && t < 0.005, "N {segments}: positions {p}, tensions {t}");
    }
}

/// A fixed-fixed segment of the 12 mm cable from the winch at 1440 m to `top`, on `segments`
/// segments of total unstretched length `length_m`, no drag, no internal damping, in calm air.
fn taut_segment(top: Vector3<f64>, length_m: f64, segments: usize, bump_m: f64) -> (DynamicSystem, DynamicState) {
    let mut tether = Tether::from_catalogue(12.0, 0.0).unwrap();
    tether.normal_drag_coefficient = 0.0;
    let system = DynamicSystem {
        line: LineProperties { tether, damping_ratio: 0.0 },
        top: TopEnd::Fixed,
        middle: None,
        winch: Winch::default(),
        segments,
    };
    let bottom = Vector3::new(0.0, 0.0, 1440.0);
    let chord = top - bottom;
    // A transverse bump, the fundamental mode's shape, normal to the chord (along y).
    let positions = (0..=segments)
        .map(|i| {
            let f = 1.0 - i as f64 / segments as f64;
            bottom + chord * f + Vector3::y() * (bump_m * (std::f64::consts::PI * f).sin())
        })
        .collect();
    (system, DynamicState::at_rest(positions, length_m))
}

fn calm() -> WindProfile {
    WindProfile::new(vec![0.0, 31_000.0], vec![0.0; 2], vec![0.0; 2]).unwrap()
}

#[test]
fn transverse_waves_on_a_taut_segment_travel_at_the_square_root_of_t_over_lambda() {
    // Both schemes: the explicit at its axial Courant step, the implicit at its default step (one
    // transverse Courant number: 0.034 s on these 25 m segments, 25 steps a period).
    // The implicit step's phase error at 79 steps a period: 0.8 % (ROS2's error constant is large).
    for (integration, tolerance) in [(IntegrationSettings::explicit(), 2e-3), (IntegrationSettings::default(), 1e-2)] {
        transverse_wave_period(integration, tolerance);
    }
}

fn transverse_wave_period(integration: IntegrationSettings, tolerance: f64) {
    // The fundamental of a string fixed at both ends has period 2·L/c, c = √(T/λ') with λ' = λ/(1+ε)
    // the stretched line density; gravity varies T along 1 km by λ·g·L = 0.9 kN of 50 kN.
    let tether = Tether::from_catalogue(12.0, 1.17).unwrap();
    let strain = 50_000.0 / tether.axial_stiffness_n;
    let (system, state) = taut_segment(Vector3::new(0.0, 0.0, 2440.0), 1000.0 / (1.0 + strain), 40, 1.0);
    let profile = calm();
    let environment = Environment::standard(&profile);
    let wind = SteadyWind { environment: &environment };
    let mut sim = Simulation::new(system, state, &wind, &integration).unwrap();
    let mut crossings = Vec::new();
    let mut previous = (0.0, sim.state().positions_m[20].y);
    while sim.state().time_s < 12.0 {
        sim.step().unwrap();
        let now = (sim.state().time_s, sim.state().positions_m[20].y);
        if previous.1 < 0.0 && now.1 >= 0.0 {
            crossings.push(previous.0 + (now.0 - previous.0) * previous.1 / (previous.1 - now.1));
        }
        previous = now;
    }
    let periods = crossings.len() - 1;
    let period = (crossings[periods] - crossings[0]) / periods as f64;
    let c = (50_000.0 * (1.0 + strain) / tether.linear_density_kg_m).sqrt();
    assert!(periods >= 3);
    assert_relative_eq!(period, 2.0 * 1000.0 / c, max_relative = tolerance);
}

/// Largest |E(t) − E(0)| over `duration_s`, relative to the initial elastic energy.
fn energy_drift(time_step_s: f64, duration_s: f64) -> f64 {
    let tether = Tether::from_catalogue(12.0, 1.17).unwrap();
    // A 1 km chord slanting 37° off the vertical, 0.5 % stretched, plucked sideways by 5 m.
    let (system, state) = taut_segment(Vector3::new(600.0, 0.0, 2240.0), 1000.0 / 1.005, 40, 5.0);
    let profile = calm();
    let environment = Environment::standard(&profile);
    let wind = SteadyWind { environment: &environment };
    let settings = IntegrationSettings { time_step_s: Some(time_step_s), ..IntegrationSettings::explicit() };
    let mut sim = Simulation::new(system, state, &wind, &settings).unwrap();
    let elastic = 0.5 * tether.axial_stiffness_n * 1000.0 * 0.005f64.powi(2);
    let e0 = sim.tether_energy_j();
    let mut drift: f64 = 0.0;
    while sim.state().time_s < duration_s {
        sim.step().unwrap();
        drift = drift.max((sim.tether_energy_j() - e0).abs());
    }
    drift / elastic
}

#[test]
fn without_drag_or_damping_energy_is_conserved_to_first_order() {
    // Symplectic Euler: the energy error stays bounded and halves with the step.
    // (The Courant limit of these 25 m segments is 0.0032 s.)
    let coarse = energy_drift(0.002, 10.0);
    let fine = energy_drift(0.001, 10.0);
    assert!(coarse < 0.05, "energy error {coarse}");
    let order = (coarse / fine).log2();
    assert!((0.8..1.3).contains(&order), "order {order}: {coarse} then {fine}");
}

#[test]
fn a_step_beyond_the_courant_limit_is_a_named_divergence_not_a_panic() {
    let (system, state) = taut_segment(Vector3::new(600.0, 0.0, 2240.0), 1000.0 / 1.005, 40, 5.0);
    let profile = calm();
    let environment = Environment::standard(&profile);
    let wind = SteadyWind { environment: &environment };
    let settings = IntegrationSettings { time_step_s: Some(0.01), ..IntegrationSettings::explicit() };
    let mut sim = Simulation::new(system, state, &wind, &settings).unwrap();
    let error = sim.run_until(100.0, 1e9, |_| {}).unwrap_err();
    assert!(matches!(error, stratotether::dynamics::model::DynamicsError::Diverged { .. }), "{error}");
}

#[test]
fn simulate_json_contract_and_bad_gust() {
    use crate::cli::{stderr, stratotether, succeeded_json};
    let out = stratotether(&[
        "simulate",
        "scenarios/t1.toml",
        "--duration-s",
        "60",
        "--segments",
        "40",
        "--gust",
        "5,20,8000,14000",
        "--format",
        "json",
    ]);
    let v = succeeded_json(&out);
    let end = &v["end"];
    for key in ["max_tension_kgf", "theta_ground_deg", "top_altitude_m", "middle_altitude_m", "tether_length_m"] {
        assert!(end[key].as_f64().unwrap().is_finite(), "{key}");
    }
    assert!(end["settled"].is_boolean());
    let quasi = v["quasi_static"][0]["max_tension_kgf"].as_f64().unwrap();
    assert!((quasi - 5216.1).abs() < 0.5, "quasi-static {quasi}");
    // The gust raises the peak above the steady static tension.
    let peak = v["peaks"]["max_tension_kgf"].as_f64().unwrap();
    assert!(peak > quasi && peak < 1.5 * quasi, "peak {peak}");
    assert!((v["tether_length_m"].is_null()) && (end["tether_length_m"].as_f64().unwrap() - 33_028.6).abs() < 0.5);

    let bad = stratotether(&["simulate", "scenarios/t1.toml", "--gust", "5,0,8000,14000"]);
    assert_eq!(bad.status.code(), Some(2));
    assert!(stderr(&bad).contains("--gust"), "{}", stderr(&bad));
}

/// A paper system (`t1`, `t2`, `s1`, `s2`) released at rest on its elastic static solution at
/// the envelope scale `scale`, `segments` segments, run for `duration_s`: the largest relative
/// node-position and segment-tension differences from that static solution at the start and at
/// the end, and the fastest node at the end.
fn released_on_static(name: &str, scale: f64, segments: usize, duration_s: f64) -> ([f64; 2], [f64; 2], f64) {
    let flight = scenario(name).flight.unwrap();
    let profile = envelope().max_profile().scaled(scale);
    let environment = Environment::standard(&profile);
    let settings = SolverSettings { max_step_m: 25.0, ..elastic() };
    let start =
        held(solve_equilibrium(&flight.system, &environment, flight.target_altitude_m, 1440.0, &settings).unwrap());
    let model =
        DynamicSystem::from_tether_system(&flight.system, segments, start.tether_length_m, Winch::default()).unwrap();
    let state = model.state_from_static(&start).unwrap();
    let wind = SteadyWind { environment: &environment };
    let mut sim = Simulation::new(model, state, &wind, &IntegrationSettings::default()).unwrap();
    let (p0, t0) = static_errors(&sim, &start);
    sim.run_until(duration_s, 1e9, |_| {}).unwrap();
    let (p, t) = static_errors(&sim, &start);
    ([p0, t0], [p, t], sim.snapshot().max_node_speed_m_s)
}

/// The envelope's 70, 80, 90 and 100 % curves (scenarios/wind/siziwangqi-2019-07-envelope.csv).
const LEVELS: [(&str, f64); 4] = [("p70", 0.508), ("p80", 0.610), ("p90", 0.745), ("max", 1.0)];

#[test]
fn the_four_paper_systems_settle_on_their_static_solutions_at_70_to_100_percent_winds() {
    // Released on the elastic static solution (interpolated onto the nodes, so up to ~2 % off in
    // tension at the start), each system settles back on it: nodes and tensions within 0.5 %.
    // S2 cannot hold at the maximum wind (docs/model.md §10), so it runs at 70–90 %.
    for name in ["t1", "t2", "s1", "s2"] {
        for (level, scale) in LEVELS {
            if name == "s2" && level == "max" {
                continue;
            }
            let (start, end, speed) = released_on_static(name, scale, 40, 600.0);
            println!("{name} {level}: start {start:?}, end {end:?}, fastest node {speed:.4} m/s");
            assert!(start[0] < 0.002, "{name} {level}: start positions {start:?}");
            assert!(end[0] < 0.005 && end[1] < 0.005, "{name} {level}: positions, tensions off by {end:?}");
            assert!(speed < 0.05, "{name} {level}: still moving at {speed} m/s");
        }
    }
}

#[test]
#[ignore = "heavier: 11 runs of 3,000 s or more, until settled (about 45 s); its result is in the README"]
fn the_four_paper_systems_settle_from_the_70_percent_state_to_each_wind() {
    // From rest on the static solution at the 70 % wind, the wind set to the 80/90/100 % curve and
    // the winch paying out to that wind's static length (as in the T1 test above), run until every
    // node is slower than 5 mm/s.
    for name in ["t1", "t2", "s1", "s2"] {
        let flight = scenario(name).flight.unwrap();
        let max = envelope().max_profile().clone();
        let settings = SolverSettings { max_step_m: 25.0, ..elastic() };
        let h = flight.target_altitude_m;
        let solve_at = |p: &WindProfile| {
            held(solve_equilibrium(&flight.system, &Environment::standard(p), h, 1440.0, &settings).unwrap())
        };
        let start = solve_at(&max.scaled(LEVELS[0].1));
        for (level, scale) in &LEVELS[1..] {
            if name == "s2" && *level == "max" {
                continue;
            }
            let profile = max.scaled(*scale);
            let target = solve_at(&profile);
            let winch = Winch { max_rate_m_s: 5.0, max_acceleration_m_s2: 0.2 };
            let model = DynamicSystem::from_tether_system(&flight.system, 50, start.tether_length_m, winch).unwrap();
            let state = model.state_from_static(&start).unwrap();
            let environment = Environment::standard(&profile);
            let wind = SteadyWind { environment: &environment };
            let mut sim = Simulation::new(model, state, &wind, &IntegrationSettings::default()).unwrap();
            sim.set_winch_target_m(target.tether_length_m);
            // Until every node is slower than 5 mm/s, in 1,000 s pieces, at least 3,000 s.
            let mut end_s = 3000.0;
            sim.run_until(end_s, 1e9, |_| {}).unwrap();
            while sim.snapshot().max_node_speed_m_s > 0.005 && end_s < 30_000.0 {
                end_s += 1000.0;
                sim.run_until(end_s, 1e9, |_| {}).unwrap();
            }
            let (position, tension) = static_errors(&sim, &target);
            let speed = sim.snapshot().max_node_speed_m_s;
            println!(
                "{name} p70 → {level}: after {end_s} s positions {position:.5}, tensions {tension:.5}, fastest node {speed:.4} m/s"
            );
            assert!(position < 0.005 && tension < 0.005, "{name} {level}: {position}, {tension}");
        }
    }
}

/// tests/data/moordyn/balloon_step.csv: its `# param:` values and its rows.
fn moordyn_result() -> (std::collections::HashMap<String, f64>, Vec<[f64; 5]>) {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/moordyn/balloon_step.csv");
    let text = std::fs::read_to_string(path).unwrap();
    let mut params = std::collections::HashMap::new();
    let mut rows = Vec::new();
    for line in text.lines() {
        if let Some(p) = line.strip_prefix("# param: ") {
            let (k, v) = p.split_once(" = ").unwrap();
            params.insert(k.to_string(), v.parse().unwrap());
        } else if !line.starts_with('#') && !line.starts_with("time_s") {
            let v: Vec<f64> = line.split(',').map(|x| x.parse().unwrap()).collect();
            rows.push([v[0], v[1], v[2], v[3], v[4]]);
        }
    }
    (params, rows)
}

/// stratotether's run of the cross-check's configuration against MoorDyn's rows, with the balloon's
/// added-mass coefficient `added_mass`: the largest differences of the top and anchor tensions
/// (relative), the body's x and z (m), and the rise of the top tension over the run, N.
fn moordyn_differences(added_mass: Option<f64>, integration: &IntegrationSettings) -> ([f64; 4], f64) {
    use stratotether::dynamics::bodies::BalloonBody;
    use stratotether::dynamics::field::UniformFlow;
    use stratotether::physics::atmosphere::AirState;
    use stratotether::physics::balloon::Balloon;
    let (p, md) = moordyn_result();
    let air = AirState {
        density_kg_m3: p["density_kg_m3"],
        temperature_k: p["temperature_k"],
        pressure_pa: p["pressure_pa"],
    };
    let tether = Tether {
        diameter_m: p["diameter_m"],
        linear_density_kg_m: p["linear_density_kg_m"],
        breaking_force_n: 16_157.0 * G,
        normal_drag_coefficient: p["normal_drag_coefficient"],
        axial_stiffness_n: p["axial_stiffness_n"],
    };
    let balloon = Balloon {
        volume_m3: p["volume_m3"],
        envelope_mass_kg: p["envelope_mass_kg"],
        payload_mass_kg: 0.0,
        helium_mass_kg: p["helium_mass_kg"],
        drag_coefficient: p["drag_coefficient"],
        lift_coefficient: 0.0,
        gas_temperature_excess_k: 0.0,
        gas: Default::default(),
    };
    let segments = p["segments"] as usize;
    let length = p["tether_length_m"];
    let body = BalloonBody { balloon, added_mass_coefficient: added_mass.unwrap_or(p["added_mass_coefficient"]) };
    let system = DynamicSystem {
        line: LineProperties { tether, damping_ratio: p["damping_ratio"] },
        top: TopEnd::Balloon(body),
        middle: None,
        winch: Winch::default(),
        segments,
    };
    assert!(
        (system.line.internal_damping_n_s(length / segments as f64) / p["internal_damping_n_s"] - 1.0).abs() < 1e-12
    );
    // At rest in still fluid: |T| = T₀ − λ·g·s from the top, z(s) = ∫_s^L (1 + |T|/EA) ds.
    let t0 = balloon.load(&air, &Vector3::zeros()).force_n.z;
    let (w, ea) = (tether.weight_per_length_n_m(), tether.axial_stiffness_n);
    let z = |s: f64| (length - s) + (t0 * (length - s) - 0.5 * w * (length * length - s * s)) / ea;
    let positions = (0..=segments).map(|i| Vector3::new(0.0, 0.0, z(length * i as f64 / segments as f64))).collect();
    let flow = UniformFlow {
        air,
        before_m_s: Vector3::zeros(),
        after_m_s: Vector3::new(p["current_m_s"], 0.0, 0.0),
        start_s: 0.0,
        ramp_s: 0.0,
        fluid_inertia: false,
    };
    let state = DynamicState::at_rest(positions, length);
    let mut sim = Simulation::new(system, state, &flow, integration).unwrap();
    let mut worst = [0.0f64; 4];
    for row in &md {
        sim.run_until(row[0], 1e9, |_| {}).unwrap();
        let seg = sim.segment_states();
        let r = sim.state().positions_m[0];
        let now = [
            (seg[0].tension_n - row[1]).abs() / row[1],
            (seg[segments - 1].tension_n - row[2]).abs() / row[2],
            (r.x - row[3]).abs(),
            (r.z - row[4]).abs(),
        ];
        for (w, n) in worst.iter_mut().zip(now) {
            *w = w.max(n);
        }
    }
    let rise = md.last().unwrap()[1] - md[0][1];
    (worst, rise)
}

#[test]
fn moordyn_current_step_tension_agrees() {
    // tools/moordyn_crosscheck.py: a 2,000 m³ balloon on 1 km of 12 mm cable anchored at the
    // ground, in one fluid of 1.225 kg/m³; the current steps from 0 to 10 m/s at t = 0 and the
    // body swings 280 m downstream in 120 s while the top tension rises by 668 N. The same
    // configuration here, built from the CSV's parameters, on the same 40 segments. Tolerance:
    // 0.1 % of the tension (18 N, 2.7 % of the rise) and 0.5 m, for what differs between the models
    // (MoorDyn's drag at the nodes on the mean tangent against ours at segment midpoints, its RK2
    // against our symplectic Euler); measured: 0.009 % and 0.016 m.
    // Both schemes; the implicit one at a step of 0.05 s, so that MoorDyn's rows every 0.5 s are
    // met within a step. The current's step at t = 0 rings the cable's axial modes, which MoorDyn
    // and the explicit scheme resolve and the L-stable implicit step damps: its tensions are
    // within 0.3 % (measured 0.16 % and 0.17 %), the body's motion as close as the explicit's.
    let implicit = IntegrationSettings { time_step_s: Some(0.05), ..IntegrationSettings::default() };
    for (integration, tolerance) in [(IntegrationSettings::explicit(), 1e-3), (implicit, 3e-3)] {
        let ([top, anchor, x, z], rise) = moordyn_differences(None, &integration);
        let scheme = integration.scheme.name();
        println!("{scheme}: top {top:.2e}, anchor {anchor:.2e}, x {x:.4} m, z {z:.4} m, rise {rise:.1} N");
        assert!((660.0..680.0).contains(&rise), "MoorDyn's top tension rises by {rise} N");
        assert!(top < tolerance && anchor < tolerance, "{scheme}: tensions differ by {top:.2e}, {anchor:.2e}");
        assert!(x < 0.5 && z < 0.5, "{scheme}: the body is {x} m, {z} m off");
    }
    // The check sees the body's inertia: without its added mass (C_a = 0, MoorDyn keeps 0.5) the
    // transient is off by more than the tolerance.
    let ([top, _, x, _], _) = moordyn_differences(Some(0.0), &IntegrationSettings::explicit());
    println!("C_a = 0: top {top:.2e}, x {x:.3} m");
    assert!(top > 1e-3 || x > 0.5, "C_a = 0 passes too: top {top:.2e}, x {x} m");
}

const SERIES: &str = "scenarios/wind/siziwangqi-2019-07-synthetic.csv";

#[test]
fn simulate_takes_its_wind_from_a_series_at_a_valid_time() {
    use crate::cli::{stratotether, succeeded_json};
    use stratotether::io::wind_file::read_wind_file;
    // The start is the elastic static solution in the series' profile at --at, as the library
    // computes it from the same file; released on it, the system stays within 0.5 % of it (the
    // dynamic maximum is a segment's tension, at its midpoint: λ·g·l/2 = 13 kgf below the static
    // peak at the middle balloon on 100 segments).
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(SERIES);
    let series = read_wind_file(&path, None, &Default::default()).unwrap().series;
    let time: chrono::DateTime<chrono::Utc> = "2019-07-10T00:00:00Z".parse().unwrap();
    let profile = &series.instants().iter().find(|i| i.time == time).unwrap().profile;
    let settings = SolverSettings { max_step_m: 25.0, ..elastic() };
    let expected = solve(&t1_system(), profile, &settings);
    let args = ["simulate", "scenarios/t1.toml", "--wind", SERIES, "--at", "2019-07-10T00:00Z"];
    let out = stratotether(&[&args[..], &["--duration-s", "600", "--format", "json"]].concat());
    let v = succeeded_json(&out);
    assert_eq!(v["wind"], format!("{SERIES} at 2019-07-10T00:00Z"));
    assert!(v["envelope_level"].is_null());
    let quasi = v["quasi_static"][0]["max_tension_kgf"].as_f64().unwrap();
    assert_relative_eq!(quasi, expected.max_tension_n / G, max_relative = 1e-9);
    let end = v["end"]["max_tension_kgf"].as_f64().unwrap();
    assert!((end / quasi - 1.0).abs() < 0.005, "end {end} against static {quasi}");
    let length = v["end"]["tether_length_m"].as_f64().unwrap();
    assert_relative_eq!(length, expected.tether_length_m, max_relative = 1e-9);
    assert!(length < 30_000.0, "a calmer day than the maximum wind pays out {length} m");
}

#[test]
fn simulate_changes_between_two_profiles_of_a_series() {
    use crate::cli::{stratotether, succeeded_json};
    // 10 July 00:00 to 18 July 12:00 over 60 s from t = 10 s, the winch holding: both static
    // references are listed and the dynamic peak lies above the start's static tension.
    let out = stratotether(&[
        "simulate",
        "scenarios/t1.toml",
        "--wind",
        SERIES,
        "--at",
        "2019-07-10T00:00Z",
        "--to-at",
        "2019-07-18T12:00Z",
        "--duration-s",
        "120",
        "--segments",
        "40",
        "--format",
        "json",
    ]);
    let v = succeeded_json(&out);
    assert_eq!(v["to_wind"], format!("{SERIES} at 2019-07-18T12:00Z"));
    let quasi = v["quasi_static"].as_array().unwrap();
    assert_eq!(quasi.len(), 2, "{quasi:?}");
    let (a, b) = (quasi[0]["max_tension_kgf"].as_f64().unwrap(), quasi[1]["max_tension_kgf"].as_f64().unwrap());
    assert!((a - b).abs() > 1.0, "the two profiles give different static tensions: {a}, {b}");
    let peak = v["peaks"]["max_tension_kgf"].as_f64().unwrap();
    assert!(peak > a, "peak {peak} against the start's {a}");
}

#[test]
fn simulate_wind_file_errors_name_the_flag_and_the_file() {
    use crate::cli::{stderr, stratotether};
    let missing = stratotether(&["simulate", "scenarios/t1.toml", "--wind", SERIES, "--at", "2019-07-10T01:00Z"]);
    assert_eq!(missing.status.code(), Some(2));
    let e = stderr(&missing);
    assert!(e.contains("--at 2019-07-10T01:00Z") && e.contains(SERIES) && e.contains("124 profiles"), "{e}");
    let no_time = stratotether(&["simulate", "scenarios/t1.toml", "--wind", SERIES]);
    assert_eq!(no_time.status.code(), Some(2));
    assert!(stderr(&no_time).contains("--at"), "{}", stderr(&no_time));
    let both = stratotether(&[
        "simulate",
        "scenarios/t1.toml",
        "--wind",
        SERIES,
        "--at",
        "2019-07-10",
        "--to-envelope",
        "p90",
    ]);
    assert_eq!(both.status.code(), Some(2));
    let level_too =
        stratotether(&["simulate", "scenarios/t1.toml", "--wind", SERIES, "--at", "2019-07-10", "--envelope", "p90"]);
    assert_eq!(level_too.status.code(), Some(2));
    assert!(stderr(&level_too).contains("--envelope"), "{}", stderr(&level_too));
    let bad_time = stratotether(&["simulate", "scenarios/t1.toml", "--wind", SERIES, "--at", "July"]);
    assert_eq!(bad_time.status.code(), Some(2));
    assert!(stderr(&bad_time).contains("--at"), "{}", stderr(&bad_time));
    let no_file = stratotether(&["simulate", "scenarios/t1.toml", "--wind", "no/such.csv", "--at", "2019-07-10"]);
    assert_eq!(no_file.status.code(), Some(2));
    assert!(stderr(&no_file).contains("no/such.csv"), "{}", stderr(&no_file));
    let rate = stratotether(&["simulate", "scenarios/t1.toml", "--mcap", "/tmp/x.mcap", "--mcap-rate-hz", "-1"]);
    assert_eq!(rate.status.code(), Some(2));
    let onto_input = stratotether(&["simulate", "scenarios/t1.toml", "--mcap", "scenarios/t1.toml"]);
    assert_eq!(onto_input.status.code(), Some(2));
    assert!(stderr(&onto_input).contains("--mcap"), "{}", stderr(&onto_input));
}

#[test]
fn simulate_mcap_logs_the_nodes_at_ten_hertz_in_simulation_time() {
    use crate::cli::{scratch, stratotether, succeeded_json};
    use crate::replay::read_messages;
    let dir = scratch("simulate-mcap");
    let (mcap, csv) = (dir.join("motion.mcap"), dir.join("motion.csv"));
    let out = stratotether(&[
        "simulate",
        "scenarios/t1.toml",
        "--duration-s",
        "20",
        "--segments",
        "40",
        "--gust",
        "5,10,8000,14000,2",
        "--mcap",
        mcap.to_str().unwrap(),
        "--csv",
        csv.to_str().unwrap(),
        "--format",
        "json",
    ]);
    let v = succeeded_json(&out);
    let messages = read_messages(&std::fs::read(&mcap).unwrap());
    let on = |topic: &str| messages.iter().filter(|m| m.0 == topic).collect::<Vec<_>>();
    let states = on("/mission/state");
    // t = 0, 0.1, …, 20 s: 201 frames, log time = simulation time.
    assert_eq!(states.len(), 201);
    for topic in ["/tether/scene", "/tether/profile", "/tf"] {
        assert_eq!(on(topic).len(), 201, "{topic}");
    }
    assert_eq!(states[0].2, 0);
    for pair in states.windows(2) {
        let dt_ns = pair[1].2 as f64 - pair[0].2 as f64;
        assert!((0.05e9..0.15e9).contains(&dt_ns), "frames {dt_ns} ns apart");
    }
    let last: serde_json::Value = serde_json::from_slice(&states.last().unwrap().3).unwrap();
    let t_end = last["time_s"].as_f64().unwrap();
    assert_relative_eq!(states.last().unwrap().2 as f64, t_end * 1e9, max_relative = 1e-9);
    // The last frame is the reported end state.
    assert_relative_eq!(
        last["max_tension_kgf"].as_f64().unwrap(),
        v["end"]["max_tension_kgf"].as_f64().unwrap(),
        max_relative = 1e-12
    );
    assert_relative_eq!(
        last["top_altitude_m"].as_f64().unwrap(),
        v["end"]["top_altitude_m"].as_f64().unwrap(),
        max_relative = 1e-12
    );
    assert_relative_eq!(
        last["ksf"].as_f64().unwrap(),
        16_157.0 / last["max_tension_kgf"].as_f64().unwrap(),
        max_relative = 1e-9
    );
    assert!(last["middle_balloon"]["helium_kg"].as_f64().unwrap() > 0.0);
    // Every node on /tether/profile, the top one at the top balloon.
    let profile: serde_json::Value = serde_json::from_slice(&on("/tether/profile").last().unwrap().3).unwrap();
    let altitudes = profile["altitude_m"].as_array().unwrap();
    assert_eq!(altitudes.len(), 41);
    // (to the centimetre)
    assert!((altitudes[0].as_f64().unwrap() - last["top_altitude_m"].as_f64().unwrap()).abs() <= 0.005);
    assert_relative_eq!(altitudes[40].as_f64().unwrap(), 1440.0, max_relative = 1e-12);
    let start = on("/events");
    assert!(!start.is_empty() && start[0].2 == 0);
    // The CSV: a row every second (t = 0 … 20 s).
    let rows = std::fs::read_to_string(&csv).unwrap().lines().count();
    assert_eq!(rows, 1 + 21);
}

/// T1's elastic static solution at the 90 % wind with a 25 m step and its run settings.
fn t1_run(
    segments: usize,
    duration_s: f64,
) -> (TetherSystem, Solution, WindProfile, stratotether::dynamics::run::RunSettings) {
    let system = t1_system();
    let profile = envelope().max_profile().scaled(0.745);
    let start = solve(&system, &profile, &SolverSettings { max_step_m: 25.0, ..elastic() });
    let settings = stratotether::dynamics::run::RunSettings {
        segments,
        integration: IntegrationSettings::default(),
        winch: Winch::default(),
        payout_m: 0.0,
        duration_s,
        every_s: 1.0,
    };
    (system, start, profile, settings)
}

/// The settled state reads the static solution's largest tension: the tension at a node (the
/// segment's tension extrapolated to its end by half its load), not a segment's own, which sits at
/// its midpoint λ·g·l/2 below (13 kgf on T1's 100 segments).
#[test]
fn a_settled_run_reads_the_static_maximum_tension_at_a_node() {
    use stratotether::dynamics::run::run_from_static;
    let (system, start, profile, settings) = t1_run(100, 600.0);
    let environment = Environment::standard(&profile);
    let wind = SteadyWind { environment: &environment };
    let mut segment_max: f64 = 0.0;
    let result = run_from_static(&system, &start, &wind, &settings, |f| {
        segment_max = f.segments.iter().map(|s| s.tension_n).fold(0.0, f64::max);
    })
    .unwrap();
    assert!(result.settled(), "{:?}", result.end);
    let end = result.end.max_tension_n;
    println!(
        "static {:.2} kgf, settled node maximum {:.2} kgf, largest segment tension {:.2} kgf",
        start.max_tension_n / G,
        end / G,
        segment_max / G
    );
    assert!((end / start.max_tension_n - 1.0).abs() < 2e-4, "{} against {} kgf", end / G, start.max_tension_n / G);
    let half_segment = 0.5 * system.tether.weight_per_length_n_m() * start.tether_length_m / 100.0;
    let below = start.max_tension_n - segment_max;
    assert!(below > 0.5 * half_segment && below < 1.5 * half_segment, "{below} N against λ·g·l/2 = {half_segment} N");
    assert!(result.tether_break.is_none());
}

/// Every `simulate` setting is bounded before any step, each error naming the setting, its value
/// and its bound; `usize::MAX` segments is an error, not a capacity overflow.
#[test]
fn run_settings_beyond_their_bounds_are_refused_before_any_step() {
    use stratotether::dynamics::model::DynamicsError;
    use stratotether::dynamics::run::{run_from_static, RunSettings};
    let (system, start, profile, settings) = t1_run(100, 600.0);
    let environment = Environment::standard(&profile);
    let wind = SteadyWind { environment: &environment };
    let run = |s: &RunSettings, system: &TetherSystem| {
        let mut frames = 0;
        let e = run_from_static(system, &start, &wind, s, |_| frames += 1).unwrap_err();
        assert_eq!(frames, 0, "{e}: no work before the refusal");
        e
    };
    for segments in [0, 1, 3, 2_001, 100_000, usize::MAX] {
        let e = run(&RunSettings { segments, ..settings }, &system);
        assert!(matches!(e, DynamicsError::TooFewSegments { .. } | DynamicsError::TooManySegments { .. }), "{e}");
        assert!(e.to_string().contains(&segments.to_string()), "{e}");
    }
    let tiny = |dt: f64| RunSettings {
        integration: IntegrationSettings { time_step_s: Some(dt), ..settings.integration },
        ..settings
    };
    let e = run(&tiny(1e-9), &system);
    assert!(matches!(e, DynamicsError::TooMuchWork { setting: "time_step_s", .. }), "{e}");
    assert!(e.to_string().contains("limit"), "{e}");
    for duration_s in [0.0, -5.0, f64::NAN, 1e12] {
        let e = run(&RunSettings { duration_s, ..settings }, &system);
        assert!(e.to_string().contains("duration_s") && e.to_string().contains("1e6"), "{e}");
    }
    let e = run(&RunSettings { duration_s: 5.0, ..tiny(10.0) }, &system);
    assert!(matches!(e, DynamicsError::TimeStepBeyondDuration { .. }), "{e}");
    // A cable too stiff for its tension (strain 5e-7 at 1e11 N), or absurdly stiff, is refused.
    let mut stiff = system;
    for ea in [1e11, 1e30] {
        stiff.tether.axial_stiffness_n = ea;
        let e = run(&settings, &stiff);
        assert!(e.to_string().contains("axial_stiffness_n"), "{e}");
    }
    // The explicit step of a cable near the stiffest accepted (strain 1.2e-4 at 4e8 N: a step of
    // 2.3e-3 s on 300 m segments) on a day-long run is refused by the work estimate.
    stiff.tether.axial_stiffness_n = 4e8;
    let explicit = RunSettings { integration: IntegrationSettings::explicit(), duration_s: 1e5, ..settings };
    let e = run(&explicit, &stiff);
    assert!(matches!(e, DynamicsError::TooMuchWork { setting: "axial_stiffness_n", .. }), "{e}");
    let mut soft = system;
    soft.tether.axial_stiffness_n = 1.0;
    let e = run(&settings, &soft);
    assert!(
        matches!(e, DynamicsError::StrainOutOfRange { .. }) && e.to_string().contains("[tether] axial_stiffness_n"),
        "{e}"
    );
    // The implicit step takes that stiff cable in its stride: released on its own static solution
    // it stays there (60 s of ≈ 0.45 s steps).
    let mut stiff = system;
    stiff.tether.axial_stiffness_n = 4e8;
    let stiff_start = solve(&stiff, &profile, &SolverSettings { max_step_m: 25.0, ..elastic() });
    let short = RunSettings { duration_s: 60.0, ..settings };
    let ok = run_from_static(&stiff, &stiff_start, &wind, &short, |_| {}).unwrap();
    assert!(ok.steps < 1_000, "{ok:?}");
    assert!((ok.end.max_tension_n / stiff_start.max_tension_n - 1.0).abs() < 1e-3, "{ok:?}");
}

/// A gust that pulls the tether past its breaking force parts it: the run stops at the first
/// instant any node's tension passes F_break and says when, where and how hard.
#[test]
fn a_run_stops_where_the_tether_breaks() {
    use stratotether::dynamics::gust::{Gust, Gusty};
    use stratotether::dynamics::run::run_from_static;
    let (mut system, start, profile, settings) = t1_run(40, 120.0);
    // F_break 1 % above the settled maximum: the 1-cosine gust (≈ 10 % on the tension) breaks it.
    system.tether.breaking_force_n = 1.01 * start.max_tension_n;
    let environment = Environment::standard(&profile);
    let base = SteadyWind { environment: &environment };
    let gust = Gust {
        amplitude_m_s: 10.0,
        direction_deg: 270.0,
        start_s: 10.0,
        duration_s: 40.0,
        bottom_m: 8_000.0,
        top_m: 15_000.0,
        edge_m: 500.0,
    };
    let wind = Gusty { base, gust };
    let result = run_from_static(&system, &start, &wind, &settings, |_| {}).unwrap();
    let at = result.tether_break.expect("the gust breaks the tether");
    println!("{at}");
    assert!(at.time_s > 10.0 && at.time_s < 50.0, "{at:?}");
    assert!(at.tension_n > at.breaking_force_n && at.tension_n < 1.01 * at.breaking_force_n);
    assert!((result.end.time_s - at.time_s).abs() < 1e-9, "the run stops at the break");
    assert!(at.to_string().contains(" m below the top"), "{at}");
    // Without the gust it holds.
    let calm = run_from_static(&system, &start, &base, &settings, |_| {}).unwrap();
    assert!(calm.tether_break.is_none() && (calm.end.time_s - 120.0).abs() < 1.0);
}
