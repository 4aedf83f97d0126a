//! A synthetic wind series built from an envelope, so that the program runs out of the box
//! without the paper's (non-public) ECMWF month.
//!
//! Speeds: a latent Gaussian field X(t, z), autoregressive in time (lag-one correlation φ) and
//! along altitude (correlation exp(−Δz/L)), is turned into speeds level by level through its
//! ranks (a Gaussian copula): at each altitude the k-th smallest of the N values becomes
//! max(z)·Q(k/(N−1)), where Q is the piecewise-linear quantile function through the envelope's
//! quantile scales (p70 → 0.508, … , Q(1) = 1). So the month's maximum at every altitude is the
//! envelope maximum and its empirical quantiles are the envelope's, while X keeps speeds
//! correlated in time and altitude. Directions: the envelope's mean-direction profile shifted in
//! altitude by Δ(t) (moving the reversal layer up and down, an autoregressive process squeezed
//! into a range) plus a smooth scatter ε(t, z). The envelope intervals where the mean direction
//! turns are refined to 250 m so that the shifted reversal is resolved.

use super::series::{WindInstant, WindSeries};
use crate::physics::wind::{wind_components_m_s, WindProfile};
use crate::weather::envelope::WindEnvelope;
use chrono::{DateTime, TimeDelta, Utc};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;
use thiserror::Error;

/// Settings of the generator, with the defaults used for the bundled month.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SynthSettings {
    /// First valid time.
    pub start: DateTime<Utc>,
    /// Number of profiles (124 for July at 6 h).
    pub count: usize,
    /// Time between profiles.
    pub every: TimeDelta,
    /// Seed of the ChaCha8 random stream; the same seed gives the same series.
    pub seed: u64,
    /// Lag-one correlation of the latent speed field between instants (default 0.85).
    pub time_correlation: f64,
    /// Vertical correlation length of the latent speed field, m (default 6,000 m: the jet moves as one).
    pub altitude_correlation_m: f64,
    /// Standard deviation of the direction scatter, degrees (default 8°, clipped at ±3σ).
    pub direction_scatter_deg: f64,
    /// Lowest shift of the direction profile, m (default −400 m: reversal at 19.1 km).
    pub min_direction_shift_m: f64,
    /// Highest shift of the direction profile, m (default +900 m: reversal at 20.4 km).
    pub max_direction_shift_m: f64,
    /// Step of the refined levels where the mean direction turns, m (default 250 m).
    pub refine_step_m: f64,
}

impl SynthSettings {
    /// Defaults for `count` profiles every `every` from `start` with `seed`.
    pub fn new(start: DateTime<Utc>, count: usize, every: TimeDelta, seed: u64) -> Self {
        Self {
            start,
            count,
            every,
            seed,
            time_correlation: 0.85,
            altitude_correlation_m: 6_000.0,
            direction_scatter_deg: 8.0,
            min_direction_shift_m: -400.0,
            max_direction_shift_m: 900.0,
            refine_step_m: 250.0,
        }
    }
}

/// Settings that cannot make a series.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum SynthError {
    /// Fewer than two profiles, or a non-positive spacing.
    #[error("a synthetic series needs at least 2 profiles a positive time apart (count {count}, every {every_s} s)")]
    Size {
        /// Profiles asked for.
        count: usize,
        /// Spacing, s.
        every_s: i64,
    },
    /// A correlation or range out of bounds.
    #[error("synthetic setting `{name}` = {value} is out of range ({expected})")]
    Setting {
        /// Setting name.
        name: &'static str,
        /// Its value.
        value: f64,
        /// The valid range.
        expected: &'static str,
    },
    /// The result failed validation (should not happen).
    #[error("{0}")]
    Invalid(String),
}

/// The quantile function of speed as a fraction of the maximum: (probability, fraction) nodes.
fn quantile_nodes(envelope: &WindEnvelope) -> Vec<(f64, f64)> {
    let mut nodes: Vec<(f64, f64)> = envelope
        .quantile_scales()
        .iter()
        .filter_map(|q| q.name.strip_prefix('p')?.parse::<f64>().ok().map(|p| (p / 100.0, q.scale)))
        .filter(|(p, _)| *p > 0.0 && *p < 1.0)
        .collect();
    nodes.sort_by(|a, b| a.0.total_cmp(&b.0));
    // Without quantiles in the file, the paper's site's shape (docs/model.md §9).
    if nodes.is_empty() {
        nodes = vec![(0.7, 0.508), (0.8, 0.610), (0.9, 0.745)];
    }
    let lowest = nodes[0].1;
    nodes.insert(0, (0.0, 0.2 * lowest));
    nodes.push((1.0, 1.0));
    nodes
}

fn interpolate(nodes: &[(f64, f64)], x: f64) -> f64 {
    let k = nodes.partition_point(|n| n.0 < x).clamp(1, nodes.len() - 1);
    let ((x0, y0), (x1, y1)) = (nodes[k - 1], nodes[k]);
    y0 + (x - x0) / (x1 - x0) * (y1 - y0)
}

/// The altitude levels: the envelope's, with the intervals where the mean direction turns by
/// 30° or more (and their neighbours) refined to `step_m`.
fn levels(envelope: &WindEnvelope, step_m: f64) -> Vec<(f64, f64)> {
    let (h, s, d) = (envelope.altitudes_m(), envelope.max_speeds_m_s(), envelope.directions_deg());
    let n = h.len();
    let turning: Vec<bool> = (0..n - 1).map(|i| angle_between(d[i], d[i + 1]) >= 30.0).collect();
    let mut out = Vec::new();
    for i in 0..n - 1 {
        out.push((h[i], s[i]));
        let near_turn = turning[i] || (i > 0 && turning[i - 1]) || (i + 1 < n - 1 && turning[i + 1]);
        if near_turn {
            let parts = ((h[i + 1] - h[i]) / step_m).ceil() as usize;
            for k in 1..parts {
                let f = k as f64 / parts as f64;
                out.push((h[i] + f * (h[i + 1] - h[i]), s[i] + f * (s[i + 1] - s[i])));
            }
        }
    }
    out.push((h[n - 1], s[n - 1]));
    out
}

fn angle_between(a_deg: f64, b_deg: f64) -> f64 {
    let d = (a_deg - b_deg).rem_euclid(360.0);
    d.min(360.0 - d)
}

/// Mean direction of the envelope at `altitude_m`, degrees, interpolated along the shorter arc.
fn mean_direction_deg(envelope: &WindEnvelope, altitude_m: f64) -> f64 {
    let (h, d) = (envelope.altitudes_m(), envelope.directions_deg());
    if altitude_m <= h[0] {
        return d[0];
    }
    if altitude_m >= h[h.len() - 1] {
        return d[d.len() - 1];
    }
    let i = h.partition_point(|&x| x <= altitude_m) - 1;
    let f = (altitude_m - h[i]) / (h[i + 1] - h[i]);
    let delta = (d[i + 1] - d[i] + 540.0).rem_euclid(360.0) - 180.0;
    (d[i] + f * delta).rem_euclid(360.0)
}

/// A field N(0, 1) at each level, correlated along altitude with length `length_m`.
fn vertical_noise(rng: &mut ChaCha8Rng, levels_m: &[f64], length_m: f64) -> Vec<f64> {
    let mut out = Vec::with_capacity(levels_m.len());
    let mut previous: f64 = rng.sample(StandardNormal);
    out.push(previous);
    for pair in levels_m.windows(2) {
        let rho = (-(pair[1] - pair[0]) / length_m).exp();
        let fresh: f64 = rng.sample(StandardNormal);
        previous = rho * previous + (1.0 - rho * rho).sqrt() * fresh;
        out.push(previous);
    }
    out
}

/// Generates a synthetic series from `envelope` (see the module documentation).
pub fn synthesize(envelope: &WindEnvelope, settings: &SynthSettings) -> Result<WindSeries, SynthError> {
    let s = settings;
    if s.count < 2 || s.every <= TimeDelta::zero() {
        return Err(SynthError::Size { count: s.count, every_s: s.every.num_seconds() });
    }
    let check = |name, value: f64, ok: bool, expected| {
        if ok {
            Ok(())
        } else {
            Err(SynthError::Setting { name, value, expected })
        }
    };
    check("time_correlation", s.time_correlation, (0.0..1.0).contains(&s.time_correlation), "[0, 1)")?;
    check("altitude_correlation_m", s.altitude_correlation_m, s.altitude_correlation_m > 0.0, "> 0")?;
    check(
        "direction_scatter_deg",
        s.direction_scatter_deg,
        (0.0..=45.0).contains(&s.direction_scatter_deg),
        "[0, 45]",
    )?;
    check("refine_step_m", s.refine_step_m, s.refine_step_m > 0.0, "> 0")?;
    check(
        "max_direction_shift_m",
        s.max_direction_shift_m,
        s.max_direction_shift_m >= s.min_direction_shift_m,
        ">= min_direction_shift_m",
    )?;

    let mut rng = ChaCha8Rng::seed_from_u64(s.seed);
    let levels = levels(envelope, s.refine_step_m);
    let heights: Vec<f64> = levels.iter().map(|l| l.0).collect();
    let (phi, innovation) = (s.time_correlation, (1.0 - s.time_correlation.powi(2)).sqrt());
    let direction_phi: f64 = 0.7;
    let direction_innovation = (1.0 - direction_phi * direction_phi).sqrt();

    // Latent speed field, direction scatter and reversal shift, all autoregressive in time.
    let mut latent = vertical_noise(&mut rng, &heights, s.altitude_correlation_m);
    let mut scatter = vertical_noise(&mut rng, &heights, 2_000.0);
    let mut shift: f64 = rng.sample(StandardNormal);
    let mut fields = Vec::with_capacity(s.count);
    for t in 0..s.count {
        if t > 0 {
            let fresh = vertical_noise(&mut rng, &heights, s.altitude_correlation_m);
            latent.iter_mut().zip(&fresh).for_each(|(x, n)| *x = phi * *x + innovation * n);
            let fresh = vertical_noise(&mut rng, &heights, 2_000.0);
            scatter.iter_mut().zip(&fresh).for_each(|(x, n)| *x = direction_phi * *x + direction_innovation * n);
            let fresh: f64 = rng.sample(StandardNormal);
            shift = direction_phi * shift + direction_innovation * fresh;
        }
        fields.push((latent.clone(), scatter.clone(), shift));
    }

    // Ranks per level → speeds through the quantile function.
    let nodes = quantile_nodes(envelope);
    let n = s.count;
    let mut speeds = vec![vec![0.0; heights.len()]; n];
    for (k, &(_, max_speed)) in levels.iter().enumerate() {
        let mut order: Vec<usize> = (0..n).collect();
        order.sort_by(|&a, &b| fields[a].0[k].total_cmp(&fields[b].0[k]));
        for (rank, &t) in order.iter().enumerate() {
            speeds[t][k] = max_speed * interpolate(&nodes, rank as f64 / (n - 1) as f64);
        }
    }

    let span = s.max_direction_shift_m - s.min_direction_shift_m;
    let mut instants = Vec::with_capacity(n);
    for (t, (_, scatter, shift)) in fields.iter().enumerate() {
        // A logistic squeeze keeps the shift inside its range (≈ the normal CDF).
        let delta_m = s.min_direction_shift_m + span / (1.0 + (-1.7 * shift).exp());
        let (u, v): (Vec<f64>, Vec<f64>) = heights
            .iter()
            .enumerate()
            .map(|(k, &h)| {
                let noise = (s.direction_scatter_deg * scatter[k])
                    .clamp(-3.0 * s.direction_scatter_deg, 3.0 * s.direction_scatter_deg);
                wind_components_m_s(speeds[t][k], mean_direction_deg(envelope, h - delta_m) + noise)
            })
            .unzip();
        let profile = WindProfile::new(heights.clone(), u, v).map_err(|e| SynthError::Invalid(e.to_string()))?;
        instants.push(WindInstant { time: s.start + s.every * t as i32, profile });
    }
    WindSeries::new(instants).map_err(|e| SynthError::Invalid(e.to_string()))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::weather::envelope::QuantileScale;
    use chrono::TimeZone;

    fn envelope() -> WindEnvelope {
        WindEnvelope::new(
            vec![0.0, 10_000.0, 19_000.0, 20_000.0, 30_000.0],
            vec![10.0, 50.0, 8.0, 6.0, 20.0],
            vec![270.0, 270.0, 270.0, 90.0, 90.0],
            vec![QuantileScale { name: "p90".into(), scale: 0.745 }],
        )
        .unwrap()
    }

    fn settings(seed: u64) -> SynthSettings {
        SynthSettings::new(Utc.with_ymd_and_hms(2019, 7, 1, 0, 0, 0).unwrap(), 50, TimeDelta::hours(6), seed)
    }

    #[test]
    fn same_seed_same_series_and_exact_maxima() {
        let e = envelope();
        let a = synthesize(&e, &settings(7)).unwrap();
        assert_eq!(a, synthesize(&e, &settings(7)).unwrap());
        assert_ne!(a, synthesize(&e, &settings(8)).unwrap());
        for (k, &h) in e.altitudes_m().iter().enumerate() {
            let (speeds, _) = super::super::stats::speeds_and_directions_at(&a, h);
            let max = speeds.iter().copied().fold(0.0, f64::max);
            assert!((max - e.max_speeds_m_s()[k]).abs() < 1e-9, "max {max} at {h} m");
        }
        // The turning interval 19–20 km and its neighbours are refined to 250 m.
        assert!(a.instants()[0].profile.altitudes_m().contains(&19_250.0));
    }

    #[test]
    fn rejects_bad_settings() {
        let mut s = settings(1);
        s.count = 1;
        assert!(matches!(synthesize(&envelope(), &s), Err(SynthError::Size { .. })));
        let mut s = settings(1);
        s.time_correlation = 1.0;
        assert!(matches!(synthesize(&envelope(), &s), Err(SynthError::Setting { name: "time_correlation", .. })));
    }
}
