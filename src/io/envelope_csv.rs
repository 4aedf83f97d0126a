//! The wind-envelope CSV format.
//!
//! ```text
//! # free comment lines (provenance)
//! # notice: text shown to users wherever the envelope is used
//! # quantile-scale: p70 = 0.508
//! altitude_m,max_speed_m_s,direction_deg
//! 1440,10.0,270
//! ```
//! Lines starting with `#` are comments; two kinds carry meaning: `# notice:` (shown beside
//! every result computed from the envelope, e.g. that it is reconstructed and not ECMWF data) and
//! `# quantile-scale: NAME = FACTOR` (the quantile curve NAME is the maximum curve times FACTOR).
//! Then a header with exactly the three columns, then one row per altitude, increasing.

use crate::weather::envelope::{EnvelopeError, QuantileScale, WindEnvelope};
use std::io::Read;
use std::path::Path;
use thiserror::Error;

/// The columns of an envelope file, in order.
pub const ENVELOPE_COLUMNS: [&str; 3] = ["altitude_m", "max_speed_m_s", "direction_deg"];

/// An envelope file that cannot be read.
#[derive(Debug, Error)]
pub enum EnvelopeFileError {
    /// The file cannot be opened or read.
    #[error("{source_name}: cannot read: {error}")]
    Io {
        /// The file.
        source_name: String,
        /// The system error.
        error: std::io::Error,
    },
    /// The header is not the three expected columns.
    #[error("{source_name}: line {line}: header must be `altitude_m,max_speed_m_s,direction_deg`, found `{found}`")]
    Header {
        /// The file.
        source_name: String,
        /// Line number, 1-based.
        line: u64,
        /// The header found.
        found: String,
    },
    /// A row that does not parse.
    #[error("{source_name}: line {line}: {message}")]
    Row {
        /// The file.
        source_name: String,
        /// Line number, 1-based.
        line: u64,
        /// What is wrong.
        message: String,
    },
    /// A `# quantile-scale:` line that does not parse.
    #[error("{source_name}: line {line}: `{text}` is not `# quantile-scale: NAME = FACTOR`")]
    Directive {
        /// The file.
        source_name: String,
        /// Line number, 1-based.
        line: u64,
        /// The line.
        text: String,
    },
    /// The values do not make a valid envelope.
    #[error("{source_name}: {error}")]
    Invalid {
        /// The file.
        source_name: String,
        /// Why.
        error: EnvelopeError,
    },
}

/// An envelope with the notices of its file.
#[derive(Debug, Clone, PartialEq)]
pub struct EnvelopeFile {
    /// The envelope.
    pub envelope: WindEnvelope,
    /// `# notice:` lines, to show users beside any result.
    pub notices: Vec<String>,
}

/// Reads an envelope file from `path`.
///
/// # Example
/// ```
/// let file = stratotether::io::envelope_csv::read_envelope_path(
///     "scenarios/wind/siziwangqi-2019-07-envelope.csv".as_ref(),
/// )?;
/// assert!(!file.notices.is_empty(), "the bundled envelope says it is reconstructed");
/// assert!(file.envelope.quantile_scales().iter().any(|q| q.name == "p90"));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn read_envelope_path(path: &Path) -> Result<EnvelopeFile, EnvelopeFileError> {
    let source_name = path.display().to_string();
    let file =
        std::fs::File::open(path).map_err(|error| EnvelopeFileError::Io { source_name: source_name.clone(), error })?;
    read_envelope(file, &source_name)
}

/// Reads an envelope from `reader`; `source_name` names it in errors.
pub fn read_envelope(mut reader: impl Read, source_name: &str) -> Result<EnvelopeFile, EnvelopeFileError> {
    let name = || source_name.to_string();
    let mut text = String::new();
    reader.read_to_string(&mut text).map_err(|error| EnvelopeFileError::Io { source_name: name(), error })?;

    let mut notices = Vec::new();
    let mut scales = Vec::new();
    for (index, line) in text.lines().enumerate() {
        let Some(comment) = line.trim_start().strip_prefix('#') else {
            continue;
        };
        let comment = comment.trim();
        if let Some(notice) = comment.strip_prefix("notice:") {
            notices.push(notice.trim().to_string());
        } else if let Some(rest) = comment.strip_prefix("quantile-scale:") {
            let bad =
                || EnvelopeFileError::Directive { source_name: name(), line: index as u64 + 1, text: line.to_string() };
            let (key, value) = rest.split_once('=').ok_or_else(bad)?;
            let scale: f64 = value.trim().parse().map_err(|_| bad())?;
            let key = key.trim();
            if key.is_empty() {
                return Err(bad());
            }
            scales.push(QuantileScale { name: key.to_string(), scale });
        }
    }

    let mut csv = csv::ReaderBuilder::new().comment(Some(b'#')).trim(csv::Trim::All).from_reader(text.as_bytes());
    let header = csv.headers().map_err(|e| row_error(source_name, &e))?.clone();
    if header.iter().collect::<Vec<_>>() != ENVELOPE_COLUMNS {
        let line = header.position().map_or(1, |p| p.line());
        return Err(EnvelopeFileError::Header {
            source_name: name(),
            line,
            found: header.iter().collect::<Vec<_>>().join(","),
        });
    }
    let mut columns: [Vec<f64>; 3] = Default::default();
    for record in csv.records() {
        let record = record.map_err(|e| row_error(source_name, &e))?;
        let line = record.position().map_or(0, |p| p.line());
        for (i, column) in ENVELOPE_COLUMNS.iter().enumerate() {
            let field = record.get(i).unwrap_or("");
            let value = field.parse::<f64>().ok().filter(|v| v.is_finite()).ok_or_else(|| EnvelopeFileError::Row {
                source_name: name(),
                line,
                message: format!("`{column}` = `{field}` is not a finite number"),
            })?;
            columns[i].push(value);
        }
    }
    let [altitude_m, max_speed_m_s, direction_deg] = columns;
    let envelope = WindEnvelope::new(altitude_m, max_speed_m_s, direction_deg, scales)
        .map_err(|error| EnvelopeFileError::Invalid { source_name: name(), error })?;
    Ok(EnvelopeFile { envelope, notices })
}

fn row_error(source_name: &str, error: &csv::Error) -> EnvelopeFileError {
    let line = error.position().map_or(0, |p| p.line());
    let message = match error.kind() {
        csv::ErrorKind::UnequalLengths { expected_len, len, .. } => {
            format!("expected {expected_len} fields, found {len}")
        }
        _ => error.to_string(),
    };
    EnvelopeFileError::Row { source_name: source_name.to_string(), line, message }
}

#[cfg(test)]
mod tests {
    use super::*;

    const GOOD: &str = "# made up\n# notice: not real\n# quantile-scale: p90 = 0.745\naltitude_m,max_speed_m_s,direction_deg\n0,10,270\n1000, 20 ,90\n";

    #[test]
    fn reads_values_notices_and_scales() {
        let file = read_envelope(GOOD.as_bytes(), "e.csv").unwrap();
        assert_eq!(file.notices, vec!["not real".to_string()]);
        assert_eq!(file.envelope.altitudes_m(), &[0.0, 1000.0]);
        assert_eq!(file.envelope.max_speeds_m_s(), &[10.0, 20.0]);
        assert_eq!(file.envelope.quantile_scales()[0].scale, 0.745);
    }

    fn message(text: &str) -> String {
        read_envelope(text.as_bytes(), "e.csv").unwrap_err().to_string()
    }

    #[test]
    fn errors_name_the_file_line_and_value() {
        assert_eq!(
            message("altitude_m,speed,direction_deg\n0,1,2\n"),
            "e.csv: line 1: header must be `altitude_m,max_speed_m_s,direction_deg`, found `altitude_m,speed,direction_deg`"
        );
        assert_eq!(
            message("altitude_m,max_speed_m_s,direction_deg\n0,1,2\n10,x,2\n"),
            "e.csv: line 3: `max_speed_m_s` = `x` is not a finite number"
        );
        assert_eq!(
            message("altitude_m,max_speed_m_s,direction_deg\n0,1,2\n10,NaN,2\n"),
            "e.csv: line 3: `max_speed_m_s` = `NaN` is not a finite number"
        );
        assert_eq!(
            message("altitude_m,max_speed_m_s,direction_deg\n0,1,2\n10,2\n"),
            "e.csv: line 3: expected 3 fields, found 2"
        );
        assert_eq!(
            message("altitude_m,max_speed_m_s,direction_deg\n10,1,2\n0,1,2\n"),
            "e.csv: wind profile altitudes must increase strictly: 10 m is followed by 0 m"
        );
        assert_eq!(
            message("# quantile-scale: p90 0.7\naltitude_m,max_speed_m_s,direction_deg\n0,1,2\n10,1,2\n"),
            "e.csv: line 1: `# quantile-scale: p90 0.7` is not `# quantile-scale: NAME = FACTOR`"
        );
        assert_eq!(message(""), "e.csv: line 1: header must be `altitude_m,max_speed_m_s,direction_deg`, found ``");
        assert_eq!(
            message("altitude_m,max_speed_m_s,direction_deg\n0,1,2\n"),
            "e.csv: a wind profile needs at least two altitude samples, got 1"
        );
    }
}
