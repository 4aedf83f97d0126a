//! `stratotether simulate`: the tether dynamics of a scenario's system in time, released at rest
//! from its elastic static solution, under a wind that changes (another envelope level, another
//! profile of a wind series) or a 1-cosine gust. Argument handling and formatting only: the run is
//! [`stratotether::dynamics::run`], the MCAP encoder [`stratotether::log::motion`].

use super::args::{Format, GlobalArgs, SimulateArgs};
use super::common::{parse_utc, scenario_plan, Loaded};
use super::output::{key_values, num, print_json};
use super::outputs::AtomicFile;
use super::progress::bar;
use super::solve::flight_system;
use super::Outcome;
use anyhow::{anyhow, bail, Context, Result};
use serde::Serialize;
use std::collections::BTreeMap;
use std::fs::File;
use std::io::{BufWriter, Write};
use stratotether::dynamics::field::{ProfileChange, SteadyWind, WindField};
use stratotether::dynamics::gust::{Gust, Gusty};
use stratotether::dynamics::integrator::{IntegrationSettings, Snapshot};
use stratotether::dynamics::run::{elastic_static, frozen_profile, run_from_static, Frame, RunResult, RunSettings};
use stratotether::dynamics::winch::Winch;
use stratotether::io::wind_file::read_wind_file;
use stratotether::log::motion::{MotionInfo, MotionLog};
use stratotether::physics::atmosphere::STANDARD_GRAVITY_M_S2 as G;
use stratotether::physics::environment::Environment;
use stratotether::physics::equilibrium::{Solution, SolveOutcome, TetherSystem};
use stratotether::physics::wind::{wind_direction_deg, WindProfile};
use stratotether::weather::time::utc_text;

#[derive(Serialize)]
struct StateJson {
    time_s: f64,
    max_tension_kgf: f64,
    theta_ground_deg: f64,
    top_altitude_m: f64,
    top_offset_m: [f64; 2],
    middle_altitude_m: Option<f64>,
    tether_length_m: f64,
    stretched_tether_length_m: f64,
    max_node_speed_m_s: f64,
    settled: bool,
}

#[derive(Serialize)]
struct PeaksJson {
    max_tension_kgf: f64,
    max_tension_time_s: f64,
    max_tension_arc_length_m: f64,
    min_theta_ground_deg: f64,
    top_altitude_range_m: [f64; 2],
    max_top_offset_m: f64,
    max_winch_rate_m_s: f64,
}

#[derive(Serialize)]
struct QuasiStaticJson {
    wind: String,
    max_tension_kgf: f64,
    theta_ground_deg: f64,
    tether_length_m: f64,
}

#[derive(Serialize)]
struct SimulateJson {
    scenario: String,
    wind: String,
    to_wind: Option<String>,
    envelope_level: Option<String>,
    to_envelope_level: Option<String>,
    gust: Option<String>,
    duration_s: f64,
    segments: usize,
    time_step_s: f64,
    steps: u64,
    end: StateJson,
    peaks: PeaksJson,
    quasi_static: Vec<QuasiStaticJson>,
    dynamic_over_quasi_static: f64,
}

/// A wind the run starts in or changes to: its profile and how it is named.
struct NamedWind {
    label: String,
    level: Option<String>,
    profile: WindProfile,
}

/// The start and end winds: envelope levels, or profiles of a `--wind` series at `--at`/`--to-at`.
fn resolve_winds(args: &SimulateArgs, loaded: &Loaded) -> Result<(NamedWind, Option<NamedWind>)> {
    let Some(path) = &args.wind else {
        let named = |level: &str| -> Result<NamedWind> {
            let w = loaded.level(level)?;
            Ok(NamedWind {
                label: format!("envelope {}", w.level),
                level: Some(w.level.to_string()),
                profile: w.profile,
            })
        };
        return Ok((named(&args.envelope)?, args.to_envelope.as_deref().map(named).transpose()?));
    };
    let site = loaded.scenario.era5_site();
    let read =
        read_wind_file(path, site.as_ref(), &args.read.options(loaded.scenario.wind_reading)).context("--wind")?;
    let series = read.series;
    let at = |flag: &str, text: &str| -> Result<NamedWind> {
        let time = parse_utc(text).with_context(|| flag.to_string())?;
        let instant = series.instants().iter().find(|i| i.time == time).ok_or_else(|| {
            anyhow!(
                "{flag} {text}: {} has no profile at that valid time (its {} profiles run from {} to {})",
                path.display(),
                series.len(),
                utc_text(series.start()),
                utc_text(series.end())
            )
        })?;
        let label = format!("{} at {}", path.display(), utc_text(time));
        Ok(NamedWind { label, level: None, profile: instant.profile.clone() })
    };
    let start = at("--at", args.at.as_deref().unwrap_or_default())?;
    Ok((start, args.to_at.as_deref().map(|t| at("--to-at", t)).transpose()?))
}

fn check_positive(name: &str, value: f64) -> Result<()> {
    if !(value.is_finite() && value > 0.0) {
        bail!("{name} = {value} must be a finite number > 0");
    }
    Ok(())
}

fn check_args(args: &SimulateArgs) -> Result<()> {
    check_positive("--duration-s", args.duration_s)?;
    check_positive("--every-s", args.every_s)?;
    check_positive("--winch-rate-m-s", args.winch_rate_m_s)?;
    check_positive("--winch-acceleration-m-s2", args.winch_acceleration_m_s2)?;
    check_positive("--mcap-rate-hz", args.mcap_rate_hz)?;
    if !(args.change_at_s.is_finite() && args.change_at_s >= 0.0) {
        bail!("--change-at-s = {} must be a finite number >= 0", args.change_at_s);
    }
    if !(args.change_over_s.is_finite() && args.change_over_s >= 0.0) {
        bail!("--change-over-s = {} must be a finite number >= 0", args.change_over_s);
    }
    if !args.payout_m.is_finite() {
        bail!("--payout-m = {} must be finite", args.payout_m);
    }
    Ok(())
}

fn parse_gust(spec: &str, base: &dyn WindField) -> Result<Gust> {
    let parts: Vec<f64> = spec
        .split(',')
        .map(|p| p.trim().parse::<f64>().with_context(|| format!("--gust: `{p}` is not a number")))
        .collect::<Result<_>>()?;
    if !(4..=6).contains(&parts.len()) {
        bail!("--gust wants AMPLITUDE_M_S,DURATION_S,BOTTOM_M,TOP_M[,START_S[,FROM_DEG]], got `{spec}`");
    }
    let (amplitude, duration, bottom, top) = (parts[0], parts[1], parts[2], parts[3]);
    let valid = amplitude.is_finite() && duration.is_finite() && duration > 0.0 && bottom < top && top.is_finite();
    if !valid {
        bail!("--gust `{spec}`: the amplitude must be finite, the duration > 0 and the band's bottom below its top");
    }
    let start_s = parts.get(4).copied().unwrap_or(10.0);
    let direction_deg = match parts.get(5) {
        Some(&d) => d,
        None => {
            let w = base.wind_m_s(0.5 * (bottom + top), 0.0);
            wind_direction_deg(w.x, w.y)
        }
    };
    if !start_s.is_finite() || !direction_deg.is_finite() {
        bail!("--gust `{spec}`: start and direction must be finite");
    }
    Ok(Gust {
        amplitude_m_s: amplitude,
        direction_deg,
        start_s,
        duration_s: duration,
        bottom_m: bottom,
        top_m: top,
        edge_m: 500.0,
    })
}

/// The run's system and settings, with the scenario's solver and density.
struct Setup<'a> {
    loaded: &'a Loaded,
    system: TetherSystem,
    top_m: f64,
}

impl Setup<'_> {
    fn environment<'p>(&self, profile: &'p WindProfile) -> Result<Environment<'p>> {
        Ok(Environment::new(profile, self.loaded.scenario.density)?)
    }

    /// The elastic static solution in `profile` (a profile that ends below the top is an error).
    fn solve(&self, wind: &str, profile: &WindProfile) -> Result<SolveOutcome> {
        if profile.top_altitude_m() < self.top_m {
            bail!(
                "{wind}: the wind ends at {} m, below the top balloon's {} m",
                num(profile.top_altitude_m(), 0),
                num(self.top_m, 0)
            );
        }
        let scenario = &self.loaded.scenario;
        let env = self.environment(profile)?;
        let ground = scenario.site.ground_altitude_m;
        elastic_static(&self.system, &env, self.top_m, ground, &scenario.solver).with_context(|| wind.to_string())
    }
}

/// The files a run writes as it goes: `--csv` rows every `--every-s`, `--mcap` frames.
struct Outputs {
    csv: Option<(AtomicFile, BufWriter<File>)>,
    csv_next_s: f64,
    every_s: f64,
    observe_s: f64,
    mcap: Option<(AtomicFile, MotionLog<BufWriter<File>>)>,
    error: Option<anyhow::Error>,
}

const CSV_HEADER: &str = "time_s,max_tension_kgf,theta_ground_deg,top_x_m,top_y_m,top_z_m,middle_z_m,tether_length_m,stretched_length_m,winch_rate_m_s,max_node_speed_m_s";

fn csv_row(s: &Snapshot) -> String {
    let middle = s.middle_position_m.map_or(String::new(), |m| format!("{:.3}", m.z));
    format!(
        "{:.3},{:.3},{:.4},{:.3},{:.3},{:.3},{middle},{:.3},{:.3},{:.4},{:.4}",
        s.time_s,
        s.max_tension_n / G,
        s.ground_angle_deg(),
        s.top_position_m.x,
        s.top_position_m.y,
        s.top_position_m.z,
        s.tether_length_m,
        s.stretched_length_m,
        s.winch_rate_m_s,
        s.max_node_speed_m_s
    )
}

impl Outputs {
    fn open(args: &SimulateArgs, setup: &Setup<'_>, wind: &str) -> Result<Self> {
        let csv = match &args.csv {
            Some(path) => {
                let (atomic, file) = AtomicFile::create(path)?;
                let mut w = BufWriter::new(file);
                writeln!(w, "{CSV_HEADER}").with_context(|| format!("{}: cannot write", path.display()))?;
                Some((atomic, w))
            }
            None => None,
        };
        let mcap = match &args.mcap {
            Some(path) => {
                let (atomic, file) = AtomicFile::create(path)?;
                let scenario = &setup.loaded.scenario;
                let metadata = BTreeMap::from([
                    ("scenario".into(), scenario.name.clone()),
                    ("scenario_path".into(), scenario.path.display().to_string()),
                    ("scenario_toml".into(), std::fs::read_to_string(&scenario.path).unwrap_or_default()),
                    ("wind".into(), wind.to_string()),
                    ("command".into(), std::env::args().collect::<Vec<_>>().join(" ")),
                ]);
                let info = MotionInfo {
                    metadata,
                    system: setup.system,
                    ground_altitude_m: scenario.site.ground_altitude_m,
                    design_safety_factor: scenario.flight.as_ref().and_then(|f| f.design_safety_factor),
                    events: scenario.events,
                    rate_hz: args.mcap_rate_hz,
                    description: format!("{} released on its elastic static solution in {wind}", scenario.name),
                };
                Some((atomic, MotionLog::new(BufWriter::new(file), info).context("--mcap")?))
            }
            None => None,
        };
        Ok(Self { csv, csv_next_s: 0.0, every_s: args.every_s, observe_s: Self::interval_s(args), mcap, error: None })
    }

    /// How often the run must call [`Outputs::observe`], s.
    fn interval_s(args: &SimulateArgs) -> f64 {
        if args.mcap.is_some() {
            args.every_s.min(1.0 / args.mcap_rate_hz)
        } else {
            args.every_s
        }
    }

    fn observe(&mut self, frame: &Frame<'_>, wind: &dyn WindField) {
        if self.error.is_some() {
            return;
        }
        let t = frame.snapshot.time_s;
        if let Some((_, w)) = self.csv.as_mut() {
            // A row on the first observation within half an observation interval of each mark.
            if t >= self.csv_next_s - 0.5 * self.observe_s {
                self.csv_next_s = (t / self.every_s).round() * self.every_s + self.every_s;
                if let Err(e) = writeln!(w, "{}", csv_row(&frame.snapshot)) {
                    self.error = Some(anyhow!(e).context("--csv: cannot write"));
                }
            }
        }
        if let Some((_, log)) = self.mcap.as_mut() {
            if let Err(e) = log.write_frame(frame, wind) {
                self.error = Some(anyhow!(e).context("--mcap: cannot write"));
            }
        }
    }

    fn finish(self) -> Result<()> {
        if let Some(e) = self.error {
            return Err(e);
        }
        if let Some((atomic, w)) = self.csv {
            atomic.commit_buffered(w)?;
        }
        if let Some((atomic, log)) = self.mcap {
            atomic.commit_buffered(log.finish().context("--mcap")?)?;
        }
        Ok(())
    }
}

/// The elastic static references: the start wind, the end wind, the wind at the gust's peak.
fn references(
    setup: &Setup<'_>,
    start: (&NamedWind, &Solution),
    end: Option<&NamedWind>,
    gust: Option<(&Gust, &dyn WindField)>,
) -> Result<Vec<QuasiStaticJson>> {
    let mut held = vec![(start.0.label.clone(), start.1.clone())];
    if let Some(w) = end {
        if let SolveOutcome::Held(s) = setup.solve(&w.label, &w.profile)? {
            held.push((w.label.clone(), s));
        }
    }
    if let Some((g, wind)) = gust {
        let peak = frozen_profile(wind, &start.0.profile, g.start_s + 0.5 * g.duration_s)?;
        if let SolveOutcome::Held(s) = setup.solve("--gust", &peak)? {
            held.push(("gust peak, frozen".into(), s));
        }
    }
    Ok(held
        .into_iter()
        .map(|(wind, s)| QuasiStaticJson {
            wind,
            max_tension_kgf: s.max_tension_n / G,
            theta_ground_deg: s.ground_angle_deg(),
            tether_length_m: s.tether_length_m,
        })
        .collect())
}

pub fn run(args: &SimulateArgs, global: &GlobalArgs) -> Result<Outcome> {
    check_args(args)?;
    let mut plan = scenario_plan(&args.scenario)?;
    if let Some(p) = &args.wind {
        plan.input("--wind", p);
    }
    for (role, path) in [("--csv", &args.csv), ("--mcap", &args.mcap)] {
        if let Some(p) = path {
            plan.output(role, p);
        }
    }
    plan.check()?;
    let loaded = Loaded::from_args(&args.scenario)?;
    let (system, top_m) = flight_system(&loaded)?;
    let setup = Setup { loaded: &loaded, system, top_m };
    let (start_wind, end_wind) = resolve_winds(args, &loaded)?;
    let start = match setup.solve(&start_wind.label, &start_wind.profile)? {
        SolveOutcome::Held(s) => s,
        SolveOutcome::CannotHold(f) => {
            println!("{}: the system cannot hold at the start wind ({}): {f}", loaded.scenario.name, start_wind.label);
            return Ok(Outcome::NoGo);
        }
    };
    let start_env = setup.environment(&start_wind.profile)?;
    let end_env = end_wind.as_ref().map(|w| setup.environment(&w.profile)).transpose()?;
    let steady = SteadyWind { environment: &start_env };
    let change = end_env.as_ref().map(|after| ProfileChange {
        before: &start_env,
        after,
        start_s: args.change_at_s,
        ramp_s: args.change_over_s,
    });
    let base: &dyn WindField = change.as_ref().map_or(&steady as &dyn WindField, |c| c);
    let gust = args.gust.as_deref().map(|spec| parse_gust(spec, base)).transpose()?;
    let gusty = gust.map(|gust| Gusty { base, gust });
    let wind: &dyn WindField = gusty.as_ref().map_or(base, |g| g);
    let quasi_static = references(&setup, (&start_wind, &start), end_wind.as_ref(), gust.as_ref().map(|g| (g, wind)))?;

    let settings = RunSettings {
        segments: args.segments,
        integration: IntegrationSettings { time_step_s: args.time_step_s, ..IntegrationSettings::default() },
        winch: Winch { max_rate_m_s: args.winch_rate_m_s, max_acceleration_m_s2: args.winch_acceleration_m_s2 },
        payout_m: args.payout_m,
        duration_s: args.duration_s,
        every_s: Outputs::interval_s(args),
    };
    let mut outputs = Outputs::open(args, &setup, &start_wind.label)?;
    let progress = bar(args.duration_s.ceil() as u64, "simulating (s)", global.quiet);
    let result = run_from_static(&system, &start, wind, &settings, |f| {
        progress.set_position(f.snapshot.time_s as u64);
        outputs.observe(f, wind);
    })?;
    progress.finish_and_clear();
    outputs.finish()?;
    let report = report(args, &loaded, (&start_wind, end_wind.as_ref()), &result, quasi_static);
    match global.format {
        Format::Json => print_json(&report)?,
        Format::Table => print_table(&report),
    }
    Ok(Outcome::Done)
}

fn report(
    args: &SimulateArgs,
    loaded: &Loaded,
    winds: (&NamedWind, Option<&NamedWind>),
    result: &RunResult,
    quasi_static: Vec<QuasiStaticJson>,
) -> SimulateJson {
    let (e, x) = (&result.end, &result.extremes);
    let quasi_peak = quasi_static.iter().map(|q| q.max_tension_kgf).fold(0.0, f64::max);
    SimulateJson {
        scenario: loaded.scenario.name.clone(),
        wind: winds.0.label.clone(),
        to_wind: winds.1.map(|w| w.label.clone()),
        envelope_level: winds.0.level.clone(),
        to_envelope_level: winds.1.and_then(|w| w.level.clone()),
        gust: args.gust.clone(),
        duration_s: args.duration_s,
        segments: args.segments,
        time_step_s: result.time_step_s,
        steps: result.steps,
        end: StateJson {
            time_s: e.time_s,
            max_tension_kgf: e.max_tension_n / G,
            theta_ground_deg: e.ground_angle_deg(),
            top_altitude_m: e.top_position_m.z,
            top_offset_m: [e.top_position_m.x, e.top_position_m.y],
            middle_altitude_m: e.middle_position_m.map(|m| m.z),
            tether_length_m: e.tether_length_m,
            stretched_tether_length_m: e.stretched_length_m,
            max_node_speed_m_s: e.max_node_speed_m_s,
            settled: result.settled(),
        },
        peaks: PeaksJson {
            max_tension_kgf: x.tension.tension_n / G,
            max_tension_time_s: x.tension.time_s,
            max_tension_arc_length_m: x.tension.arc_length_m,
            min_theta_ground_deg: x.min_theta_ground_deg,
            top_altitude_range_m: x.top_altitude_range_m,
            max_top_offset_m: x.max_top_offset_m,
            max_winch_rate_m_s: x.max_winch_rate_m_s,
        },
        dynamic_over_quasi_static: x.tension.tension_n / G / quasi_peak,
        quasi_static,
    }
}

fn print_table(r: &SimulateJson) {
    let mut wind = r.wind.clone();
    if let Some(to) = &r.to_wind {
        wind.push_str(&format!(" → {to}"));
    }
    if let Some(g) = &r.gust {
        wind.push_str(&format!(", gust {g}"));
    }
    println!(
        "{} — dynamics over {} s ({}), {} segments, Δt {:.4} s, {} steps",
        r.scenario,
        num(r.duration_s, 0),
        wind,
        r.segments,
        r.time_step_s,
        num(r.steps as f64, 0)
    );
    println!();
    let e = &r.end;
    println!("at the end ({}):", if e.settled { "settled" } else { "still moving" });
    let mut pairs = vec![
        ("max tension", format!("{} kgf", num(e.max_tension_kgf, 1))),
        ("θ(h_gnd)", format!("{:.2}°", e.theta_ground_deg)),
        (
            "top balloon",
            format!(
                "{} m, offset E, N {}, {} m",
                num(e.top_altitude_m, 1),
                num(e.top_offset_m[0], 0),
                num(e.top_offset_m[1], 0)
            ),
        ),
        (
            "tether length",
            format!("{} m unstretched, {} m stretched", num(e.tether_length_m, 1), num(e.stretched_tether_length_m, 1)),
        ),
        ("fastest node", format!("{:.3} m/s", e.max_node_speed_m_s)),
    ];
    if let Some(m) = e.middle_altitude_m {
        pairs.insert(3, ("middle balloon altitude", format!("{} m", num(m, 1))));
    }
    println!("{}", key_values(&pairs));
    println!();
    let p = &r.peaks;
    println!("peaks over the run:");
    println!(
        "{}",
        key_values(&[
            (
                "max tension",
                format!(
                    "{} kgf at t = {:.1} s, {} m below the top",
                    num(p.max_tension_kgf, 1),
                    p.max_tension_time_s,
                    num(p.max_tension_arc_length_m, 0)
                )
            ),
            ("min θ(h_gnd)", format!("{:.2}°", p.min_theta_ground_deg)),
            (
                "top altitude",
                format!("{} … {} m", num(p.top_altitude_range_m[0], 1), num(p.top_altitude_range_m[1], 1))
            ),
            ("largest top offset", format!("{} m", num(p.max_top_offset_m, 0))),
            ("fastest winch", format!("{:.2} m/s", p.max_winch_rate_m_s)),
        ])
    );
    println!();
    println!("quasi-static (elastic, top at the target):");
    for q in &r.quasi_static {
        println!(
            "  {}: max tension {} kgf, θ(h_gnd) {:.2}°, tether {} m",
            q.wind,
            num(q.max_tension_kgf, 1),
            q.theta_ground_deg,
            num(q.tether_length_m, 0)
        );
    }
    println!("dynamic peak / quasi-static peak: {:.4}", r.dynamic_over_quasi_static);
}
