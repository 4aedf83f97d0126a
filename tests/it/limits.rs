//! Analytic limits: the calm tether and the catenary.

use crate::common::{held, scenario};
use stratotether::physics::environment::Environment;
use stratotether::physics::equilibrium::{solve_equilibrium, SolverSettings, TetherSystem};
use stratotether::physics::wind::WindProfile;

fn calm() -> WindProfile {
    WindProfile::new(vec![0.0, 40_000.0], vec![0.0; 2], vec![0.0; 2]).unwrap()
}

fn t1() -> TetherSystem {
    scenario("t1").flight.unwrap().system
}

#[test]
fn calm_tether_is_vertical_and_tension_falls_by_its_weight() {
    let system = t1();
    let profile = calm();
    let s = held(
        solve_equilibrium(&system, &Environment::standard(&profile), 30_000.0, 1440.0, &SolverSettings::default())
            .unwrap(),
    );
    let w = system.tether.weight_per_length_n_m();
    let middle = system.middle.unwrap();
    assert!((s.tether_length_m - 28_560.0).abs() < 1e-6, "length {}", s.tether_length_m);
    assert!(s.top_offset_m.norm() < 1e-9);
    let top_pull = s.top_load.force_n.z;
    let middle_pull = s.middle.unwrap().load.force_n.z;
    // The middle balloon's node appears twice: above its pull, then below it.
    let mut middle_nodes_seen = 0;
    for node in &s.nodes {
        assert!(node.position_enu_m.xy().norm() < 1e-9, "horizontal offset at {} m", node.position_enu_m.z);
        assert!(node.tension_n.xy().norm() < 1e-9);
        assert!((node.position_enu_m.z - (30_000.0 - node.arc_length_m)).abs() < 1e-6);
        if node.arc_length_m == middle.tether_length_below_top_m {
            middle_nodes_seen += 1;
        }
        let below_middle = node.arc_length_m > middle.tether_length_below_top_m || middle_nodes_seen == 2;
        // Linear fall by the tether weight, plus the middle balloon's pull below it.
        let expected = top_pull - w * node.arc_length_m + if below_middle { middle_pull } else { 0.0 };
        assert!(
            (node.tension_n.z - expected).abs() < 1e-6 * top_pull,
            "T_z {} vs {} at s = {}",
            node.tension_n.z,
            expected,
            node.arc_length_m
        );
    }
    assert_eq!(middle_nodes_seen, 2);
    assert!((s.ground_angle_deg() - 90.0).abs() < 1e-9);
    assert!((s.middle.unwrap().altitude_m - (30_000.0 - middle.tether_length_below_top_m)).abs() < 1e-6);
}

#[test]
fn weight_only_tether_under_a_horizontal_pull_is_a_catenary() {
    // C_n = 0: the wind drags only the balloon, so the tether carries its weight and a constant
    // horizontal tension H: the catenary.
    let mut system = scenario("s2").flight.unwrap().system;
    system.tether.normal_drag_coefficient = 0.0;
    let profile = WindProfile::new(vec![0.0, 40_000.0], vec![30.0, 30.0], vec![-10.0, -10.0]).unwrap();
    let s = held(
        solve_equilibrium(&system, &Environment::standard(&profile), 30_000.0, 1440.0, &SolverSettings::default())
            .unwrap(),
    );
    let w = system.tether.weight_per_length_n_m();
    let top = s.top_load.force_n;
    let h = top.xy().norm();
    let v0 = top.z;
    let dz = 30_000.0 - 1440.0;
    let ground_magnitude = top.norm() - w * dz;
    let vg = (ground_magnitude.powi(2) - h * h).sqrt();
    let length = (v0 - vg) / w;
    let offset = h / w * ((v0 / h).asinh() - (vg / h).asinh());
    assert!((s.tether_length_m - length).abs() < 1e-6 * length, "length {} vs catenary {}", s.tether_length_m, length);
    assert!(
        (s.top_offset_m.norm() - offset).abs() < 1e-6 * offset,
        "offset {} vs catenary {}",
        s.top_offset_m.norm(),
        offset
    );
    assert!((s.ground_tension_n.z - vg).abs() < 1e-6 * vg);
    // The horizontal tension is constant along the tether and points along the balloon's drag.
    for node in &s.nodes {
        assert!((node.tension_n.xy() - top.xy()).norm() < 1e-6 * h);
        let u = node.tension_n.z / h;
        let z = 30_000.0 - h / w * ((1.0 + (v0 / h).powi(2)).sqrt() - (1.0 + u * u).sqrt());
        assert!((node.position_enu_m.z - z).abs() < 1e-3, "altitude {} vs catenary {}", node.position_enu_m.z, z);
    }
    let direction = s.top_offset_m.normalize();
    assert!((direction - top.xy().normalize()).norm() < 1e-9, "the top balloon drifts downwind of the winch");
    // A weight-only tether hanging from a balloon is tightest at the top: T_max = |T(0)|.
    assert!((s.max_tension_n - top.norm()).abs() < 1e-9 * top.norm(), "max {} vs top {}", s.max_tension_n, top.norm());
}
