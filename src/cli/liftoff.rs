//! `launch --dynamic --detail TIME [--mcap FILE]`: the motion behind one screened instant, flown
//! again as the screen flew it, as a time history table and a motion log for Foxglove.

use super::output::{num, outln, Table};
use super::outputs::AtomicFile;
use anyhow::{Context, Result};
use chrono::{DateTime, Utc};
use std::io::BufWriter;
use std::path::Path;
use stratotether::log::motion::MotionLog;
use stratotether::plan::screen::{LiftoffRow, ScreenDone, ScreenedInstant};
use stratotether::weather::time::utc_text;

/// Simulated time between the time history's rows, s.
const ROW_INTERVAL_S: f64 = 300.0;

/// Flies the lift-off at `time` again, prints its time history (when `print`) and commits its
/// motion log.
pub(super) fn show(done: &ScreenDone, time: DateTime<Utc>, mcap: Option<&Path>, print: bool) -> Result<()> {
    let (ascent, rows) = match mcap {
        Some(path) => {
            let (atomic, file) = AtomicFile::create(path)?;
            let named = || format!("--mcap {}", path.display());
            let mut log = MotionLog::new(BufWriter::new(file), done.motion_info(time)).with_context(named)?;
            let flown = done.lift_off_history(time, ROW_INTERVAL_S, Some(log.watch()))?;
            atomic.commit_buffered(log.finish().with_context(named)?)?;
            flown
        }
        None => done.lift_off_history(time, ROW_INTERVAL_S, None)?,
    };
    if !print {
        return Ok(());
    }
    outln!();
    outln!("dynamic lift-off from {} (every {} min of simulated time):", utc_text(time), ROW_INTERVAL_S / 60.0);
    outln!("{}", history_table(&rows).render());
    let row = ScreenedInstant::new(done.launch_at(time)?, done.allowable_tension_n());
    if let Some(peak) = ascent.peak {
        outln!(
            "peak {} kgf at t = {} s, top at {} m; climb {} s, top balloon {} m/s on average ({} m/s fastest)",
            num(row.optimized_max_tension_kgf.or(row.dynamic_laminar_max_tension_kgf).unwrap_or(f64::NAN), 1),
            num(peak.time_s, 0),
            num(peak.top_altitude_m, 0),
            ascent.climb_duration_s.map_or("—".into(), |s| num(s, 0)),
            format!("{:.2}", ascent.climb.top_mean_m_s),
            format!("{:.2}", ascent.climb.top_max_m_s),
        );
    }
    if let Some(f) = &ascent.failure {
        outln!("the lift-off stops: {f}");
    }
    Ok(())
}

fn history_table(rows: &[LiftoffRow]) -> Table {
    let mut t =
        Table::new(&["time s", "top altitude m", "middle altitude m", "tether m", "payout m/s", "max tension kgf"]);
    for r in rows {
        t.row(vec![
            num(r.time_s, 0),
            num(r.top_altitude_m, 0),
            r.middle_altitude_m.map_or("at the winch".into(), |h| num(h, 0)),
            num(r.tether_length_m, 0),
            format!("{:.2}", r.payout_rate_m_s),
            num(r.max_tension_kgf, 0),
        ]);
    }
    t
}
