use stratotether::physics::{atmosphere::standard_air, balloon::Balloon, envelope::*, environment::Environment, equilibrium::*, tether::Tether};
use stratotether::design::method::*;
fn main() {
    let alt = vec![1440.,3000.,5000.,8000.,10000.,12000.,13000.,15000.,17000.,18000.,19000.,19500.,20000.,21000.,23000.,26000.,30000.,32000.];
    let sp = vec![10.0,10.0,17.6,35.7,49.3,55.0,52.7,35.7,13.0,9.4,7.9,7.4,5.5,8.5,13.1,19.2,19.35,20.0];
    let dir = vec![270.,270.,270.,270.,270.,270.,270.,270.,270.,270.,270.,180.,90.,90.,90.,90.,90.,90.];
    let env_ = WindEnvelope::new(alt, sp, dir, vec![]).unwrap();
    let tether = Tether::from_catalogue(12.0, 1.17).unwrap();
    let settings = SolverSettings::default();
    let mk = |v: f64, m: f64, pay: f64, fill: f64| Balloon { volume_m3: v, envelope_mass_kg: m, payload_mass_kg: pay, helium_mass_kg: Balloon::fill_mass_kg(v, &standard_air(fill), 0.0, 0.0), drag_coefficient: 0.53, lift_coefficient: 0.1, gas_temperature_excess_k: 0.0 };
    let t1 = TetherSystem { top: mk(452062.0, 1695.0, 500.0, 30000.0), middle: Some(MiddleBalloon { balloon: mk(14147.0, 172.9, 0.0, 20000.0), tether_length_below_top_m: 10174.0 }), tether };
    let t2 = TetherSystem { top: mk(407589.0, 1582.0, 500.0, 30000.0), middle: Some(MiddleBalloon { balloon: mk(14209.0, 173.4, 0.0, 20000.0), tether_length_below_top_m: 10200.0 }), tether };
    let s2 = TetherSystem { top: mk(452062.0, 1695.0, 500.0, 30000.0), middle: None, tether };
    let s1 = TetherSystem { top: mk(57612.0, 433.0, 500.0, 18000.0), middle: None, tether };
    for (name, sys, top) in [("T1", &t1, 30000.0), ("T2", &t2, 30000.0), ("S2", &s2, 30000.0), ("S1", &s1, 18000.0)] {
        for scale in [0.508, 0.610, 0.745, 1.0] {
            let p = env_.profile(scale);
            let e = Environment::standard(&p);
            let t0 = std::time::Instant::now();
            let o = solve_equilibrium(sys, &e, top, 1440.0, &settings).unwrap();
            let dt = t0.elapsed();
            match o {
                SolveOutcome::Held(s) => println!("{name} {scale}: theta {:.2} len {:.1} maxT {:.1} kgf mid {:?} ground E {:.1} U {:.1} nodes {} {:?}", s.ground_angle_deg(), s.tether_length_m, s.max_tension_n/9.80665, s.middle.map(|m| m.altitude_m), s.ground_tension_n.x/9.80665, s.ground_tension_n.z/9.80665, s.nodes.len(), dt),
                SolveOutcome::CannotHold(f) => println!("{name} {scale}: {f}"),
            }
        }
    }
    let p = env_.profile(1.0);
    let e = Environment::standard(&p);
    for (name, k, mid, top) in [("T1", 3.1, Some(20000.0), 30000.0), ("T2", 3.5, Some(20000.0), 30000.0), ("S1", 3.1, None, 18000.0)] {
        let spec = DesignSpec { target_altitude_m: top, middle_altitude_m: mid, ground_altitude_m: 1440.0, payload_mass_kg: 500.0, safety_factor: k, tether, drag_coefficient: 0.53, lift_coefficient: 0.1 };
        match design_system(&spec, &e, &settings).unwrap() {
            DesignOutcome::Feasible(d) => println!("{name} design: V1 {:.0} m1 {:.1} V2 {:?} L12 {:?} theta {:.2} len {:.1}", d.system.top.volume_m3, d.system.top.structural_mass_kg(), d.system.middle.map(|m| (m.balloon.volume_m3, m.balloon.envelope_mass_kg)), d.system.middle.map(|m| m.tether_length_below_top_m), d.solution.ground_angle_deg(), d.solution.tether_length_m),
            DesignOutcome::Infeasible(i) => println!("{name} design infeasible: {i}"),
        }
    }
}
