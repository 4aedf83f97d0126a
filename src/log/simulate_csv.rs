//! The motion of a `simulate` run as CSV: one row every `every_s` of simulated time (the first
//! observed frame within half an observation interval of each mark), tensions in kgf, positions
//! in the winch's ENU frame, for spreadsheets and plotting tools.

use crate::dynamics::integrator::Snapshot;
use crate::dynamics::run::Frame;
use crate::physics::atmosphere::STANDARD_GRAVITY_M_S2 as G;
use std::io::Write;

/// The header of a motion file.
pub const SIMULATE_CSV_HEADER: &str = "time_s,max_tension_kgf,theta_ground_deg,top_x_m,top_y_m,top_z_m,middle_z_m,\
                                       tether_length_m,stretched_length_m,winch_rate_m_s,max_node_speed_m_s";

/// One row: the snapshot's values to the millimetre (angles and rates to 1e-4).
fn row(s: &Snapshot) -> String {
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

/// The CSV writer of a run observed every `observe_s`, a row every `every_s`.
#[derive(Debug)]
pub struct SimulateCsv<W: Write> {
    writer: W,
    every_s: f64,
    observe_s: f64,
    next_s: f64,
}

impl<W: Write> SimulateCsv<W> {
    /// A writer of rows every `every_s`, s, from frames observed every `observe_s` (≤ `every_s`).
    pub fn new(writer: W, every_s: f64, observe_s: f64) -> Self {
        Self { writer, every_s, observe_s, next_s: 0.0 }
    }

    /// Writes the header.
    pub fn header(&mut self) -> std::io::Result<()> {
        writeln!(self.writer, "{SIMULATE_CSV_HEADER}")
    }

    /// Writes `frame` if a row is due.
    pub fn write_frame(&mut self, frame: &Frame<'_>) -> std::io::Result<()> {
        let t = frame.snapshot.time_s;
        if t >= self.next_s - 0.5 * self.observe_s {
            self.next_s = (t / self.every_s).round() * self.every_s + self.every_s;
            writeln!(self.writer, "{}", row(&frame.snapshot))?;
        }
        Ok(())
    }

    /// Flushes what was written.
    pub fn flush(&mut self) -> std::io::Result<()> {
        self.writer.flush()
    }

    /// The underlying writer.
    pub fn into_inner(self) -> W {
        self.writer
    }
}
