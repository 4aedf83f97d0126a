//! `stratotether simulate`: the tether dynamics of a scenario's system in time
//! ([`stratotether::plan::simulate`]): the flags as overrides, the sinks (progress, `--csv`,
//! `--mcap`) through the safe outputs, the table or JSON.

use super::args::{Format, GlobalArgs, SimulateArgs};
use super::common::{parse_utc, scenario_plan};
use super::output::{key_values, num, outln, print_json};
use super::outputs::AtomicFile;
use super::progress::{bar, ProgressObserver};
use super::Outcome;
use anyhow::{Context, Result};
use std::fs::File;
use std::io::BufWriter;
use stratotether::log::motion::MotionLog;
use stratotether::log::simulate_csv::SimulateCsv;
use stratotether::observe::{Observer, ObserverError, Observers, RunKind};
use stratotether::plan::simulate::{MotionWind, SimulateOverrides, SimulatePlan, SimulateReport};
use stratotether::scenario::load::Scenario;

/// The run's overrides from the flags.
fn overrides(args: &SimulateArgs) -> Result<SimulateOverrides> {
    let wind = match &args.wind {
        None => MotionWind::Envelope { start: args.envelope.clone(), end: args.to_envelope.clone() },
        Some(file) => MotionWind::Series {
            file: file.clone(),
            at: parse_utc(args.at.as_deref().unwrap_or_default()).context("--at")?,
            to_at: args.to_at.as_deref().map(parse_utc).transpose().context("--to-at")?,
            read: args.read.overrides(),
        },
    };
    Ok(SimulateOverrides {
        envelope_file: args.scenario.wind_envelope.clone(),
        wind,
        change_at_s: args.change_at_s,
        change_over_s: args.change_over_s,
        gust: args.gust.clone(),
        duration_s: args.duration_s,
        segments: args.segments,
        time_step_s: args.time_step_s,
        payout_m: args.payout_m,
        winch_rate_m_s: args.winch_rate_m_s,
        winch_acceleration_m_s2: args.winch_acceleration_m_s2,
        every_s: args.every_s,
        mcap_rate_hz: args.mcap_rate_hz,
        mcap: args.mcap.is_some(),
    })
}

/// A sink whose errors name its flag (`--csv: cannot write: …`).
struct Named<O> {
    flag: String,
    sink: O,
}

impl<O> Named<O> {
    fn error(&self, error: ObserverError) -> ObserverError {
        format!("{}: cannot write: {error}", self.flag).into()
    }
}

impl<K: RunKind, O: Observer<K>> Observer<K> for Named<O> {
    fn start(&mut self, start: &K::Start<'_>) -> Result<(), ObserverError> {
        self.sink.start(start).map_err(|e| self.error(e))
    }

    fn wants_detail(&self) -> bool {
        self.sink.wants_detail()
    }

    fn record(&mut self, record: &K::Record<'_>) -> Result<(), ObserverError> {
        self.sink.record(record).map_err(|e| self.error(e))
    }

    fn finish(&mut self, summary: Option<&K::Summary<'_>>) -> Result<(), ObserverError> {
        self.sink.finish(summary).map_err(|e| self.error(e))
    }
}

pub fn run(args: &SimulateArgs, global: &GlobalArgs) -> Result<Outcome> {
    let mut outputs = scenario_plan(&args.scenario)?;
    if let Some(p) = &args.wind {
        outputs.input("--wind", p);
    }
    if let Some(p) = &args.csv {
        outputs.output("--csv", p);
    }
    if let Some(p) = &args.mcap {
        outputs.seekable_output("--mcap", p);
    }
    outputs.check()?;
    let plan = SimulatePlan::new(&Scenario::load(&args.scenario.scenario)?, overrides(args)?)?;
    let mut csv = match &args.csv {
        Some(path) => {
            let (atomic, file) = AtomicFile::create(path)?;
            let sink = SimulateCsv::new(BufWriter::new(file), args.every_s, plan.observe_every_s());
            Some((atomic, Named { flag: format!("--csv {}", path.display()), sink }))
        }
        None => None,
    };
    let mut mcap = match &args.mcap {
        Some(path) => {
            let (atomic, file) = AtomicFile::create(path)?;
            let mut info = plan.motion_info();
            info.metadata.insert("command".into(), std::env::args().collect::<Vec<_>>().join(" "));
            let flag = format!("--mcap {}", path.display());
            let sink = MotionLog::new(BufWriter::new(file), info).with_context(|| flag.clone())?;
            Some((atomic, Named { flag, sink }))
        }
        None => None,
    };
    let mut progress = ProgressObserver(bar(plan.duration_s().ceil() as u64, "simulating (s)", global.quiet));
    let done = {
        let mut observers = Observers::new();
        observers.push(&mut progress);
        if let Some((_, sink)) = csv.as_mut() {
            observers.push(sink);
        }
        if let Some((_, sink)) = mcap.as_mut() {
            observers.push(sink);
        }
        plan.run(&mut observers)?
    };
    let Some(report) = done.report() else {
        let failure = done.start_failure().map(ToString::to_string).unwrap_or_default();
        let (name, wind) = (done.scenario_name(), &done.start_wind().label);
        outln!("{name}: the system cannot hold at the start wind ({wind}): {failure}");
        return Ok(Outcome::NoGo);
    };
    commit(csv, mcap)?;
    match global.format {
        Format::Json => print_json(&report)?,
        Format::Table => print_table(&report)?,
    }
    Ok(Outcome::Done)
}

type CsvSink = Named<SimulateCsv<BufWriter<File>>>;
type McapSink = Named<MotionLog<BufWriter<File>>>;

/// Renames the finished files into place.
fn commit(csv: Option<(AtomicFile, CsvSink)>, mcap: Option<(AtomicFile, McapSink)>) -> Result<()> {
    if let Some((atomic, named)) = csv {
        atomic.commit_buffered(named.sink.into_inner())?;
    }
    if let Some((atomic, named)) = mcap {
        atomic.commit_buffered(named.sink.finish().context(named.flag)?)?;
    }
    Ok(())
}

fn print_table(r: &SimulateReport) -> Result<()> {
    let mut wind = r.wind.clone();
    if let Some(to) = &r.to_wind {
        wind.push_str(&format!(" → {to}"));
    }
    if let Some(g) = &r.gust {
        wind.push_str(&format!(", gust {g}"));
    }
    outln!(
        "{} — dynamics over {} s ({}), {} segments, Δt {:.4} s, {} steps",
        r.scenario,
        num(r.duration_s, 0),
        wind,
        r.segments,
        r.time_step_s,
        num(r.steps as f64, 0)
    );
    outln!();
    print_end(r)?;
    outln!();
    print_peaks(r)?;
    outln!();
    outln!("quasi-static (elastic, top at the target):");
    for q in &r.quasi_static {
        outln!(
            "  {}: max tension {} kgf, θ(h_gnd) {:.2}°, tether {} m",
            q.wind,
            num(q.max_tension_kgf, 1),
            q.theta_ground_deg,
            num(q.tether_length_m, 0)
        );
    }
    outln!("dynamic peak / quasi-static peak: {:.4}", r.dynamic_over_quasi_static);
    Ok(())
}

fn print_end(r: &SimulateReport) -> Result<()> {
    let e = &r.end;
    outln!("at the end ({}):", if e.settled { "settled" } else { "still moving" });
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
    outln!("{}", key_values(&pairs));
    Ok(())
}

fn print_peaks(r: &SimulateReport) -> Result<()> {
    let p = &r.peaks;
    outln!("peaks over the run:");
    outln!(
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
    Ok(())
}
