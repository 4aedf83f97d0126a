//! The one time format of every table, message and file name the program writes: RFC 3339 in
//! UTC with a `Z`, to the minute when the seconds are zero (`2019-07-01T06:00Z`), else to the
//! second (`2019-07-01T06:00:30Z`). The readers accept this and every RFC 3339 form.

use chrono::{DateTime, Timelike, Utc};

/// `time` as `2019-07-01T06:00Z` (or `…T06:00:30Z` when it has seconds).
pub fn utc_text(time: DateTime<Utc>) -> String {
    if time.second() == 0 && time.nanosecond() == 0 {
        time.format("%Y-%m-%dT%H:%MZ").to_string()
    } else {
        time.format("%Y-%m-%dT%H:%M:%SZ").to_string()
    }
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
}
