//! A payout schedule: the winch's payout rate by the altitude the top balloon has reached,
//! piecewise constant, written as text the way an operator would give it.
//!
//! `8000:3,15000:6,30000:5` pays out at 3 m/s until the top balloon reaches 8,000 m, then 6 m/s
//! until 15,000 m, then 5 m/s (and 5 m/s above the last altitude too: the last rate is held). The
//! winch changes between rates at its acceleration limit and never beyond its rate limit
//! ([`super::winch`]), so a schedule whose rate is above the winch's limit is refused rather than
//! silently clipped. Printing a schedule gives the text that parses back to it exactly (Rust's
//! shortest round-trip formatting of each number).

use super::winch::Winch;
use std::fmt;
use std::str::FromStr;
use thiserror::Error;

/// The most bands a schedule may have.
pub const MAX_BANDS: usize = 8;

/// One band: the rate up to a top-balloon altitude.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PayoutBand {
    /// The top balloon's altitude up to which the rate holds, m.
    pub top_altitude_m: f64,
    /// Payout rate, m/s (> 0).
    pub rate_m_s: f64,
}

/// A piecewise-constant payout rate by top-balloon altitude (1 to [`MAX_BANDS`] bands, altitudes
/// strictly increasing). `Copy`, so settings that hold one stay `Copy`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PayoutSchedule {
    bands: [PayoutBand; MAX_BANDS],
    len: usize,
}

/// A schedule that cannot be built or parsed.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ScheduleError {
    /// No band.
    #[error("a payout schedule needs at least one band `ALTITUDE_M:RATE_M_S`")]
    Empty,
    /// More than [`MAX_BANDS`] bands.
    #[error("a payout schedule has at most {maximum} bands, got {bands}")]
    TooManyBands {
        /// Bands given.
        bands: usize,
        /// [`MAX_BANDS`].
        maximum: usize,
    },
    /// A piece of the text that is not `ALTITUDE_M:RATE_M_S`, or not a valid band.
    #[error("payout schedule piece {index} `{piece}`: {problem}")]
    Piece {
        /// Its position, from 1.
        index: usize,
        /// The piece as written.
        piece: String,
        /// What is wrong with it.
        problem: String,
    },
    /// A rate above the winch's limit.
    #[error("payout schedule band {index} (up to {top_altitude_m} m) asks {rate_m_s} m/s, above the winch's limit of {limit_m_s} m/s")]
    AboveWinch {
        /// Its position, from 1.
        index: usize,
        /// Its altitude, m.
        top_altitude_m: f64,
        /// Its rate, m/s.
        rate_m_s: f64,
        /// The winch's limit, m/s.
        limit_m_s: f64,
    },
}

fn piece_error(index: usize, band: &PayoutBand, problem: String) -> ScheduleError {
    ScheduleError::Piece { index, piece: format!("{}:{}", band.top_altitude_m, band.rate_m_s), problem }
}

impl PayoutSchedule {
    /// The schedule of `bands` (checked: each altitude finite and above the previous one, each
    /// rate finite and > 0).
    pub fn new(bands: &[PayoutBand]) -> Result<Self, ScheduleError> {
        if bands.is_empty() {
            return Err(ScheduleError::Empty);
        }
        if bands.len() > MAX_BANDS {
            return Err(ScheduleError::TooManyBands { bands: bands.len(), maximum: MAX_BANDS });
        }
        let mut previous = f64::NEG_INFINITY;
        for (k, band) in bands.iter().enumerate() {
            let index = k + 1;
            if !band.top_altitude_m.is_finite() {
                return Err(piece_error(index, band, "the altitude must be a finite number of m".into()));
            }
            if band.top_altitude_m <= previous {
                return Err(piece_error(
                    index,
                    band,
                    format!("the altitude must be above the previous band's {previous} m"),
                ));
            }
            if !(band.rate_m_s.is_finite() && band.rate_m_s > 0.0) {
                return Err(piece_error(index, band, "the rate must be a finite number of m/s > 0".into()));
            }
            previous = band.top_altitude_m;
        }
        let mut all = [PayoutBand::default(); MAX_BANDS];
        all[..bands.len()].copy_from_slice(bands);
        Ok(Self { bands: all, len: bands.len() })
    }

    /// One rate everywhere (a band up to `top_altitude_m`).
    pub fn constant(rate_m_s: f64, top_altitude_m: f64) -> Result<Self, ScheduleError> {
        Self::new(&[PayoutBand { top_altitude_m, rate_m_s }])
    }

    /// The bands, lowest first.
    pub fn bands(&self) -> &[PayoutBand] {
        &self.bands[..self.len]
    }

    /// The band that holds a top balloon at `top_altitude_m` (the last above the last altitude).
    pub fn band_index(&self, top_altitude_m: f64) -> usize {
        self.bands().iter().position(|b| top_altitude_m < b.top_altitude_m).unwrap_or(self.len - 1)
    }

    /// The rate for a top balloon at `top_altitude_m`, m/s.
    pub fn rate_at_m_s(&self, top_altitude_m: f64) -> f64 {
        self.bands[self.band_index(top_altitude_m)].rate_m_s
    }

    /// The largest rate, m/s.
    pub fn max_rate_m_s(&self) -> f64 {
        self.bands().iter().map(|b| b.rate_m_s).fold(0.0, f64::max)
    }

    /// Refuses a rate above `winch`'s limit, naming the band.
    pub fn check_within(&self, winch: &Winch) -> Result<(), ScheduleError> {
        match self.bands().iter().position(|b| b.rate_m_s > winch.max_rate_m_s) {
            Some(k) => Err(ScheduleError::AboveWinch {
                index: k + 1,
                top_altitude_m: self.bands[k].top_altitude_m,
                rate_m_s: self.bands[k].rate_m_s,
                limit_m_s: winch.max_rate_m_s,
            }),
            None => Ok(()),
        }
    }

    /// The time to pay out from a top balloon at `from_m` to `to_m` if it climbed at the payout
    /// rate, s (what the duration bound of a lift-off estimates from).
    pub fn climb_time_s(&self, from_m: f64, to_m: f64) -> f64 {
        let mut t = 0.0;
        let mut low = from_m;
        for (k, band) in self.bands().iter().enumerate() {
            let high = if k + 1 == self.len { to_m } else { band.top_altitude_m.min(to_m) };
            if high > low {
                t += (high - low) / band.rate_m_s;
                low = high;
            }
        }
        t
    }
}

impl fmt::Display for PayoutSchedule {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (k, band) in self.bands().iter().enumerate() {
            if k > 0 {
                f.write_str(",")?;
            }
            write!(f, "{}:{}", band.top_altitude_m, band.rate_m_s)?;
        }
        Ok(())
    }
}

impl FromStr for PayoutSchedule {
    type Err = ScheduleError;

    /// Parses `ALTITUDE_M:RATE_M_S[,ALTITUDE_M:RATE_M_S…]` (spaces around the numbers allowed).
    fn from_str(text: &str) -> Result<Self, Self::Err> {
        if text.trim().is_empty() {
            return Err(ScheduleError::Empty);
        }
        let pieces: Vec<&str> = text.split(',').collect();
        if pieces.len() > MAX_BANDS {
            return Err(ScheduleError::TooManyBands { bands: pieces.len(), maximum: MAX_BANDS });
        }
        let mut bands = Vec::with_capacity(pieces.len());
        for (k, piece) in pieces.iter().enumerate() {
            let bad = |problem: String| ScheduleError::Piece { index: k + 1, piece: piece.to_string(), problem };
            let Some((altitude, rate)) = piece.split_once(':') else {
                return Err(bad("not ALTITUDE_M:RATE_M_S (no `:`)".into()));
            };
            let top_altitude_m = altitude
                .trim()
                .parse::<f64>()
                .map_err(|_| bad(format!("the altitude `{}` is not a number", altitude.trim())))?;
            let rate_m_s =
                rate.trim().parse::<f64>().map_err(|_| bad(format!("the rate `{}` is not a number", rate.trim())))?;
            bands.push(PayoutBand { top_altitude_m, rate_m_s });
        }
        Self::new(&bands).map_err(|e| match e {
            // Name the piece as written.
            ScheduleError::Piece { index, problem, .. } => {
                ScheduleError::Piece { index, piece: pieces[index - 1].to_string(), problem }
            }
            other => other,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_prints_and_looks_up_by_altitude() {
        let s: PayoutSchedule = "8000:3,15000:6,30000:5".parse().unwrap();
        assert_eq!(s.bands().len(), 3);
        assert_eq!((s.rate_at_m_s(1_500.0), s.rate_at_m_s(8_000.0), s.rate_at_m_s(29_999.0)), (3.0, 6.0, 5.0));
        // Above the last altitude the last rate holds.
        assert_eq!(s.rate_at_m_s(31_000.0), 5.0);
        assert_eq!(s.to_string(), "8000:3,15000:6,30000:5");
        let odd: PayoutSchedule = " 8123.25 : 2.75 , 30000:0.1".parse().unwrap();
        assert_eq!(odd.to_string().parse::<PayoutSchedule>().unwrap(), odd);
        assert_eq!(odd.to_string(), "8123.25:2.75,30000:0.1");
        // 6,560 m at 3 m/s, 7,000 m at 6 and 15,000 at 5.
        let t = s.climb_time_s(1_440.0, 30_000.0);
        assert!((t - (6_560.0 / 3.0 + 7_000.0 / 6.0 + 15_000.0 / 5.0)).abs() < 1e-9, "{t}");
    }

    #[test]
    fn errors_name_the_bad_piece() {
        let e = |t: &str| t.parse::<PayoutSchedule>().unwrap_err().to_string();
        assert!(e("8000:3,15000:x,30000:5").contains("piece 2 `15000:x`: the rate `x` is not a number"));
        assert!(e("8000:3,15000").contains("piece 2 `15000`: not ALTITUDE_M:RATE_M_S"));
        assert!(e("8000:3,7000:4").contains("piece 2 `7000:4`: the altitude must be above"));
        assert!(e("8000:-3").contains("piece 1 `8000:-3`: the rate must be"));
        assert!(e("8000:NaN").contains("piece 1"));
        assert!(e("inf:3").contains("piece 1 `inf:3`: the altitude must be a finite"));
        assert!(e("").contains("at least one band"));
        assert!(e("1:1,2:1,3:1,4:1,5:1,6:1,7:1,8:1,9:1").contains("at most 8 bands"));
        let s: PayoutSchedule = "8000:3,30000:12".parse().unwrap();
        let w = s.check_within(&Winch { max_rate_m_s: 10.0, max_acceleration_m_s2: 0.1 }).unwrap_err();
        assert!(w.to_string().contains("band 2 (up to 30000 m) asks 12 m/s, above the winch's limit of 10 m/s"), "{w}");
    }
}
