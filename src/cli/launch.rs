//! `stratotether launch`: lift-off screening of launch windows over a wind series.

use super::args::{Format, GlobalArgs, LaunchArgs};
use super::common::{flight_plan, load_flight_series, parse_utc, FlightSeries};
use super::output::outln;
use super::output::{key_values, num, print_json, Table};
use super::outputs::AtomicFile;
use super::progress::{bar, ProgressObserver};
use super::Outcome;
use anyhow::{anyhow, bail, Context, Result};
use serde::Serialize;
use std::fs::File;
use std::io::BufWriter;
use std::path::Path;
use stratotether::dynamics::liftoff::DynamicLiftoffSettings;
use stratotether::launch::liftoff::{AscentStep, LiftoffSettings};
use stratotether::launch::observer::{screen_launches_observed, LaunchObserver};
use stratotether::launch::screen::{launch_windows, LaunchWindow, ScreenSettings, ScreenedLaunch, Thresholds};
use stratotether::log::launch::LaunchLog;
use stratotether::mission::replay::ObserverError;
use stratotether::physics::atmosphere::STANDARD_GRAVITY_M_S2 as G;
use stratotether::weather::time::utc_text;

/// One instant of the screen (JSON and CSV).
#[derive(Serialize)]
struct LaunchJson {
    time: String,
    /// The peak that decides the class: the dynamic one with `--dynamic`.
    max_tension_kgf: Option<f64>,
    max_tension_top_altitude_m: Option<f64>,
    max_tension_arc_length_m: Option<f64>,
    ratio_to_allowable: Option<f64>,
    quasi_static_max_tension_kgf: Option<f64>,
    class: &'static str,
    class_reason: &'static str,
    class_reason_text: String,
    surface_wind_m_s: f64,
    low_level_wind_m_s: f64,
    failure_reason: Option<&'static str>,
    failure_top_altitude_m: Option<f64>,
    middle_join_top_altitude_m: Option<f64>,
    dynamic_duration_s: Option<f64>,
    dynamic_segments: Option<usize>,
}

#[derive(Serialize)]
struct SummaryJson {
    scenario: String,
    wind: String,
    notices: Vec<String>,
    step_m: f64,
    design_ksf: f64,
    allowable_tension_kgf: f64,
    dynamic: Option<DynamicJson>,
    criteria: CriteriaJson,
    safe: usize,
    marginal: usize,
    dangerous: usize,
    windows: Vec<LaunchWindow>,
}

#[derive(Serialize)]
struct DynamicJson {
    payout_rate_m_s: f64,
    payout_acceleration_m_s2: f64,
    max_segment_length_m: f64,
    /// Instants whose class differs from the quasi-static one.
    class_changed: usize,
}

#[derive(Serialize)]
struct CriteriaJson {
    max_surface_wind_m_s: Option<f64>,
    low_level_height_m: f64,
    max_low_level_wind_m_s: Option<f64>,
}

#[derive(Serialize)]
struct ScreenJson {
    summary: SummaryJson,
    instants: Vec<LaunchJson>,
}

fn to_json(launch: &ScreenedLaunch, allowable_n: f64) -> LaunchJson {
    let quasi = launch.ascent.peak();
    let (peak_altitude_m, peak_arc_m, failure_reason, failure_m, join_m) = match &launch.dynamic {
        Some(d) => (
            d.peak.map(|p| p.top_altitude_m),
            d.peak.map(|p| p.arc_length_m),
            d.failure.map(|f| f.code()),
            d.failure.and_then(|f| f.top_altitude_m()),
            d.middle_join_top_altitude_m,
        ),
        None => (
            quasi.map(|p| p.top_altitude_m),
            quasi.map(|p| p.max_tension_arc_length_m),
            launch.ascent.failure.as_ref().map(|(_, f)| f.reason.code()),
            launch.ascent.failure.as_ref().map(|(h, _)| *h),
            launch.ascent.middle_join_altitude_m(),
        ),
    };
    let peak_n = launch.max_tension_n();
    LaunchJson {
        time: utc_text(launch.time),
        max_tension_kgf: peak_n.map(|t| t / G),
        max_tension_top_altitude_m: peak_altitude_m,
        max_tension_arc_length_m: peak_arc_m,
        ratio_to_allowable: peak_n.map(|t| t / allowable_n),
        quasi_static_max_tension_kgf: quasi.map(|p| p.max_tension_n / G),
        class: launch.class.name(),
        class_reason: launch.reason.code(),
        class_reason_text: launch.reason.to_string(),
        surface_wind_m_s: launch.winds.surface_m_s,
        low_level_wind_m_s: launch.winds.low_level_m_s,
        failure_reason,
        failure_top_altitude_m: failure_m,
        middle_join_top_altitude_m: join_m,
        dynamic_duration_s: launch.dynamic.map(|d| d.duration_s),
        dynamic_segments: launch.dynamic.map(|d| d.segments),
    }
}

/// The screen's settings from the flags and the scenario's `[launch]` section, checked.
fn screen_settings(args: &LaunchArgs, f: &FlightSeries) -> Result<ScreenSettings> {
    let launch = f.scenario.launch;
    let dynamic = if args.dynamic {
        let mut winch = launch.winch;
        if let Some(rate) = args.payout_rate_m_s {
            if !(rate.is_finite() && rate > 0.0) {
                bail!("--payout-rate-m-s {rate}: must be a positive number of m/s");
            }
            winch.max_rate_m_s = rate;
        }
        let d = DynamicLiftoffSettings {
            winch,
            max_segment_length_m: args.max_segment_m,
            solver: f.scenario.solver,
            ..DynamicLiftoffSettings::default()
        };
        d.validate().map_err(|e| anyhow!("--max-segment-m {}: {e}", args.max_segment_m))?;
        Some(d)
    } else {
        None
    };
    // The scenario's [solver] section (lift_off records the profile only with keep_solutions).
    let liftoff = LiftoffSettings { step_m: args.step_m, solver: f.scenario.solver, keep_solutions: false };
    Ok(ScreenSettings { liftoff, dynamic, criteria: launch.criteria })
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
    let settings = screen_settings(args, &f)?;

    let what = if settings.dynamic.is_some() { "dynamic lift-off" } else { "lift-off" };
    let mut progress = ProgressObserver(bar(f.wind.len() as u64, what, global.quiet));
    let mut mcap = args.mcap.as_deref().map(|path| mcap_sink(path, &f, design_ksf)).transpose()?;
    let mut csv = args.csv.as_deref().map(|path| CsvSink::create(path, allowable_n)).transpose()?;
    let launches = {
        let mut observers: Vec<&mut dyn LaunchObserver> = vec![&mut progress];
        if let Some((_, log)) = mcap.as_mut() {
            observers.push(log);
        }
        if let Some(csv) = csv.as_mut() {
            observers.push(csv);
        }
        screen_launches_observed(&f.mission, &f.wind, f.scenario.density, &settings, &thresholds, &mut observers)?
    };
    // The sinks finished themselves (the screen's finish hooks); the files are committed whole.
    if let (Some((atomic, log)), Some(path)) = (mcap, &args.mcap) {
        atomic.commit_buffered(log.finish().with_context(|| format!("{}: cannot finish", path.display()))?)?;
    }
    if let (Some(csv), Some(path)) = (csv, &args.csv) {
        csv.commit(path.display().to_string())?;
    }
    let instants: Vec<LaunchJson> = launches.iter().map(|l| to_json(l, allowable_n)).collect();
    let summary = summarise(&f, &settings, &launches, &instants, args.step_m, design_ksf, allowable_n);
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

fn summarise(
    f: &FlightSeries,
    settings: &ScreenSettings,
    launches: &[ScreenedLaunch],
    instants: &[LaunchJson],
    step_m: f64,
    design_ksf: f64,
    allowable_n: f64,
) -> SummaryJson {
    let count = |name: &str| instants.iter().filter(|i| i.class == name).count();
    let c = &settings.criteria;
    SummaryJson {
        scenario: f.scenario.name.clone(),
        wind: f.wind_path.display().to_string(),
        notices: f.notices.clone(),
        step_m,
        design_ksf,
        allowable_tension_kgf: allowable_n / G,
        dynamic: settings.dynamic.map(|d| DynamicJson {
            payout_rate_m_s: d.winch.max_rate_m_s,
            payout_acceleration_m_s2: d.winch.max_acceleration_m_s2,
            max_segment_length_m: d.max_segment_length_m,
            class_changed: launches.iter().filter(|l| l.class != l.quasi_static_class).count(),
        }),
        criteria: CriteriaJson {
            max_surface_wind_m_s: c.max_surface_wind_m_s,
            low_level_height_m: c.low_level_height_m,
            max_low_level_wind_m_s: c.max_low_level_wind_m_s,
        },
        safe: count("safe"),
        marginal: count("marginal"),
        dangerous: count("dangerous"),
        windows: launch_windows(launches),
    }
}

/// The launch MCAP log, to be committed once the screen has finished it.
fn mcap_sink(path: &Path, f: &FlightSeries, design_ksf: f64) -> Result<(AtomicFile, LaunchLog<BufWriter<File>>)> {
    let (atomic, file) = AtomicFile::create(path)?;
    let log =
        LaunchLog::new(BufWriter::new(file), f.provenance(), f.mission.system, f.mission.ground_altitude_m, design_ksf)
            .with_context(|| format!("{}", path.display()))?;
    Ok((atomic, log))
}

/// One CSV row per screened instant, written as the screen delivers them.
struct CsvSink {
    atomic: AtomicFile,
    writer: csv::Writer<BufWriter<File>>,
    allowable_n: f64,
}

impl CsvSink {
    fn create(path: &Path, allowable_n: f64) -> Result<Self> {
        let (atomic, file) = AtomicFile::create(path)?;
        Ok(Self { atomic, writer: csv::Writer::from_writer(BufWriter::new(file)), allowable_n })
    }

    fn commit(self, shown: String) -> Result<()> {
        let writer = self.writer.into_inner().map_err(|e| anyhow!("{shown}: cannot write: {}", e.error()))?;
        self.atomic.commit_buffered(writer)
    }
}

impl LaunchObserver for CsvSink {
    fn record(&mut self, launch: &ScreenedLaunch) -> Result<(), ObserverError> {
        Ok(self.writer.serialize(to_json(launch, self.allowable_n))?)
    }

    fn finish(&mut self, _launches: Option<&[ScreenedLaunch]>) -> Result<(), ObserverError> {
        Ok(self.writer.flush()?)
    }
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
    if let Some(d) = &s.dynamic {
        outln!(
            "dynamic lift-off: payout ≤ {} m/s, ≤ {} m/s², segments ≤ {} m; classed by the dynamic peak",
            d.payout_rate_m_s,
            d.payout_acceleration_m_s2,
            num(d.max_segment_length_m, 0)
        );
    }
    outln!("{}", criteria_line(&s.criteria));
    outln!();
    outln!("{}", instants_table(instants, s.dynamic.is_some()).render());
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

fn criteria_line(c: &CriteriaJson) -> String {
    let limit = |v: Option<f64>| v.map_or("none".to_string(), |v| format!("{v} m/s"));
    format!(
        "wind limits: at the winch {}, below {} m {}",
        limit(c.max_surface_wind_m_s),
        num(c.low_level_height_m, 0),
        limit(c.max_low_level_wind_m_s)
    )
}

fn instants_table(instants: &[LaunchJson], dynamic: bool) -> Table {
    let mut head = vec!["time (UTC)", "max tension kgf"];
    if dynamic {
        head.push("quasi-static kgf");
    }
    head.extend(["× allowable", "top altitude at max m", "class", "decided by"]);
    let mut t = Table::new(&head);
    let dash = |v: Option<f64>, d: usize| v.map_or("—".into(), |v| num(v, d));
    for i in instants {
        let class = match (i.class, i.failure_top_altitude_m) {
            ("dangerous", Some(h)) if i.class_reason == "ascent_fails" => {
                format!("dangerous (fails at {} m)", num(h, 0))
            }
            (c, _) => c.to_string(),
        };
        let mut row = vec![i.time.clone(), dash(i.max_tension_kgf, 0)];
        if dynamic {
            row.push(dash(i.quasi_static_max_tension_kgf, 0));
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
pub(super) fn thresholds(args: &LaunchArgs, f: &FlightSeries) -> Result<(f64, Thresholds)> {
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
