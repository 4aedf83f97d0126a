//! Write a replay's MCAP log for Foxglove and its CSV rows (docs/guide/foxglove.md), as
//! `stratotether replay -o FILE --csv FILE` does: the files are written to temporaries beside
//! their targets while the replay runs and renamed into place whole at the end.
//!
//! `cargo run --release --example write_mcap`

use std::path::Path;
use std::sync::atomic::AtomicBool;
use stratotether::observe::Observers;
use stratotether::plan::replay::{ReplayOverrides, ReplayPlan};
use stratotether::scenario::load::Scenario;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let scenario = Scenario::load(&root.join("scenarios/t1.toml"))?;
    let mut overrides = ReplayOverrides::default();
    overrides.flight.range.to = Some("2019-07-08T00:00:00Z".parse()?);
    let plan = ReplayPlan::new(&scenario, overrides)?;
    let folder = std::env::temp_dir();
    let (mcap, csv) = (folder.join("stratotether-example.mcap"), folder.join("stratotether-example.csv"));
    let mut files = plan.files(Some(&mcap), Some(&csv))?;
    let done = {
        let mut observers = Observers::new();
        files.observe(&mut observers);
        plan.run(&mut observers, &AtomicBool::new(false))?
    };
    let committed = files.commit()?;
    println!("{} instants replayed", done.summary.instants);
    println!("{}: {} messages (open it in Foxglove)", mcap.display(), committed.mcap_messages.unwrap_or(0));
    println!("{}: {} bytes", csv.display(), std::fs::metadata(&csv)?.len());
    Ok(())
}
