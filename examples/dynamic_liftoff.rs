//! One lift-off in time (docs/guide/dynamics.md): the tandem system released on 200 m of tether
//! at rest on its elastic static solution and paid out at the winch's limit through one profile
//! held steady, with an observer that prints the climb every ten minutes of simulated time —
//! beside the quasi-static ascent through the same profile, whose peak the dynamic one undercuts
//! as the top balloon drifts downwind on the extra cable.
//!
//! `cargo run --release --example dynamic_liftoff`

use std::path::Path;
use stratotether::dynamics::field::ProfileWind;
use stratotether::dynamics::liftoff::{
    dynamic_lift_off_in, DynamicLiftoffSettings, Launch, Liftoff, LiftoffFrame, LiftoffWatch,
};
use stratotether::observe::{Observer, ObserverError};
use stratotether::physics::atmosphere::STANDARD_GRAVITY_M_S2 as G;
use stratotether::prelude::*;

/// Prints a line every ten minutes of simulated time.
struct Climb {
    next_s: f64,
}

impl Observer<Liftoff> for Climb {
    fn record(&mut self, record: &LiftoffFrame<'_>) -> Result<(), ObserverError> {
        let s = &record.frame.snapshot;
        if s.time_s >= self.next_s {
            self.next_s += 600.0;
            println!(
                "t = {:>5.0} s  top {:>6.0} m  tether {:>6.0} m  tension {:>5.0} kgf",
                s.time_s,
                s.top_position_m.z,
                s.tether_length_m,
                s.max_tension_n / G
            );
        }
        Ok(())
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let scenario = Scenario::load(&root.join("scenarios/t1.toml"))?;
    let mission = scenario.mission()?;
    let (month, _) = read_wind_series(&root.join("scenarios/wind/siziwangqi-2019-07-synthetic.csv"), None)?;
    let time: chrono::DateTime<chrono::Utc> = "2019-07-03T12:00:00Z".parse()?;
    let instant = month.instants().iter().find(|i| i.time == time).ok_or("no profile at 3 July 12:00")?;
    let environment = Environment::new(&instant.profile, scenario.density)?;

    let quasi = lift_off(&mission, &environment, &LiftoffSettings::default())?;
    let settings = DynamicLiftoffSettings { winch: scenario.launch.winch, ..DynamicLiftoffSettings::default() };
    let wind = ProfileWind::new(&environment);
    let launch =
        Launch::new(&mission.system, mission.ground_altitude_m, mission.target_altitude_m, &environment, &wind);
    // Frames every 10 s of simulated time; the observer prints one in sixty.
    let ascent = dynamic_lift_off_in(&launch, &settings, Some(LiftoffWatch::new(&mut Climb { next_s: 0.0 }, 10.0)))?;

    let quasi_kgf = quasi.peak().map_or(f64::NAN, |p| p.max_tension_n / G);
    let peak = ascent.peak.ok_or("the start could not be held")?;
    println!(
        "dynamic peak {:.1} kgf at t = {:.0} s (top at {:.0} m, relative wind {:.1} m/s); quasi-static {:.1} kgf",
        peak.tension_n / G,
        peak.time_s,
        peak.top_altitude_m,
        peak.top_relative_wind_m_s,
        quasi_kgf
    );
    Ok(())
}
