//! The one time format of every table, message and file name the program writes: RFC 3339 in
//! UTC with a `Z`, to the minute when the seconds are zero (`2019-07-01T06:00Z`), else to the
//! second (`2019-07-01T06:00:30Z`). The records of the logs (the MCAP messages and events, the
//! replay CSV, the replay's JSON instants) always carry the seconds, as RFC 3339 asks
//! (`2019-07-01T06:00:00Z`, [`utc_rfc3339`]), so that every record of a log has the same width and
//! parses as RFC 3339 everywhere. The readers accept both and every RFC 3339 form.

use chrono::{DateTime, SecondsFormat, Timelike, Utc};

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
