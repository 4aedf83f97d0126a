//! A sweep's points as CSV, for spreadsheets: one row per point, the swept value first under the
//! parameter's column name, then every scalar output of [`SweepPoint`] in its field order (the
//! tether profiles of the flight stage are JSON only). Numbers are written as the JSON output
//! writes them (`2.0`, shortest round trip); a value that does not exist is an empty cell.

use crate::design::sweep::{SweepParameter, SweepPoint};
use std::io::Write;

/// The columns after the swept value, in [`SweepPoint`]'s field order.
pub const SWEEP_COLUMNS: [&str; 18] = [
    "tether_diameter_mm",
    "ksf_design",
    "status",
    "reason",
    "top_volume_m3",
    "middle_volume_m3",
    "middle_tether_length_m",
    "theta_ground_deg",
    "tether_length_m",
    "max_tension_kgf",
    "ksf",
    "max_ksf",
    "max_ksf_reason",
    "max_ksf_top_volume_m3",
    "max_ksf_middle_volume_m3",
    "max_ksf_single",
    "top_offset_m",
    "middle_altitude_m",
];

/// A number as JSON writes it; nothing for a missing or non-finite one (JSON's `null`).
fn number(value: Option<f64>) -> String {
    match value.filter(|v| v.is_finite()) {
        Some(v) => serde_json::Number::from_f64(v).map_or_else(String::new, |n| n.to_string()),
        None => String::new(),
    }
}

/// The cells of `p` under [`SWEEP_COLUMNS`], the swept value first.
fn cells(p: &SweepPoint) -> [String; 19] {
    [
        number(Some(p.value)),
        number(Some(p.tether_diameter_mm)),
        number(p.ksf_design),
        p.status.to_string(),
        p.reason.clone().unwrap_or_default(),
        number(p.top_volume_m3),
        number(p.middle_volume_m3),
        number(p.middle_tether_length_m),
        number(p.theta_ground_deg),
        number(p.tether_length_m),
        number(p.max_tension_kgf),
        number(p.ksf),
        number(p.max_ksf),
        p.max_ksf_reason.clone().unwrap_or_default(),
        number(p.max_ksf_top_volume_m3),
        number(p.max_ksf_middle_volume_m3),
        number(p.max_ksf_single),
        number(p.top_offset_m),
        number(p.middle_altitude_m),
    ]
}

/// Writes `points` of a sweep of `parameter` as CSV (a header, then one row per point; only the
/// value's column when there are no points).
pub fn write_sweep_csv(writer: impl Write, parameter: SweepParameter, points: &[SweepPoint]) -> Result<(), csv::Error> {
    let mut csv = csv::Writer::from_writer(writer);
    let mut header = vec![parameter.column()];
    if !points.is_empty() {
        header.extend(SWEEP_COLUMNS);
    }
    csv.write_record(&header)?;
    for p in points {
        csv.write_record(cells(p))?;
    }
    csv.flush()?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::design::sweep::{sweep, Stage, SweepBase, WindDirection};
    use crate::io::envelope_csv::read_envelope_path;
    use crate::scenario::load::Scenario;

    /// The columns are every scalar field of a point, in order: a field added to `SweepPoint`
    /// and not here fails.
    #[test]
    fn the_columns_are_the_points_scalar_fields_and_the_cells_their_json_numbers() {
        let scenario = Scenario::load("scenarios/t1.toml".as_ref()).unwrap();
        let envelope = read_envelope_path("scenarios/wind/siziwangqi-2019-07-envelope.csv".as_ref()).unwrap();
        let base = SweepBase {
            design: scenario.design,
            ground_altitude_m: scenario.site.ground_altitude_m,
            flight: scenario.flight.as_ref().map(|f| (f.system, f.target_altitude_m)),
            envelope: &envelope.envelope,
            direction: WindDirection::Actual,
            density: scenario.density,
            solver: scenario.solver,
            max_ksf_ground_angle_deg: scenario.max_ksf_ground_angle_deg,
        };
        let points = sweep(&base, SweepParameter::BalloonLift, Stage::Flight, &[0.1], &|| ()).unwrap();
        let serde_json::Value::Object(json) = serde_json::to_value(&points[0]).unwrap() else { panic!() };
        let scalars: Vec<&str> =
            json.iter().filter(|(k, v)| !v.is_array() && !k.starts_with("profile_")).map(|(k, _)| k.as_str()).collect();
        assert_eq!(scalars[0], "value");
        assert_eq!(scalars[1..], SWEEP_COLUMNS);
        let mut out = Vec::new();
        write_sweep_csv(&mut out, SweepParameter::BalloonLift, &points).unwrap();
        let text = String::from_utf8(out).unwrap();
        let row: Vec<&str> = text.lines().nth(1).unwrap().split(',').collect();
        assert_eq!(row.len(), 19);
        let theta = json["theta_ground_deg"].to_string();
        assert_eq!((row[0], row[1], row[8]), ("0.1", "12.0", theta.as_str()));
        assert!(row[2].is_empty(), "no K_SF designed for at the flight stage");
    }
}
