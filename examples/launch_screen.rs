//! Screen launch windows through the run layer (docs/guide/launch.md): the launch-screen plan
//! takes the scenario and explicit overrides, reads the wind once, classes every profile's
//! quasi-static lift-off against F_break/K_SF_design and the `[launch]` wind limits, and reports
//! the windows — what `stratotether launch` prints, without the command line.
//!
//! `cargo run --release --example launch_screen`

use std::path::Path;
use stratotether::plan::screen::{ScreenOverrides, ScreenPlan};
use stratotether::scenario::load::Scenario;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let scenario = Scenario::load(&root.join("scenarios/t1.toml"))?;
    // The first three days of the bundled month (the scenario's series).
    let mut overrides = ScreenOverrides::default();
    overrides.flight.range.to = Some("2019-07-03T18:00:00Z".parse()?);
    let done = ScreenPlan::new(&scenario, overrides)?.run(&mut ())?;
    let report = done.report();
    let s = &report.summary;
    println!("allowable tension {:.1} kgf (K_SF_design {})", s.allowable_tension_kgf, s.design_ksf);
    for i in &report.instants {
        let peak = i.max_tension_kgf.map_or("—".into(), |t| format!("{t:.0} kgf"));
        println!("{}  {peak:>10}  {:<9} {}", i.time, i.class, i.class_reason_text);
    }
    println!("safe {}, marginal {}, dangerous {}", s.safe, s.marginal, s.dangerous);
    for w in &s.windows {
        println!("window {} → {} ({} profiles)", w.start, w.end, w.instants);
    }
    Ok(())
}
