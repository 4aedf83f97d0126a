//! `stratotether launch`: lift-off screening of launch windows over a wind series.

use super::args::{Format, GlobalArgs, LaunchArgs};
use super::common::parse_utc;
use super::output::outln;
use super::output::{key_values, num, print_json, Table};
use super::overrides::screen_overrides;
use super::progress::{bar, ProgressObserver};
use super::Outcome;
use anyhow::{bail, Context, Result};
use stratotether::launch::liftoff::AscentStep;
use stratotether::launch::screen::ScreenedLaunch;
use stratotether::observe::Observers;
use stratotether::plan::screen::{CriteriaSummary, DynamicSummary, ScreenPlan, ScreenSummary, ScreenedInstant};
use stratotether::scenario::load::Scenario;
use stratotether::weather::time::utc_text;

/// `launch` of one series, its outputs already checked.
pub fn run(args: &LaunchArgs, global: &GlobalArgs) -> Result<Outcome> {
    if args.dynamic && args.mcap.is_some() && args.detail.is_none() {
        bail!("--mcap with --dynamic logs the motion of one lift-off: give its valid time with --detail TIME");
    }
    let scenario = Scenario::load(&args.flight.scenario)?;
    let detail_time = args.detail.as_deref().map(parse_utc).transpose().context("--detail")?;
    let plan = ScreenPlan::new(&scenario, screen_overrides(args)?)?;
    let (flight, setup) = (plan.flight(), *plan.setup());
    let what = if setup.settings.dynamic.is_some() { "dynamic lift-off" } else { "lift-off" };
    let mut progress = ProgressObserver(bar(flight.wind.len() as u64, what, global.quiet));
    // With --dynamic the log is the detailed lift-off's motion, written after the screen.
    let ascents_log = args.mcap.as_deref().filter(|_| !args.dynamic);
    let mut files = plan.files(ascents_log, args.csv.as_deref())?;
    let done = {
        let mut observers = Observers::new();
        observers.push(&mut progress);
        files.observe(&mut observers);
        plan.run(&mut observers)?
    };
    // The sinks finished themselves (the screen's finish hooks); the files are committed whole.
    files.commit()?;
    let detail = detail_time.map(|t| done.launch_at(t)).transpose()?;
    let report = done.report();
    let table = global.format == Format::Table;
    match global.format {
        Format::Json => print_json(&report)?,
        Format::Table => {
            print_table(&report.summary, &report.instants)?;
            if let Some(launch) = detail {
                print_detail(launch, done.allowable_tension_n())?;
            }
        }
    }
    if let (Some(time), true) = (detail_time, args.dynamic) {
        super::liftoff::show(&done, time, args.mcap.as_deref(), table)?;
    }
    Ok(Outcome::Done)
}

fn print_table(s: &ScreenSummary, instants: &[ScreenedInstant]) -> Result<()> {
    outln!("{} lift-off screen over {} ({} profiles, Δh = {} m)", s.scenario, s.wind, instants.len(), s.step_m);
    for n in &s.notices {
        outln!("note: {n}");
    }
    outln!(
        "allowable tension F_break/K_SF_design = {} kgf (K_SF_design {})",
        num(s.allowable_tension_kgf, 1),
        s.design_ksf
    );
    if let Some(d) = &s.dynamic {
        outln!("{}", dynamic_line(d));
    }
    outln!("{}", criteria_line(&s.criteria));
    outln!();
    outln!("{}", instants_table(instants, s.dynamic.as_ref()).render());
    outln!();
    let windows: Vec<String> = s
        .windows
        .iter()
        .take(5)
        .map(|w| format!("{} → {} ({} profiles)", utc_text(w.start), utc_text(w.end), num(w.instants as f64, 0)))
        .collect();
    let mut pairs = vec![
        ("safe", format!("{} of {}", s.safe, instants.len())),
        ("marginal (≤ 1.2 × allowable)", format!("{}", s.marginal)),
        ("dangerous", format!("{}", s.dangerous)),
        ("longest launch windows", if windows.is_empty() { "none".into() } else { windows.join("; ") }),
    ];
    if let Some(d) = &s.dynamic {
        pairs.insert(3, ("class changed from quasi-static", format!("{}", d.class_changed)));
    }
    outln!("{}", key_values(&pairs));
    Ok(())
}

fn dynamic_line(d: &DynamicSummary) -> String {
    let mut line = format!(
        "dynamic lift-off: payout ≤ {} m/s, ≤ {} m/s², segments ≤ {} m, wind {}",
        d.payout_rate_m_s,
        d.payout_acceleration_m_s2,
        num(d.max_segment_length_m, 0),
        if d.steady_wind { "held at the launch profile" } else { "changing in time" }
    );
    if let Some(schedule) = &d.payout_schedule {
        line += &format!(", schedule {schedule}");
    }
    let decided = match (d.optimize_max_rate_m_s, d.turbulence) {
        (_, Some(t)) => {
            let p = t.probability_of_exceedance;
            format!("the p{} of {} turbulent lift-offs (exceedance {p:e})", t.percentile, t.seeds)
        }
        (Some(rate), None) => format!("the peak of each lift-off's optimised payout (≤ {rate} m/s)"),
        (None, None) => "the dynamic peak".into(),
    };
    format!("{line}; classed by {decided}")
}

fn criteria_line(c: &CriteriaSummary) -> String {
    let limit = |v: Option<f64>| v.map_or("none".to_string(), |v| format!("{v} m/s"));
    format!(
        "wind limits: at the winch {}, below {} m {}",
        limit(c.max_surface_wind_m_s),
        num(c.low_level_height_m, 0),
        limit(c.max_low_level_wind_m_s)
    )
}

fn instants_table(instants: &[ScreenedInstant], dynamic: Option<&DynamicSummary>) -> Table {
    let turbulent = dynamic.and_then(|d| d.turbulence);
    let optimized = dynamic.is_some_and(|d| d.optimize_max_rate_m_s.is_some());
    let mut head = vec!["time (UTC)", "max tension kgf"];
    if dynamic.is_some() {
        head.push("quasi-static kgf");
    }
    if optimized {
        head.extend(["at the given payout kgf", "payout schedule (m:m/s)"]);
    }
    if turbulent.is_some() {
        head.push("turbulent p50 / p95 kgf");
    }
    head.extend(["× allowable", "top altitude at max m", "class", "decided by"]);
    let mut t = Table::new(&head);
    let dash = |v: Option<f64>, d: usize| v.map_or("—".into(), |v| num(v, d));
    for i in instants {
        let class = match (i.class, i.failure_top_altitude_m) {
            ("dangerous", Some(h)) if i.class_reason == "ascent_fails" => {
                format!("dangerous (fails at {} m)", num(h, 0))
            }
            ("dangerous", Some(h)) if i.class_reason == "tether_breaks" => {
                format!("dangerous (breaks at {} m)", num(h, 0))
            }
            (c, _) => c.to_string(),
        };
        let mut row = vec![i.time.clone(), dash(i.max_tension_kgf, 0)];
        if dynamic.is_some() {
            row.push(dash(i.quasi_static_max_tension_kgf, 0));
        }
        if optimized {
            row.push(dash(i.dynamic_laminar_max_tension_kgf, 0));
            row.push(i.payout_schedule.clone().unwrap_or_else(|| "—".into()));
        }
        if turbulent.is_some() {
            row.push(format!("{} / {}", dash(i.turbulent_p50_kgf, 0), dash(i.turbulent_p95_kgf, 0)));
        }
        row.extend([
            i.ratio_to_allowable.map_or("—".into(), |v| format!("{v:.2}")),
            dash(i.max_tension_top_altitude_m, 0),
            class,
            i.class_reason_text.clone(),
        ]);
        t.row(row);
    }
    t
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
                num(step.max_tension_kgf(), 0),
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
