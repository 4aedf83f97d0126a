//! `stratotether launch`: lift-off screening of launch windows over a wind series.

use super::args::{Format, GlobalArgs, LaunchArgs};
use super::common::{flight_plan, load_flight_series, parse_utc, provenance, write_atomically};
use super::output::outln;
use super::output::{key_values, num, print_json, Table};
use super::outputs::AtomicFile;
use super::progress::bar;
use super::Outcome;
use anyhow::{anyhow, bail, Context, Result};
use rayon::prelude::*;
use serde::Serialize;
use std::io::BufWriter;
use stratotether::io::mcap_launch::LaunchLog;
use stratotether::launch::liftoff::{lift_off, AscentStep, LiftoffSettings};
use stratotether::launch::screen::{launch_windows, screen_launches, LaunchWindow, ScreenedLaunch, Thresholds};
use stratotether::physics::atmosphere::STANDARD_GRAVITY_M_S2 as G;
use stratotether::physics::environment::Environment;
use stratotether::weather::time::utc_text;

/// One instant of the screen (JSON and CSV).
#[derive(Serialize)]
struct LaunchJson {
    time: String,
    max_tension_kgf: Option<f64>,
    max_tension_top_altitude_m: Option<f64>,
    max_tension_arc_length_m: Option<f64>,
    ratio_to_allowable: Option<f64>,
    class: &'static str,
    failure_reason: Option<&'static str>,
    failure_top_altitude_m: Option<f64>,
    middle_join_top_altitude_m: Option<f64>,
}

#[derive(Serialize)]
struct SummaryJson {
    scenario: String,
    wind: String,
    notices: Vec<String>,
    step_m: f64,
    design_ksf: f64,
    allowable_tension_kgf: f64,
    safe: usize,
    marginal: usize,
    dangerous: usize,
    windows: Vec<LaunchWindow>,
}

#[derive(Serialize)]
struct ScreenJson {
    summary: SummaryJson,
    instants: Vec<LaunchJson>,
}

fn to_json(launch: &ScreenedLaunch, allowable_n: f64) -> LaunchJson {
    let peak = launch.ascent.peak();
    LaunchJson {
        time: utc_text(launch.time),
        max_tension_kgf: peak.map(|p| p.max_tension_n / G),
        max_tension_top_altitude_m: peak.map(|p| p.top_altitude_m),
        max_tension_arc_length_m: peak.map(|p| p.max_tension_arc_length_m),
        ratio_to_allowable: peak.map(|p| p.max_tension_n / allowable_n),
        class: launch.class.name(),
        failure_reason: launch.ascent.failure.as_ref().map(|(_, f)| f.reason.code()),
        failure_top_altitude_m: launch.ascent.failure.as_ref().map(|(h, _)| *h),
        middle_join_top_altitude_m: launch.ascent.middle_join_altitude_m(),
    }
}

pub fn run(args: &LaunchArgs, global: &GlobalArgs) -> Result<Outcome> {
    let mut plan = flight_plan(&args.flight)?;
    if let Some(path) = &args.csv {
        plan.output("--csv", path);
    }
    if let Some(path) = &args.mcap {
        plan.output("--mcap", path);
    }
    plan.check()?;
    if args.members.is_some() {
        return super::ensemble::launch_members(args, global);
    }
    let f = load_flight_series(&args.flight)?;
    let (design_ksf, thresholds) = thresholds(args, &f)?;
    let allowable_n = thresholds.allowable_tension_n;
    let detail_time = args.detail.as_deref().map(parse_utc).transpose().context("--detail")?;
    // The scenario's [solver] section (lift_off records the profile only with keep_solutions).
    let settings = LiftoffSettings { step_m: args.step_m, solver: f.scenario.solver, keep_solutions: false };
    let density = f.scenario.density;

    let progress = bar(f.series.len() as u64, "lift-off", global.quiet);
    let launches = screen_launches(&f.mission, &f.series, density, &settings, &thresholds, &|| progress.inc(1))?;
    progress.finish_and_clear();

    if let Some(path) = &args.mcap {
        let (atomic, file) = AtomicFile::create(path)?;
        let mut log = LaunchLog::new(
            BufWriter::new(file),
            provenance(&f),
            f.mission.system,
            f.mission.ground_altitude_m,
            design_ksf,
        )?;
        let keep = LiftoffSettings { keep_solutions: true, ..settings };
        let bar = bar(launches.len() as u64, "logging ascents", global.quiet);
        // A few ascents at a time: each keeps every step's tether profile.
        for (chunk, instants) in launches.chunks(8).zip(f.series.instants().chunks(8)) {
            let ascents = instants
                .par_iter()
                .map(|i| Ok(lift_off(&f.mission, &Environment::new(&i.profile, density)?, &keep)?))
                .collect::<Result<Vec<_>>>()?;
            for (launch, ascent) in chunk.iter().zip(&ascents) {
                log.write_ascent(launch.time, ascent, launch.class)?;
                bar.inc(1);
            }
        }
        bar.finish_and_clear();
        let writer = log.finish().with_context(|| format!("{}: cannot finish", path.display()))?;
        atomic.commit_buffered(writer)?;
    }
    let instants: Vec<LaunchJson> = launches.iter().map(|l| to_json(l, allowable_n)).collect();
    if let Some(path) = &args.csv {
        write_atomically(path, |w| {
            let mut csv = csv::Writer::from_writer(w);
            for row in &instants {
                csv.serialize(row)?;
            }
            Ok(csv.flush()?)
        })?;
    }
    let count = |name: &str| instants.iter().filter(|i| i.class == name).count();
    let summary = SummaryJson {
        scenario: f.scenario.name.clone(),
        wind: f.wind_path.display().to_string(),
        notices: f.notices.clone(),
        step_m: args.step_m,
        design_ksf,
        allowable_tension_kgf: allowable_n / G,
        safe: count("safe"),
        marginal: count("marginal"),
        dangerous: count("dangerous"),
        windows: launch_windows(&launches),
    };

    let detail = match detail_time {
        Some(t) => Some(
            launches
                .iter()
                .find(|l| l.time == t)
                .ok_or_else(|| anyhow!("--detail {t}: no profile at that valid time"))?,
        ),
        None => None,
    };
    match global.format {
        Format::Json => print_json(&ScreenJson { summary, instants })?,
        Format::Table => {
            print_table(&summary, &instants)?;
            if let Some(launch) = detail {
                print_detail(launch, allowable_n)?;
            }
        }
    }
    Ok(Outcome::Done)
}

fn print_table(s: &SummaryJson, instants: &[LaunchJson]) -> Result<()> {
    outln!("{} lift-off screen over {} ({} profiles, Δh = {} m)", s.scenario, s.wind, instants.len(), s.step_m);
    for n in &s.notices {
        outln!("note: {n}");
    }
    outln!(
        "allowable tension F_break/K_SF_design = {} kgf (K_SF_design {})",
        num(s.allowable_tension_kgf, 1),
        s.design_ksf
    );
    outln!();
    let mut t = Table::new(&["time (UTC)", "max tension kgf", "× allowable", "top altitude at max m", "class"]);
    for i in instants {
        let class = match (i.class, i.failure_top_altitude_m) {
            ("dangerous", Some(h)) => format!("dangerous (fails at {} m)", num(h, 0)),
            (c, _) => c.to_string(),
        };
        t.row(vec![
            i.time.clone(),
            i.max_tension_kgf.map_or("—".into(), |v| num(v, 0)),
            i.ratio_to_allowable.map_or("—".into(), |v| format!("{v:.2}")),
            i.max_tension_top_altitude_m.map_or("—".into(), |v| num(v, 0)),
            class,
        ]);
    }
    outln!("{}", t.render());
    outln!();
    let windows: Vec<String> = s
        .windows
        .iter()
        .take(5)
        .map(|w| format!("{} → {} ({} profiles)", utc_text(w.start), utc_text(w.end), num(w.instants as f64, 0)))
        .collect();
    outln!(
        "{}",
        key_values(&[
            ("safe", format!("{} of {}", s.safe, instants.len())),
            ("marginal (≤ 1.2 × allowable)", format!("{}", s.marginal)),
            ("dangerous", format!("{}", s.dangerous)),
            ("longest launch windows", if windows.is_empty() { "none".into() } else { windows.join("; ") }),
        ])
    );
    Ok(())
}

fn print_detail(launch: &ScreenedLaunch, allowable_n: f64) -> Result<()> {
    outln!();
    outln!("ascent through the profile of {} ({}):", utc_text(launch.time), launch.class.name());
    let peak_altitude = launch.ascent.peak().map(|p| p.top_altitude_m);
    let mut t = Table::new(&["top altitude m", "tether m", "max tension kgf", "× allowable", "middle on tether"]);
    // One row per kilometre of ascent, plus the first, the peak and the last step; the located
    // peak (between the coarse steps) in its place.
    let mut steps: Vec<&AscentStep> = launch.ascent.steps.iter().collect();
    if let Some(p) = launch.ascent.peak().filter(|p| !steps.iter().any(|s| s.top_altitude_m == p.top_altitude_m)) {
        steps.insert(steps.partition_point(|s| s.top_altitude_m < p.top_altitude_m), p);
    }
    for (k, step) in steps.iter().enumerate() {
        let new_kilometre =
            k > 0 && (step.top_altitude_m / 1000.0).floor() > (steps[k - 1].top_altitude_m / 1000.0).floor();
        let peak = Some(step.top_altitude_m) == peak_altitude;
        if k == 0 || k + 1 == steps.len() || new_kilometre || peak {
            t.row(vec![
                format!("{}{}", num(step.top_altitude_m, 0), if peak { " ← peak" } else { "" }),
                num(step.tether_length_m, 0),
                num(step.max_tension_n / G, 0),
                format!("{:.2}", step.max_tension_n / allowable_n),
                if step.middle_attached { "yes" } else { "no" }.into(),
            ]);
        }
    }
    outln!("{}", t.render());
    if let Some((h, f)) = &launch.ascent.failure {
        outln!("the ascent stops at a top altitude of {} m: {f}", num(*h, 0));
    }
    Ok(())
}

/// The design K_SF (flag, else the scenario's) and the classification thresholds, checked.
pub(super) fn thresholds(args: &LaunchArgs, f: &super::common::FlightSeries) -> Result<(f64, Thresholds)> {
    let design_ksf = args.design_ksf.or(f.design_safety_factor).ok_or_else(|| {
        anyhow!("{}: set `mission.design_safety_factor` or pass --design-ksf K", args.flight.scenario.display())
    })?;
    if !(args.step_m.is_finite() && args.step_m > 0.0) {
        bail!("--step-m {}: must be a positive number of metres", args.step_m);
    }
    for (name, value) in
        [("--design-ksf", design_ksf), ("--safe-factor", args.safe_factor), ("--marginal-factor", args.marginal_factor)]
    {
        if !(value.is_finite() && value > 0.0) {
            bail!("{name} {value}: must be a positive number");
        }
    }
    if args.marginal_factor < args.safe_factor {
        bail!("--marginal-factor {} is below --safe-factor {}", args.marginal_factor, args.safe_factor);
    }
    let thresholds = Thresholds {
        allowable_tension_n: f.mission.system.tether.breaking_force_n / design_ksf,
        safe_factor: args.safe_factor,
        marginal_factor: args.marginal_factor,
    };
    Ok((design_ksf, thresholds))
}
