//! `stratotether replay`: a wind time series against a fixed system, logged to MCAP and CSV.

use super::args::{Format, GlobalArgs, ReplayArgs};
use super::common::{load_flight_series, FlightSeries};
use super::output::{key_values, num, print_json, Table};
use super::progress::{bar, ProgressObserver};
use super::Outcome;
use anyhow::{Context, Result};
use serde::Serialize;
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;
use std::sync::Arc;
use stratotether::io::mcap_log::{McapInfo, McapLog};
use stratotether::io::mission_state::MissionState;
use stratotether::io::replay_csv::ReplayCsv;
use stratotether::mission::replay::{
    replay, InstantRecord, ObserverError, Range, ReplayObserver, ReplaySettings, ReplaySummary,
};
use stratotether::physics::wind::WindProfile;

/// Keeps every state for `--format json`.
struct Collect(Vec<MissionState>);

impl ReplayObserver for Collect {
    fn record(&mut self, record: &InstantRecord, _wind: &WindProfile) -> Result<(), ObserverError> {
        self.0.push(MissionState::new(record));
        Ok(())
    }
}

#[derive(Serialize)]
struct FailedJson {
    time: String,
    reason: &'static str,
    message: String,
    altitude_m: f64,
}

#[derive(Serialize)]
struct OverRatingJson {
    time: String,
    balloon: &'static str,
    superpressure_pa: f64,
}

#[derive(Serialize)]
struct SummaryJson {
    scenario: String,
    wind: String,
    wind_sha256: String,
    notices: Vec<String>,
    instants: usize,
    delivered: usize,
    interrupted: bool,
    failed: usize,
    failed_instants: Vec<FailedJson>,
    max_tension_kgf: Option<Range>,
    ksf: Option<Range>,
    theta_ground_deg: Option<Range>,
    tether_length_m: Option<Range>,
    middle_altitude_m: Option<Range>,
    max_payout_rate_m_per_h: Option<f64>,
    top_helium_lost_kg: f64,
    middle_helium_lost_kg: f64,
    top_net_lift_first_kgf: f64,
    top_net_lift_last_kgf: f64,
    top_gas: &'static str,
    middle_gas: Option<&'static str>,
    top_helium_vented_kg: f64,
    middle_helium_vented_kg: f64,
    top_superpressure_pa: Option<Range>,
    middle_superpressure_pa: Option<Range>,
    over_rating_instants: Vec<OverRatingJson>,
    solves: usize,
    mcap: String,
    mcap_messages: u64,
    csv: Option<String>,
}

#[derive(Serialize)]
struct ReplayJson {
    summary: SummaryJson,
    instants: Vec<MissionState>,
}

fn default_output(scenario: &Path) -> PathBuf {
    let stem = scenario.file_stem().map_or("replay".into(), |s| s.to_string_lossy().into_owned());
    PathBuf::from(format!("{stem}.mcap"))
}

pub fn run(args: &ReplayArgs, global: &GlobalArgs) -> Result<Outcome> {
    // First of all, so that Ctrl-C at any later point finishes the files instead of killing.
    let stop = Arc::new(AtomicBool::new(false));
    let handler_flag = Arc::clone(&stop);
    let _ = ctrlc::set_handler(move || handler_flag.store(true, std::sync::atomic::Ordering::SeqCst));
    let loaded = load_flight_series(&args.flight)?;
    let FlightSeries { scenario, mission, design_safety_factor, wind_path, wind_sha256, series, notices } = loaded;
    let settings = ReplaySettings {
        leakage: !args.no_leak,
        density: scenario.density,
        solver: scenario.solver,
        ..ReplaySettings::default()
    };
    let output = args.output.clone().unwrap_or_else(|| default_output(&args.flight.scenario));
    let info = McapInfo {
        scenario_name: scenario.name.clone(),
        scenario_path: args.flight.scenario.display().to_string(),
        scenario_toml: std::fs::read_to_string(&args.flight.scenario).unwrap_or_default(),
        wind_path: wind_path.display().to_string(),
        wind_sha256: wind_sha256.clone(),
        notices: notices.clone(),
        system: mission.system,
        ground_altitude_m: mission.ground_altitude_m,
        design_safety_factor,
        theta_warning_deg: args.theta_warning_deg,
    };
    let file = File::create(&output).with_context(|| format!("{}: cannot create", output.display()))?;
    let mut mcap = McapLog::new(BufWriter::new(file), info).with_context(|| format!("{}", output.display()))?;
    let mut csv = match &args.csv {
        Some(path) => Some(ReplayCsv::new(BufWriter::new(
            File::create(path).with_context(|| format!("{}: cannot create", path.display()))?,
        ))),
        None => None,
    };
    let mut collect = Collect(Vec::new());
    let mut progress = ProgressObserver(bar(series.len() as u64, "replay", global.quiet));

    let result = {
        let mut observers: Vec<&mut dyn ReplayObserver> = vec![&mut mcap, &mut progress];
        if let Some(csv) = csv.as_mut() {
            observers.push(csv);
        }
        if global.format == Format::Json {
            observers.push(&mut collect);
        }
        replay(&mission, &series, &settings, &mut observers, &stop)
    };
    progress.0.finish_and_clear();
    // Whatever happened, finish the files: every delivered instant stays readable.
    let messages = mcap.messages();
    mcap.finish().with_context(|| format!("{}: cannot finish the MCAP file", output.display()))?;
    if let Some(csv) = csv.as_mut() {
        csv.flush().context("cannot flush the CSV file")?;
    }
    let summary = result?;

    let report = SummaryJson {
        scenario: scenario.name.clone(),
        wind: wind_path.display().to_string(),
        wind_sha256,
        notices,
        instants: summary.instants,
        delivered: summary.delivered,
        interrupted: summary.interrupted,
        failed: summary.failed.len(),
        failed_instants: summary
            .failed
            .iter()
            .map(|(t, f)| FailedJson {
                time: t.to_rfc3339(),
                reason: f.reason.code(),
                message: f.to_string(),
                altitude_m: f.altitude_m,
            })
            .collect(),
        max_tension_kgf: summary.max_tension_kgf.get(),
        ksf: summary.ksf.get(),
        theta_ground_deg: summary.theta_ground_deg.get(),
        tether_length_m: summary.tether_length_m.get(),
        middle_altitude_m: summary.middle_altitude_m.get(),
        max_payout_rate_m_per_h: summary.max_payout_rate_m_per_h,
        top_helium_lost_kg: summary.helium_lost_kg.0,
        middle_helium_lost_kg: summary.helium_lost_kg.1,
        top_net_lift_first_kgf: summary.top_net_lift_n.0 / 9.80665,
        top_net_lift_last_kgf: summary.top_net_lift_n.1 / 9.80665,
        top_gas: mission.system.top.gas.name(),
        middle_gas: mission.system.middle.map(|m| m.balloon.gas.name()),
        top_helium_vented_kg: summary.helium_vented_kg.0,
        middle_helium_vented_kg: summary.helium_vented_kg.1,
        top_superpressure_pa: summary.top_superpressure_pa.get(),
        middle_superpressure_pa: summary.middle_superpressure_pa.get(),
        over_rating_instants: summary
            .over_rating
            .iter()
            .map(|(t, balloon, dp)| OverRatingJson { time: t.to_rfc3339(), balloon, superpressure_pa: *dp })
            .collect(),
        solves: summary.solves,
        mcap: output.display().to_string(),
        mcap_messages: messages,
        csv: args.csv.as_ref().map(|p| p.display().to_string()),
    };
    match global.format {
        Format::Json => print_json(&ReplayJson { summary: report, instants: collect.0 })?,
        Format::Table => print_summary(&report, &series_span(&summary, &series)),
    }
    Ok(if summary.interrupted { Outcome::Interrupted } else { Outcome::Done })
}

fn series_span(summary: &ReplaySummary, series: &stratotether::weather::series::WindSeries) -> String {
    format!(
        "{} profiles, {} … {}",
        summary.instants,
        series.start().format("%Y-%m-%d %H:%MZ"),
        series.end().format("%Y-%m-%d %H:%MZ")
    )
}

fn print_summary(r: &SummaryJson, span: &str) {
    println!("{} replayed over {}: {span}", r.scenario, r.wind);
    for n in &r.notices {
        println!("note: {n}");
    }
    if r.interrupted {
        println!("INTERRUPTED after {} of {} instants; the files hold every finished instant", r.delivered, r.instants);
    }
    println!();
    let mut t = Table::new(&["quantity", "min", "max"]);
    let mut row = |name: &str, range: Option<Range>, decimals: usize| {
        let (lo, hi) = range.map_or(("—".into(), "—".into()), |r| (num(r.min, decimals), num(r.max, decimals)));
        t.row(vec![name.to_string(), lo, hi]);
    };
    row("max tension, kgf", r.max_tension_kgf, 1);
    row("K_SF", r.ksf, 3);
    row("θ(h_gnd), °", r.theta_ground_deg, 2);
    row("tether length, m", r.tether_length_m, 0);
    row("middle balloon altitude, m", r.middle_altitude_m, 0);
    row("top overpressure, Pa", r.top_superpressure_pa, 1);
    row("middle overpressure, Pa", r.middle_superpressure_pa, 1);
    println!("{}", t.render());
    println!();
    let failed = if r.failed == 0 {
        "none".to_string()
    } else {
        let first: Vec<String> =
            r.failed_instants.iter().take(5).map(|f| format!("{} ({})", f.time, f.message)).collect();
        format!("{}: {}{}", r.failed, first.join("; "), if r.failed > 5 { "; …" } else { "" })
    };
    println!(
        "{}",
        key_values(&[
            ("instants solved", format!("{} of {}", r.delivered, r.instants)),
            ("failed instants", failed),
            ("fastest winch", r.max_payout_rate_m_per_h.map_or("—".into(), |v| format!("{} m/h", num(v, 0)))),
            (
                "helium lost",
                format!("top {} kg, middle {} kg", num(r.top_helium_lost_kg, 2), num(r.middle_helium_lost_kg, 2))
            ),
            ("gas model", format!("top {}, middle {}", r.top_gas, r.middle_gas.unwrap_or("—"))),
            (
                "helium vented",
                format!("top {} kg, middle {} kg", num(r.top_helium_vented_kg, 3), num(r.middle_helium_vented_kg, 3))
            ),
            (
                "over the overpressure rating",
                if r.over_rating_instants.is_empty() {
                    "none".to_string()
                } else {
                    format!(
                        "{} instants (burst risk), first {} ({} balloon)",
                        r.over_rating_instants.len(),
                        r.over_rating_instants[0].time,
                        r.over_rating_instants[0].balloon
                    )
                }
            ),
            ("equilibrium solves", format!("{} for {} instants", r.solves, r.delivered)),
            (
                "top net lift at target",
                format!(
                    "{} → {} kgf ({} kgf)",
                    num(r.top_net_lift_first_kgf, 1),
                    num(r.top_net_lift_last_kgf, 1),
                    num(r.top_net_lift_last_kgf - r.top_net_lift_first_kgf, 1)
                )
            ),
            ("MCAP for Foxglove", format!("{} ({} messages)", r.mcap, r.mcap_messages)),
            ("CSV", r.csv.clone().unwrap_or_else(|| "— (--csv FILE)".into())),
        ])
    );
}
