//! Solve one static equilibrium from code: the paper's T1 at the envelope's maximum wind and at
//! its 90 % curve (docs/model.md §5, Eqs. 12–17), without the command line.
//!
//! `cargo run --release --example solve_equilibrium`

use std::path::Path;
use stratotether::prelude::*;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let scenario = Scenario::load(&root.join("scenarios/t1.toml"))?;
    let envelope = read_envelope_path(&root.join("scenarios/wind/siziwangqi-2019-07-envelope.csv"))?;
    let flight = scenario.require_flight()?;
    for name in ["max", "p90"] {
        let level: EnvelopeLevel = name.parse()?;
        let scale = envelope.envelope.scale_of(&level).ok_or("the envelope has no such level")?;
        let wind = envelope.envelope.profile(scale);
        let environment = Environment::new(&wind, scenario.density)?;
        let outcome = solve_equilibrium(
            &flight.system,
            &environment,
            flight.target_altitude_m,
            scenario.site.ground_altitude_m,
            &scenario.solver,
        )?;
        match outcome {
            SolveOutcome::Held(s) => println!(
                "{} at {name}: tether {:.0} m, max tension {:.0} N, K_SF {:.3}, θ(h_gnd) {:.2}°",
                scenario.name,
                s.tether_length_m,
                s.max_tension_n,
                s.safety_factor(),
                s.ground_angle_deg()
            ),
            SolveOutcome::CannotHold(f) => println!("{} at {name}: cannot hold: {f}", scenario.name),
        }
    }
    Ok(())
}
