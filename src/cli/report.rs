//! `stratotether report`: the figures and tables of a study in one self-contained HTML file
//! ([`stratotether::plan::report`]); this file checks the outputs and writes the HTML, SVG and
//! PNG files.

use super::args::{FlightArgs, Format, GlobalArgs, ReportArgs};
use super::common::{flight_plan, parse_utc, write_file};
use super::output::{errln, print_json};
use super::outputs::OutputPlan;
use super::progress::bar;
use super::Outcome;
use anyhow::{bail, Context, Result};
use std::io::Write;
use stratotether::plan::flight::WindInput;
use stratotether::plan::report::{ReportFiles, ReportOverrides, ReportPlan, FIGURE_IDS};
use stratotether::report::figures::PngRenderer;
use stratotether::report::html::Report;
use stratotether::scenario::load::Scenario;

pub fn run(args: &ReportArgs, global: &GlobalArgs) -> Result<Outcome> {
    let flight_args = FlightArgs {
        scenario: args.scenario.clone(),
        wind: args.wind.clone(),
        from: None,
        to: None,
        read: Default::default(),
    };
    let mut plan = flight_plan(&flight_args)?;
    plan.output("-o", &args.output);
    if let Some(dir) = &args.svg_dir {
        plan.output_folder("--svg-dir", dir);
    }
    if let Some(dir) = &args.png_dir {
        plan.output_folder("--png-dir", dir);
    }
    plan.check()?;
    // Every figure file too, before any work: none may land on an input or a file the user could
    // not replace.
    for (role, dir, extension) in [("--svg-dir", &args.svg_dir, "svg"), ("--png-dir", &args.png_dir, "png")] {
        if let Some(dir) = dir {
            for id in FIGURE_IDS {
                plan.check_inside(role, &dir.join(format!("{id}.{extension}")))?;
            }
        }
    }
    let overrides = ReportOverrides {
        wind: args.wind.clone().map_or(WindInput::Scenario, WindInput::File),
        ascent: args.ascent.as_deref().map(parse_utc).transpose().context("--ascent")?,
    };
    let report = ReportPlan::new(&Scenario::load(&args.scenario)?, overrides)?;
    let progress = bar(4, "report", global.quiet);
    let done = report.run(&|| progress.inc(1))?;
    progress.finish_and_clear();
    write_files(&done.document, args, &plan)?;
    if global.format == Format::Json {
        let files =
            ReportFiles { output: args.output.clone(), svg_dir: args.svg_dir.clone(), png_dir: args.png_dir.clone() };
        print_json(&done.report(files))?;
    } else if !global.quiet {
        errln!("wrote {} ({} figures)", args.output.display(), done.figures());
    }
    Ok(Outcome::Done)
}

/// The HTML, and the figures as SVG and PNG files when asked for.
fn write_files(report: &Report, args: &ReportArgs, plan: &OutputPlan) -> Result<()> {
    // A figure missing from the list would have escaped the check before the work.
    if let Some(f) = report.sections.iter().flat_map(|s| &s.figures).find(|f| !FIGURE_IDS.contains(&f.id.as_str())) {
        bail!("internal: figure `{}` is not in the report's list of figure files", f.id);
    }
    let html = report.render();
    write_file(&args.output, |w| w.write_all(html.as_bytes()))?;
    if let Some(dir) = &args.svg_dir {
        std::fs::create_dir_all(dir).with_context(|| format!("{}: cannot create", dir.display()))?;
        for figure in report.sections.iter().flat_map(|s| &s.figures) {
            let path = dir.join(format!("{}.svg", figure.id));
            plan.check_inside("--svg-dir", &path)?;
            write_file(&path, |w| w.write_all(figure.svg.as_bytes()))?;
        }
    }
    if let Some(dir) = &args.png_dir {
        std::fs::create_dir_all(dir).with_context(|| format!("{}: cannot create", dir.display()))?;
        let renderer = PngRenderer::new();
        if !renderer.has_fonts() {
            errln!("warning: no system fonts found: the PNG figures will have no text (install fonts-dejavu-core)");
        }
        for figure in report.sections.iter().flat_map(|s| &s.figures) {
            let png = renderer.png(&figure.id, &figure.svg)?;
            let path = dir.join(format!("{}.png", figure.id));
            plan.check_inside("--png-dir", &path)?;
            write_file(&path, |w| w.write_all(&png))?;
        }
    }
    Ok(())
}
