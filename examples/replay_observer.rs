//! Replay a wind series with a custom observer (docs/model.md §7): the observer is started before the
//! first instant, sees every record in time order, and is finished at the end — the seam the
//! MCAP and CSV writers use. This one keeps the instant with the lowest ground angle θ(h_gnd).
//!
//! `cargo run --release --example replay_observer`

use std::path::Path;
use std::sync::atomic::AtomicBool;
use stratotether::observe::{Observer, ObserverError};
use stratotether::prelude::*;

/// Keeps the lowest θ(h_gnd) of the run and when it happened.
#[derive(Default)]
struct LowestGroundAngle {
    instants: usize,
    lowest: Option<(chrono::DateTime<chrono::Utc>, f64)>,
}

impl Observer<Replay> for LowestGroundAngle {
    fn start(&mut self, series: &WindSeries) -> Result<(), ObserverError> {
        println!("replaying {} profiles from {} to {}", series.len(), series.start(), series.end());
        Ok(())
    }

    fn record(&mut self, ReplayInstant { record, .. }: &ReplayInstant<'_>) -> Result<(), ObserverError> {
        self.instants += 1;
        if let Some(s) = record.solution() {
            let theta_deg = s.ground_angle_deg();
            if self.lowest.is_none_or(|(_, lowest)| theta_deg < lowest) {
                self.lowest = Some((record.time, theta_deg));
            }
        }
        Ok(())
    }

    fn finish(&mut self, summary: Option<&ReplaySummary>) -> Result<(), ObserverError> {
        let summary = summary.ok_or("the replay failed")?;
        println!("{} of {} instants seen, {} failed", self.instants, summary.instants, summary.failed.len());
        if let Some((time, theta_deg)) = self.lowest {
            println!("lowest θ(h_gnd) {theta_deg:.2}° at {time}");
        }
        Ok(())
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let scenario = Scenario::load(&root.join("scenarios/t1.toml"))?;
    let mission = scenario.mission()?;
    let (month, _provenance) = read_wind_series(&root.join("scenarios/wind/siziwangqi-2019-07-synthetic.csv"), None)?;
    // The first week of the month.
    let week = month.between(None, Some(month.start() + chrono::TimeDelta::days(7)))?;
    let mut observer = LowestGroundAngle::default();
    let settings = ReplaySettings { density: scenario.density, solver: scenario.solver, ..ReplaySettings::default() };
    let summary = replay(&mission, &week, &settings, &mut observer, &AtomicBool::new(false))?;
    if let Some(ksf) = summary.ksf.get() {
        println!("K_SF between {:.3} and {:.3}", ksf.min, ksf.max);
    }
    Ok(())
}
