//! A discrete 1-cosine gust added to a wind field, in a band of altitude.
//!
//! The gust velocity is g(z, t) = A·½·(1 − cos(2π·(t − t₀)/D))·b(z)·ê for t₀ ≤ t ≤ t₀ + D, zero
//! otherwise (the discrete gust of aircraft loads, e.g. CS-25.341), with A the amplitude, D the
//! duration, ê the horizontal unit vector the gust blows toward (from its meteorological direction)
//! and b(z) = 1 inside the band [bottom, top], falling to 0 as cos² over `edge_m` outside it so
//! that the tether never meets a jump in wind. ∂w/∂t is exact.

use super::field::WindField;
use crate::physics::atmosphere::AirState;
use crate::physics::wind::wind_components_m_s;
use nalgebra::Vector3;
use std::f64::consts::PI;

/// A 1-cosine gust.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Gust {
    /// Peak gust speed A, m/s.
    pub amplitude_m_s: f64,
    /// Direction the gust blows from, degrees clockwise from north (meteorological).
    pub direction_deg: f64,
    /// Start time t₀, s.
    pub start_s: f64,
    /// Duration D, s.
    pub duration_s: f64,
    /// Bottom of the band, m.
    pub bottom_m: f64,
    /// Top of the band, m.
    pub top_m: f64,
    /// Width of the cos² taper outside the band, m (default 500 m).
    pub edge_m: f64,
}

impl Gust {
    /// Band weight b(z), 0 to 1.
    pub fn band_weight(&self, altitude_m: f64) -> f64 {
        let outside = if altitude_m < self.bottom_m {
            self.bottom_m - altitude_m
        } else if altitude_m > self.top_m {
            altitude_m - self.top_m
        } else {
            return 1.0;
        };
        if outside >= self.edge_m {
            0.0
        } else {
            (0.5 * PI * outside / self.edge_m).cos().powi(2)
        }
    }

    fn direction(&self) -> Vector3<f64> {
        let (u, v) = wind_components_m_s(1.0, self.direction_deg);
        Vector3::new(u, v, 0.0)
    }

    /// Gust velocity at `altitude_m` and `time_s`, m/s, ENU.
    pub fn velocity_m_s(&self, altitude_m: f64, time_s: f64) -> Vector3<f64> {
        let tau = time_s - self.start_s;
        if tau < 0.0 || tau > self.duration_s {
            return Vector3::zeros();
        }
        let shape = 0.5 * (1.0 - (2.0 * PI * tau / self.duration_s).cos());
        self.direction() * (self.amplitude_m_s * shape * self.band_weight(altitude_m))
    }

    /// ∂g/∂t at `altitude_m` and `time_s`, m/s².
    pub fn acceleration_m_s2(&self, altitude_m: f64, time_s: f64) -> Vector3<f64> {
        let tau = time_s - self.start_s;
        if tau < 0.0 || tau > self.duration_s {
            return Vector3::zeros();
        }
        let rate = PI / self.duration_s * (2.0 * PI * tau / self.duration_s).sin();
        self.direction() * (self.amplitude_m_s * rate * self.band_weight(altitude_m))
    }
}

/// A wind field with a gust added.
#[derive(Debug, Clone, Copy)]
pub struct Gusty<W> {
    /// The wind without the gust.
    pub base: W,
    /// The gust.
    pub gust: Gust,
}

impl<W: WindField> WindField for Gusty<W> {
    fn wind_m_s(&self, altitude_m: f64, time_s: f64) -> Vector3<f64> {
        self.base.wind_m_s(altitude_m, time_s) + self.gust.velocity_m_s(altitude_m, time_s)
    }
    fn air(&self, altitude_m: f64) -> AirState {
        self.base.air(altitude_m)
    }
    fn air_density_kg_m3(&self, altitude_m: f64) -> f64 {
        self.base.air_density_kg_m3(altitude_m)
    }
    fn wind_acceleration_m_s2(&self, altitude_m: f64, time_s: f64) -> Vector3<f64> {
        self.base.wind_acceleration_m_s2(altitude_m, time_s) + self.gust.acceleration_m_s2(altitude_m, time_s)
    }
    fn air_at(&self, altitude_m: f64, time_s: f64) -> AirState {
        self.base.air_at(altitude_m, time_s)
    }
    fn air_density_at_kg_m3(&self, altitude_m: f64, time_s: f64) -> f64 {
        self.base.air_density_at_kg_m3(altitude_m, time_s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn gust() -> Gust {
        Gust {
            amplitude_m_s: 10.0,
            direction_deg: 270.0,
            start_s: 100.0,
            duration_s: 60.0,
            bottom_m: 8_000.0,
            top_m: 14_000.0,
            edge_m: 500.0,
        }
    }

    #[test]
    fn peaks_at_mid_duration_inside_the_band_and_vanishes_outside() {
        let g = gust();
        let peak = g.velocity_m_s(10_000.0, 130.0);
        // A west gust blows toward the east.
        assert_relative_eq!(peak.x, 10.0, max_relative = 1e-12);
        assert_relative_eq!(peak.y, 0.0, epsilon = 1e-12);
        assert_eq!(g.velocity_m_s(10_000.0, 99.0), Vector3::zeros());
        assert_eq!(g.velocity_m_s(10_000.0, 161.0), Vector3::zeros());
        assert_eq!(g.velocity_m_s(7_400.0, 130.0), Vector3::zeros());
        assert_relative_eq!(g.velocity_m_s(7_750.0, 130.0).x, 5.0, max_relative = 1e-12);
        assert_relative_eq!(g.band_weight(14_250.0), 0.5, max_relative = 1e-12);
    }

    #[test]
    fn the_exact_rate_matches_a_difference_quotient() {
        let g = gust();
        for t in [105.0, 120.0, 145.0] {
            let h = 1e-4;
            let numeric = (g.velocity_m_s(9_000.0, t + h) - g.velocity_m_s(9_000.0, t - h)) / (2.0 * h);
            assert_relative_eq!(g.acceleration_m_s2(9_000.0, t).x, numeric.x, max_relative = 1e-6);
        }
    }
}
