//! An ensemble replay's spread as CSV: one row per instant, the members and how many held, then
//! the minimum, median and maximum over the members that held of the max tension (kgf), K_SF,
//! θ(h_gnd) (degrees) and the middle balloon's altitude (m); empty cells where none held.

use crate::mission::ensemble::InstantSpread;
use crate::weather::time::utc_text;
use std::io::Write;

/// The spread's quantities, in column order.
const QUANTITIES: [&str; 4] = ["max_tension_kgf", "ksf", "theta_ground_deg", "middle_altitude_m"];

/// Writes `spread` as CSV.
pub fn write_ensemble_csv(w: &mut impl Write, spread: &[InstantSpread]) -> std::io::Result<()> {
    let mut header = vec!["time_utc".to_string(), "members".into(), "held".into()];
    for n in QUANTITIES {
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
