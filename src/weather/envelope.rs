//! A wind envelope: the maximum wind speed and mean direction against altitude for a site and
//! season, with the scale factors that turn the maximum curve into the quantile curves.
//!
//! The paper designs for the maximum curve of its month with the mean direction (§2.1, Fig. 4)
//! and checks the 70/80/90 % curves (Table 3). docs/model.md §9 gives the envelope reconstructed for
//! the paper's site and the quantile curves as the maximum curve scaled by 0.508, 0.610 and
//! 0.745. A level of the envelope is the maximum curve scaled by one factor.

use crate::physics::wind::{WindProfile, WindProfileError, MAX_PLAUSIBLE_WIND_M_S};
use std::fmt;
use std::str::FromStr;
use thiserror::Error;

/// A named quantile curve of the envelope: the maximum curve times `scale`.
#[derive(Debug, Clone, PartialEq)]
pub struct QuantileScale {
    /// Name, `p` and the percentage: `p70`, `p80`, `p90`.
    pub name: String,
    /// Factor on the maximum speed, dimensionless, in (0, 1].
    pub scale: f64,
}

/// Why an envelope is not valid.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum EnvelopeError {
    /// The samples do not make a wind profile.
    #[error(transparent)]
    Profile(#[from] WindProfileError),
    /// A negative maximum speed.
    #[error("maximum speed {speed_m_s} m/s at {altitude_m} m is negative")]
    NegativeSpeed {
        /// The speed, m/s.
        speed_m_s: f64,
        /// Its altitude, m.
        altitude_m: f64,
    },
    /// Two quantile scales of one name.
    #[error("quantile scale `{name}` is given twice ({first} and {second})")]
    DuplicateScale {
        /// Its name.
        name: String,
        /// The first value.
        first: f64,
        /// The second value.
        second: f64,
    },
    /// Quantile scales that do not increase with the quantile (`p70` must be below `p90`).
    #[error(
        "quantile scales must increase with the quantile: `{lower}` = {lower_scale} but `{higher}` = {higher_scale}"
    )]
    ScalesNotIncreasing {
        /// The lower quantile's name.
        lower: String,
        /// Its scale.
        lower_scale: f64,
        /// The higher quantile's name.
        higher: String,
        /// Its scale, not above the lower one's.
        higher_scale: f64,
    },
    /// A level factor that is not a finite number ≥ 0, or that would make winds faster than any
    /// atmosphere has ([`MAX_PLAUSIBLE_WIND_M_S`]).
    #[error(
        "wind scale {scale:?} must be a number from 0 to {max_scale:.3} on this envelope (×{max_scale:.3} takes its \
         fastest wind, {max_speed_m_s} m/s at {altitude_m} m, to the plausible {MAX_PLAUSIBLE_WIND_M_S} m/s)"
    )]
    ScaleOutOfRange {
        /// The factor asked for, dimensionless.
        scale: f64,
        /// The largest factor allowed, dimensionless.
        max_scale: f64,
        /// The envelope's fastest maximum wind, m/s.
        max_speed_m_s: f64,
        /// Its altitude, m.
        altitude_m: f64,
    },
    /// A quantile scale outside (0, 1].
    #[error("quantile scale `{name}` = {scale} must be in (0, 1]")]
    BadScale {
        /// Its name.
        name: String,
        /// Its value.
        scale: f64,
    },
}

/// A wind envelope (docs/model.md §9).
#[derive(Debug, Clone, PartialEq)]
pub struct WindEnvelope {
    altitude_m: Vec<f64>,
    max_speed_m_s: Vec<f64>,
    direction_deg: Vec<f64>,
    quantile_scales: Vec<QuantileScale>,
    max_profile: WindProfile,
}

impl WindEnvelope {
    /// An envelope from altitude samples (m, increasing), maximum speeds (m/s) and mean
    /// meteorological directions (degrees FROM), with its quantile scales.
    pub fn new(
        altitude_m: Vec<f64>,
        max_speed_m_s: Vec<f64>,
        direction_deg: Vec<f64>,
        quantile_scales: Vec<QuantileScale>,
    ) -> Result<Self, EnvelopeError> {
        let max_profile = WindProfile::from_speed_direction(altitude_m.clone(), &max_speed_m_s, &direction_deg)?;
        if let Some((s, h)) = max_speed_m_s.iter().zip(&altitude_m).find(|(s, _)| **s < 0.0) {
            return Err(EnvelopeError::NegativeSpeed { speed_m_s: *s, altitude_m: *h });
        }
        if let Some(q) = quantile_scales.iter().find(|q| !(q.scale > 0.0 && q.scale <= 1.0)) {
            return Err(EnvelopeError::BadScale { name: q.name.clone(), scale: q.scale });
        }
        for (k, q) in quantile_scales.iter().enumerate() {
            if let Some(first) = quantile_scales[..k].iter().find(|p| p.name == q.name) {
                let (first, second) = (first.scale, q.scale);
                return Err(EnvelopeError::DuplicateScale { name: q.name.clone(), first, second });
            }
        }
        // `pNN` names are quantiles: their scales must grow with NN.
        let mut ranked: Vec<(u32, &QuantileScale)> =
            quantile_scales.iter().filter_map(|q| Some((q.name.strip_prefix('p')?.parse().ok()?, q))).collect();
        ranked.sort_by_key(|(rank, _)| *rank);
        for pair in ranked.windows(2) {
            let ((_, lower), (_, higher)) = (pair[0], pair[1]);
            if higher.scale <= lower.scale {
                return Err(EnvelopeError::ScalesNotIncreasing {
                    lower: lower.name.clone(),
                    lower_scale: lower.scale,
                    higher: higher.name.clone(),
                    higher_scale: higher.scale,
                });
            }
        }
        Ok(Self { altitude_m, max_speed_m_s, direction_deg, quantile_scales, max_profile })
    }

    /// Altitude samples, m.
    pub fn altitudes_m(&self) -> &[f64] {
        &self.altitude_m
    }

    /// Maximum speeds, m/s.
    pub fn max_speeds_m_s(&self) -> &[f64] {
        &self.max_speed_m_s
    }

    /// Mean directions, degrees FROM.
    pub fn directions_deg(&self) -> &[f64] {
        &self.direction_deg
    }

    /// The named quantile scales.
    pub fn quantile_scales(&self) -> &[QuantileScale] {
        &self.quantile_scales
    }

    /// The maximum curve with the mean direction.
    pub fn max_profile(&self) -> &WindProfile {
        &self.max_profile
    }

    /// The maximum curve scaled by `scale`, with the mean direction; `scale` within
    /// [0, [`max_scale`](Self::max_scale)] (see [`checked_profile`](Self::checked_profile)).
    pub fn profile(&self, scale: f64) -> WindProfile {
        self.max_profile.scaled(scale)
    }

    /// The largest level factor whose winds stay within [`MAX_PLAUSIBLE_WIND_M_S`], with the
    /// envelope's fastest wind and its altitude (∞ for a calm envelope).
    pub fn max_scale(&self) -> (f64, f64, f64) {
        let (speed, altitude) = self
            .max_speed_m_s
            .iter()
            .zip(&self.altitude_m)
            .fold((0.0, self.altitude_m[0]), |best, (&s, &h)| if s > best.0 { (s, h) } else { best });
        (MAX_PLAUSIBLE_WIND_M_S / speed, speed, altitude)
    }

    /// The maximum curve scaled by `scale`, refused unless `scale` is a finite number from 0 to
    /// [`max_scale`](Self::max_scale): an `--envelope 1e6` would make winds no atmosphere has.
    pub fn checked_profile(&self, scale: f64) -> Result<WindProfile, EnvelopeError> {
        let (max_scale, max_speed_m_s, altitude_m) = self.max_scale();
        if !(scale.is_finite() && scale >= 0.0 && scale <= max_scale) {
            return Err(EnvelopeError::ScaleOutOfRange { scale, max_scale, max_speed_m_s, altitude_m });
        }
        Ok(self.profile(scale))
    }

    /// The factor on the maximum curve for `level`, if the envelope defines it.
    pub fn scale_of(&self, level: &EnvelopeLevel) -> Option<f64> {
        match level {
            EnvelopeLevel::Max => Some(1.0),
            EnvelopeLevel::Scale(s) => Some(*s),
            EnvelopeLevel::Quantile(name) => self.quantile_scales.iter().find(|q| &q.name == name).map(|q| q.scale),
        }
    }
}

/// A level of the envelope: `max`, a named quantile (`p90`), or a plain scale factor (`0.85`).
#[derive(Debug, Clone, PartialEq)]
pub enum EnvelopeLevel {
    /// The maximum curve.
    Max,
    /// A named quantile curve of the envelope file.
    Quantile(String),
    /// The maximum curve times this factor.
    Scale(f64),
}

impl fmt::Display for EnvelopeLevel {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Max => write!(f, "max"),
            Self::Quantile(name) => write!(f, "{name}"),
            Self::Scale(s) => write!(f, "{s}"),
        }
    }
}

/// An envelope level that does not parse.
#[derive(Debug, Clone, PartialEq, Error)]
#[error("envelope level `{0}` is not `max`, a quantile such as `p90`, or a positive scale factor such as `0.85`")]
pub struct BadLevel(pub String);

impl FromStr for EnvelopeLevel {
    type Err = BadLevel;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let t = s.trim();
        if t.eq_ignore_ascii_case("max") {
            return Ok(Self::Max);
        }
        if let Some(rest) = t.strip_prefix('p') {
            if !rest.is_empty() && rest.chars().all(|c| c.is_ascii_digit()) {
                return Ok(Self::Quantile(t.to_string()));
            }
        }
        match t.parse::<f64>() {
            Ok(v) if v.is_finite() && v >= 0.0 => Ok(Self::Scale(v)),
            _ => Err(BadLevel(s.to_string())),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn small() -> WindEnvelope {
        WindEnvelope::new(
            vec![0.0, 10_000.0],
            vec![10.0, 50.0],
            vec![270.0, 270.0],
            vec![QuantileScale { name: "p90".into(), scale: 0.745 }],
        )
        .unwrap()
    }

    #[test]
    fn levels_parse_and_resolve() {
        let e = small();
        for (text, scale) in [("max", 1.0), ("p90", 0.745), ("0.5", 0.5)] {
            let level: EnvelopeLevel = text.parse().unwrap();
            assert_eq!(e.scale_of(&level), Some(scale));
        }
        assert_eq!(e.scale_of(&"p70".parse().unwrap()), None);
        assert!("fast".parse::<EnvelopeLevel>().is_err());
        assert!("-1".parse::<EnvelopeLevel>().is_err());
        assert!((e.profile(0.5).wind_m_s(10_000.0).x - 25.0).abs() < 1e-12);
    }

    #[test]
    fn rejects_bad_envelopes() {
        let neg = WindEnvelope::new(vec![0.0, 1.0], vec![1.0, -1.0], vec![0.0, 0.0], vec![]);
        assert!(matches!(neg, Err(EnvelopeError::NegativeSpeed { .. })));
        let scale = WindEnvelope::new(
            vec![0.0, 1.0],
            vec![1.0, 1.0],
            vec![0.0, 0.0],
            vec![QuantileScale { name: "p9".into(), scale: 1.5 }],
        );
        assert!(matches!(scale, Err(EnvelopeError::BadScale { .. })));
        let scales = |pairs: &[(&str, f64)]| {
            let scales = pairs.iter().map(|(name, scale)| QuantileScale { name: name.to_string(), scale: *scale });
            WindEnvelope::new(vec![0.0, 1.0], vec![1.0, 1.0], vec![0.0, 0.0], scales.collect())
        };
        assert!(matches!(
            scales(&[("p90", 0.745), ("p90", 0.5)]),
            Err(EnvelopeError::DuplicateScale { first: 0.745, second: 0.5, .. })
        ));
        assert!(matches!(
            scales(&[("p90", 0.5), ("p70", 0.8)]),
            Err(EnvelopeError::ScalesNotIncreasing { lower_scale: 0.8, higher_scale: 0.5, .. })
        ));
        assert!(scales(&[("p90", 0.745), ("p70", 0.508), ("p80", 0.61)]).is_ok());
    }

    #[test]
    fn a_level_beyond_the_plausible_wind_is_refused() {
        let e = small();
        assert_eq!(e.max_scale(), (5.0, 50.0, 10_000.0));
        assert!(e.checked_profile(5.0).is_ok());
        for scale in [5.000001, 1e300, f64::INFINITY, f64::NAN, -1.0] {
            let error = e.checked_profile(scale).unwrap_err();
            assert!(matches!(error, EnvelopeError::ScaleOutOfRange { max_scale: 5.0, .. }), "{error}");
        }
    }
}
