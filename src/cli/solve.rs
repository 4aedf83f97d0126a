//! `stratotether solve`: one equilibrium of a scenario's system under an envelope wind.

use super::args::{Format, GlobalArgs, SolveArgs};
use super::common::{scenario_plan, write_atomically, LevelWind, Loaded};
use super::output::outln;
use super::output::{key_values, num, print_json};
use super::Outcome;
use anyhow::{bail, Context, Result};
use serde::Serialize;
use std::path::Path;
use stratotether::log::profile_csv::write_profile;
use stratotether::physics::atmosphere::STANDARD_GRAVITY_M_S2 as G;
use stratotether::physics::environment::Environment;
use stratotether::physics::equilibrium::{
    solve_equilibrium, Failure, FailureReason, Solution, SolveOutcome, SolverSettings, TetherSystem,
};
use stratotether::studies::solve::{flown_system, middle_off_tether, FlownSystemError};

/// The JSON form of a failure.
#[derive(Serialize)]
pub struct FailureJson {
    pub reason: &'static str,
    pub message: String,
    pub altitude_m: f64,
    pub arc_length_m: f64,
}

impl From<&Failure> for FailureJson {
    fn from(f: &Failure) -> Self {
        Self {
            reason: f.reason.code(),
            message: f.reason.to_string(),
            altitude_m: f.altitude_m,
            arc_length_m: f.arc_length_m,
        }
    }
}

/// The JSON form of one equilibrium (`null` fields when it failed).
#[derive(Serialize)]
pub struct SolveJson {
    pub scenario: String,
    pub envelope_level: String,
    pub envelope_scale: f64,
    pub top_altitude_m: f64,
    pub status: &'static str,
    pub failure: Option<FailureJson>,
    pub tether_length_m: Option<f64>,
    pub elastic_tether: bool,
    pub stretched_tether_length_m: Option<f64>,
    pub max_tension_kgf: Option<f64>,
    pub max_tension_n: Option<f64>,
    pub max_tension_altitude_m: Option<f64>,
    pub ksf: Option<f64>,
    pub theta_ground_deg: Option<f64>,
    pub middle_altitude_m: Option<f64>,
    pub ground_tension_n: Option<[f64; 3]>,
    pub top_offset_m: Option<[f64; 2]>,
    pub middle_offset_m: Option<[f64; 2]>,
    pub notices: Vec<String>,
}

/// The system a scenario flies: its flight section, or else its design at the envelope maximum
/// (`studies::solve::flown_system`), with the scenario's keys in the errors.
pub fn flight_system(loaded: &Loaded) -> Result<(TetherSystem, f64)> {
    let scenario = &loaded.scenario;
    let flight = scenario.flight.as_ref().map(|f| (f.system, f.target_altitude_m));
    let max = loaded.envelope.envelope.max_profile();
    match flown_system(flight, scenario.design.as_ref(), max, scenario.density, &scenario.solver) {
        Ok(flown) => Ok(flown),
        Err(FlownSystemError::Nothing) => Err(scenario
            .require_design()
            .err()
            .map_or_else(|| anyhow::anyhow!("{}: no flight system", scenario.path.display()), anyhow::Error::from)),
        Err(FlownSystemError::Infeasible(why)) => {
            bail!("{}: the [design] section has no feasible design: {why}", scenario.path.display())
        }
        Err(other) => Err(other.into()),
    }
}

pub fn run(args: &SolveArgs, global: &GlobalArgs) -> Result<Outcome> {
    let mut plan = scenario_plan(&args.scenario)?;
    if let Some(path) = &args.profile_csv {
        plan.output("--profile-csv", path);
    }
    plan.check()?;
    let loaded = Loaded::from_args(&args.scenario)?;
    let wind = loaded.level(&args.envelope)?;
    let scenario = &loaded.scenario;
    let (system, top_m) = flight_system(&loaded)?;
    let environment = Environment::new(&wind.profile, scenario.density)?;
    let settings = SolverSettings { elastic_tether: scenario.solver.elastic_tether || args.elastic, ..scenario.solver };
    let outcome = solve_equilibrium(&system, &environment, top_m, scenario.site.ground_altitude_m, &settings)
        .with_context(|| format!("{}", scenario.path.display()))?;
    if let SolveOutcome::CannotHold(Failure { reason: FailureReason::ProfileTooLow { profile_top_m }, .. }) = &outcome {
        bail!(
            "{}: the envelope ends at {} m, below the top balloon's {} m",
            loaded.envelope_path.display(),
            num(*profile_top_m, 0),
            num(top_m, 0)
        );
    }
    if let (Some(path), SolveOutcome::Held(solution)) = (&args.profile_csv, &outcome) {
        write_profile_file(path, solution)?;
    }
    let report = solve_json(&loaded, &wind, &system, top_m, settings.elastic_tether, &outcome);
    match global.format {
        Format::Json => print_json(&report)?,
        Format::Table => print_solve(&loaded, &wind, &report, &outcome)?,
    }
    Ok(if outcome.solution().is_some() { Outcome::Done } else { Outcome::NoGo })
}

fn solve_json(
    loaded: &Loaded,
    wind: &LevelWind,
    system: &TetherSystem,
    top_m: f64,
    elastic_tether: bool,
    outcome: &SolveOutcome,
) -> SolveJson {
    let solution = outcome.solution();
    let failure = match outcome {
        SolveOutcome::CannotHold(f) => Some(f),
        SolveOutcome::Held(_) => None,
    };
    let mut notices = loaded.envelope.notices.clone();
    if let Some((l12, paid_out)) = solution.and_then(|s| middle_off_tether(system, s)) {
        notices.push(format!(
            "the middle balloon is not on the tether: L₁₂ = {} m is longer than the {} m paid out",
            num(l12, 0),
            num(paid_out, 0)
        ));
    }
    SolveJson {
        scenario: loaded.scenario.name.clone(),
        envelope_level: wind.level.to_string(),
        envelope_scale: wind.scale,
        top_altitude_m: top_m,
        status: if solution.is_some() { "ok" } else { "failed" },
        failure: failure.map(FailureJson::from),
        tether_length_m: solution.map(|s| s.tether_length_m),
        elastic_tether,
        stretched_tether_length_m: solution.map(|s| s.stretched_tether_length_m),
        max_tension_kgf: solution.map(|s| s.max_tension_n / G),
        max_tension_n: solution.map(|s| s.max_tension_n),
        max_tension_altitude_m: solution.map(|s| s.max_tension_altitude_m),
        ksf: solution.map(Solution::safety_factor),
        theta_ground_deg: solution.map(Solution::ground_angle_deg),
        middle_altitude_m: solution.and_then(|s| s.middle.map(|m| m.altitude_m)),
        ground_tension_n: solution.map(|s| s.ground_tension_n.into()),
        top_offset_m: solution.map(|s| s.top_offset_m.into()),
        middle_offset_m: solution.and_then(|s| s.middle.map(|m| m.offset_m.into())),
        notices,
    }
}

fn print_solve(loaded: &Loaded, wind: &LevelWind, report: &SolveJson, outcome: &SolveOutcome) -> Result<()> {
    let scenario = &loaded.scenario;
    outln!("{} — {}", scenario.name, scenario.description.as_deref().unwrap_or(""));
    outln!("wind: envelope {} (×{:.3} of the maximum) from {}", wind.level, wind.scale, loaded.envelope_path.display());
    for notice in &report.notices {
        outln!("note: {notice}");
    }
    outln!();
    match outcome {
        SolveOutcome::Held(s) => outln!("{}", solution_table(s)),
        SolveOutcome::CannotHold(f) => {
            outln!("{}", key_values(&[("status", "CANNOT HOLD".into()), ("reason", f.to_string())]))
        }
    }
    Ok(())
}

/// The readable summary of a solution.
pub fn solution_table(s: &Solution) -> String {
    let t = &s.ground_tension_n;
    let mut pairs = vec![("status", "held".to_string()), ("tether length", format!("{} m", num(s.tether_length_m, 1)))];
    if s.stretched_tether_length_m != s.tether_length_m {
        let stretch = s.stretched_tether_length_m - s.tether_length_m;
        let percent = 100.0 * stretch / s.tether_length_m;
        let text = format!("{} m (+{} m, {percent:.2} %)", num(s.stretched_tether_length_m, 1), num(stretch, 1));
        pairs.push(("stretched length", text));
    }
    pairs.extend([
        (
            "max tension",
            format!(
                "{} kgf ({} N) at {} m",
                num(s.max_tension_n / G, 1),
                num(s.max_tension_n, 0),
                num(s.max_tension_altitude_m, 0)
            ),
        ),
        ("K_SF", format!("{:.3}", s.safety_factor())),
        ("θ(h_gnd)", format!("{:.2}°", s.ground_angle_deg())),
        ("ground tension E, N, U", format!("{}, {}, {} kgf", num(t.x / G, 1), num(t.y / G, 1), num(t.z / G, 1))),
        ("top balloon offset E, N", format!("{}, {} m", num(s.top_offset_m.x, 0), num(s.top_offset_m.y, 0))),
    ]);
    if let Some(m) = &s.middle {
        pairs.push(("middle balloon altitude", format!("{} m", num(m.altitude_m, 1))));
        pairs.push(("middle balloon offset E, N", format!("{}, {} m", num(m.offset_m.x, 0), num(m.offset_m.y, 0))));
    }
    key_values(&pairs)
}

fn write_profile_file(path: &Path, solution: &Solution) -> Result<()> {
    write_atomically(path, |w| Ok(write_profile(w, solution)?))
}
