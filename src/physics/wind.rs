//! One vertical wind profile: horizontal wind against geometric altitude.
//!
//! The paper's model takes the wind as a function of altitude only (§3.1: the dynamic pressures of
//! Eqs. 5 and 7 use the wind at the altitude of the balloon or tether element). docs/model.md §1 fixes
//! the interpolation: the components u (toward east) and v (toward north) are interpolated
//! linearly in geometric altitude, never speed and direction; below the lowest sample the lowest
//! sample's wind holds; above the highest sample there is no wind data, and a solve whose top
//! balloon is above it is refused by the caller. A profile may also carry air temperature and
//! pressure at the same altitudes (ERA5 does), so that density can come from the data.
//!
//! Every profile is bounded, whatever made it (a reader, the synthetic month, an envelope level):
//! at most [`MAX_PROFILE_SAMPLES`] samples, altitudes within [`PROFILE_ALTITUDE_RANGE_M`], and no
//! wind faster than [`MAX_PLAUSIBLE_WIND_M_S`]; beyond them is a mistake in the data, refused
//! with the value and its altitude before any solve.

use nalgebra::Vector3;
use thiserror::Error;

/// Why a set of samples is not a valid wind profile.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum WindProfileError {
    /// Fewer than two altitude samples.
    #[error("a wind profile needs at least two altitude samples, got {count}")]
    TooFewSamples {
        /// Number of samples given.
        count: usize,
    },
    /// More samples than a profile may have ([`MAX_PROFILE_SAMPLES`]).
    #[error("a wind profile has {count} altitude samples, more than the {max} allowed")]
    TooManySamples {
        /// Number of samples given.
        count: usize,
        /// The bound, [`MAX_PROFILE_SAMPLES`].
        max: usize,
    },
    /// An altitude outside [`PROFILE_ALTITUDE_RANGE_M`].
    #[error(
        "wind profile altitude {altitude_m} m is outside {} … {} m",
        PROFILE_ALTITUDE_RANGE_M.0,
        PROFILE_ALTITUDE_RANGE_M.1
    )]
    AltitudeOutOfRange {
        /// The altitude, m.
        altitude_m: f64,
    },
    /// Columns of different lengths.
    #[error("wind profile column `{column}` has {found} values, expected {expected}")]
    LengthMismatch {
        /// Column name.
        column: &'static str,
        /// Values found.
        found: usize,
        /// Values expected (the number of altitudes).
        expected: usize,
    },
    /// A NaN or infinite value.
    #[error("wind profile column `{column}` has a non-finite value {value} at altitude {altitude_m} m")]
    NonFinite {
        /// Column name.
        column: &'static str,
        /// The bad value.
        value: f64,
        /// Altitude of the sample, m (NaN if the altitude itself is bad).
        altitude_m: f64,
    },
    /// Altitudes not strictly increasing.
    #[error("wind profile altitudes must increase strictly: {previous_m} m is followed by {next_m} m")]
    UnsortedAltitude {
        /// The earlier altitude, m.
        previous_m: f64,
        /// The altitude that does not exceed it, m.
        next_m: f64,
    },
    /// A wind faster than any atmosphere has ([`MAX_PLAUSIBLE_WIND_M_S`]): a unit or scaling
    /// mistake in the data, refused before it reaches a solve.
    #[error(
        "wind speed {speed_m_s:?} m/s at altitude {altitude_m} m is beyond the plausible {MAX_PLAUSIBLE_WIND_M_S} m/s \
         (no atmosphere has it: a unit or scaling mistake?)"
    )]
    Implausible {
        /// The speed |w| = √(u² + v²), m/s.
        speed_m_s: f64,
        /// Altitude of the sample, m.
        altitude_m: f64,
    },
    /// A non-positive temperature or pressure.
    #[error("wind profile column `{column}` must be positive, got {value} at altitude {altitude_m} m")]
    NonPositive {
        /// Column name.
        column: &'static str,
        /// The bad value.
        value: f64,
        /// Altitude of the sample, m.
        altitude_m: f64,
    },
}

/// The fastest horizontal wind a profile may carry, m/s. The strongest jet streams measured are
/// near 110 m/s (≈ 400 km/h) and the fastest stratospheric and mesospheric winds below 80 km stay
/// under ≈ 200 m/s; a wind beyond 250 m/s is a unit mistake (km/h, knots × 1000) or a scaling
/// error, so every reader, the synthetic month and the envelope levels refuse it.
pub const MAX_PLAUSIBLE_WIND_M_S: f64 = 250.0;

/// The most altitude samples one profile may have. ERA5 has 37 pressure or 137 model levels and a
/// high-resolution radiosonde ascent to 35 km a few thousand; every solve lands on every sample,
/// so the bound keeps a solve (and a launch screen's hundred of them) bounded in time: a profile
/// of 10⁶ levels is refused before any work instead of running for hours.
pub const MAX_PROFILE_SAMPLES: usize = 10_000;

/// The altitudes a profile sample may have, m (geometric, above mean sea level): from 5 km below
/// sea level (a 1000 hPa level extrapolated under a deep low lies a kilometre or so below it) to
/// 100 km (the Kármán line; ERA5's top is near 80 km). Outside is a unit mistake (feet, km).
pub const PROFILE_ALTITUDE_RANGE_M: (f64, f64) = (-5_000.0, 100_000.0);

/// Air temperature and pressure carried by a profile, at its altitude samples.
#[derive(Debug, Clone, PartialEq)]
pub struct ProfileThermo {
    /// Air temperature at each altitude sample, K.
    pub temperature_k: Vec<f64>,
    /// Air pressure at each altitude sample, Pa.
    pub pressure_pa: Vec<f64>,
}

/// A validated wind profile (docs/model.md §1).
#[derive(Debug, Clone, PartialEq)]
pub struct WindProfile {
    altitude_m: Vec<f64>,
    u_m_s: Vec<f64>,
    v_m_s: Vec<f64>,
    thermo: Option<ProfileThermo>,
}

fn check_finite(column: &'static str, values: &[f64], altitude_m: &[f64]) -> Result<(), WindProfileError> {
    for (value, altitude) in values.iter().zip(altitude_m) {
        if !value.is_finite() {
            return Err(WindProfileError::NonFinite { column, value: *value, altitude_m: *altitude });
        }
    }
    Ok(())
}

fn check_length(column: &'static str, values: &[f64], expected: usize) -> Result<(), WindProfileError> {
    if values.len() == expected {
        Ok(())
    } else {
        Err(WindProfileError::LengthMismatch { column, found: values.len(), expected })
    }
}

impl WindProfile {
    /// A profile from altitude samples (m, strictly increasing) and the wind components u (toward
    /// east) and v (toward north), m/s.
    ///
    /// # Example
    /// ```
    /// use stratotether::physics::wind::WindProfile;
    /// let calm = WindProfile::new(vec![0.0, 40_000.0], vec![0.0, 0.0], vec![0.0, 0.0]).unwrap();
    /// assert_eq!(calm.wind_m_s(10_000.0).norm(), 0.0);
    /// ```
    pub fn new(altitude_m: Vec<f64>, u_m_s: Vec<f64>, v_m_s: Vec<f64>) -> Result<Self, WindProfileError> {
        let n = altitude_m.len();
        if n < 2 {
            return Err(WindProfileError::TooFewSamples { count: n });
        }
        if n > MAX_PROFILE_SAMPLES {
            return Err(WindProfileError::TooManySamples { count: n, max: MAX_PROFILE_SAMPLES });
        }
        check_length("u_m_s", &u_m_s, n)?;
        check_length("v_m_s", &v_m_s, n)?;
        for &h in &altitude_m {
            if !h.is_finite() {
                return Err(WindProfileError::NonFinite { column: "altitude_m", value: h, altitude_m: h });
            }
            if !(PROFILE_ALTITUDE_RANGE_M.0..=PROFILE_ALTITUDE_RANGE_M.1).contains(&h) {
                return Err(WindProfileError::AltitudeOutOfRange { altitude_m: h });
            }
        }
        for pair in altitude_m.windows(2) {
            if pair[1] <= pair[0] {
                return Err(WindProfileError::UnsortedAltitude { previous_m: pair[0], next_m: pair[1] });
            }
        }
        check_finite("u_m_s", &u_m_s, &altitude_m)?;
        check_finite("v_m_s", &v_m_s, &altitude_m)?;
        for ((u, v), altitude) in u_m_s.iter().zip(&v_m_s).zip(&altitude_m) {
            let speed_m_s = u.hypot(*v);
            if speed_m_s > MAX_PLAUSIBLE_WIND_M_S {
                return Err(WindProfileError::Implausible { speed_m_s, altitude_m: *altitude });
            }
        }
        Ok(Self { altitude_m, u_m_s, v_m_s, thermo: None })
    }

    /// A profile from wind speed (m/s) and meteorological direction (degrees the wind blows
    /// FROM, clockwise from north): u = −s·sin(dir), v = −s·cos(dir).
    pub fn from_speed_direction(
        altitude_m: Vec<f64>,
        speed_m_s: &[f64],
        direction_deg: &[f64],
    ) -> Result<Self, WindProfileError> {
        let n = altitude_m.len();
        check_length("speed_m_s", speed_m_s, n)?;
        check_length("direction_deg", direction_deg, n)?;
        check_finite("speed_m_s", speed_m_s, &altitude_m)?;
        check_finite("direction_deg", direction_deg, &altitude_m)?;
        let (u, v) = speed_m_s.iter().zip(direction_deg).map(|(s, d)| wind_components_m_s(*s, *d)).unzip();
        Self::new(altitude_m, u, v)
    }

    /// Attaches air temperature (K) and pressure (Pa) at the profile's altitude samples.
    pub fn with_thermo(mut self, temperature_k: Vec<f64>, pressure_pa: Vec<f64>) -> Result<Self, WindProfileError> {
        let n = self.altitude_m.len();
        check_length("temperature_k", &temperature_k, n)?;
        check_length("pressure_pa", &pressure_pa, n)?;
        for (column, values) in [("temperature_k", &temperature_k), ("pressure_pa", &pressure_pa)] {
            check_finite(column, values, &self.altitude_m)?;
            for (value, altitude) in values.iter().zip(&self.altitude_m) {
                if *value <= 0.0 {
                    return Err(WindProfileError::NonPositive { column, value: *value, altitude_m: *altitude });
                }
            }
        }
        self.thermo = Some(ProfileThermo { temperature_k, pressure_pa });
        Ok(self)
    }

    /// Altitude samples, m, strictly increasing.
    pub fn altitudes_m(&self) -> &[f64] {
        &self.altitude_m
    }

    /// Eastward wind component at each sample, m/s.
    pub fn u_m_s(&self) -> &[f64] {
        &self.u_m_s
    }

    /// Northward wind component at each sample, m/s.
    pub fn v_m_s(&self) -> &[f64] {
        &self.v_m_s
    }

    /// Temperature and pressure samples, if the profile carries them.
    pub fn thermo(&self) -> Option<&ProfileThermo> {
        self.thermo.as_ref()
    }

    /// Lowest sampled altitude, m.
    pub fn bottom_altitude_m(&self) -> f64 {
        self.altitude_m[0]
    }

    /// Highest sampled altitude, m.
    pub fn top_altitude_m(&self) -> f64 {
        self.altitude_m[self.altitude_m.len() - 1]
    }

    /// Index `i` of the interval [h_i, h_{i+1}] holding `altitude_m` and the fraction along it,
    /// clamped to the ends (hold the end samples outside the range).
    pub(crate) fn locate(&self, altitude_m: f64) -> (usize, f64) {
        let h = &self.altitude_m;
        let last = h.len() - 1;
        if altitude_m <= h[0] {
            return (0, 0.0);
        }
        if altitude_m >= h[last] {
            return (last - 1, 1.0);
        }
        let i = h.partition_point(|&x| x <= altitude_m) - 1;
        (i, (altitude_m - h[i]) / (h[i + 1] - h[i]))
    }

    /// The smooth piece of the profile holding `altitude_m`, as seen when descending: the number
    /// of samples strictly below it. Piece 0 (at or below the lowest sample) and piece n (above
    /// the highest) hold the end values; piece k in between is the interval (h_{k−1}, h_k], so a
    /// point exactly on a sample belongs to the interval below it.
    pub(crate) fn piece_at(&self, altitude_m: f64) -> usize {
        self.altitude_m.partition_point(|&x| x < altitude_m)
    }

    /// The wind of piece `piece` at `altitude_m`, extended linearly beyond the piece's ends, so
    /// that an integrator step that slightly overshoots a sample sees a smooth function.
    #[inline]
    pub(crate) fn wind_in_piece(&self, piece: usize, altitude_m: f64) -> Vector3<f64> {
        let n = self.altitude_m.len();
        let i = match piece {
            0 => return Vector3::new(self.u_m_s[0], self.v_m_s[0], 0.0),
            p if p >= n => return Vector3::new(self.u_m_s[n - 1], self.v_m_s[n - 1], 0.0),
            p => p - 1,
        };
        let h = &self.altitude_m;
        self.wind_at((i, (altitude_m - h[i]) / (h[i + 1] - h[i])))
    }

    /// Wind velocity (u, v, 0) in ENU, m/s, at geometric altitude `altitude_m`.
    #[inline]
    pub fn wind_m_s(&self, altitude_m: f64) -> Vector3<f64> {
        self.wind_at(self.locate(altitude_m))
    }

    /// Wind velocity at a located point (interval, fraction).
    #[inline]
    pub(crate) fn wind_at(&self, (i, f): (usize, f64)) -> Vector3<f64> {
        let u = self.u_m_s[i] + f * (self.u_m_s[i + 1] - self.u_m_s[i]);
        let v = self.v_m_s[i] + f * (self.v_m_s[i + 1] - self.v_m_s[i]);
        Vector3::new(u, v, 0.0)
    }

    /// Wind speed at each sample, m/s.
    pub fn speeds_m_s(&self) -> Vec<f64> {
        self.u_m_s.iter().zip(&self.v_m_s).map(|(u, v)| u.hypot(*v)).collect()
    }

    /// The same profile with every wind component multiplied by `factor` (thermo unchanged).
    pub fn scaled(&self, factor: f64) -> Self {
        Self {
            altitude_m: self.altitude_m.clone(),
            u_m_s: self.u_m_s.iter().map(|u| u * factor).collect(),
            v_m_s: self.v_m_s.iter().map(|v| v * factor).collect(),
            thermo: self.thermo.clone(),
        }
    }

    /// The same profile with its wind mapped through `map(u, v) -> (u, v)` at every sample.
    pub fn mapped(&self, map: impl Fn(f64, f64) -> (f64, f64)) -> Self {
        let (u_m_s, v_m_s) = self.u_m_s.iter().zip(&self.v_m_s).map(|(u, v)| map(*u, *v)).unzip();
        Self { altitude_m: self.altitude_m.clone(), u_m_s, v_m_s, thermo: self.thermo.clone() }
    }
}

/// Wind components (u toward east, v toward north), m/s, of a wind of speed `speed_m_s` blowing
/// FROM `direction_deg` (meteorological, clockwise from north).
pub fn wind_components_m_s(speed_m_s: f64, direction_deg: f64) -> (f64, f64) {
    let dir = direction_deg.to_radians();
    (-speed_m_s * dir.sin(), -speed_m_s * dir.cos())
}

/// Meteorological direction (degrees FROM, clockwise from north, in [0, 360)) of wind (u, v).
pub fn wind_direction_deg(u_m_s: f64, v_m_s: f64) -> f64 {
    let deg = (-u_m_s).atan2(-v_m_s).to_degrees();
    if deg < 0.0 {
        deg + 360.0
    } else {
        deg
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn west_wind_blows_toward_east() {
        let (u, v) = wind_components_m_s(10.0, 270.0);
        assert_relative_eq!(u, 10.0, epsilon = 1e-12);
        assert_relative_eq!(v, 0.0, epsilon = 1e-12);
        assert_relative_eq!(wind_direction_deg(u, v), 270.0, epsilon = 1e-9);
        let (u, v) = wind_components_m_s(5.0, 180.0);
        assert_relative_eq!(v, 5.0, epsilon = 1e-12);
        assert_relative_eq!(u, 0.0, epsilon = 1e-12);
    }

    #[test]
    fn interpolates_components_not_speed() {
        // 10 m/s from the west at 0 m, 10 m/s from the east at 1000 m: calm half-way.
        let p = WindProfile::from_speed_direction(vec![0.0, 1000.0], &[10.0, 10.0], &[270.0, 90.0]).unwrap();
        assert!(p.wind_m_s(500.0).norm() < 1e-12);
        assert_relative_eq!(p.wind_m_s(250.0).x, 5.0, epsilon = 1e-12);
        // Held outside the range.
        assert_relative_eq!(p.wind_m_s(-100.0).x, 10.0, epsilon = 1e-12);
        assert_relative_eq!(p.wind_m_s(2000.0).x, -10.0, epsilon = 1e-12);
        // Exactly at an interior sample.
        let q = WindProfile::new(vec![0.0, 1.0, 2.0], vec![0.0, 3.0, 1.0], vec![0.0; 3]).unwrap();
        assert_relative_eq!(q.wind_m_s(1.0).x, 3.0, epsilon = 1e-12);
    }

    #[test]
    fn rejects_bad_samples() {
        assert_eq!(
            WindProfile::new(vec![0.0], vec![0.0], vec![0.0]),
            Err(WindProfileError::TooFewSamples { count: 1 })
        );
        assert_eq!(
            WindProfile::new(vec![0.0, 10.0, 10.0], vec![0.0; 3], vec![0.0; 3]),
            Err(WindProfileError::UnsortedAltitude { previous_m: 10.0, next_m: 10.0 })
        );
        assert!(matches!(
            WindProfile::new(vec![0.0, 10.0], vec![0.0, f64::NAN], vec![0.0; 2]),
            Err(WindProfileError::NonFinite { column: "u_m_s", altitude_m, .. }) if altitude_m == 10.0
        ));
        assert!(matches!(
            WindProfile::new(vec![0.0, 10.0], vec![0.0; 2], vec![0.0; 3]),
            Err(WindProfileError::LengthMismatch { column: "v_m_s", found: 3, expected: 2 })
        ));
        let p = WindProfile::new(vec![0.0, 10.0], vec![0.0; 2], vec![0.0; 2]).unwrap();
        assert!(matches!(
            p.with_thermo(vec![250.0, -1.0], vec![1e5, 9e4]),
            Err(WindProfileError::NonPositive { column: "temperature_k", .. })
        ));
    }
}
