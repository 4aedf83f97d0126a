//! `stratotether solve`: one equilibrium of a scenario's system under an envelope wind
//! ([`stratotether::plan::solve`]), a table or JSON, optionally the profile CSV.

use super::args::{Format, GlobalArgs, SolveArgs};
use super::common::{scenario_plan, write_file};
use super::output::outln;
use super::output::{key_values, num, print_json};
use super::Outcome;
use anyhow::Result;
use stratotether::log::profile_csv::write_profile;
use stratotether::plan::solve::{SolveDone, SolveOverrides, SolvePlan, SolveReport};
use stratotether::scenario::load::Scenario;

pub fn run(args: &SolveArgs, global: &GlobalArgs) -> Result<Outcome> {
    let mut plan = scenario_plan(&args.scenario)?;
    if let Some(path) = &args.profile_csv {
        plan.output("--profile-csv", path);
    }
    plan.check()?;
    let overrides = SolveOverrides {
        envelope_file: args.scenario.wind_envelope.clone(),
        level: args.envelope.clone(),
        elastic: args.elastic,
        profile: None,
    };
    let done = SolvePlan::new(&Scenario::load(&args.scenario.scenario)?, overrides)?.run()?;
    if let (Some(path), Some(solution)) = (&args.profile_csv, done.solution()) {
        write_file(path, |w| write_profile(w, solution))?;
    }
    let report = done.report();
    match global.format {
        Format::Json => print_json(&report)?,
        Format::Table => print_solve(&done, &report)?,
    }
    Ok(if done.solution().is_some() { Outcome::Done } else { Outcome::NoGo })
}

fn print_solve(done: &SolveDone, report: &SolveReport) -> Result<()> {
    let scenario = &done.scenario;
    outln!("{} — {}", scenario.name, scenario.description.as_deref().unwrap_or(""));
    match (&done.envelope, done.wind.scale) {
        (Some(e), Some(scale)) => {
            let (level, path) = (&done.wind.label, e.envelope_path.display());
            outln!("wind: envelope {level} (×{scale:.3} of the maximum) from {path}");
        }
        _ => outln!("wind: {}", done.wind.label),
    }
    for notice in &report.notices {
        outln!("note: {notice}");
    }
    outln!();
    match done.failure() {
        None => outln!("{}", solution_table(report)),
        Some(f) => outln!("{}", key_values(&[("status", "CANNOT HOLD".into()), ("reason", f.to_string())])),
    }
    Ok(())
}

/// The readable summary of a held solve.
fn solution_table(r: &SolveReport) -> String {
    let v = |x: Option<f64>| x.unwrap_or(f64::NAN);
    let (length, stretched) = (v(r.tether_length_m), v(r.stretched_tether_length_m));
    let mut pairs = vec![("status", "held".to_string()), ("tether length", format!("{} m", num(length, 1)))];
    if stretched != length {
        let stretch = stretched - length;
        let percent = 100.0 * stretch / length;
        let text = format!("{} m (+{} m, {percent:.2} %)", num(stretched, 1), num(stretch, 1));
        pairs.push(("stretched length", text));
    }
    let [e, n, u] = r.ground_tension_kgf().unwrap_or([f64::NAN; 3]);
    let [x, y] = r.top_offset_m.unwrap_or([f64::NAN; 2]);
    pairs.extend([
        (
            "max tension",
            format!(
                "{} kgf ({} N) at {} m",
                num(v(r.max_tension_kgf), 1),
                num(v(r.max_tension_n), 0),
                num(v(r.max_tension_altitude_m), 0)
            ),
        ),
        ("K_SF", format!("{:.3}", v(r.ksf))),
        ("θ(h_gnd)", format!("{:.2}°", v(r.theta_ground_deg))),
        ("ground tension E, N, U", format!("{}, {}, {} kgf", num(e, 1), num(n, 1), num(u, 1))),
        ("top balloon offset E, N", format!("{}, {} m", num(x, 0), num(y, 0))),
    ]);
    if let (Some(altitude), Some([x, y])) = (r.middle_altitude_m, r.middle_offset_m) {
        pairs.push(("middle balloon altitude", format!("{} m", num(altitude, 1))));
        pairs.push(("middle balloon offset E, N", format!("{}, {} m", num(x, 0), num(y, 0))));
    }
    key_values(&pairs)
}
