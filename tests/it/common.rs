//! Shared fixtures: the bundled scenarios and envelope, loaded as a user would.

use std::path::{Path, PathBuf};
use stratotether::io::envelope_csv::read_envelope_path;
use stratotether::physics::equilibrium::{Solution, SolveOutcome};
use stratotether::scenario::load::Scenario;
use stratotether::weather::envelope::WindEnvelope;

pub const G: f64 = 9.80665;

pub fn scenario_path(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios").join(format!("{name}.toml"))
}

pub fn scenario(name: &str) -> Scenario {
    Scenario::load(&scenario_path(name)).unwrap()
}

pub fn envelope() -> WindEnvelope {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/wind/siziwangqi-2019-07-envelope.csv");
    read_envelope_path(&path).unwrap().envelope
}

pub fn held(outcome: SolveOutcome) -> Solution {
    match outcome {
        SolveOutcome::Held(s) => s,
        SolveOutcome::CannotHold(f) => panic!("expected a held equilibrium, got: {f}"),
    }
}
