//! `stratotether climatology`: the flags become a [`ClimatologyPlan`] and a [`WindSource`], the
//! library runs the units of the shard into part files, and when every unit's part is there the
//! parts are merged into the aggregate Parquet file (and the per-profile file, the HTML page).

use super::args::{ClimatologyArgs, ClimatologyCommand, ClimatologyMergeArgs, ClimatologyRunArgs, Format, GlobalArgs};
use super::common::write_file;
use super::output::{key_values, num, outln, print_json};
use super::outputs::{stop_gracefully, OutputPlan};
use super::progress::bar;
use super::Outcome;
use anyhow::{bail, Context, Result};
use serde::Serialize;
use std::io::Write;
use std::path::{Path, PathBuf};
use stratotether::climatology::aggregate::Aggregate;
use stratotether::climatology::page::climatology_page;
use stratotether::climatology::parts::{
    aggregate_table, merge_parts, profile_table, provenance, read_part, write_table_file, PartInfo,
};
use stratotether::climatology::plan::{ClimatologyPlan, ClimatologySettings};
use stratotether::climatology::run::{run_units, RunSummary};
use stratotether::climatology::source::{self, read_sites, SiteSelection, WindSource};
use stratotether::climatology::units::{Shard, Site};
use stratotether::scenario::load::Scenario;

#[derive(Serialize)]
struct RunJson {
    scenario: String,
    plan: String,
    shard: String,
    sites: usize,
    years: (i32, i32),
    units: usize,
    computed: usize,
    skipped: usize,
    profiles: usize,
    interrupted: bool,
    parts: String,
    output: Option<String>,
}

pub fn run(args: &ClimatologyArgs, global: &GlobalArgs) -> Result<Outcome> {
    match &args.command {
        Some(ClimatologyCommand::Merge(merge)) => run_merge(merge, global),
        None => run_climatology(&args.run, global),
    }
}

/// The settings from the flags.
fn settings(args: &ClimatologyRunArgs) -> ClimatologySettings {
    ClimatologySettings {
        window_h: args.window_h,
        percentiles: args.percentiles.clone(),
        dynamic: args.dynamic,
        step_m: args.classes.step_m,
        design_ksf: args.classes.design_ksf,
        safe_factor: args.classes.safe_factor,
        marginal_factor: args.classes.marginal_factor,
        payout_rate_m_s: args.payout_rate_m_s,
        max_segment_m: args.max_segment_m,
    }
}

/// The scenario's site as the climatology's default site.
fn scenario_site(scenario: &Scenario, path: &Path) -> Result<Site> {
    match source::scenario_site(scenario) {
        Some(site) => Ok(site),
        None => {
            bail!("{}: `site.latitude_deg` and `site.longitude_deg` are needed (or pass --sites FILE)", path.display())
        }
    }
}

fn run_climatology(args: &ClimatologyRunArgs, global: &GlobalArgs) -> Result<Outcome> {
    let scenario_path = args.scenario.as_deref().context("SCENARIO is required")?;
    let shard: Shard = args.shard.parse().context("--shard")?;
    let parts_dir = match (&args.parts, &args.output) {
        (Some(dir), _) => dir.clone(),
        (None, Some(output)) => PathBuf::from(format!("{}.parts", output.display())),
        (None, None) => bail!("give -o FILE.parquet (the aggregate) or --parts DIR (the part files' folder)"),
    };
    check_outputs(args, scenario_path, &parts_dir)?;
    let scenario = Scenario::load(scenario_path)?;
    let plan = ClimatologyPlan::new(&scenario, settings(args))?;
    let (default_site, selection) = sites(args, &scenario, scenario_path)?;
    let source =
        WindSource::open(&args.wind, &selection, &default_site, args.read.overrides().options(scenario.wind_reading))
            .context("--wind")?;
    std::fs::create_dir_all(&parts_dir).with_context(|| format!("--parts {}: cannot create", parts_dir.display()))?;
    let summary = run_with_progress(&plan, &source, &parts_dir, shard, global.quiet)?;
    let complete = !summary.interrupted && summary.all_parts.iter().all(|p| p.exists());
    let inputs = args.wind.iter().map(|p| p.display().to_string()).collect::<Vec<_>>().join(" ");
    if complete {
        let (aggregate, info) = merge_parts(&summary.all_parts)?;
        let extra = [("sites", source.sites().len().to_string()), ("units", summary.all_parts.len().to_string())];
        write_outputs(
            &aggregate,
            &info,
            &summary.all_parts,
            &inputs,
            &extra,
            args.output.as_deref(),
            args.per_profile.as_deref(),
            args.html.as_deref(),
        )?;
    }
    print_run(
        &plan,
        &source,
        shard,
        &summary,
        &parts_dir,
        complete.then_some(args.output.as_deref()).flatten(),
        global,
    )?;
    Ok(if summary.interrupted { Outcome::Interrupted } else { Outcome::Done })
}

/// Every input and output of the run, checked before any work.
fn check_outputs(args: &ClimatologyRunArgs, scenario_path: &Path, parts_dir: &Path) -> Result<()> {
    let mut outputs = OutputPlan::new();
    outputs.input("SCENARIO", scenario_path);
    args.wind.iter().for_each(|p| {
        outputs.input("--wind", p);
    });
    outputs.output_folder("--parts", parts_dir);
    for (role, path) in [("-o", &args.output), ("--per-profile", &args.per_profile), ("--html", &args.html)] {
        if let Some(path) = path {
            outputs.output(role, path);
        }
    }
    Ok(outputs.check()?)
}

/// The scenario's site (the default) and the sites the flags select.
fn sites(args: &ClimatologyRunArgs, scenario: &Scenario, scenario_path: &Path) -> Result<(Site, SiteSelection)> {
    let default_site = match (&args.sites, scenario_site(scenario, scenario_path)) {
        (Some(_), Err(_)) => Site {
            name: scenario.name.clone(),
            latitude_deg: 0.0,
            longitude_deg: 0.0,
            ground_altitude_m: scenario.site.ground_altitude_m,
        },
        (_, site) => site?,
    };
    let selection = match (&args.region, &args.sites) {
        (Some(region), _) => region.parse::<SiteSelection>().context("--region")?,
        (None, Some(path)) => {
            SiteSelection::Sites(read_sites(path, scenario.site.ground_altitude_m).context("--sites")?)
        }
        (None, None) => SiteSelection::Scenario,
    };
    Ok((default_site, selection))
}

fn run_with_progress(
    plan: &ClimatologyPlan,
    source: &WindSource,
    parts_dir: &Path,
    shard: Shard,
    quiet: bool,
) -> Result<RunSummary> {
    let units = stratotether::climatology::units::all_units(source.sites().len(), source.years());
    let mine = stratotether::climatology::units::shard_units(&units, shard).len();
    let progress = bar(mine as u64, "climatology units", quiet);
    // A signal stops after the unit in progress; finished parts stay.
    let stop = stop_gracefully();
    let summary = run_units(plan, source, parts_dir, shard, stop, &mut |_| progress.inc(1));
    progress.finish_and_clear();
    Ok(summary?)
}

#[allow(clippy::too_many_arguments)]
fn write_outputs(
    aggregate: &Aggregate,
    info: &PartInfo,
    parts: &[PathBuf],
    inputs: &str,
    extra: &[(&str, String)],
    output: Option<&Path>,
    per_profile: Option<&Path>,
    html: Option<&Path>,
) -> Result<()> {
    let scenario = info_scenario(parts)?;
    let metadata = provenance(&info.plan, &scenario, &info.settings, inputs, extra);
    if let Some(path) = output {
        write_table_file(path, &aggregate_table(aggregate, metadata.clone()))?;
    }
    if let Some(path) = per_profile {
        let results = parts.iter().map(|p| read_part(p).map(|(_, r)| r)).collect::<Result<Vec<_>, _>>()?;
        let refs: Vec<_> = results.iter().collect();
        write_table_file(path, &profile_table(&refs, metadata.clone()))?;
    }
    if let Some(path) = html {
        let title = format!("{scenario}: launch and operability climatology");
        let notices = synthetic_notice(inputs);
        let page = climatology_page(&title, aggregate, notices, metadata)?;
        write_file(path, |w| w.write_all(page.as_bytes()))?;
    }
    Ok(())
}

/// The scenario name recorded in the first part.
fn info_scenario(parts: &[PathBuf]) -> Result<String> {
    let first = parts.first().context("no part files")?;
    let file = std::fs::File::open(first).with_context(|| format!("{}: cannot read", first.display()))?;
    let meta = stratotether::io::parquet::read_metadata(file, &first.display().to_string())?;
    Ok(meta.into_iter().find(|(k, _)| k == "stratotether.scenario").map(|(_, v)| v).unwrap_or_default())
}

/// A notice when an input's name says it is synthetic.
fn synthetic_notice(inputs: &str) -> Vec<String> {
    if inputs.to_lowercase().contains("synthetic") {
        vec!["the wind input is SYNTHETIC (generated by `wind synth`), not reanalysis data".into()]
    } else {
        Vec::new()
    }
}

fn print_run(
    plan: &ClimatologyPlan,
    source: &WindSource,
    shard: Shard,
    s: &RunSummary,
    parts_dir: &Path,
    output: Option<&Path>,
    global: &GlobalArgs,
) -> Result<()> {
    let years = source.years();
    let json = RunJson {
        scenario: plan.scenario_name.clone(),
        plan: plan.fingerprint(),
        shard: shard.to_string(),
        sites: source.sites().len(),
        years: (*years.start(), *years.end()),
        units: s.units,
        computed: s.computed,
        skipped: s.skipped,
        profiles: s.profiles,
        interrupted: s.interrupted,
        parts: parts_dir.display().to_string(),
        output: output.map(|p| p.display().to_string()),
    };
    if global.format == Format::Json {
        return print_json(&json);
    }
    outln!(
        "{} climatology: {} sites × {}–{} ({} units in shard {})",
        json.scenario,
        json.sites,
        json.years.0,
        json.years.1,
        json.units,
        json.shard
    );
    let pairs = vec![
        ("units computed now", format!("{} ({} profiles)", json.computed, num(json.profiles as f64, 0))),
        ("units already done (skipped)", json.skipped.to_string()),
        ("part files", json.parts.clone()),
        (
            "aggregate",
            json.output.clone().unwrap_or_else(|| {
                "not written (units missing: run the other shards, then `climatology merge`)".into()
            }),
        ),
    ];
    outln!("{}", key_values(&pairs));
    if s.interrupted {
        outln!("interrupted: run the same command again to resume");
    }
    Ok(())
}

/// The part files among `paths` (folders: every `*.parquet` inside, sorted).
fn part_files(paths: &[PathBuf]) -> Result<Vec<PathBuf>> {
    let mut out = Vec::new();
    for path in paths {
        if path.is_dir() {
            let mut found: Vec<PathBuf> = std::fs::read_dir(path)
                .with_context(|| format!("{}: cannot list", path.display()))?
                .filter_map(Result::ok)
                .map(|e| e.path())
                .filter(|p| p.extension().is_some_and(|e| e == "parquet"))
                .collect();
            found.sort();
            out.extend(found);
        } else {
            out.push(path.clone());
        }
    }
    if out.is_empty() {
        bail!("no part files in {}", paths.iter().map(|p| p.display().to_string()).collect::<Vec<_>>().join(", "));
    }
    Ok(out)
}

fn run_merge(args: &ClimatologyMergeArgs, global: &GlobalArgs) -> Result<Outcome> {
    let parts = part_files(&args.parts)?;
    let mut outputs = OutputPlan::new();
    parts.iter().for_each(|p| {
        outputs.input("PARTS", p);
    });
    outputs.output("-o", &args.output);
    for (role, path) in [("--per-profile", &args.per_profile), ("--html", &args.html)] {
        if let Some(path) = path {
            outputs.output(role, path);
        }
    }
    outputs.check()?;
    let (aggregate, info) = merge_parts(&parts)?;
    let inputs = info_inputs(&parts)?;
    let extra = [("units", parts.len().to_string())];
    write_outputs(
        &aggregate,
        &info,
        &parts,
        &inputs,
        &extra,
        Some(&args.output),
        args.per_profile.as_deref(),
        args.html.as_deref(),
    )?;
    let sites: std::collections::BTreeSet<&str> = aggregate.rows.iter().map(|r| r.site.as_str()).collect();
    if global.format == Format::Json {
        #[derive(Serialize)]
        struct MergeJson<'a> {
            plan: &'a str,
            parts: usize,
            sites: usize,
            rows: usize,
            output: String,
        }
        let output = args.output.display().to_string();
        print_json(&MergeJson {
            plan: &info.plan,
            parts: parts.len(),
            sites: sites.len(),
            rows: aggregate.rows.len(),
            output,
        })?;
    } else {
        outln!(
            "merged {} parts of plan {} ({} sites, {} rows) into {}",
            parts.len(),
            info.plan,
            sites.len(),
            aggregate.rows.len(),
            args.output.display()
        );
    }
    Ok(Outcome::Done)
}

/// The inputs recorded by the parts (distinct, in order).
fn info_inputs(parts: &[PathBuf]) -> Result<String> {
    let mut seen: Vec<String> = Vec::new();
    for path in parts {
        let file = std::fs::File::open(path).with_context(|| format!("{}: cannot read", path.display()))?;
        let meta = stratotether::io::parquet::read_metadata(file, &path.display().to_string())?;
        if let Some((_, v)) = meta.into_iter().find(|(k, _)| k == "stratotether.inputs_text") {
            if !seen.contains(&v) {
                seen.push(v);
            }
        }
    }
    Ok(seen.join("; "))
}
