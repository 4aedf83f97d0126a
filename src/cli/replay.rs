//! `stratotether replay`: a wind time series against a fixed system, logged to MCAP and CSV.

use super::args::{Format, GlobalArgs, ReplayArgs};
use super::common::{flight_plan, survey_flight_wind, FlightWind};
use super::output::outln;
use super::output::{key_values, num, print_json, Table};
use super::outputs::{stop_gracefully, AtomicFile, STOP};
use super::progress::{bar, ProgressObserver};
use super::Outcome;
use anyhow::{bail, Context, Result};
use serde::Serialize;
use std::io::BufWriter;
use std::path::{Path, PathBuf};
use stratotether::log::replay::{McapInfo, McapLog};
use stratotether::log::replay_csv::ReplayCsv;
use stratotether::log::state::MissionState;
use stratotether::mission::flight::Mission;
use stratotether::mission::replay::{
    replay_stream, InstantRecord, ObserverError, Range, ReplayObserver, ReplaySettings, ReplaySummary,
};
use stratotether::physics::wind::WindProfile;
use stratotether::scenario::load::Scenario;
use stratotether::weather::series::SeriesSurvey;
use stratotether::weather::time::{utc_rfc3339, utc_text};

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
    held: usize,
    interrupted: bool,
    failed: usize,
    failed_instants: Vec<FailedJson>,
    max_tension_kgf: Option<Range>,
    ksf: Option<Range>,
    theta_ground_deg: Option<Range>,
    tether_length_m: Option<Range>,
    stretched_tether_length_m: Option<Range>,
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

/// The MCAP file when `-o` is not given: the scenario's name with `suffix` (`.mcap`, or
/// `-ensemble.mcap` for `--members all`), in the current folder.
fn default_output(scenario: &Path, suffix: &str) -> PathBuf {
    let stem = scenario.file_stem().map_or("replay".into(), |s| s.to_string_lossy().into_owned());
    PathBuf::from(format!("{stem}{suffix}"))
}

/// The replay's settings: leakage unless `--no-leak`, the scenario's density source and solver.
pub(super) fn replay_settings(args: &ReplayArgs, scenario: &Scenario) -> ReplaySettings {
    let (density, solver) = (scenario.density, scenario.solver);
    ReplaySettings { leakage: !args.no_leak, density, solver, ..ReplaySettings::default() }
}

pub fn run(args: &ReplayArgs, global: &GlobalArgs) -> Result<Outcome> {
    // Every output checked before any work and before any file is touched.
    let suffix = if args.members.is_some() { "-ensemble.mcap" } else { ".mcap" };
    let output = args.output.clone().unwrap_or_else(|| default_output(&args.flight.scenario, suffix));
    let mut plan = flight_plan(&args.flight)?;
    plan.output("-o", &output);
    if let Some(csv) = &args.csv {
        plan.output("--csv", csv);
    }
    plan.check()?;
    if args.members.is_some() {
        return super::ensemble::replay_members(args, &output, global);
    }
    if let Some(theta) = args.theta_warning_deg.filter(|t| !(t.is_finite() && (0.0..=90.0).contains(t))) {
        bail!("--theta-warning-deg {theta}: must be an angle from 0 to 90°");
    }
    // From here a signal (SIGINT, SIGTERM, SIGHUP) stops after the current batch and the files
    // are still finished.
    let stop = stop_gracefully();
    // A first pass checks the series and keeps only what the checks and the summary need; the
    // replay reads the profiles again as it goes (a CSV file is never held, issue #16).
    let loaded = survey_flight_wind(&args.flight)?;
    let provenance = loaded.provenance();
    let FlightWind { scenario, mission, design_safety_factor, wind_path, wind_sha256, wind, notices } = loaded;
    let survey = wind.survey.clone();
    let mut instants = wind.instants()?;
    let settings = replay_settings(args, &scenario);
    let mut events = scenario.events;
    if let Some(theta) = args.theta_warning_deg {
        events.theta_warning_deg = theta;
    }
    let (system, ground_altitude_m) = (mission.system, mission.ground_altitude_m);
    let info = McapInfo { provenance, system, ground_altitude_m, design_safety_factor, events };
    let (mcap_file, file) = AtomicFile::create(&output)?;
    let mut mcap = McapLog::new(BufWriter::new(file), info)
        .with_context(|| format!("{}", output.display()))?
        .with_profile_every(args.profile_every as usize);
    let (csv_file, mut csv) = open_csv(args.csv.as_deref())?.unzip();
    let mut pause = PauseForTest::from_env();
    let mut collect = Collect(Vec::new());
    let mut progress = ProgressObserver(bar(survey.selected as u64, "replay", global.quiet));

    let result = {
        let mut observers: Vec<&mut dyn ReplayObserver> = vec![&mut mcap, &mut progress];
        if let Some(csv) = csv.as_mut() {
            observers.push(csv);
        }
        if global.format == Format::Json {
            observers.push(&mut collect);
        }
        if let Some(pause) = pause.as_mut() {
            observers.push(pause);
        }
        replay_stream(&mission, &mut *instants, survey.selected, &settings, &mut observers, stop)
    };
    // The sinks finished themselves (the replay's finish hooks: chunks, summary and footer of the
    // MCAP, every CSV row) and the progress bar cleared itself. A replay that failed with an error
    // leaves the previous files as they were (the temporary files are dropped); an interrupted one
    // commits them: every delivered instant stays readable.
    let summary = result?;
    let messages = mcap.messages();
    let writer = mcap.finish().with_context(|| format!("{}: cannot finish the MCAP file", output.display()))?;
    if let (Some(atomic), Some(csv)) = (csv_file, csv) {
        let writer = csv.into_inner().with_context(|| format!("{}: cannot write", atomic_path(&args.csv)))?;
        atomic.commit_buffered(writer)?;
    }
    mcap_file.commit_buffered(writer)?;
    let held = summary.delivered - summary.failed.len();
    let sources = Sources { scenario: &scenario.name, wind_path: &wind_path, wind_sha256, notices };
    let outputs = Outputs { mcap: &output, mcap_messages: messages, csv: args.csv.as_deref() };
    // The table names the first five failed instants; only the JSON lists every one (a decade
    // can fail at tens of thousands, 18 MB of text for a table that shows five).
    let failed_shown = if global.format == Format::Json { usize::MAX } else { FAILED_IN_TABLE };
    let report = summary_json(&summary, &mission, sources, outputs, failed_shown);
    match global.format {
        Format::Json => print_json(&ReplayJson { summary: report, instants: collect.0 })?,
        Format::Table => print_summary(&report, &series_span(&summary, &survey))?,
    }
    Ok(if summary.interrupted {
        Outcome::Interrupted
    } else if held == 0 {
        Outcome::NoGo
    } else {
        Outcome::Done
    })
}

/// Where the replay's numbers came from, for its summary.
struct Sources<'a> {
    scenario: &'a str,
    wind_path: &'a Path,
    wind_sha256: String,
    notices: Vec<String>,
}

/// The files the replay wrote, for its summary.
struct Outputs<'a> {
    mcap: &'a Path,
    mcap_messages: u64,
    csv: Option<&'a Path>,
}

/// Failed instants the summary table names.
const FAILED_IN_TABLE: usize = 5;

/// The summary's JSON form (and what the table prints): the replay's summary in display units,
/// with the first `failed_shown` failed instants.
fn summary_json(
    summary: &ReplaySummary,
    mission: &Mission,
    sources: Sources<'_>,
    outputs: Outputs<'_>,
    failed_shown: usize,
) -> SummaryJson {
    SummaryJson {
        scenario: sources.scenario.to_string(),
        wind: sources.wind_path.display().to_string(),
        wind_sha256: sources.wind_sha256,
        notices: sources.notices,
        instants: summary.instants,
        delivered: summary.delivered,
        held: summary.delivered - summary.failed.len(),
        interrupted: summary.interrupted,
        failed: summary.failed.len(),
        failed_instants: summary
            .failed
            .iter()
            .take(failed_shown)
            .map(|(t, f)| FailedJson {
                time: utc_text(*t),
                reason: f.reason.code(),
                message: f.to_string(),
                altitude_m: f.altitude_m,
            })
            .collect(),
        max_tension_kgf: summary.max_tension_kgf.get(),
        ksf: summary.ksf.get(),
        theta_ground_deg: summary.theta_ground_deg.get(),
        tether_length_m: summary.tether_length_m.get(),
        stretched_tether_length_m: summary.stretched_tether_length_m.get(),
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
            .map(|(t, balloon, dp)| OverRatingJson { time: utc_rfc3339(*t), balloon, superpressure_pa: *dp })
            .collect(),
        solves: summary.solves,
        mcap: outputs.mcap.display().to_string(),
        mcap_messages: outputs.mcap_messages,
        csv: outputs.csv.map(|p| p.display().to_string()),
    }
}

fn series_span(summary: &ReplaySummary, survey: &SeriesSurvey) -> String {
    let (start, end) = survey.span.map_or((String::new(), String::new()), |(a, b)| (utc_text(a), utc_text(b)));
    format!("{} profiles, {start} … {end}", num(summary.instants as f64, 0))
}

fn print_summary(r: &SummaryJson, span: &str) -> Result<()> {
    outln!("{} replayed over {}: {span}", r.scenario, r.wind);
    for n in &r.notices {
        outln!("note: {n}");
    }
    if r.interrupted {
        outln!("INTERRUPTED after {} of {} instants; the files hold every finished instant", r.delivered, r.instants);
    }
    outln!();
    let mut t = Table::new(&["quantity", "min", "max"]);
    let mut row = |name: &str, range: Option<Range>, decimals: usize| {
        let (lo, hi) = range.map_or(("—".into(), "—".into()), |r| (num(r.min, decimals), num(r.max, decimals)));
        t.row(vec![name.to_string(), lo, hi]);
    };
    row("max tension, kgf", r.max_tension_kgf, 1);
    row("K_SF", r.ksf, 3);
    row("θ(h_gnd), °", r.theta_ground_deg, 2);
    row("tether length, m", r.tether_length_m, 0);
    if r.stretched_tether_length_m != r.tether_length_m {
        row("stretched tether length, m", r.stretched_tether_length_m, 0);
    }
    row("middle balloon altitude, m", r.middle_altitude_m, 0);
    row("top overpressure, Pa", r.top_superpressure_pa, 1);
    row("middle overpressure, Pa", r.middle_superpressure_pa, 1);
    outln!("{}", t.render());
    outln!();
    outln!("{}", key_values(&summary_pairs(r)));
    if r.held == 0 && !r.interrupted {
        outln!();
        outln!("NO-GO: the system held its altitude at none of the {} solved instants", num(r.delivered as f64, 0));
    }
    Ok(())
}

/// The key-value lines under the summary's table.
fn summary_pairs(r: &SummaryJson) -> Vec<(&'static str, String)> {
    let failed = if r.failed == 0 {
        "none".to_string()
    } else {
        let first: Vec<String> =
            r.failed_instants.iter().take(FAILED_IN_TABLE).map(|f| format!("{} ({})", f.time, f.message)).collect();
        format!("{}: {}{}", r.failed, first.join("; "), if r.failed > FAILED_IN_TABLE { "; …" } else { "" })
    };
    vec![
        (
            "instants held",
            if r.delivered == r.instants {
                format!("{} of {}", num(r.held as f64, 0), num(r.instants as f64, 0))
            } else {
                format!(
                    "{} of {} ({} of {} solved)",
                    num(r.held as f64, 0),
                    num(r.delivered as f64, 0),
                    num(r.delivered as f64, 0),
                    num(r.instants as f64, 0)
                )
            },
        ),
        ("failed instants", failed),
        ("fastest winch", r.max_payout_rate_m_per_h.map_or("—".into(), |v| format!("{} m/h", num(v, 0)))),
        (
            "helium lost",
            format!("top {} kg, middle {} kg", num(r.top_helium_lost_kg, 2), num(r.middle_helium_lost_kg, 2)),
        ),
        ("gas model", format!("top {}, middle {}", r.top_gas, r.middle_gas.unwrap_or("—"))),
        (
            "helium vented",
            format!("top {} kg, middle {} kg", num(r.top_helium_vented_kg, 3), num(r.middle_helium_vented_kg, 3)),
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
            },
        ),
        ("equilibrium solves", format!("{} for {} instants", r.solves, r.delivered)),
        (
            "top net lift at target",
            format!(
                "{} → {} kgf ({} kgf)",
                num(r.top_net_lift_first_kgf, 1),
                num(r.top_net_lift_last_kgf, 1),
                num(r.top_net_lift_last_kgf - r.top_net_lift_first_kgf, 1)
            ),
        ),
        ("MCAP for Foxglove", format!("{} ({} messages)", r.mcap, r.mcap_messages)),
        ("CSV", r.csv.clone().unwrap_or_else(|| "— (--csv FILE)".into())),
    ]
}

/// The `--csv` file, created as a hidden temporary, and its writer.
fn open_csv(path: Option<&Path>) -> Result<Option<(AtomicFile, ReplayCsv<BufWriter<std::fs::File>>)>> {
    let Some(path) = path else { return Ok(None) };
    let (atomic, file) = AtomicFile::create(path)?;
    Ok(Some((atomic, ReplayCsv::new(BufWriter::new(file)))))
}

fn atomic_path(path: &Option<PathBuf>) -> String {
    path.as_ref().map_or(String::new(), |p| p.display().to_string())
}

/// For the integration tests only: with `STRATOTETHER_TEST_PAUSE_AFTER=N` the replay says so on
/// stderr after N instants and waits (at most 60 s) for a signal, so a test can send SIGTERM or
/// SIGKILL at a known point instead of sleeping.
struct PauseForTest {
    after: usize,
    seen: usize,
}

impl PauseForTest {
    fn from_env() -> Option<Self> {
        let after = std::env::var("STRATOTETHER_TEST_PAUSE_AFTER").ok()?.parse().ok()?;
        Some(Self { after, seen: 0 })
    }
}

impl ReplayObserver for PauseForTest {
    fn record(&mut self, _record: &InstantRecord, _wind: &WindProfile) -> Result<(), ObserverError> {
        self.seen += 1;
        if self.seen == self.after {
            eprintln!("test: paused after {} instants", self.after);
            let start = std::time::Instant::now();
            while !STOP.load(std::sync::atomic::Ordering::SeqCst) && start.elapsed().as_secs() < 60 {
                std::thread::sleep(std::time::Duration::from_millis(5));
            }
        }
        Ok(())
    }
}
