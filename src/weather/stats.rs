//! Statistics of a wind series: per-altitude speed quantiles and mean direction (the paper's
//! Fig. 4 is built the same way from its 124 July profiles), lag correlations, time spacing.

use super::series::WindSeries;
use crate::physics::wind::wind_direction_deg;

/// Empirical quantile of `values` at probability `p` ∈ [0, 1]: linear interpolation between
/// order statistics (Hyndman & Fan type 7, the default of R and NumPy). `NaN` if empty.
pub fn quantile(values: &[f64], p: f64) -> f64 {
    if values.is_empty() {
        return f64::NAN;
    }
    let mut sorted = values.to_vec();
    sorted.sort_by(f64::total_cmp);
    let position = p.clamp(0.0, 1.0) * (sorted.len() - 1) as f64;
    let below = position.floor() as usize;
    let above = (below + 1).min(sorted.len() - 1);
    sorted[below] + (position - below as f64) * (sorted[above] - sorted[below])
}

/// Lag-one autocorrelation of `x` (sample estimate about the mean), `NaN` for fewer than 3 values
/// or a constant series.
pub fn lag_one_autocorrelation(x: &[f64]) -> f64 {
    if x.len() < 3 {
        return f64::NAN;
    }
    let mean = x.iter().sum::<f64>() / x.len() as f64;
    let variance: f64 = x.iter().map(|v| (v - mean).powi(2)).sum();
    let covariance: f64 = x.windows(2).map(|w| (w[0] - mean) * (w[1] - mean)).sum();
    covariance / variance
}

/// Circular mean of meteorological directions, degrees in [0, 360).
pub fn mean_direction_deg(directions_deg: &[f64]) -> f64 {
    let (s, c) =
        directions_deg.iter().fold((0.0, 0.0), |(s, c), d| (s + d.to_radians().sin(), c + d.to_radians().cos()));
    let mean = s.atan2(c).to_degrees().rem_euclid(360.0);
    if mean >= 360.0 {
        0.0
    } else {
        mean
    }
}

/// Statistics of the wind at one altitude over a series.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct AltitudeStats {
    /// Altitude, m.
    pub altitude_m: f64,
    /// Median speed, m/s.
    pub p50_m_s: f64,
    /// 70 % quantile, m/s.
    pub p70_m_s: f64,
    /// 80 % quantile, m/s.
    pub p80_m_s: f64,
    /// 90 % quantile, m/s.
    pub p90_m_s: f64,
    /// Maximum speed, m/s.
    pub max_m_s: f64,
    /// Circular mean of the directions, degrees FROM.
    pub mean_direction_deg: f64,
}

/// Speeds and directions of every instant at `altitude_m` (interpolated components).
pub fn speeds_and_directions_at(series: &WindSeries, altitude_m: f64) -> (Vec<f64>, Vec<f64>) {
    series
        .instants()
        .iter()
        .map(|i| {
            let w = i.profile.wind_m_s(altitude_m);
            (w.x.hypot(w.y), wind_direction_deg(w.x, w.y))
        })
        .unzip()
}

/// Statistics at each of `altitudes_m`.
pub fn altitude_stats(series: &WindSeries, altitudes_m: &[f64]) -> Vec<AltitudeStats> {
    altitudes_m
        .iter()
        .map(|&h| {
            let (speeds, directions) = speeds_and_directions_at(series, h);
            AltitudeStats {
                altitude_m: h,
                p50_m_s: quantile(&speeds, 0.5),
                p70_m_s: quantile(&speeds, 0.7),
                p80_m_s: quantile(&speeds, 0.8),
                p90_m_s: quantile(&speeds, 0.9),
                max_m_s: quantile(&speeds, 1.0),
                mean_direction_deg: mean_direction_deg(&directions),
            }
        })
        .collect()
}

/// The altitudes to report a series on: the profiles' own altitudes if all share them, else
/// every `step_m` from the highest bottom to the lowest top.
pub fn report_altitudes_m(series: &WindSeries, step_m: f64) -> Vec<f64> {
    let first = series.instants()[0].profile.altitudes_m();
    if series.instants().iter().all(|i| i.profile.altitudes_m() == first) {
        return first.to_vec();
    }
    let bottom = series.instants().iter().map(|i| i.profile.bottom_altitude_m()).fold(f64::NEG_INFINITY, f64::max);
    let top = series.lowest_top_m();
    // At most 1,000 levels, whatever the altitudes span.
    let step_m = step_m.max((top - bottom) / 1000.0);
    let mut h = (bottom / step_m).ceil() * step_m;
    let mut out = Vec::new();
    while h <= top {
        out.push(h);
        h += step_m;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn quantiles_are_type_7() {
        let x = [4.0, 1.0, 3.0, 2.0, 5.0];
        assert_eq!(quantile(&x, 0.0), 1.0);
        assert_eq!(quantile(&x, 1.0), 5.0);
        assert_eq!(quantile(&x, 0.5), 3.0);
        assert_relative_eq!(quantile(&x, 0.9), 4.6, epsilon = 1e-12);
        assert!(quantile(&[], 0.5).is_nan());
    }

    #[test]
    fn autocorrelation_and_mean_direction() {
        let alternating: Vec<f64> = (0..100).map(|k| if k % 2 == 0 { 1.0 } else { -1.0 }).collect();
        assert_relative_eq!(lag_one_autocorrelation(&alternating), -0.99, epsilon = 1e-12);
        let north = mean_direction_deg(&[350.0, 10.0]);
        assert!(north.min(360.0 - north) < 1e-9, "{north}");
        assert_relative_eq!(mean_direction_deg(&[260.0, 280.0]), 270.0, epsilon = 1e-9);
    }
}
