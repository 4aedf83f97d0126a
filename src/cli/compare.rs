//! `stratotether compare`: the paper's Tables 2 and 3 beside this model.
//!
//! Loads the scenario files, calls `stratotether::studies::compare` (which holds the paper's
//! numbers and computes the "model" columns), and prints the tables or the JSON.

use super::args::{CompareArgs, Format, GlobalArgs};
use super::common::load_scenario;
use super::output::outln;
use super::output::{num, print_json, Table};
use super::solve::flight_system;
use super::Outcome;
use anyhow::{bail, Result};
use serde::Serialize;
use stratotether::studies::compare::{
    design_row, system_row, CompareError, DesignRow, FlownSystem, Pair, SystemRow, LEVELS, PAPER_TABLE_2, PAPER_TABLE_3,
};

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
        let winds = LEVELS.iter().map(|level| Ok(loaded.level(level)?.profile)).collect::<Result<Vec<_>>>()?;
        let flown = FlownSystem {
            name: &scenario.name,
            system: &system,
            top_altitude_m: top_m,
            ground_altitude_m: scenario.site.ground_altitude_m,
            density: scenario.density,
            solver: &scenario.solver,
        };
        table_3.push(system_row(&flown, &winds, paper_tension, paper_theta)?);
    }

    let mut table_2 = Vec::new();
    for (name, v1, m1, middle) in PAPER_TABLE_2 {
        let loaded = load_scenario(&args.scenario_dir.join(format!("{name}.toml")), args.wind_envelope.as_deref())?;
        let scenario = &loaded.scenario;
        let spec = scenario.require_design()?;
        let max_wind = loaded.envelope.envelope.max_profile();
        match design_row(&scenario.name, spec, max_wind, scenario.density, &scenario.solver, (v1, m1, middle)) {
            Err(CompareError::Infeasible(_)) => {
                bail!("{}: the design is infeasible in this envelope", scenario.path.display())
            }
            row => table_2.push(row?),
        }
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
