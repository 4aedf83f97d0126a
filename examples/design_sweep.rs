//! Design a system and sweep a parameter (docs/model.md §6, Eqs. 18–19; the paper's Figs. 15–16):
//! the constant-K_SF design of T1 at the envelope's maximum wind, then the design re-run at
//! several safety factors.
//!
//! `cargo run --release --example design_sweep`

use std::path::Path;
use stratotether::prelude::*;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let scenario = Scenario::load(&root.join("scenarios/t1-design.toml"))?;
    let envelope = read_envelope_path(&root.join("scenarios/wind/siziwangqi-2019-07-envelope.csv"))?;
    let spec = *scenario.require_design()?;

    // The design in the envelope's maximum wind, blowing from its mean direction at each altitude.
    let wind = envelope.envelope.max_profile();
    let environment = Environment::new(wind, scenario.density)?;
    match design_system(&spec, &environment, &scenario.solver)? {
        DesignOutcome::Feasible(d) => println!(
            "{} at K_SF {}: top {:.0} m³, middle {:.0} m³, θ(h_gnd) {:.2}°",
            scenario.name,
            spec.safety_factor,
            d.system.top.volume_m3,
            d.system.middle.map_or(0.0, |m| m.balloon.volume_m3),
            d.solution.ground_angle_deg()
        ),
        DesignOutcome::Infeasible(why) => println!("{}: no design: {why}", scenario.name),
    }

    // The same design re-run at five safety factors.
    let base = SweepBase {
        design: Some(spec),
        ground_altitude_m: scenario.site.ground_altitude_m,
        flight: None,
        envelope: &envelope.envelope,
        direction: WindDirection::Actual,
        density: scenario.density,
        solver: scenario.solver,
        max_ksf_ground_angle_deg: scenario.max_ksf_ground_angle_deg,
    };
    let values = [2.5, 2.8, 3.1, 3.4, 3.7];
    for point in sweep(&base, SweepParameter::SafetyFactor, Stage::Design, &values, &|| ())? {
        match point.theta_ground_deg {
            Some(theta_deg) => println!("K_SF {:.1}: θ(h_gnd) {theta_deg:.2}°", point.value),
            None => println!("K_SF {:.1}: infeasible ({})", point.value, point.reason.unwrap_or_default()),
        }
    }
    Ok(())
}
