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
use std::io::{BufRead, Read, Write};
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
    fn with_capacity(n: usize, thermo: bool) -> Self {
        let t = if thermo { n } else { 0 };
        Self {
            altitude: Vec::with_capacity(n),
            a: Vec::with_capacity(n),
            b: Vec::with_capacity(n),
            temperature: Vec::with_capacity(t),
            pressure: Vec::with_capacity(t),
            ..Self::default()
        }
    }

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

/// Reads a wind series CSV file from `path`.
pub fn read_wind_csv_path(path: &Path) -> Result<(WindSeries, Vec<String>), WindCsvError> {
    let source_name = path.display().to_string();
    let file =
        std::fs::File::open(path).map_err(|error| WindCsvError::Io { source_name: source_name.clone(), error })?;
    read_wind_csv(std::io::BufReader::with_capacity(1 << 16, file), &source_name)
}

/// Reads a wind series from `reader`; returns it with the file's `#` comment lines.
pub fn read_wind_csv(reader: impl Read, source_name: &str) -> Result<(WindSeries, Vec<String>), WindCsvError> {
    let mut rows = WindCsvReader::new(std::io::BufReader::new(reader), source_name)?;
    let instants = rows.by_ref().collect::<Result<Vec<WindInstant>, WindCsvError>>()?;
    if instants.is_empty() {
        return Err(WindCsvError::Empty { source_name: source_name.to_string() });
    }
    let series = WindSeries::new(instants).map_err(|e| WindCsvError::Row {
        source_name: source_name.to_string(),
        line: 0,
        message: e.to_string(),
    })?;
    Ok((series, rows.into_comments()))
}

/// Reads a wind series from `reader` into `survey`, holding one profile at a time (the first
/// pass of a replay too long to hold); returns the file's `#` comment lines. The rules
/// and messages are those of [`read_wind_csv`].
pub fn survey_wind_csv(
    reader: impl Read,
    source_name: &str,
    survey: &mut crate::weather::series::SeriesSurvey,
) -> Result<Vec<String>, WindCsvError> {
    let mut rows = WindCsvReader::new(std::io::BufReader::with_capacity(1 << 16, reader), source_name)?;
    for instant in rows.by_ref() {
        survey.add(&instant?);
    }
    if survey.profiles == 0 {
        return Err(WindCsvError::Empty { source_name: source_name.to_string() });
    }
    Ok(rows.into_comments())
}

/// The fields of one line: byte ranges into `text`, trimmed of ASCII blanks.
#[derive(Default)]
struct Fields {
    /// The line, or for a quoted line the csv reader's unquoted fields back to back.
    text: Vec<u8>,
    ranges: Vec<(usize, usize)>,
}

impl Fields {
    fn get(&self, i: usize) -> &[u8] {
        self.ranges.get(i).map_or(&[][..], |&(a, b)| self.text[a..b].trim_ascii())
    }

    /// Splits `self.text` at commas; a line with a `"` goes through the csv reader (quoting rules).
    fn split(&mut self) -> Result<(), csv::Error> {
        self.ranges.clear();
        let mut start = 0;
        for (k, &b) in self.text.iter().enumerate() {
            if b == b',' {
                self.ranges.push((start, k));
                start = k + 1;
            } else if b == b'"' {
                return self.split_quoted();
            }
        }
        self.ranges.push((start, self.text.len()));
        Ok(())
    }

    fn split_quoted(&mut self) -> Result<(), csv::Error> {
        self.ranges.clear();
        let mut reader = csv::ReaderBuilder::new().has_headers(false).from_reader(&self.text[..]);
        let mut record = csv::ByteRecord::new();
        reader.read_byte_record(&mut record)?;
        self.ranges.extend((0..record.len()).filter_map(|i| record.range(i)).map(|r| (r.start, r.end)));
        self.text = record.as_slice().to_vec();
        Ok(())
    }
}

/// `BufRead::read_until(b'\n')` with a SIMD search for the line end; false at the end of input.
fn read_line(reader: &mut impl BufRead, line: &mut Vec<u8>) -> std::io::Result<bool> {
    let mut any = false;
    loop {
        let available = match reader.fill_buf() {
            Ok(bytes) => bytes,
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => continue,
            Err(e) => return Err(e),
        };
        if available.is_empty() {
            return Ok(any);
        }
        any = true;
        if let Some(k) = memchr::memchr(b'\n', available) {
            line.extend_from_slice(&available[..=k]);
            reader.consume(k + 1);
            return Ok(true);
        }
        let n = available.len();
        line.extend_from_slice(available);
        reader.consume(n);
    }
}

/// Text of a field for a message (bytes that are not UTF-8 replaced).
fn shown(bytes: &[u8]) -> std::borrow::Cow<'_, str> {
    String::from_utf8_lossy(bytes)
}

/// Parses a finite number (the syntax of `str::parse::<f64>`, straight from the bytes).
fn finite(bytes: &[u8]) -> Option<f64> {
    fast_float2::parse::<f64, _>(bytes).ok().filter(|v| v.is_finite())
}

/// Increasing times kept as runs of equal steps (start, step, count): an hourly decade is one
/// run, not 87,600 times, so a streamed file's reader does not grow with its length.
#[derive(Default)]
struct PastTimes {
    runs: Vec<(DateTime<Utc>, i64, usize)>,
}

impl PastTimes {
    /// One more time, later than every one before.
    fn push(&mut self, time: DateTime<Utc>) {
        if let Some((start, step, count)) = self.runs.last_mut() {
            // Steps in nanoseconds: a run spans at most the ±292 years an i64 holds.
            if let Some(offset) = (time - *start).num_nanoseconds() {
                if *count == 1 {
                    (*step, *count) = (offset, 2);
                    return;
                }
                if offset == *step * *count as i64 {
                    *count += 1;
                    return;
                }
            }
        }
        self.runs.push((time, 0, 1));
    }

    fn contains(&self, time: DateTime<Utc>) -> bool {
        let i = self.runs.partition_point(|r| r.0 <= time);
        let Some(&(start, step, count)) = i.checked_sub(1).map(|i| &self.runs[i]) else { return false };
        match (time - start).num_nanoseconds() {
            Some(0) => true,
            Some(offset) => count > 1 && offset % step == 0 && ((offset / step) as usize) < count,
            None => false,
        }
    }
}

/// One row: its time, (altitude, u or speed, v or direction, unused), and temperature and pressure.
type RowValues = (DateTime<Utc>, [f64; 4], Option<(f64, f64)>);

/// A wind CSV read as a stream: the header first ([`WindCsvReader::new`]), then one
/// [`WindInstant`] at a time, so that a caller can hold a bounded window of a long series. The
/// rules and the messages are those of [`read_wind_csv`]; the comment lines are collected as they
/// pass ([`WindCsvReader::comments`]).
///
/// The lines are split at commas by hand: the csv crate's general record machine and its UTF-8
/// check of every record took a third of the reading time. A line holding a `"` goes
/// through the csv crate, so quoted fields read as before.
pub struct WindCsvReader<R: BufRead> {
    reader: R,
    source_name: String,
    /// Number of the line last read (from 1).
    line: u64,
    layout: Layout,
    header_len: usize,
    comments: Vec<String>,
    fields: Fields,
    group: Group,
    /// The valid times of the finished profiles (for the "appears again" message).
    times: PastTimes,
    cached: Option<(Vec<u8>, DateTime<Utc>)>,
    done: bool,
}

impl<R: BufRead> WindCsvReader<R> {
    /// Reads the comment lines before the header, and the header.
    pub fn new(reader: R, source_name: &str) -> Result<Self, WindCsvError> {
        let mut this = Self {
            reader,
            source_name: source_name.to_string(),
            line: 0,
            layout: Layout { time: 0, altitude: 0, wind: WindColumns::Components { u: 0, v: 0 }, thermo: None },
            header_len: 0,
            comments: Vec::new(),
            fields: Fields::default(),
            group: Group::default(),
            times: PastTimes::default(),
            cached: None,
            done: false,
        };
        let found = this.next_line()?;
        let header_line = if found { this.line } else { 1 };
        let mut header = csv::StringRecord::new();
        if found {
            let text = String::from_utf8(this.fields.text.clone()).map_err(|e| WindCsvError::Row {
                source_name: this.source_name.clone(),
                line: header_line,
                message: format!("the header is not UTF-8 ({e})"),
            })?;
            let text = text.strip_prefix('\u{feff}').unwrap_or(&text);
            let mut csv = csv::ReaderBuilder::new().has_headers(false).from_reader(text.as_bytes());
            csv.read_record(&mut header).map_err(|e| WindCsvError::Row {
                source_name: this.source_name.clone(),
                line: header_line,
                message: e.to_string(),
            })?;
            header.trim();
        }
        this.layout = layout(&header, source_name, header_line)?;
        this.header_len = header.len();
        Ok(this)
    }

    /// The `#` comment lines read so far (all of them once the stream has ended).
    pub fn comments(&self) -> &[String] {
        &self.comments
    }

    /// The comment lines, taking them.
    pub fn into_comments(self) -> Vec<String> {
        self.comments
    }

    fn io_error(&self, error: std::io::Error) -> WindCsvError {
        WindCsvError::Io { source_name: self.source_name.clone(), error }
    }

    fn row_error(&self, line: u64, message: String) -> WindCsvError {
        WindCsvError::Row { source_name: self.source_name.clone(), line, message }
    }

    /// The next line that is neither empty nor a comment into `self.fields.text`; false at the
    /// end. Comment lines (`#` first) are kept, as are lines that are only blanks before a `#`.
    fn next_line(&mut self) -> Result<bool, WindCsvError> {
        loop {
            self.fields.text.clear();
            if !read_line(&mut self.reader, &mut self.fields.text).map_err(|e| self.io_error(e))? {
                return Ok(false);
            }
            self.line += 1;
            let text = &mut self.fields.text;
            // A UTF-8 byte-order mark before the first line, be it the header or a comment.
            if self.line == 1 && text.starts_with("\u{feff}".as_bytes()) {
                text.drain(..3);
            }
            while matches!(text.last(), Some(b'\n' | b'\r')) {
                text.pop();
            }
            if text.is_empty() {
                continue;
            }
            if let Some(comment) = text.trim_ascii_start().strip_prefix(b"#") {
                self.comments.push(String::from_utf8_lossy(comment).trim().to_string());
                if text[0] == b'#' {
                    continue;
                }
            }
            return Ok(true);
        }
    }

    /// The time of the current row, parsed once per profile (the rows of one time repeat it).
    fn row_time(&mut self, line: u64, (start, end): (usize, usize)) -> Result<DateTime<Utc>, WindCsvError> {
        let text = self.fields.text[start..end].trim_ascii();
        if let Some((cached, time)) = &self.cached {
            if cached.as_slice() == text {
                return Ok(*time);
            }
        }
        let parsed =
            std::str::from_utf8(text).map_err(|e| e.to_string()).and_then(|t| parse_time(t).map_err(|e| e.to_string()));
        let time = parsed
            .map_err(|e| self.row_error(line, format!("`time` = `{}` is not an RFC 3339 time ({e})", shown(text))))?;
        self.cached = Some((text.to_vec(), time));
        Ok(time)
    }

    /// The row's values when every field is clean (finite numbers, no quotes, as many fields as
    /// the header): one pass over the line, parsing as it splits. `None` sends the row through
    /// [`Self::checked_values`], which gives the message of whatever is wrong.
    fn fast_values(&self) -> Option<((usize, usize), [f64; 8])> {
        let text = &self.fields.text;
        let blank = |b: u8| b == b' ' || b == b'\t';
        let mut values = [0.0; 8];
        let mut time = (0, 0);
        let mut pos = 0;
        let n = self.header_len;
        for i in 0..n {
            while pos < text.len() && blank(text[pos]) {
                pos += 1;
            }
            if i == self.layout.time {
                // Mostly the time of the row before: compare with it before searching for the comma.
                let same = self.cached.as_ref().map(|(t, _)| t.len()).filter(|&len| {
                    let rest = &text[pos..];
                    rest.starts_with(self.cached.as_ref().map_or(&[][..], |c| &c.0))
                        && matches!(rest.get(len), None | Some(b','))
                });
                let end = match same {
                    Some(len) => pos + len,
                    None => memchr::memchr(b',', &text[pos..]).map_or(text.len(), |k| pos + k),
                };
                time = (pos, end);
                pos = end;
            } else {
                let (value, used) = fast_float2::parse_partial::<f64, _>(&text[pos..]).ok()?;
                if !value.is_finite() {
                    return None;
                }
                *values.get_mut(i)? = value;
                pos += used;
                while pos < text.len() && blank(text[pos]) {
                    pos += 1;
                }
            }
            if i + 1 < n {
                if text.get(pos) != Some(&b',') {
                    return None;
                }
                pos += 1;
            }
        }
        let time_text = &text[time.0..time.1];
        (pos == text.len() && !time_text.contains(&b'"')).then_some((time, values))
    }

    /// The row's time and values through the general split, with the message of the first field
    /// that is wrong.
    fn checked_values(&mut self, line: u64) -> Result<RowValues, WindCsvError> {
        if let Err(e) = self.fields.split() {
            return Err(self.row_error(line, e.to_string()));
        }
        if self.fields.ranges.len() != self.header_len {
            let message = format!("expected {} fields, found {}", self.header_len, self.fields.ranges.len());
            return Err(self.row_error(line, message));
        }
        let time_range = self.fields.ranges[self.layout.time];
        let time = self.row_time(line, time_range)?;
        let fields = &self.fields;
        let row_error = |message: String| self.row_error(line, message);
        let number = |i: usize, column: &str| {
            finite(fields.get(i))
                .ok_or_else(|| row_error(format!("`{column}` = `{}` is not a finite number", shown(fields.get(i)))))
        };
        let altitude = number(self.layout.altitude, "altitude_m")?;
        let (a, b) = match self.layout.wind {
            WindColumns::Components { u, v } => (number(u, "u_m_s")?, number(v, "v_m_s")?),
            WindColumns::Polar { speed, direction } => {
                (number(speed, "speed_m_s")?, number(direction, "direction_deg")?)
            }
        };
        let thermo = match self.layout.thermo {
            Some((t, p)) => Some((number(t, "temperature_k")?, number(p, "pressure_pa")?)),
            None => None,
        };
        Ok((time, [altitude, a, b, 0.0], thermo))
    }

    /// One more row into the current group; `Some(instant)` when the row starts a new time.
    fn row(&mut self) -> Result<Option<WindInstant>, WindCsvError> {
        let line = self.line;
        let (time, [altitude, a, b, _], thermo) = match self.fast_values() {
            Some((time_range, v)) => {
                let time = self.row_time(line, time_range)?;
                let (altitude, (a, b)) = (
                    v[self.layout.altitude],
                    match self.layout.wind {
                        WindColumns::Components { u, v: v_column } => (v[u], v[v_column]),
                        WindColumns::Polar { speed, direction } => (v[speed], v[direction]),
                    },
                );
                (time, [altitude, a, b, 0.0], self.layout.thermo.map(|(t, p)| (v[t], v[p])))
            }
            None => self.checked_values(line)?,
        };
        let row_error = |message: String| WindCsvError::Row { source_name: self.source_name.clone(), line, message };
        let (a, b) = match self.layout.wind {
            WindColumns::Components { .. } => (a, b),
            WindColumns::Polar { .. } => {
                let (speed_m_s, direction_deg) = (a, b);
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
        let mut finished = None;
        let group = &mut self.group;
        if group.time != Some(time) {
            if let Some(previous) = group.time {
                // Times strictly increase, so only a time not after the previous one can repeat
                // an earlier one: the search runs once, on the error path (linear reading).
                if time <= previous {
                    let what =
                        if self.times.contains(time) || time == previous { "appears again" } else { "goes back" };
                    return Err(row_error(format!(
                        "time {} {what} after {} (rows of one time must be contiguous, times increasing)",
                        utc_text(time),
                        utc_text(previous)
                    )));
                }
                // The next profile most likely has as many samples as this one.
                let next = Group::with_capacity(group.altitude.len(), self.layout.thermo.is_some());
                let done = std::mem::replace(group, next);
                self.times.push(previous);
                finished = Some(done.finish(&self.layout, &self.source_name)?);
            }
            let group = &mut self.group;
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
        let group = &mut self.group;
        group.altitude.push(altitude);
        group.a.push(a);
        group.b.push(b);
        if let Some((t, p)) = thermo {
            group.temperature.push(t);
            group.pressure.push(p);
        }
        Ok(finished)
    }
}

impl<R: BufRead> Iterator for WindCsvReader<R> {
    type Item = Result<WindInstant, WindCsvError>;

    fn next(&mut self) -> Option<Self::Item> {
        if self.done {
            return None;
        }
        let result = loop {
            match self.next_line() {
                Ok(true) => {}
                Ok(false) => {
                    self.done = true;
                    self.group.time?;
                    break std::mem::take(&mut self.group).finish(&self.layout, &self.source_name);
                }
                Err(e) => break Err(e),
            }
            match self.row() {
                Ok(Some(instant)) => break Ok(instant),
                Ok(None) => {}
                Err(e) => break Err(e),
            }
        };
        self.done |= result.is_err();
        Some(result)
    }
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
    fn past_times_are_runs_of_equal_steps() {
        let at = |h: i64| DateTime::<Utc>::UNIX_EPOCH + chrono::TimeDelta::hours(h);
        let mut past = PastTimes::default();
        for h in [0, 6, 12, 18, 19, 20, 100] {
            past.push(at(h));
        }
        assert_eq!(past.runs.len(), 3, "{:?}", past.runs);
        for h in -1..=101 {
            assert_eq!(past.contains(at(h)), [0, 6, 12, 18, 19, 20, 100].contains(&h), "hour {h}");
        }
        assert!(!past.contains(at(3) + chrono::TimeDelta::nanoseconds(1)));
        let hourly = (0..87_600).fold(PastTimes::default(), |mut p, h| {
            p.push(at(h));
            p
        });
        assert_eq!((hourly.runs.len(), hourly.contains(at(50_000)), hourly.contains(at(87_600))), (1, true, false));
    }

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

    #[test]
    fn quoted_blank_padded_and_crlf_rows_read_as_plain_ones() {
        let plain = read_wind_csv(GOOD.as_bytes(), "w.csv").unwrap().0;
        let odd = "\u{feff}time,altitude_m,u_m_s,v_m_s\r\n\"2019-07-01T00:00:00Z\",\"0\",1.5,-2\r\n\r\n\
                   # between\n 2019-07-01T00:00:00Z , 1000 ,0.1, 0.30000000000000004\n\
                   2019-07-01T06:00:00+00:00,0,3,4\n2019-07-01T06:00:00Z,1000,5,6";
        let (series, comments) = read_wind_csv(odd.as_bytes(), "w.csv").unwrap();
        assert_eq!(series, plain);
        assert_eq!(comments, vec!["between".to_string()]);
        assert_eq!(
            message("time,altitude_m,u_m_s,v_m_s\n2019-07-01T00:00:00Z,0,\"x\",1\n"),
            "w.csv: line 2: `u_m_s` = `x` is not a finite number"
        );
        assert_eq!(
            message("time,altitude_m,u_m_s,v_m_s\n2019-07-01T00:00:00Z,0,1,1,\n"),
            "w.csv: line 2: expected 4 fields, found 5"
        );
        assert_eq!(
            message("time,altitude_m,u_m_s,v_m_s\n2019-07-01T00:00:00Z,0,1.5e,1\n"),
            "w.csv: line 2: `u_m_s` = `1.5e` is not a finite number"
        );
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
