//! `stratotether compare`: the paper's Tables 2 and 3 beside this model
//! ([`stratotether::plan::compare`]), printed as tables or JSON.

use super::args::{CompareArgs, Format, GlobalArgs};
use super::output::outln;
use super::output::{num, print_json, Table};
use super::Outcome;
use anyhow::Result;
use stratotether::plan::compare::{CompareOverrides, ComparePlan, CompareReport};
use stratotether::studies::compare::Pair;

pub fn run(args: &CompareArgs, global: &GlobalArgs) -> Result<Outcome> {
    let overrides =
        CompareOverrides { scenario_dir: args.scenario_dir.clone(), envelope_file: args.wind_envelope.clone() };
    let report = ComparePlan::new(overrides)?.run()?;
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

fn print_tables(report: &CompareReport) -> Result<()> {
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
