//! `stratotether wind synth | info | convert`: the wind data a mission replays.

use super::args::{ConvertArgs, Format, GlobalArgs, InfoArgs, SiteArgs, SynthArgs, WindCommand};
use super::common::{parse_span, parse_utc, write_file};
use super::output::{errln, outln};
use super::output::{key_values, num, print_json, Table};
use super::outputs::OutputPlan;
use super::Outcome;
use anyhow::{Context, Result};
use stratotether::io::era5::WindFileInfo;
use stratotether::plan::wind::{
    SiteOverrides, SynthOverrides, SynthPlan, WindConvertPlan, WindInfoPlan, WindInfoReport,
};
use stratotether::scenario::load::Scenario;

pub fn run(command: &WindCommand, global: &GlobalArgs) -> Result<Outcome> {
    match command {
        WindCommand::Synth(args) => synth(args, global),
        WindCommand::Info(args) => info(args, global),
        WindCommand::Convert(args) => convert(args, global),
    }
}

/// The site flags as the plan's overrides (the scenario loaded).
fn site(args: &SiteArgs) -> Result<SiteOverrides> {
    Ok(SiteOverrides {
        scenario: args.scenario.as_deref().map(Scenario::load).transpose()?,
        latitude_deg: args.lat,
        longitude_deg: args.lon,
        ground_altitude_m: args.ground_altitude_m,
        read: args.read.overrides(),
    })
}

fn synth(args: &SynthArgs, global: &GlobalArgs) -> Result<Outcome> {
    OutputPlan::new().input("ENVELOPE", &args.envelope).output("-o", &args.output).check()?;
    let overrides = SynthOverrides {
        start: parse_utc(&args.start).context("--start")?,
        count: args.count,
        every: parse_span(&args.every).context("--every")?,
        seed: args.seed,
    };
    let done = SynthPlan::new(&args.envelope, overrides)?.run()?;
    let command = format!(
        "stratotether wind synth {} --start {} --count {} --every {} --seed {} -o {}",
        args.envelope.display(),
        args.start,
        args.count,
        args.every,
        args.seed,
        args.output.display()
    );
    write_file(&args.output, |w| done.write_csv(w, &command))?;
    if global.format == Format::Json {
        print_json(&done.report(&args.output, &command))?;
    } else if !global.quiet {
        errln!("wrote {} profiles to {}", done.series.len(), args.output.display());
    }
    Ok(Outcome::Done)
}

fn span_text(seconds: i64) -> String {
    match seconds {
        s if s % 86_400 == 0 && s > 0 => format!("{} d", s / 86_400),
        s if s % 3_600 == 0 && s > 0 => format!("{} h", s / 3_600),
        s if s % 60 == 0 && s > 0 => format!("{} min", s / 60),
        s => format!("{s} s"),
    }
}

fn info(args: &InfoArgs, global: &GlobalArgs) -> Result<Outcome> {
    let report = WindInfoPlan::new(&args.file, site(&args.site)?)?.run().report();
    match global.format {
        Format::Json => print_json(&report)?,
        Format::Table => print_info(&report)?,
    }
    Ok(Outcome::Done)
}

fn print_info(report: &WindInfoReport) -> Result<()> {
    outln!("{}", report.file);
    for n in &report.notices {
        outln!("note: {n}");
    }
    let [lo, hi] = report.spacing_s;
    let spacing = if report.instants == 1 {
        "a single profile".to_string()
    } else if lo == hi {
        format!("every {}", span_text(lo))
    } else {
        format!("every {} to {}", span_text(lo), span_text(hi))
    };
    let profiles = if report.instants == 1 {
        format!("1, {} ({spacing})", report.first)
    } else {
        format!("{}, {} … {}, {spacing}", report.instants, report.first, report.last)
    };
    let mut rows = Vec::new();
    if let Some(g) = &report.grid_file {
        rows.extend(grid_rows(g));
    }
    rows.extend([
        ("profiles", profiles),
        ("lowest sample", format!("{} … {} m", num(report.bottom_m[0], 0), num(report.bottom_m[1], 0))),
        ("highest sample", format!("{} … {} m", num(report.top_m[0], 0), num(report.top_m[1], 0))),
    ]);
    let rows: Vec<(&str, String)> = rows;
    outln!("{}", key_values(&rows));
    outln!();
    let mut t = Table::new(&["altitude m", "p50 m/s", "p70 m/s", "p80 m/s", "p90 m/s", "max m/s", "mean dir °"]);
    for a in &report.altitudes {
        t.row(vec![
            num(a.altitude_m, 0),
            num(a.p50_m_s, 1),
            num(a.p70_m_s, 1),
            num(a.p80_m_s, 1),
            num(a.p90_m_s, 1),
            num(a.max_m_s, 1),
            num(a.mean_direction_deg, 0),
        ]);
    }
    outln!("{}", t.render());
    for w in &report.warnings {
        outln!("warning: {w}");
    }
    Ok(())
}

/// The rows of what a NetCDF or GRIB file holds.
fn grid_rows(g: &WindFileInfo) -> Vec<(&'static str, String)> {
    let levels = match (g.levels_hpa.first(), g.levels_hpa.last()) {
        (Some(a), Some(b)) => format!("{} ({a} … {b} hPa)", g.levels_hpa.len()),
        _ => "none".into(),
    };
    let members = match (g.members.len(), g.member) {
        (0, _) => "none".to_string(),
        (n, Some(m)) => {
            format!("{n} ({}), reading member {m}", g.members.iter().map(i64::to_string).collect::<Vec<_>>().join(", "))
        }
        (n, None) => format!("{n}"),
    };
    vec![
        ("format", g.format.clone()),
        ("layout", g.layout.clone()),
        ("variables", g.variables.join(", ")),
        ("levels", levels),
        ("members", members),
        (
            "grid",
            format!(
                "latitude {} … {} ({}), longitude {} … {} ({})",
                g.latitudes_deg.0,
                g.latitudes_deg.1,
                g.latitudes_deg.2,
                g.longitudes_deg.0,
                g.longitudes_deg.1,
                g.longitudes_deg.2
            ),
        ),
        ("site cell", g.cell.clone()),
    ]
}

fn convert(args: &ConvertArgs, global: &GlobalArgs) -> Result<Outcome> {
    let mut plan = OutputPlan::new();
    plan.input("INPUT", &args.input);
    if let Some(scenario) = &args.site.scenario {
        plan.input("--scenario", scenario);
    }
    plan.output("-o", &args.output).check()?;
    let done = WindConvertPlan::new(&args.input, site(&args.site)?)?.run();
    write_file(&args.output, |w| done.write_csv(w))?;
    if global.format == Format::Json {
        print_json(&done.report(&args.output))?;
    } else if !global.quiet {
        errln!("wrote {} profiles to {}", done.series().len(), args.output.display());
    }
    Ok(Outcome::Done)
}
