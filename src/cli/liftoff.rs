//! `launch --dynamic --detail TIME [--mcap FILE]`: the motion behind one screened instant, flown
//! again as the screen flew it, as a time history table and a motion log for Foxglove.

use super::output::{num, outln, Table};
use super::outputs::AtomicFile;
use anyhow::{Context, Result};
use std::fs::File;
use std::io::BufWriter;
use std::path::Path;
use stratotether::dynamics::field::WindField;
use stratotether::dynamics::liftoff::{DynamicAscent, LiftoffObserver};
use stratotether::dynamics::run::Frame;
use stratotether::log::motion::{MotionInfo, MotionLog};
use stratotether::physics::atmosphere::STANDARD_GRAVITY_M_S2 as G;
use stratotether::plan::screen::ScreenDone;
use stratotether::weather::time::utc_text;

/// Simulated time between the time history's rows, s.
const ROW_INTERVAL_S: f64 = 300.0;

/// One row of the time history.
struct Row {
    time_s: f64,
    top_altitude_m: f64,
    middle_altitude_m: Option<f64>,
    tether_length_m: f64,
    winch_rate_m_s: f64,
    max_tension_n: f64,
}

/// The frames of a lift-off: every row due, and every frame to the motion log if there is one.
struct Recorder {
    rows: Vec<Row>,
    next_row_s: f64,
    log: Option<MotionLog<BufWriter<File>>>,
}

impl LiftoffObserver for Recorder {
    fn interval_s(&self) -> f64 {
        // The motion log takes one frame a second; the table alone needs far fewer.
        if self.log.is_some() {
            1.0
        } else {
            10.0
        }
    }

    fn frame(
        &mut self,
        frame: &Frame<'_>,
        wind: &dyn WindField,
    ) -> Result<(), Box<dyn std::error::Error + Send + Sync>> {
        let s = &frame.snapshot;
        if s.time_s >= self.next_row_s {
            self.next_row_s += ROW_INTERVAL_S;
            self.rows.push(Row {
                time_s: s.time_s,
                top_altitude_m: s.top_position_m.z,
                middle_altitude_m: s.middle_position_m.map(|p| p.z),
                tether_length_m: s.tether_length_m,
                winch_rate_m_s: s.winch_rate_m_s,
                max_tension_n: s.max_tension_n,
            });
        }
        if let Some(log) = self.log.as_mut() {
            log.write_frame(frame, wind)?;
        }
        Ok(())
    }
}

/// Flies the lift-off at `time` again, prints its time history (when `print`) and commits its
/// motion log.
pub(super) fn show(
    done: &ScreenDone,
    time: chrono::DateTime<chrono::Utc>,
    mcap: Option<&Path>,
    print: bool,
) -> Result<()> {
    let log = match mcap {
        Some(path) => Some((path, AtomicFile::create(path)?)),
        None => None,
    };
    let (atomic, log) = match log {
        Some((path, (atomic, file))) => {
            let flight = &done.flight;
            let info = MotionInfo {
                metadata: flight.provenance().metadata(),
                system: flight.mission.system,
                ground_altitude_m: flight.mission.ground_altitude_m,
                design_safety_factor: Some(done.setup.design_ksf),
                events: flight.scenario.events,
                rate_hz: 1.0,
                description: format!("{} lifted off at {}", flight.scenario.name, utc_text(time)),
            };
            let log =
                MotionLog::new(BufWriter::new(file), info).with_context(|| format!("--mcap {}", path.display()))?;
            (Some((path, atomic)), Some(log))
        }
        None => (None, None),
    };
    let mut recorder = Recorder { rows: Vec::new(), next_row_s: 0.0, log };
    let ascent = done.fly_again(time, &mut recorder)?;
    if let (Some((path, atomic)), Some(log)) = (atomic, recorder.log.take()) {
        atomic.commit_buffered(log.finish().with_context(|| format!("{}: cannot finish", path.display()))?)?;
    }
    if print {
        print_history(&recorder.rows, &ascent, time)?;
    }
    Ok(())
}

fn print_history(rows: &[Row], ascent: &DynamicAscent, time: chrono::DateTime<chrono::Utc>) -> Result<()> {
    outln!();
    outln!("dynamic lift-off from {} (every {} min of simulated time):", utc_text(time), ROW_INTERVAL_S / 60.0);
    let mut t =
        Table::new(&["time s", "top altitude m", "middle altitude m", "tether m", "payout m/s", "max tension kgf"]);
    for r in rows {
        t.row(vec![
            num(r.time_s, 0),
            num(r.top_altitude_m, 0),
            r.middle_altitude_m.map_or("at the winch".into(), |h| num(h, 0)),
            num(r.tether_length_m, 0),
            format!("{:.2}", r.winch_rate_m_s),
            num(r.max_tension_n / G, 0),
        ]);
    }
    outln!("{}", t.render());
    if let Some(p) = &ascent.peak {
        outln!(
            "peak {} kgf at t = {} s, top at {} m; climb {} s, top balloon {} m/s on average ({} m/s fastest)",
            num(p.tension_n / G, 1),
            num(p.time_s, 0),
            num(p.top_altitude_m, 0),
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
