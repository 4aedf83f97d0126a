//! `replay --members all`: every ensemble member replayed, the per-instant spread reported
//! (table, `--format json`, `--csv`, and an MCAP log for Foxglove); the work is
//! [`stratotether::mission::ensemble`], the log [`stratotether::log::ensemble`].

use super::args::{Format, GlobalArgs, LaunchArgs, ReplayArgs};
use super::common::write_file;
use super::output::{errln, num, outln, print_json, Table};
use super::outputs::stop_gracefully;
use super::overrides::{replay_overrides, screen_overrides};
use super::Outcome;
use anyhow::Result;
use serde::Serialize;
use std::path::Path;
use stratotether::log::ensemble_csv::write_ensemble_csv;
use stratotether::mission::ensemble::Spread;
use stratotether::plan::replay::{EnsembleReplayPlan, EnsembleReport};
use stratotether::plan::screen::{EnsembleScreenPlan, EnsembleScreenReport};
use stratotether::scenario::load::Scenario;
use stratotether::weather::time::utc_text;

#[derive(Serialize)]
struct ReportJson {
    #[serde(flatten)]
    report: EnsembleReport,
    csv: Option<String>,
    mcap: String,
    mcap_messages: u64,
}

/// `replay --members all`, its outputs (the MCAP log `output`, `--csv`) already checked by `replay`.
pub fn replay_members(args: &ReplayArgs, output: &Path, global: &GlobalArgs) -> Result<Outcome> {
    let scenario = Scenario::load(&args.flight.scenario)?;
    let overrides = replay_overrides(args)?;
    // A signal while the members are read ends the command at once; from the replay on, it stops
    // after the current batch and the files are still written.
    let plan = EnsembleReplayPlan::new(&scenario, overrides)?;
    let mut log = plan.log(output)?;
    let stop = stop_gracefully();
    let done = plan.run(&mut log, stop)?;
    if done.ensemble.interrupted && done.ensemble.summaries.iter().all(|s| s.delivered == 0) {
        errln!("interrupted before the first instant: no output was changed");
        return Ok(Outcome::Interrupted);
    }
    if let Some(path) = &args.csv {
        write_file(path, |w| write_ensemble_csv(w, &done.ensemble.spread))?;
    }
    let mcap_messages = log.commit()?;
    let report = ReportJson {
        report: done.report(),
        csv: args.csv.as_ref().map(|p| p.display().to_string()),
        mcap: output.display().to_string(),
        mcap_messages,
    };
    let outcome = if report.report.ensemble.interrupted {
        Outcome::Interrupted
    } else if !done.held_any() {
        Outcome::NoGo
    } else {
        Outcome::Done
    };
    match global.format {
        Format::Json => print_json(&report)?,
        Format::Table => print_table(&report)?,
    }
    Ok(outcome)
}

fn cell(s: Option<Spread>, decimals: usize) -> String {
    s.map_or("—".into(), |s| {
        format!("{} / {} / {}", num(s.min, decimals), num(s.median, decimals), num(s.max, decimals))
    })
}

fn print_table(files: &ReportJson) -> Result<()> {
    let r = &files.report;
    let e = &r.ensemble;
    outln!(
        "{} replayed over {} members ({}) of {}",
        r.scenario,
        e.members.len(),
        e.members.iter().map(i64::to_string).collect::<Vec<_>>().join(", "),
        r.wind
    );
    for n in &r.notices {
        outln!("note: {n}");
    }
    if e.interrupted {
        outln!("INTERRUPTED: the spread covers the instants every member reached");
    }
    outln!("per instant: min / median / max over the members that held");
    outln!();
    let mut t = Table::new(&["time", "held", "max tension, kgf", "K_SF", "θ(h_gnd), °", "middle altitude, m"]);
    for s in &e.spread {
        t.row(vec![
            utc_text(s.time),
            format!("{} of {}", s.held, s.members),
            cell(s.max_tension_kgf, 1),
            cell(s.ksf, 3),
            cell(s.theta_ground_deg, 2),
            cell(s.middle_altitude_m, 0),
        ]);
    }
    outln!("{}", t.render());
    outln!();
    for m in &e.per_member {
        outln!("member {}: held {} of {} instants", m.member, m.held, m.delivered);
    }
    outln!(
        "MCAP for Foxglove: {} ({} messages; layout tools/foxglove-ensemble-layout.json)",
        files.mcap,
        files.mcap_messages
    );
    outln!("CSV: {}", files.csv.clone().unwrap_or_else(|| "— (--csv FILE)".into()));
    Ok(())
}

/// `launch --members all`: every member screened with the screen's own settings; per profile the
/// fraction classed safe.
pub fn launch_members(args: &LaunchArgs, global: &GlobalArgs) -> Result<Outcome> {
    let scenario = Scenario::load(&args.flight.scenario)?;
    let plan = EnsembleScreenPlan::new(&scenario, screen_overrides(args)?)?;
    let report = plan.run()?.report();
    match global.format {
        Format::Json => print_json(&report)?,
        Format::Table => print_launch_table(&report)?,
    }
    Ok(Outcome::Done)
}

fn print_launch_table(report: &EnsembleScreenReport) -> Result<()> {
    outln!(
        "{} launch screen over {} members ({}) of {}",
        report.scenario,
        report.members.len(),
        report.members.iter().map(i64::to_string).collect::<Vec<_>>().join(", "),
        report.wind
    );
    for n in &report.notices {
        outln!("note: {n}");
    }
    outln!("allowable tension {} kgf (K_SF_design {})", num(report.allowable_tension_kgf, 1), report.design_ksf);
    outln!();
    let mut t = Table::new(&["time", "safe", "marginal", "dangerous", "safe fraction"]);
    for p in &report.profiles {
        t.row(vec![
            utc_text(p.time),
            p.safe.to_string(),
            p.marginal.to_string(),
            p.dangerous.to_string(),
            format!("{} of {} ({}%)", p.safe, p.members, num(100.0 * p.safe_fraction, 0)),
        ]);
    }
    outln!("{}", t.render());
    Ok(())
}
