//! The one time format of every table, message and file name the program writes: RFC 3339 in
//! UTC with a `Z`, to the minute when the seconds are zero (`2019-07-01T06:00Z`), else to the
//! second (`2019-07-01T06:00:30Z`). The records of the logs (the MCAP messages and events, the
//! replay CSV, the replay's JSON instants) always carry the seconds, as RFC 3339 asks
//! (`2019-07-01T06:00:00Z`, [`utc_rfc3339`]), so that every record of a log has the same width and
//! parses as RFC 3339 everywhere. The readers accept both and every RFC 3339 form, and the
//! options a user types (`--from`, `--every`) are parsed here too, so that every front reads them
//! alike.

use chrono::{DateTime, NaiveDate, NaiveDateTime, NaiveTime, SecondsFormat, TimeDelta, Timelike, Utc};
use thiserror::Error;

/// A time or span a user typed that is not one.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
pub enum TimeTextError {
    /// Not a UTC time.
    #[error("`{0}` is not a UTC time such as 2019-07-01T00:00Z")]
    Time(String),
    /// Not a span.
    #[error("`{0}` is not a span such as 6h, 30m, 1d or 3600s")]
    Span(String),
    /// A span beyond ten thousand years.
    #[error("`{0}`: the span is too long (at most 3,652,500 days)")]
    SpanTooLong(String),
    /// A span of zero or less.
    #[error("`{0}`: the span must be positive")]
    SpanNotPositive(String),
}

/// Parses a UTC time: RFC 3339 (`2019-07-01T00:00:00Z`), or without seconds
/// (`2019-07-01T00:00Z`), or a date (`2019-07-01`).
pub fn parse_utc(text: &str) -> Result<DateTime<Utc>, TimeTextError> {
    let t = text.trim();
    if let Ok(d) = DateTime::parse_from_rfc3339(t) {
        return Ok(d.with_timezone(&Utc));
    }
    let bare = t.trim_end_matches('Z').trim_end_matches("+00:00");
    for format in ["%Y-%m-%dT%H:%M", "%Y-%m-%d %H:%M", "%Y-%m-%dT%H:%M:%S"] {
        if let Ok(n) = NaiveDateTime::parse_from_str(bare, format) {
            return Ok(n.and_utc());
        }
    }
    if let Ok(d) = NaiveDate::parse_from_str(bare, "%Y-%m-%d") {
        return Ok(d.and_time(NaiveTime::MIN).and_utc());
    }
    Err(TimeTextError::Time(text.to_string()))
}

/// Parses a time span: `6h`, `30m`, `1d`, `3600s`.
pub fn parse_span(text: &str) -> Result<TimeDelta, TimeTextError> {
    let t = text.trim();
    let split = t.find(|c: char| !c.is_ascii_digit()).unwrap_or(t.len());
    let (number, unit) = t.split_at(split);
    let n: i64 = number.parse().map_err(|_| TimeTextError::Span(text.to_string()))?;
    let span = match unit {
        "s" => TimeDelta::try_seconds(n),
        "m" | "min" => TimeDelta::try_minutes(n),
        "h" => TimeDelta::try_hours(n),
        "d" => TimeDelta::try_days(n),
        _ => return Err(TimeTextError::Span(text.to_string())),
    };
    // Ten thousand years is beyond any wind series (and beyond the times chrono represents).
    let span =
        span.filter(|s| s.num_days() <= 3_652_500).ok_or_else(|| TimeTextError::SpanTooLong(text.to_string()))?;
    if span <= TimeDelta::zero() {
        return Err(TimeTextError::SpanNotPositive(text.to_string()));
    }
    Ok(span)
}

/// `time` as `2019-07-01T06:00Z` (or `…T06:00:30Z` when it has seconds).
pub fn utc_text(time: DateTime<Utc>) -> String {
    if time.second() == 0 && time.nanosecond() == 0 {
        time.format("%Y-%m-%dT%H:%MZ").to_string()
    } else {
        time.format("%Y-%m-%dT%H:%M:%SZ").to_string()
    }
}

/// `time` as `2019-07-01T06:00:00Z` (fractions of a second only when it has them), the time of
/// every log record.
pub fn utc_rfc3339(time: DateTime<Utc>) -> String {
    time.to_rfc3339_opts(SecondsFormat::AutoSi, true)
}

#[cfg(test)]
mod tests {
    use super::*;
    use chrono::TimeZone;

    #[test]
    fn minutes_unless_there_are_seconds() {
        assert_eq!(utc_text(Utc.with_ymd_and_hms(2019, 7, 1, 6, 0, 0).unwrap()), "2019-07-01T06:00Z");
        assert_eq!(utc_text(Utc.with_ymd_and_hms(2019, 7, 1, 6, 0, 30).unwrap()), "2019-07-01T06:00:30Z");
    }

    #[test]
    fn log_records_always_carry_the_seconds_and_a_z() {
        let t = Utc.with_ymd_and_hms(2019, 7, 1, 6, 0, 0).unwrap();
        assert_eq!(utc_rfc3339(t), "2019-07-01T06:00:00Z");
        assert_eq!(utc_rfc3339(t + chrono::Duration::milliseconds(500)), "2019-07-01T06:00:00.500Z");
    }
}
