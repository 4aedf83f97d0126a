//! A wind time series: timestamped wind profiles at one site, as a mission replays them.
//!
//! The paper's long-duration analysis (§5.3) replays 124 ECMWF profiles of July 2019 (00, 06, 12
//! and 18 UTC). Each instant is a [`WindProfile`] (validated: finite, strictly increasing
//! altitudes, at least two samples, optional temperature and pressure); the series adds the UTC
//! valid times, strictly increasing with no duplicates.

use crate::physics::wind::WindProfile;
use chrono::{DateTime, Utc};
use thiserror::Error;

/// One profile at its valid time.
#[derive(Debug, Clone, PartialEq)]
pub struct WindInstant {
    /// Valid time, UTC.
    pub time: DateTime<Utc>,
    /// The profile.
    pub profile: WindProfile,
}

/// Why instants do not make a series.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum SeriesError {
    /// No instants.
    #[error("the wind series has no profiles")]
    Empty,
    /// Two instants at the same time.
    #[error("duplicate valid time {time}")]
    DuplicateTime {
        /// The time.
        time: DateTime<Utc>,
    },
    /// Times going backwards.
    #[error("valid times must increase: {previous} is followed by {next}")]
    UnsortedTime {
        /// The earlier time in the list.
        previous: DateTime<Utc>,
        /// The time that does not follow it.
        next: DateTime<Utc>,
    },
    /// A range that selects nothing.
    #[error("no profile between {from} and {to}")]
    EmptyRange {
        /// Start of the range.
        from: String,
        /// End of the range.
        to: String,
    },
}

/// A validated wind series.
#[derive(Debug, Clone, PartialEq)]
pub struct WindSeries {
    instants: Vec<WindInstant>,
}

impl WindSeries {
    /// A series of `instants`, strictly increasing in time.
    pub fn new(instants: Vec<WindInstant>) -> Result<Self, SeriesError> {
        if instants.is_empty() {
            return Err(SeriesError::Empty);
        }
        for pair in instants.windows(2) {
            let (previous, next) = (pair[0].time, pair[1].time);
            if next == previous {
                return Err(SeriesError::DuplicateTime { time: next });
            }
            if next < previous {
                return Err(SeriesError::UnsortedTime { previous, next });
            }
        }
        Ok(Self { instants })
    }

    /// The instants, in time order.
    pub fn instants(&self) -> &[WindInstant] {
        &self.instants
    }

    /// Number of instants.
    pub fn len(&self) -> usize {
        self.instants.len()
    }

    /// Never true: a series has at least one instant.
    pub fn is_empty(&self) -> bool {
        self.instants.is_empty()
    }

    /// First valid time.
    pub fn start(&self) -> DateTime<Utc> {
        self.instants[0].time
    }

    /// Last valid time.
    pub fn end(&self) -> DateTime<Utc> {
        self.instants[self.instants.len() - 1].time
    }

    /// The instants with `from ≤ time ≤ to` (either bound optional).
    pub fn between(&self, from: Option<DateTime<Utc>>, to: Option<DateTime<Utc>>) -> Result<Self, SeriesError> {
        let instants: Vec<WindInstant> = self
            .instants
            .iter()
            .filter(|i| from.is_none_or(|f| i.time >= f) && to.is_none_or(|t| i.time <= t))
            .cloned()
            .collect();
        if instants.is_empty() {
            let show = |t: Option<DateTime<Utc>>| t.map_or("…".to_string(), crate::weather::time::utc_text);
            return Err(SeriesError::EmptyRange { from: show(from), to: show(to) });
        }
        Ok(Self { instants })
    }

    /// The lowest top altitude of all profiles, m: the series covers altitudes up to here.
    pub fn lowest_top_m(&self) -> f64 {
        self.instants.iter().map(|i| i.profile.top_altitude_m()).fold(f64::INFINITY, f64::min)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use chrono::TimeZone;

    fn instant(hour: u32) -> WindInstant {
        WindInstant {
            time: Utc.with_ymd_and_hms(2019, 7, 1, hour, 0, 0).unwrap(),
            profile: WindProfile::new(vec![0.0, 1.0], vec![0.0; 2], vec![0.0; 2]).unwrap(),
        }
    }

    #[test]
    fn validates_times() {
        assert_eq!(WindSeries::new(vec![]), Err(SeriesError::Empty));
        let dup = WindSeries::new(vec![instant(0), instant(6), instant(6)]);
        assert_eq!(dup.unwrap_err().to_string(), "duplicate valid time 2019-07-01 06:00:00 UTC");
        let back = WindSeries::new(vec![instant(6), instant(0)]);
        assert_eq!(
            back.unwrap_err().to_string(),
            "valid times must increase: 2019-07-01 06:00:00 UTC is followed by 2019-07-01 00:00:00 UTC"
        );
        let s = WindSeries::new(vec![instant(0), instant(6), instant(12)]).unwrap();
        assert_eq!(s.between(Some(instant(6).time), None).unwrap().len(), 2);
        assert!(s.between(Some(instant(13).time), None).is_err());
    }
}
