//! `stratotether replay`: a wind time series against a fixed system, logged to MCAP and CSV.

use super::args::{Format, GlobalArgs, ReplayArgs};
use super::output::{errln, outln};
use super::output::{key_values, num, print_json, Table};
use super::outputs::{stop_gracefully, STOP};
use super::overrides::replay_overrides;
use super::progress::{bar, ProgressObserver};
use super::Outcome;
use anyhow::Result;
use serde::Serialize;
use std::io::Write;
use std::path::Path;
use stratotether::log::state::MissionState;
use stratotether::mission::replay::{Range, Replay, ReplayInstant};
use stratotether::observe::{Observer, ObserverError, Observers};
use stratotether::plan::replay::{ReplayDone, ReplayPlan, ReplayReport};
use stratotether::scenario::load::Scenario;
use stratotether::weather::time::utc_text;

/// Keeps every state for `--format json`.
struct Collect(Vec<MissionState>);

impl Observer<Replay> for Collect {
    fn record(&mut self, ReplayInstant { record, .. }: &ReplayInstant<'_>) -> Result<(), ObserverError> {
        self.0.push(MissionState::new(record));
        Ok(())
    }
}

#[derive(Serialize)]
struct SummaryJson {
    #[serde(flatten)]
    report: ReplayReport,
    mcap: String,
    mcap_messages: u64,
    csv: Option<String>,
}

#[derive(Serialize)]
struct ReplayJson {
    summary: SummaryJson,
    instants: Vec<MissionState>,
}

/// `replay` of one series, its outputs (the MCAP log `output`, `--csv`) already checked.
pub fn run(args: &ReplayArgs, output: &Path, global: &GlobalArgs) -> Result<Outcome> {
    // The plan surveys the series and keeps only what the checks and the summary need; the
    // replay reads the profiles again as it goes (a CSV file is never held). A signal during the
    // survey ends the command at once, touching no output.
    let plan = ReplayPlan::new(&Scenario::load(&args.flight.scenario)?, replay_overrides(args)?)?;
    // From here a signal (SIGINT, SIGTERM, SIGHUP) stops after the current batch and the files
    // are still finished.
    let stop = stop_gracefully();
    let mut files = plan.files(Some(output), args.csv.as_deref())?;
    let mut pause = PauseForTest::from_env();
    if let Some(p) = pause.as_ref().filter(|p| p.after == 0) {
        p.pause();
    }
    let mut collect = Collect(Vec::new());
    let mut progress = ProgressObserver(bar(plan.instants() as u64, "replay", global.quiet));
    let result = {
        let mut observers = Observers::new();
        files.observe(&mut observers);
        observers.push(&mut progress);
        if global.format == Format::Json {
            observers.push(&mut collect);
        }
        if let Some(pause) = pause.as_mut() {
            observers.push(pause);
        }
        plan.run(&mut observers, stop)
    };
    // The sinks finished themselves (the replay's finish hooks: chunks, summary and footer of the
    // MCAP, every CSV row) and the progress bar cleared itself. A replay that failed with an error
    // leaves the previous files as they were (the temporary files are dropped); an interrupted one
    // commits them: every delivered instant stays readable.
    let done = result?;
    // Stopped before the first instant was delivered: nothing new to keep, so the previous files
    // stay as they were (the temporary files are dropped).
    if done.summary.interrupted && done.summary.delivered == 0 {
        errln!("interrupted before the first instant: no output was changed");
        return Ok(Outcome::Interrupted);
    }
    let messages = files.commit()?.mcap_messages.unwrap_or(0);
    // The table names the first five failed instants; only the JSON lists every one (a decade
    // can fail at tens of thousands, 18 MB of text for a table that shows five).
    let failed_shown = if global.format == Format::Json { None } else { Some(FAILED_IN_TABLE) };
    let report = SummaryJson {
        report: done.report(failed_shown),
        mcap: output.display().to_string(),
        mcap_messages: messages,
        csv: args.csv.as_ref().map(|p| p.display().to_string()),
    };
    let outcome = match &report.report {
        r if r.interrupted => Outcome::Interrupted,
        r if r.held == 0 => Outcome::NoGo,
        _ => Outcome::Done,
    };
    match global.format {
        Format::Json => print_json(&ReplayJson { summary: report, instants: collect.0 })?,
        Format::Table => print_summary(&report, &series_span(&done))?,
    }
    Ok(outcome)
}

/// Failed instants the summary table names.
const FAILED_IN_TABLE: usize = 5;

fn series_span(done: &ReplayDone) -> String {
    let (start, end) = done.span.map_or((String::new(), String::new()), |(a, b)| (utc_text(a), utc_text(b)));
    format!("{} profiles, {start} … {end}", num(done.summary.instants as f64, 0))
}

fn print_summary(summary: &SummaryJson, span: &str) -> Result<()> {
    let r = &summary.report;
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
    outln!("{}", key_values(&summary_pairs(summary)));
    if r.held == 0 && !r.interrupted {
        outln!();
        outln!("NO-GO: the system held its altitude at none of the {} solved instants", num(r.delivered as f64, 0));
    }
    Ok(())
}

/// The key-value lines under the summary's table.
fn summary_pairs(summary: &SummaryJson) -> Vec<(&'static str, String)> {
    let r = &summary.report;
    let failed = if r.failed == 0 {
        "none".to_string()
    } else {
        let first: Vec<String> =
            r.failed_instants.iter().take(FAILED_IN_TABLE).map(|f| format!("{} ({})", f.time, f.message)).collect();
        format!("{}: {}{}", r.failed, first.join("; "), if r.failed > FAILED_IN_TABLE { "; …" } else { "" })
    };
    let held = if r.delivered == r.instants {
        format!("{} of {}", num(r.held as f64, 0), num(r.instants as f64, 0))
    } else {
        let (held, delivered, instants) =
            (num(r.held as f64, 0), num(r.delivered as f64, 0), num(r.instants as f64, 0));
        format!("{held} of {delivered} ({delivered} of {instants} solved)")
    };
    let over_rating = match r.over_rating_instants.first() {
        None => "none".to_string(),
        Some(first) => format!(
            "{} instants (burst risk), first {} ({} balloon)",
            r.over_rating_instants.len(),
            first.time,
            first.balloon
        ),
    };
    vec![
        ("instants held", held),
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
        ("over the overpressure rating", over_rating),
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
        ("MCAP for Foxglove", format!("{} ({} messages)", summary.mcap, summary.mcap_messages)),
        ("CSV", summary.csv.clone().unwrap_or_else(|| "— (--csv FILE)".into())),
    ]
}

/// For the integration tests only (compiled with the `test-hooks` feature, never in a release
/// build): with `STRATOTETHER_TEST_PAUSE_AFTER=N` the replay says so on stderr after N instants
/// (0: before the first) and waits (at most 60 s) for a signal, so a test can send SIGTERM or
/// SIGKILL at a known point instead of sleeping.
struct PauseForTest {
    after: usize,
    seen: usize,
}

impl PauseForTest {
    #[cfg(feature = "test-hooks")]
    fn from_env() -> Option<Self> {
        let after = std::env::var("STRATOTETHER_TEST_PAUSE_AFTER").ok()?.parse().ok()?;
        Some(Self { after, seen: 0 })
    }

    #[cfg(not(feature = "test-hooks"))]
    fn from_env() -> Option<Self> {
        None
    }

    /// Says so and waits for a signal (at most 60 s).
    fn pause(&self) {
        let _ = writeln!(std::io::stderr(), "test: paused after {} instants", self.after);
        let start = std::time::Instant::now();
        while !STOP.load(std::sync::atomic::Ordering::SeqCst) && start.elapsed().as_secs() < 60 {
            std::thread::sleep(std::time::Duration::from_millis(5));
        }
    }
}

impl Observer<Replay> for PauseForTest {
    fn record(&mut self, _: &ReplayInstant<'_>) -> Result<(), ObserverError> {
        self.seen += 1;
        if self.seen == self.after {
            self.pause();
        }
        Ok(())
    }
}
