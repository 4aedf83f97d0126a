//! The wind-series CSV format: one row per (time, altitude), long form.
//!
//! ```text
//! # provenance comments
//! time,altitude_m,u_m_s,v_m_s,temperature_k,pressure_pa
//! 2019-07-01T00:00:00Z,1440,3.2,0.1,295.1,85300
//! ```
//! Columns, in any order: `time` (RFC 3339, converted to UTC), `altitude_m` (geometric, above
//! mean sea level), then either `u_m_s`,`v_m_s` (toward east and north) or
//! `speed_m_s`,`direction_deg` (meteorological, FROM), and optionally both `temperature_k` and
//! `pressure_pa`. The rows of one time are contiguous with strictly increasing altitude; times
//! strictly increase. `#` lines are comments. The writer emits u and v with Rust's shortest
//! round-trip float formatting, so write → read is exact.

use crate::physics::wind::WindProfile;
use crate::weather::series::{WindInstant, WindSeries};
use crate::weather::time::utc_text;
use chrono::{DateTime, SecondsFormat, Utc};
use std::io::{Read, Write};
use std::path::Path;
use thiserror::Error;

/// A wind CSV file that cannot be read.
#[derive(Debug, Error)]
pub enum WindCsvError {
    /// The file cannot be opened or read.
    #[error("{source_name}: cannot read: {error}")]
    Io {
        /// The file.
        source_name: String,
        /// The system error.
        error: std::io::Error,
    },
    /// The header lacks or repeats a column, or has an unknown one.
    #[error("{source_name}: line {line}: {message}")]
    Header {
        /// The file.
        source_name: String,
        /// Line number.
        line: u64,
        /// What is wrong.
        message: String,
    },
    /// A row that does not parse or breaks the ordering rules.
    #[error("{source_name}: line {line}: {message}")]
    Row {
        /// The file.
        source_name: String,
        /// Line number.
        line: u64,
        /// What is wrong.
        message: String,
    },
    /// A file with a header and no rows.
    #[error("{source_name}: no data rows")]
    Empty {
        /// The file.
        source_name: String,
    },
}

#[derive(Debug, Clone, Copy)]
enum WindColumns {
    Components { u: usize, v: usize },
    Polar { speed: usize, direction: usize },
}

struct Layout {
    time: usize,
    altitude: usize,
    wind: WindColumns,
    thermo: Option<(usize, usize)>,
}

const KNOWN: [&str; 8] =
    ["time", "altitude_m", "u_m_s", "v_m_s", "speed_m_s", "direction_deg", "temperature_k", "pressure_pa"];

fn layout(header: &csv::StringRecord, source_name: &str, line: u64) -> Result<Layout, WindCsvError> {
    let bad = |message: String| WindCsvError::Header { source_name: source_name.to_string(), line, message };
    for (i, name) in header.iter().enumerate() {
        if !KNOWN.contains(&name) {
            return Err(bad(format!("unknown column `{name}` (known: {})", KNOWN.join(", "))));
        }
        if header.iter().take(i).any(|n| n == name) {
            return Err(bad(format!("column `{name}` appears twice")));
        }
    }
    let find = |name: &str| header.iter().position(|n| n == name);
    let require = |name: &str| find(name).ok_or_else(|| bad(format!("missing column `{name}`")));
    let (time, altitude) = (require("time")?, require("altitude_m")?);
    let wind = match (find("u_m_s"), find("v_m_s"), find("speed_m_s"), find("direction_deg")) {
        (Some(u), Some(v), None, None) => WindColumns::Components { u, v },
        (None, None, Some(speed), Some(direction)) => WindColumns::Polar { speed, direction },
        _ => return Err(bad("give the wind as either `u_m_s,v_m_s` or `speed_m_s,direction_deg`".into())),
    };
    let thermo = match (find("temperature_k"), find("pressure_pa")) {
        (Some(t), Some(p)) => Some((t, p)),
        (None, None) => None,
        _ => return Err(bad("give both `temperature_k` and `pressure_pa`, or neither".into())),
    };
    Ok(Layout { time, altitude, wind, thermo })
}

#[derive(Default)]
struct Group {
    time: Option<DateTime<Utc>>,
    first_line: u64,
    altitude: Vec<f64>,
    a: Vec<f64>,
    b: Vec<f64>,
    temperature: Vec<f64>,
    pressure: Vec<f64>,
}

impl Group {
    fn finish(self, layout: &Layout, source_name: &str) -> Result<WindInstant, WindCsvError> {
        let err = |e: crate::physics::wind::WindProfileError| WindCsvError::Row {
            source_name: source_name.to_string(),
            line: self.first_line,
            message: format!("profile at {}: {e}", self.time.map_or(String::new(), utc_text)),
        };
        let mut profile = match layout.wind {
            WindColumns::Components { .. } => WindProfile::new(self.altitude, self.a, self.b),
            WindColumns::Polar { .. } => WindProfile::from_speed_direction(self.altitude, &self.a, &self.b),
        }
        .map_err(err)?;
        if layout.thermo.is_some() {
            profile = profile.with_thermo(self.temperature, self.pressure).map_err(err)?;
        }
        Ok(WindInstant { time: self.time.unwrap_or_default(), profile })
    }
}

/// An RFC 3339 time, also to the minute as the program writes it (`2019-07-01T06:00Z`).
fn parse_time(text: &str) -> Result<DateTime<Utc>, chrono::ParseError> {
    DateTime::parse_from_rfc3339(text)
        .map(|t| t.with_timezone(&Utc))
        .or_else(|e| chrono::NaiveDateTime::parse_from_str(text, "%Y-%m-%dT%H:%MZ").map(|t| t.and_utc()).map_err(|_| e))
}

/// A row the csv reader refuses, with its line.
fn record_error(e: csv::Error, source_name: &str) -> WindCsvError {
    let line = e.position().map_or(0, |p| p.line());
    let message = match e.kind() {
        csv::ErrorKind::UnequalLengths { expected_len, len, .. } => {
            format!("expected {expected_len} fields, found {len}")
        }
        _ => e.to_string(),
    };
    WindCsvError::Row { source_name: source_name.to_string(), line, message }
}

/// Reads a wind series CSV file from `path`.
pub fn read_wind_csv_path(path: &Path) -> Result<(WindSeries, Vec<String>), WindCsvError> {
    let source_name = path.display().to_string();
    let file =
        std::fs::File::open(path).map_err(|error| WindCsvError::Io { source_name: source_name.clone(), error })?;
    read_wind_csv(std::io::BufReader::new(file), &source_name)
}

/// Reads a wind series from `reader`; returns it with the file's `#` comment lines.
pub fn read_wind_csv(mut reader: impl Read, source_name: &str) -> Result<(WindSeries, Vec<String>), WindCsvError> {
    let name = || source_name.to_string();
    let mut text = String::new();
    reader.read_to_string(&mut text).map_err(|error| WindCsvError::Io { source_name: name(), error })?;
    let comments: Vec<String> =
        text.lines().filter_map(|l| l.trim_start().strip_prefix('#')).map(|c| c.trim().to_string()).collect();
    // Fields are trimmed where they are read: the reader's own trimming reallocates every record.
    let mut csv = csv::ReaderBuilder::new().comment(Some(b'#')).from_reader(text.as_bytes());
    // The header's own line, after the comment lines (the csv crate does not count those).
    let header_line =
        text.lines().position(|l| !l.trim().is_empty() && !l.trim_start().starts_with('#')).map_or(1, |k| k as u64 + 1);
    let header = csv
        .headers()
        .map_err(|e| WindCsvError::Row { source_name: name(), line: header_line, message: e.to_string() })?
        .clone();
    let mut header = header;
    header.trim();
    let layout = layout(&header, source_name, header_line)?;

    let mut instants: Vec<WindInstant> = Vec::new();
    let mut group = Group::default();
    let (mut cached_text, mut cached_time) = (String::new(), None::<DateTime<Utc>>);
    let mut record = csv::StringRecord::new();
    loop {
        match csv.read_record(&mut record) {
            Ok(true) => {}
            Ok(false) => break,
            Err(e) => return Err(record_error(e, source_name)),
        }
        let record = &record;
        let line = record.position().map_or(0, |p| p.line());
        let row_error = |message: String| WindCsvError::Row { source_name: name(), line, message };
        let field = |i: usize| record.get(i).unwrap_or("").trim();
        let number = |i: usize, column: &str| {
            field(i)
                .parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| row_error(format!("`{column}` = `{}` is not a finite number", field(i))))
        };
        // The rows of one time repeat its text: parse it once per profile, not once per row.
        let time_text = field(layout.time);
        let time = match cached_time {
            Some(t) if cached_text == time_text => t,
            _ => {
                let t = parse_time(time_text)
                    .map_err(|e| row_error(format!("`time` = `{time_text}` is not an RFC 3339 time ({e})")))?;
                cached_text.clear();
                cached_text.push_str(time_text);
                cached_time = Some(t);
                t
            }
        };
        let altitude = number(layout.altitude, "altitude_m")?;
        let (a, b) = match layout.wind {
            WindColumns::Components { u, v } => (number(u, "u_m_s")?, number(v, "v_m_s")?),
            WindColumns::Polar { speed, direction } => {
                let (speed_m_s, direction_deg) = (number(speed, "speed_m_s")?, number(direction, "direction_deg")?);
                if speed_m_s < 0.0 {
                    return Err(row_error(format!("`speed_m_s` = {speed_m_s}: a wind speed cannot be negative")));
                }
                if !(0.0..=360.0).contains(&direction_deg) {
                    return Err(row_error(format!(
                        "`direction_deg` = {direction_deg}: a direction is from 0 to 360° (where the wind blows from)"
                    )));
                }
                (speed_m_s, direction_deg)
            }
        };
        if group.time != Some(time) {
            if let Some(previous) = group.time {
                // Times strictly increase, so only a time not after the previous one can repeat
                // an earlier one: the search runs once, on the error path (linear reading).
                if time <= previous {
                    let what = if instants.iter().any(|i| i.time == time) || time == previous {
                        "appears again"
                    } else {
                        "goes back"
                    };
                    return Err(row_error(format!(
                        "time {} {what} after {} (rows of one time must be contiguous, times increasing)",
                        utc_text(time),
                        utc_text(previous)
                    )));
                }
                instants.push(std::mem::take(&mut group).finish(&layout, source_name)?);
            }
            group.time = Some(time);
            group.first_line = line;
        } else if let Some(&last) = group.altitude.last() {
            if group.altitude.len() > 1 && group.altitude.first() == Some(&altitude) {
                return Err(row_error(format!(
                    "time {} appears again: its altitudes restart at {altitude} m after {last} m \
                     (each time's rows once, altitudes increasing)",
                    utc_text(time)
                )));
            }
            if altitude <= last {
                return Err(row_error(format!(
                    "altitude {altitude} m does not increase on {last} m within time {}",
                    utc_text(time)
                )));
            }
        }
        group.altitude.push(altitude);
        group.a.push(a);
        group.b.push(b);
        if let Some((t, p)) = layout.thermo {
            group.temperature.push(number(t, "temperature_k")?);
            group.pressure.push(number(p, "pressure_pa")?);
        }
    }
    if group.time.is_none() {
        return Err(WindCsvError::Empty { source_name: name() });
    }
    instants.push(group.finish(&layout, source_name)?);
    let series = WindSeries::new(instants).map_err(|e| WindCsvError::Row {
        source_name: name(),
        line: 0,
        message: e.to_string(),
    })?;
    Ok((series, comments))
}

/// Writes `series` in the long format with `u_m_s`,`v_m_s` (and `temperature_k`,`pressure_pa`
/// when every profile has them), after `comments` as `#` lines.
pub fn write_wind_csv(writer: impl Write, series: &WindSeries, comments: &[String]) -> Result<(), csv::Error> {
    let mut writer = writer;
    for c in comments {
        writeln!(writer, "# {c}")?;
    }
    let thermo = series.instants().iter().all(|i| i.profile.thermo().is_some());
    let mut csv = csv::Writer::from_writer(writer);
    let mut header = vec!["time", "altitude_m", "u_m_s", "v_m_s"];
    if thermo {
        header.extend(["temperature_k", "pressure_pa"]);
    }
    csv.write_record(&header)?;
    for instant in series.instants() {
        let time = instant.time.to_rfc3339_opts(SecondsFormat::AutoSi, true);
        let p = &instant.profile;
        for (k, altitude) in p.altitudes_m().iter().enumerate() {
            let mut row = vec![time.clone(), altitude.to_string(), p.u_m_s()[k].to_string(), p.v_m_s()[k].to_string()];
            if let (true, Some(t)) = (thermo, p.thermo()) {
                row.push(t.temperature_k[k].to_string());
                row.push(t.pressure_pa[k].to_string());
            }
            csv.write_record(&row)?;
        }
    }
    csv.flush()?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    const GOOD: &str = "# a test\ntime,altitude_m,u_m_s,v_m_s\n2019-07-01T00:00:00Z,0,1.5,-2\n2019-07-01T00:00:00Z,1000,0.1,0.30000000000000004\n2019-07-01T06:00:00+00:00,0,3,4\n2019-07-01T06:00:00Z,1000,5,6\n";

    #[test]
    fn times_to_the_minute_read_as_the_program_writes_them() {
        let text = "time,altitude_m,u_m_s,v_m_s\n2019-07-01T06:00Z,0,1,1\n2019-07-01T06:00Z,10,1,1\n";
        let (series, _) = read_wind_csv(text.as_bytes(), "w.csv").unwrap();
        assert_eq!(utc_text(series.start()), "2019-07-01T06:00Z");
    }

    #[test]
    fn round_trip_is_exact() {
        let (series, comments) = read_wind_csv(GOOD.as_bytes(), "w.csv").unwrap();
        assert_eq!(comments, vec!["a test".to_string()]);
        assert_eq!(series.len(), 2);
        let mut out = Vec::new();
        write_wind_csv(&mut out, &series, &comments).unwrap();
        let (again, _) = read_wind_csv(out.as_slice(), "again.csv").unwrap();
        assert_eq!(again, series);
        assert_eq!(again.instants()[0].profile.v_m_s()[1], 0.30000000000000004);
    }

    #[test]
    fn reads_speed_direction_and_thermo() {
        let text = "time,altitude_m,speed_m_s,direction_deg,temperature_k,pressure_pa\n2019-07-01T00:00:00Z,0,10,270,290,100000\n2019-07-01T00:00:00Z,1000,10,90,280,90000\n";
        let (series, _) = read_wind_csv(text.as_bytes(), "w.csv").unwrap();
        let p = &series.instants()[0].profile;
        assert!((p.u_m_s()[0] - 10.0).abs() < 1e-12 && (p.u_m_s()[1] + 10.0).abs() < 1e-12);
        assert_eq!(p.thermo().unwrap().pressure_pa, vec![100_000.0, 90_000.0]);
    }

    fn message(text: &str) -> String {
        read_wind_csv(text.as_bytes(), "w.csv").unwrap_err().to_string()
    }

    #[test]
    fn errors_name_the_file_and_line() {
        let h = "time,altitude_m,u_m_s,v_m_s\n";
        assert_eq!(message(""), "w.csv: line 1: missing column `time`");
        assert_eq!(message(h), "w.csv: no data rows");
        assert_eq!(
            message("time,altitude_m,u_m_s\n"),
            "w.csv: line 1: give the wind as either `u_m_s,v_m_s` or `speed_m_s,direction_deg`"
        );
        assert_eq!(message("time,altitude_m,u_m_s,v_m_s,wind\n"), "w.csv: line 1: unknown column `wind` (known: time, altitude_m, u_m_s, v_m_s, speed_m_s, direction_deg, temperature_k, pressure_pa)");
        assert_eq!(message(&format!("{h}2019-07-01T00:00:00Z,0,1\n")), "w.csv: line 2: expected 4 fields, found 3");
        assert_eq!(
            message(&format!("{h}2019-07-01T00:00:00Z,0,x,1\n")),
            "w.csv: line 2: `u_m_s` = `x` is not a finite number"
        );
        assert_eq!(
            message(&format!("{h}2019-07-01T00:00:00Z,0,NaN,1\n")),
            "w.csv: line 2: `u_m_s` = `NaN` is not a finite number"
        );
        assert!(message(&format!("{h}yesterday,0,1,1\n"))
            .starts_with("w.csv: line 2: `time` = `yesterday` is not an RFC 3339 time"));
        assert_eq!(
            message(&format!("{h}2019-07-01T00:00:00Z,100,1,1\n2019-07-01T00:00:00Z,50,1,1\n")),
            "w.csv: line 3: altitude 50 m does not increase on 100 m within time 2019-07-01T00:00Z"
        );
        let back = format!("{h}2019-07-01T06:00:00Z,0,1,1\n2019-07-01T06:00:00Z,9,1,1\n2019-07-01T00:00:00Z,0,1,1\n");
        assert!(
            message(&back).starts_with("w.csv: line 4: time 2019-07-01T00:00Z goes back after 2019-07-01T06:00Z"),
            "{}",
            message(&back)
        );
        let again = format!("{h}2019-07-01T00:00:00Z,0,1,1\n2019-07-01T00:00:00Z,9,1,1\n2019-07-01T06:00:00Z,0,1,1\n2019-07-01T06:00:00Z,9,1,1\n2019-07-01T00:00:00Z,0,1,1\n");
        assert!(message(&again).contains("line 6: time 2019-07-01T00:00Z appears again"), "{}", message(&again));
        assert_eq!(
            message(&format!("{h}2019-07-01T00:00:00Z,0,1,1\n")),
            "w.csv: line 2: profile at 2019-07-01T00:00Z: a wind profile needs at least two altitude samples, got 1"
        );
    }
}
