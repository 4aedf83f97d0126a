//! `replay --members all`: every ensemble member replayed, the per-instant spread reported
//! (table, `--format json`, `--csv`, and an MCAP log for Foxglove); the work is
//! [`stratotether::mission::ensemble`], the log [`stratotether::log::ensemble`].

use super::args::{FlightArgs, Format, GlobalArgs, LaunchArgs, ReplayArgs};
use super::common::{load_flight_series, write_atomically, FlightSeries};
use super::output::{num, outln, print_json, Table};
use super::outputs::{stop_gracefully, AtomicFile};
use super::Outcome;
use anyhow::{anyhow, bail, Context, Result};
use serde::Serialize;
use std::collections::BTreeMap;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use stratotether::io::wind_file::ensemble_members;
use stratotether::launch::ensemble::{launch_fractions, LaunchFraction};
use stratotether::launch::liftoff::LiftoffSettings;
use stratotether::launch::screen::screen_launches;
use stratotether::log::ensemble::EnsembleLog;
use stratotether::mission::ensemble::{replay_ensemble, InstantSpread, Spread};
use stratotether::scenario::load::Scenario;
use stratotether::weather::series::WindSeries;
use stratotether::weather::time::utc_text;

#[derive(Serialize)]
struct MemberJson {
    member: i64,
    delivered: usize,
    held: usize,
}

#[derive(Serialize)]
struct EnsembleJson {
    members: Vec<i64>,
    per_member: Vec<MemberJson>,
    interrupted: bool,
    spread: Vec<InstantSpread>,
}

#[derive(Serialize)]
struct ReportJson {
    scenario: String,
    wind: String,
    notices: Vec<String>,
    ensemble: EnsembleJson,
    csv: Option<String>,
    mcap: String,
    mcap_messages: u64,
}

/// Each member's wind series.
type MemberSeries = Vec<(i64, WindSeries)>;

/// The wind file's members, each loaded as `--member N` would be: the first member's flight
/// series (scenario, mission, notices) and every member's series.
fn load_members(flight: &FlightArgs) -> Result<(PathBuf, FlightSeries, MemberSeries)> {
    let scenario = Scenario::load(&flight.scenario)?;
    let wind_path = flight.wind.clone().or(scenario.series_path.clone()).ok_or_else(|| {
        anyhow!("{}: [wind] names no series; add `series = \"FILE\"` or pass --wind FILE", flight.scenario.display())
    })?;
    let members =
        ensemble_members(&wind_path, scenario.era5_site().as_ref(), &flight.read.options(scenario.wind_reading))
            .with_context(|| format!("--members all: {}", wind_path.display()))?;
    if members.is_empty() {
        bail!("--members all: {} holds no ensemble members (no `number` dimension)", wind_path.display());
    }
    let mut per_member = Vec::new();
    let mut first = None;
    for &m in &members {
        let mut flight = flight.clone();
        flight.read.member = Some(m);
        let loaded = load_flight_series(&flight).with_context(|| format!("ensemble member {m}"))?;
        per_member.push((m, loaded.wind.clone()));
        first.get_or_insert(loaded);
    }
    Ok((wind_path, first.expect("at least one member"), per_member))
}

/// The ensemble log's provenance: the replay log's metadata and the members.
fn mcap_metadata(loaded: &FlightSeries, members: &[i64]) -> BTreeMap<String, String> {
    let mut metadata = loaded.provenance().metadata();
    metadata.insert("members".into(), members.iter().map(i64::to_string).collect::<Vec<_>>().join(","));
    metadata
}

/// `replay --members all`, its outputs (the MCAP log `output`, `--csv`) already checked by `replay`.
pub fn replay_members(args: &ReplayArgs, output: &Path, global: &GlobalArgs) -> Result<Outcome> {
    let stop = stop_gracefully();
    let (wind_path, loaded, per_member) = load_members(&args.flight)?;
    let settings = super::replay::replay_settings(args, &loaded.scenario);
    let ensemble = replay_ensemble(&loaded.mission, &per_member, &settings, stop)?;
    if let Some(path) = &args.csv {
        write_atomically(path, |w| write_csv(w, &ensemble.spread))?;
    }
    let (mcap_file, file) = AtomicFile::create(output)?;
    let metadata = mcap_metadata(&loaded, &ensemble.members);
    let cannot = || format!("{}: cannot write the MCAP file", output.display());
    let mut log = EnsembleLog::new(BufWriter::new(file), metadata).with_context(cannot)?;
    for (k, spread) in ensemble.spread.iter().enumerate() {
        let members = ensemble.members.iter().zip(&ensemble.values).map(|(m, v)| (*m, v[k]));
        log.write_instant(spread, members).with_context(cannot)?;
    }
    let mcap_messages = log.messages();
    mcap_file.commit_buffered(log.finish().with_context(cannot)?)?;
    let held_any = ensemble.spread.iter().any(|s| s.held > 0);
    let report = ReportJson {
        scenario: loaded.scenario.name.clone(),
        wind: wind_path.display().to_string(),
        notices: loaded.notices.clone(),
        ensemble: EnsembleJson {
            members: ensemble.members.clone(),
            per_member: ensemble
                .members
                .iter()
                .zip(&ensemble.summaries)
                .map(|(&member, s)| MemberJson { member, delivered: s.delivered, held: s.delivered - s.failed.len() })
                .collect(),
            interrupted: ensemble.interrupted,
            spread: ensemble.spread,
        },
        csv: args.csv.as_ref().map(|p| p.display().to_string()),
        mcap: output.display().to_string(),
        mcap_messages,
    };
    match global.format {
        Format::Json => print_json(&report)?,
        Format::Table => print_table(&report)?,
    }
    Ok(if report.ensemble.interrupted {
        Outcome::Interrupted
    } else if !held_any {
        Outcome::NoGo
    } else {
        Outcome::Done
    })
}

fn cell(s: Option<Spread>, decimals: usize) -> String {
    s.map_or("—".into(), |s| {
        format!("{} / {} / {}", num(s.min, decimals), num(s.median, decimals), num(s.max, decimals))
    })
}

fn print_table(r: &ReportJson) -> Result<()> {
    let e = &r.ensemble;
    outln!(
        "{} replayed over {} members ({}) of {}",
        r.scenario,
        e.members.len(),
        e.members.iter().map(i64::to_string).collect::<Vec<_>>().join(", "),
        r.wind
    );
    for n in &r.notices {
        outln!("note: {n}");
    }
    if e.interrupted {
        outln!("INTERRUPTED: the spread covers the instants every member reached");
    }
    outln!("per instant: min / median / max over the members that held");
    outln!();
    let mut t = Table::new(&["time", "held", "max tension, kgf", "K_SF", "θ(h_gnd), °", "middle altitude, m"]);
    for s in &e.spread {
        t.row(vec![
            utc_text(s.time),
            format!("{} of {}", s.held, s.members),
            cell(s.max_tension_kgf, 1),
            cell(s.ksf, 3),
            cell(s.theta_ground_deg, 2),
            cell(s.middle_altitude_m, 0),
        ]);
    }
    outln!("{}", t.render());
    outln!();
    for m in &e.per_member {
        outln!("member {}: held {} of {} instants", m.member, m.held, m.delivered);
    }
    outln!("MCAP for Foxglove: {} ({} messages; layout tools/foxglove-ensemble-layout.json)", r.mcap, r.mcap_messages);
    outln!("CSV: {}", r.csv.clone().unwrap_or_else(|| "— (--csv FILE)".into()));
    Ok(())
}

fn write_csv(w: &mut impl Write, spread: &[InstantSpread]) -> Result<()> {
    let names = ["max_tension_kgf", "ksf", "theta_ground_deg", "middle_altitude_m"];
    let mut header = vec!["time_utc".to_string(), "members".into(), "held".into()];
    for n in names {
        header.extend(["min", "median", "max"].map(|k| format!("{n}_{k}")));
    }
    writeln!(w, "{}", header.join(","))?;
    for s in spread {
        let mut row = vec![utc_text(s.time), s.members.to_string(), s.held.to_string()];
        for q in [s.max_tension_kgf, s.ksf, s.theta_ground_deg, s.middle_altitude_m] {
            match q {
                Some(q) => row.extend([q.min, q.median, q.max].map(|v| format!("{v}"))),
                None => row.extend(["", "", ""].map(String::from)),
            }
        }
        writeln!(w, "{}", row.join(","))?;
    }
    Ok(())
}

#[derive(Serialize)]
struct LaunchReportJson {
    scenario: String,
    wind: String,
    notices: Vec<String>,
    members: Vec<i64>,
    design_ksf: f64,
    allowable_tension_kgf: f64,
    profiles: Vec<LaunchFraction>,
}

/// `launch --members all`: every member screened; per profile the fraction classed safe.
pub fn launch_members(args: &LaunchArgs, global: &GlobalArgs) -> Result<Outcome> {
    let (wind_path, f, per_member) = load_members(&args.flight)?;
    let (design_ksf, thresholds) = super::launch::thresholds(args, &f)?;
    let allowable_n = thresholds.allowable_tension_n;
    let settings = LiftoffSettings { step_m: args.step_m, solver: f.scenario.solver, keep_solutions: false };
    let screened = per_member
        .iter()
        .map(|(m, series)| {
            let launches = screen_launches(&f.mission, series, f.scenario.density, &settings, &thresholds, &|| {})
                .with_context(|| format!("ensemble member {m}"))?;
            Ok((*m, launches))
        })
        .collect::<Result<Vec<_>>>()?;
    let profiles = launch_fractions(&screened)?;
    let report = LaunchReportJson {
        scenario: f.scenario.name.clone(),
        wind: wind_path.display().to_string(),
        notices: f.notices.clone(),
        members: screened.iter().map(|(m, _)| *m).collect(),
        design_ksf,
        allowable_tension_kgf: allowable_n / stratotether::physics::atmosphere::STANDARD_GRAVITY_M_S2,
        profiles,
    };
    match global.format {
        Format::Json => print_json(&report)?,
        Format::Table => {
            outln!(
                "{} launch screen over {} members ({}) of {}",
                report.scenario,
                report.members.len(),
                report.members.iter().map(i64::to_string).collect::<Vec<_>>().join(", "),
                report.wind
            );
            for n in &report.notices {
                outln!("note: {n}");
            }
            outln!("allowable tension {} kgf (K_SF_design {})", num(report.allowable_tension_kgf, 1), design_ksf);
            outln!();
            let mut t = Table::new(&["time", "safe", "marginal", "dangerous", "safe fraction"]);
            for p in &report.profiles {
                t.row(vec![
                    utc_text(p.time),
                    p.safe.to_string(),
                    p.marginal.to_string(),
                    p.dangerous.to_string(),
                    format!("{} of {} ({}%)", p.safe, p.members, num(100.0 * p.safe_fraction, 0)),
                ]);
            }
            outln!("{}", t.render());
        }
    }
    Ok(Outcome::Done)
}
