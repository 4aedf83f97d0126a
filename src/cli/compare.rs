//! `stratotether compare`: the paper's Tables 2 and 3 beside this model.
//!
//! The paper's numbers below are quoted from its Tables 2 and 3 as published (reference values,
//! not results); everything in the "model" columns is computed on the spot from the scenario
//! files and the envelope.

use super::args::{CompareArgs, Format, GlobalArgs};
use super::common::load_scenario;
use super::output::outln;
use super::output::{num, print_json, Table};
use super::solve::flight_system;
use super::Outcome;
use anyhow::{bail, Result};
use serde::Serialize;
use stratotether::design::method::{design_system, DesignOutcome};
use stratotether::physics::atmosphere::STANDARD_GRAVITY_M_S2 as G;
use stratotether::physics::environment::Environment;
use stratotether::physics::equilibrium::{solve_equilibrium, SolveOutcome};

/// Table 3 of the paper: system, max tension kgf, θ(h_gnd) at 70/80/90/100 % wind (None: fails).
const PAPER_TABLE_3: [(&str, f64, [Option<f64>; 4]); 4] = [
    ("s1", 5211.5, [Some(56.4), Some(47.5), Some(35.5), None]),
    ("s2", 5211.6, [Some(64.1), Some(53.9), Some(38.5), None]),
    ("t1", 5211.6, [Some(71.4), Some(63.7), Some(52.2), Some(28.5)]),
    ("t2", 4615.9, [Some(66.6), Some(57.3), Some(43.7), Some(13.9)]),
];

/// Middle balloon of Table 2: V₂ m³, middle mass kg, L₁₂ m.
type PaperMiddle = Option<(f64, f64, f64)>;

/// Table 2 of the paper: design, V₁ m³, top mass with payload kg, and its middle balloon.
const PAPER_TABLE_2: [(&str, f64, f64, PaperMiddle); 3] = [
    ("s1-design", 57_612.0, 933.0, None),
    ("t1-design", 452_062.0, 2195.0, Some((14_147.0, 172.9, 10_174.0))),
    ("t2-design", 407_589.0, 2082.0, Some((14_209.0, 173.4, 10_200.0))),
];

const LEVELS: [&str; 4] = ["p70", "p80", "p90", "max"];

#[derive(Serialize)]
struct Pair {
    model: Option<f64>,
    paper: Option<f64>,
}

#[derive(Serialize)]
struct SystemRow {
    system: String,
    theta_ground_deg: Vec<(String, Pair)>,
    max_tension_kgf: Pair,
    max_wind_failure: Option<String>,
}

#[derive(Serialize)]
struct DesignRow {
    design: String,
    top_volume_m3: Pair,
    top_mass_with_payload_kg: Pair,
    middle_volume_m3: Pair,
    middle_mass_kg: Pair,
    middle_tether_length_m: Pair,
    theta_ground_deg_max_wind: Option<f64>,
    tether_length_m: Option<f64>,
}

#[derive(Serialize)]
struct CompareJson {
    table_3: Vec<SystemRow>,
    table_2: Vec<DesignRow>,
    notices: Vec<String>,
}

pub fn run(args: &CompareArgs, global: &GlobalArgs) -> Result<Outcome> {
    let mut notices = Vec::new();
    let mut table_3 = Vec::new();
    for (name, paper_tension, paper_theta) in PAPER_TABLE_3 {
        let loaded = load_scenario(&args.scenario_dir.join(format!("{name}.toml")), args.wind_envelope.as_deref())?;
        notices.extend(loaded.envelope.notices.iter().cloned());
        let scenario = &loaded.scenario;
        let (system, top_m) = flight_system(&loaded)?;
        let mut thetas = Vec::new();
        let mut max_tension = None;
        let mut failure = None;
        for (level, paper) in LEVELS.iter().zip(paper_theta) {
            let wind = loaded.level(level)?;
            let environment = Environment::new(&wind.profile, scenario.density)?;
            let outcome =
                solve_equilibrium(&system, &environment, top_m, scenario.site.ground_altitude_m, &scenario.solver)?;
            let model = match &outcome {
                SolveOutcome::Held(s) => {
                    if *level == "max" {
                        max_tension = Some(s.max_tension_n / G);
                    }
                    Some(s.ground_angle_deg())
                }
                SolveOutcome::CannotHold(f) => {
                    if *level == "max" {
                        failure = Some(f.to_string());
                    }
                    None
                }
            };
            thetas.push((level.to_string(), Pair { model, paper }));
        }
        table_3.push(SystemRow {
            system: scenario.name.clone(),
            theta_ground_deg: thetas,
            max_tension_kgf: Pair { model: max_tension, paper: Some(paper_tension) },
            max_wind_failure: failure,
        });
    }

    let mut table_2 = Vec::new();
    for (name, v1, m1, middle) in PAPER_TABLE_2 {
        let loaded = load_scenario(&args.scenario_dir.join(format!("{name}.toml")), args.wind_envelope.as_deref())?;
        let scenario = &loaded.scenario;
        let spec = scenario.require_design()?;
        let environment = Environment::new(loaded.envelope.envelope.max_profile(), scenario.density)?;
        let DesignOutcome::Feasible(d) = design_system(spec, &environment, &scenario.solver)? else {
            bail!("{}: the design is infeasible in this envelope", scenario.path.display());
        };
        let m = d.system.middle;
        table_2.push(DesignRow {
            design: scenario.name.clone(),
            top_volume_m3: Pair { model: Some(d.system.top.volume_m3), paper: Some(v1) },
            top_mass_with_payload_kg: Pair { model: Some(d.system.top.structural_mass_kg()), paper: Some(m1) },
            middle_volume_m3: Pair { model: m.map(|m| m.balloon.volume_m3), paper: middle.map(|x| x.0) },
            middle_mass_kg: Pair { model: m.map(|m| m.balloon.envelope_mass_kg), paper: middle.map(|x| x.1) },
            middle_tether_length_m: Pair { model: m.map(|m| m.tether_length_below_top_m), paper: middle.map(|x| x.2) },
            theta_ground_deg_max_wind: Some(d.solution.ground_angle_deg()),
            tether_length_m: Some(d.solution.tether_length_m),
        });
    }
    notices.sort();
    notices.dedup();
    let report = CompareJson { table_3, table_2, notices };
    match global.format {
        Format::Json => print_json(&report)?,
        Format::Table => print_tables(&report)?,
    }
    Ok(Outcome::Done)
}

fn cell(pair: &Pair, decimals: usize) -> String {
    let show = |v: Option<f64>| v.map_or("fails".to_string(), |v| num(v, decimals));
    format!("{} | {}", show(pair.model), show(pair.paper))
}

fn print_tables(report: &CompareJson) -> Result<()> {
    outln!("Table 3 — θ(h_gnd) in degrees and max tension in kgf; each cell: model | paper");
    let mut t = Table::new(&["system", "70 % wind", "80 % wind", "90 % wind", "max wind", "max tension (max wind)"]);
    for row in &report.table_3 {
        let mut cells = vec![row.system.clone()];
        cells.extend(row.theta_ground_deg.iter().map(|(_, p)| cell(p, 1)));
        cells.push(cell(&row.max_tension_kgf, 1));
        t.row(cells);
    }
    outln!("{}", t.render());
    for row in &report.table_3 {
        if let Some(f) = &row.max_wind_failure {
            outln!("  {} at max wind: {f}", row.system);
        }
    }
    outln!();
    outln!("Table 2 — designed values at the envelope's maximum wind; each cell: model | paper");
    let mut t =
        Table::new(&["design", "V₁ m³", "top + payload kg", "V₂ m³", "middle kg", "L₁₂ m", "θ max wind °", "tether m"]);
    for row in &report.table_2 {
        let single = |p: &Pair, d| {
            if p.model.is_none() && p.paper.is_none() {
                "—".to_string()
            } else {
                cell(p, d)
            }
        };
        t.row(vec![
            row.design.clone(),
            cell(&row.top_volume_m3, 0),
            cell(&row.top_mass_with_payload_kg, 1),
            single(&row.middle_volume_m3, 0),
            single(&row.middle_mass_kg, 1),
            single(&row.middle_tether_length_m, 0),
            row.theta_ground_deg_max_wind.map_or("—".into(), |v| format!("{v:.1}")),
            row.tether_length_m.map_or("—".into(), |v| num(v, 0)),
        ]);
    }
    outln!("{}", t.render());
    for notice in &report.notices {
        outln!("note: {notice}");
    }
    Ok(())
}
