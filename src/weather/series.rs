//! A wind time series: timestamped wind profiles at one site, as a mission replays them.
//!
//! The paper's long-duration analysis (§5.3) replays 124 ECMWF profiles of July 2019 (00, 06, 12
//! and 18 UTC). Each instant is a [`WindProfile`] (validated: finite, strictly increasing
//! altitudes, at least two samples, optional temperature and pressure); the series adds the UTC
//! valid times, strictly increasing with no duplicates.

use crate::physics::wind::WindProfile;
use chrono::{DateTime, Utc};
use thiserror::Error;

/// A series read as it goes (a file streamed in batches by the replay, so that a decade of hourly
/// profiles is never held at once): each instant, or the reader's error.
pub type InstantStream<'a> = dyn Iterator<Item = Result<WindInstant, StreamError>> + 'a;

/// A streamed series' reading error, boxed (the same type as a run's observer errors, which the
/// replay passes on alike).
pub type StreamError = Box<dyn std::error::Error + Send + Sync>;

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
        let range = TimeRange { from, to };
        let instants: Vec<WindInstant> = self.instants.iter().filter(|i| range.contains(i.time)).cloned().collect();
        if instants.is_empty() {
            return Err(range.empty());
        }
        Ok(Self { instants })
    }

    /// The instants, taking them (a replay moves them one at a time into its batches).
    pub fn into_instants(self) -> Vec<WindInstant> {
        self.instants
    }

    /// The lowest top altitude of all profiles, m: the series covers altitudes up to here.
    pub fn lowest_top_m(&self) -> f64 {
        self.instants.iter().map(|i| i.profile.top_altitude_m()).fold(f64::INFINITY, f64::min)
    }
}

/// `from ≤ time ≤ to`, either bound optional (`--from`/`--to`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct TimeRange {
    /// First time kept.
    pub from: Option<DateTime<Utc>>,
    /// Last time kept.
    pub to: Option<DateTime<Utc>>,
}

impl TimeRange {
    /// Whether `time` is in the range.
    pub fn contains(&self, time: DateTime<Utc>) -> bool {
        self.from.is_none_or(|f| time >= f) && self.to.is_none_or(|t| time <= t)
    }

    /// The error of a range that selects no profile.
    pub fn empty(&self) -> SeriesError {
        let show = |t: Option<DateTime<Utc>>| t.map_or("…".to_string(), crate::weather::time::utc_text);
        SeriesError::EmptyRange { from: show(self.from), to: show(self.to) }
    }
}

/// What the checks of a replay need to know of a series, gathered one profile at a time so that a
/// file too long to hold can be checked in a first pass: the whole file's count and
/// its first profile without temperature and pressure, and of the profiles in `range` their
/// count, time span, highest top and how many start above the ground.
#[derive(Debug, Clone, PartialEq)]
pub struct SeriesSurvey {
    /// The profiles kept (`--from`/`--to`).
    pub range: TimeRange,
    /// The ground altitude the bottoms are compared with, m.
    pub ground_altitude_m: f64,
    /// Profiles in the file.
    pub profiles: usize,
    /// The time of the file's first profile without temperature and pressure.
    pub first_without_thermo: Option<DateTime<Utc>>,
    /// Profiles in the range.
    pub selected: usize,
    /// First and last time in the range.
    pub span: Option<(DateTime<Utc>, DateTime<Utc>)>,
    /// Profiles in the range whose lowest sample is above the ground.
    pub above_ground: usize,
    /// The highest lowest sample among those, m (−∞ if none).
    pub highest_bottom_m: f64,
    /// The highest top of the profiles in the range, m (−∞ if none).
    pub highest_top_m: f64,
}

impl SeriesSurvey {
    /// An empty survey of the profiles in `range`, with the ground at `ground_altitude_m`.
    pub fn new(range: TimeRange, ground_altitude_m: f64) -> Self {
        Self {
            range,
            ground_altitude_m,
            profiles: 0,
            first_without_thermo: None,
            selected: 0,
            span: None,
            above_ground: 0,
            highest_bottom_m: f64::NEG_INFINITY,
            highest_top_m: f64::NEG_INFINITY,
        }
    }

    /// One more profile, in time order.
    pub fn add(&mut self, instant: &WindInstant) {
        self.profiles += 1;
        if self.first_without_thermo.is_none() && instant.profile.thermo().is_none() {
            self.first_without_thermo = Some(instant.time);
        }
        if !self.range.contains(instant.time) {
            return;
        }
        self.selected += 1;
        self.span = Some((self.span.map_or(instant.time, |s| s.0), instant.time));
        let bottom = instant.profile.bottom_altitude_m();
        if bottom > self.ground_altitude_m {
            self.above_ground += 1;
            self.highest_bottom_m = self.highest_bottom_m.max(bottom);
        }
        self.highest_top_m = self.highest_top_m.max(instant.profile.top_altitude_m());
    }

    /// The survey of every profile of `series`.
    pub fn of(series: &WindSeries, range: TimeRange, ground_altitude_m: f64) -> Self {
        let mut survey = Self::new(range, ground_altitude_m);
        series.instants().iter().for_each(|i| survey.add(i));
        survey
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

    #[test]
    fn a_survey_counts_the_range_and_the_profiles_above_the_ground() {
        let high = |hour: u32, bottom: f64, top: f64| WindInstant {
            profile: WindProfile::new(vec![bottom, top], vec![0.0; 2], vec![0.0; 2]).unwrap(),
            ..instant(hour)
        };
        let s = WindSeries::new(vec![high(0, 900.0, 5_000.0), high(6, 1_200.0, 9_000.0), high(12, 1_500.0, 7_000.0)])
            .unwrap();
        let range = TimeRange { from: Some(instant(6).time), to: None };
        let survey = SeriesSurvey::of(&s, range, 1_000.0);
        assert_eq!((survey.profiles, survey.selected, survey.above_ground), (3, 2, 2));
        assert_eq!(survey.span, Some((instant(6).time, instant(12).time)));
        assert_eq!((survey.highest_bottom_m, survey.highest_top_m), (1_500.0, 9_000.0));
        assert_eq!(survey.first_without_thermo, Some(instant(0).time), "the whole file, not only the range");
        let none = SeriesSurvey::of(&s, TimeRange { from: Some(instant(13).time), to: None }, 1_000.0);
        assert_eq!((none.selected, none.span, none.highest_top_m), (0, None, f64::NEG_INFINITY));
    }
}
