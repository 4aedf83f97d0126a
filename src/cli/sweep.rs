//! `stratotether sweep` and `stratotether table4`: the paper's sensitivity studies
//! ([`stratotether::plan::sweep`]): the flags parsed into values, the table, CSV and JSON.

use super::args::{Format, GlobalArgs, SweepArgs, Table4Args};
use super::common::{scenario_plan, write_file};
use super::output::outln;
use super::output::{num, print_json, Table};
use super::progress::bar;
use super::Outcome;
use anyhow::{anyhow, bail, Result};
use stratotether::design::sweep::{Stage, SweepParameter, WindDirection};
use stratotether::log::sweep_csv::write_sweep_csv;
use stratotether::plan::sweep::Table4Report;
use stratotether::plan::sweep::{SweepOverrides, SweepPlan, SweepReport, SweepValues, Table4Overrides, Table4Plan};
use stratotether::scenario::load::Scenario;

fn parse_list(text: &str, flag: &str) -> Result<Vec<f64>> {
    text.split(',')
        .map(|v| {
            v.trim()
                .parse::<f64>()
                .ok()
                .filter(|x| x.is_finite())
                .ok_or_else(|| anyhow!("{flag}: `{v}` is not a number"))
        })
        .collect()
}

fn parse_range(text: &str) -> Result<SweepValues> {
    let parts = parse_list(&text.replace(':', ","), "--range")?;
    let [lo, hi, step] = parts[..] else { bail!("--range {text}: expected LO:HI:STEP") };
    Ok(SweepValues::Range { lo, hi, step })
}

fn direction(text: &str) -> Result<WindDirection> {
    match text.strip_prefix("constant:") {
        None if text == "actual" => Ok(WindDirection::Actual),
        Some(deg) => {
            let d: f64 = deg
                .parse()
                .ok()
                .filter(|d: &f64| d.is_finite())
                .ok_or_else(|| anyhow!("--direction {text}: `{deg}` is not a number of degrees"))?;
            Ok(WindDirection::Constant(d))
        }
        None => bail!("--direction {text}: use `actual` or `constant:DEG`"),
    }
}

/// The sweep's overrides from the flags.
fn overrides(args: &SweepArgs) -> Result<SweepOverrides> {
    let parameter = SweepParameter::from_name(&args.param)
        .ok_or_else(|| anyhow!("--param {}: not a sweep parameter", args.param))?;
    let values = match (&args.values, &args.range) {
        (Some(v), _) => SweepValues::List(parse_list(v, "--values")?),
        (None, Some(r)) => parse_range(r)?,
        (None, None) => SweepValues::Paper,
    };
    Ok(SweepOverrides {
        envelope_file: args.scenario.wind_envelope.clone(),
        parameter,
        values,
        stage: if args.stage == "flight" { Stage::Flight } else { Stage::Design },
        direction: direction(&args.direction)?,
        diameters_mm: args.diameters.as_deref().map(|d| parse_list(d, "--diameters")).transpose()?.unwrap_or_default(),
    })
}

pub fn run(args: &SweepArgs, global: &GlobalArgs) -> Result<Outcome> {
    let mut plan = scenario_plan(&args.scenario)?;
    if let Some(path) = &args.csv {
        plan.output("--csv", path);
    }
    plan.check()?;
    let scenario = Scenario::load(&args.scenario.scenario)?;
    let plan = SweepPlan::new(&scenario, overrides(args)?)?;
    let progress = bar(plan.points() as u64, "sweep", global.quiet);
    let done = plan.run(&|| progress.inc(1))?;
    progress.finish_and_clear();
    if let Some(path) = &args.csv {
        write_file(path, |w| write_sweep_csv(w, done.parameter(), &done.points))?;
    }
    let report = done.report();
    match global.format {
        Format::Json => print_json(&report)?,
        Format::Table => print_points(&report, done.parameter(), done.stage())?,
    }
    Ok(Outcome::Done)
}

fn opt(v: Option<f64>, decimals: usize) -> String {
    v.map_or("—".into(), |x| num(x, decimals))
}

fn print_points(r: &SweepReport, parameter: SweepParameter, stage: Stage) -> Result<()> {
    outln!("{} — sweep of {} ({} stage, wind direction {})", r.scenario, r.value_column, r.stage, r.direction);
    for n in &r.notices {
        outln!("note: {n}");
    }
    outln!();
    let decimals = match parameter {
        SweepParameter::Altitude => 0,
        SweepParameter::Diameter => 0,
        _ => 2,
    };
    let table = match stage {
        Stage::Design => design_table(r, parameter, decimals),
        Stage::Flight => flight_table(r, decimals),
    };
    outln!("{}", table.render());
    for p in &r.points {
        if let Some(reason) = &p.reason {
            outln!("infeasible: {} = {}: {reason}", r.value_column, num(p.value, decimals));
        }
    }
    Ok(())
}

fn design_table(r: &SweepReport, parameter: SweepParameter, decimals: usize) -> Table {
    let mut header =
        vec![r.value_column, "d mm", "K_SF", "V₁ m³", "V₂ m³", "L₁₂ m", "θ(h_gnd) °", "max K_SF", "V₁ at max m³"];
    let altitude = parameter == SweepParameter::Altitude;
    if altitude {
        header.push("max K_SF single");
    }
    let mut t = Table::new(&header);
    for p in &r.points {
        let mut row = vec![
            num(p.value, decimals),
            num(p.tether_diameter_mm, 0),
            opt(p.ksf_design, 2),
            opt(p.top_volume_m3, 0),
            opt(p.middle_volume_m3, 0),
            opt(p.middle_tether_length_m, 0),
            opt(p.theta_ground_deg, 1),
            opt(p.max_ksf, 3),
            opt(p.max_ksf_top_volume_m3, 0),
        ];
        if altitude {
            row.push(opt(p.max_ksf_single, 3));
        }
        t.row(row);
    }
    t
}

fn flight_table(r: &SweepReport, decimals: usize) -> Table {
    let mut t = Table::new(&[
        r.value_column,
        "max tension kgf",
        "K_SF",
        "θ(h_gnd) °",
        "tether m",
        "top offset m",
        "middle alt m",
    ]);
    for p in &r.points {
        t.row(vec![
            num(p.value, decimals),
            opt(p.max_tension_kgf, 1),
            opt(p.ksf, 3),
            opt(p.theta_ground_deg, 2),
            opt(p.tether_length_m, 0),
            opt(p.top_offset_m, 0),
            opt(p.middle_altitude_m, 0),
        ]);
    }
    t
}

pub fn table4(args: &Table4Args, global: &GlobalArgs) -> Result<Outcome> {
    let overrides = Table4Overrides { envelope_file: args.wind_envelope.clone() };
    let plan = Table4Plan::new(&Scenario::load(&args.scenario)?, overrides)?;
    let progress = bar(plan.points() as u64, "sweeps", global.quiet);
    let report = plan.run(&|| progress.inc(1))?;
    progress.finish_and_clear();
    match global.format {
        Format::Json => print_json(&report)?,
        Format::Table => print_table4(&report)?,
    }
    Ok(Outcome::Done)
}

fn print_table4(report: &Table4Report) -> Result<()> {
    outln!("Table 4 and Fig. 13 — the direction of each effect, measured on {} by the sweeps", report.scenario);
    for n in &report.notices {
        outln!("note: {n}");
    }
    outln!();
    let mut t = Table::new(&["where", "parameter", "output", "this model", "paper", "agrees"]).left(6);
    for row in &report.rows {
        t.row(vec![
            row.source.into(),
            row.parameter.into(),
            row.output.into(),
            row.model_trend.words().into(),
            row.paper_trend.words().into(),
            if row.agrees { "yes" } else { "NO" }.into(),
        ]);
    }
    outln!("{}", t.render());
    outln!();
    for row in &report.rows {
        outln!("- {} / {} / {}: the paper: \"{}\"", row.source, row.parameter, row.output, row.paper);
    }
    Ok(())
}
