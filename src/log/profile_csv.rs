//! The tether profile as CSV, one row per node from the top balloon to the winch, for
//! spreadsheets and plotting tools.

use crate::physics::equilibrium::Solution;
use std::io::Write;

/// The columns of a profile file.
pub const PROFILE_COLUMNS: [&str; 9] = [
    "arc_length_m",
    "east_m",
    "north_m",
    "altitude_m",
    "tension_n",
    "tension_east_n",
    "tension_north_n",
    "tension_up_n",
    "tension_kgf",
];

/// Writes the nodes of `solution` as CSV.
pub fn write_profile(writer: impl Write, solution: &Solution) -> Result<(), csv::Error> {
    let mut csv = csv::Writer::from_writer(writer);
    csv.write_record(PROFILE_COLUMNS)?;
    for node in &solution.nodes {
        let (p, t) = (&node.position_enu_m, &node.tension_n);
        let norm = t.norm();
        let values = [
            node.arc_length_m,
            p.x,
            p.y,
            p.z,
            norm,
            t.x,
            t.y,
            t.z,
            norm / crate::physics::atmosphere::STANDARD_GRAVITY_M_S2,
        ];
        csv.write_record(values.iter().map(|v| format!("{v}")))?;
    }
    csv.flush()?;
    Ok(())
}
