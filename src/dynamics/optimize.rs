//! The payout schedule that minimises a lift-off's peak tension: a piecewise-constant rate over
//! 3 to 5 bands of the top balloon's altitude, within the winch's rate and acceleration limits,
//! found by a pattern search over the dynamic lift-off itself.
//!
//! The search starts from the constant schedule at the settings' rate (the default lift-off; band
//! edges equally spaced in altitude, on a 100 m grid) and moves one coordinate at a time — a
//! band's rate by ±δ_r (first 2 m/s), an edge between two bands by ±δ_z (first 2,000 m), within
//! the rate bounds and 2 % of the climb apart — to whichever neighbour lowers the peak, halving
//! both steps after a pass that finds none, until the rate step is below
//! [`PayoutOptimizer::rate_resolution_m_s`] or the budget of lift-offs is spent.
//! Each candidate is a full dynamic lift-off ([`super::liftoff`]): its balloons climb as their drag
//! on the relative wind lets them, and a schedule whose lift-off fails (the cable on the ground,
//! the target not reached, the tether broken) counts as an infinite peak, so the optimum is a
//! physical ascent. The result is never worse than the constant default (the search only accepts
//! improvements) and is deterministic: flying it again as an explicit schedule gives the same peak.
//! The two neighbours of a coordinate are flown in parallel.

use super::field::WindField;
use super::liftoff::{dynamic_lift_off_in, DynamicAscent, DynamicLiftoffError, DynamicLiftoffSettings, Launch};
use super::schedule::{PayoutBand, PayoutSchedule};
use thiserror::Error;

/// How the schedule is searched.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PayoutOptimizer {
    /// Bands of the schedule, 3 to 5 (default 4).
    pub bands: usize,
    /// Slowest rate tried, m/s, > 0 (default 1).
    pub min_rate_m_s: f64,
    /// Fastest rate tried, m/s (default 10): the winch's rate limit for the search (its
    /// acceleration limit is the settings' own).
    pub max_rate_m_s: f64,
    /// The search stops when the rate step falls below this, m/s (default 0.25).
    pub rate_resolution_m_s: f64,
    /// Most lift-offs flown, including the default's (default 80).
    pub max_lift_offs: usize,
}

impl Default for PayoutOptimizer {
    fn default() -> Self {
        Self { bands: 4, min_rate_m_s: 1.0, max_rate_m_s: 10.0, rate_resolution_m_s: 0.25, max_lift_offs: 80 }
    }
}

/// Optimiser settings out of range.
#[derive(Debug, Clone, Copy, PartialEq, Error)]
pub enum OptimizerError {
    /// A setting out of its range.
    #[error("payout optimiser `{name}` = {value} is not valid ({expected})")]
    Invalid {
        /// The setting.
        name: &'static str,
        /// Its value.
        value: f64,
        /// Its range.
        expected: &'static str,
    },
}

impl PayoutOptimizer {
    /// Checks every setting, naming the bad one.
    pub fn validate(&self) -> Result<(), OptimizerError> {
        let bad = |name, value, expected| Err(OptimizerError::Invalid { name, value, expected });
        if !(3..=5).contains(&self.bands) {
            return bad("bands", self.bands as f64, "3, 4 or 5");
        }
        let (lo, hi) = (self.min_rate_m_s, self.max_rate_m_s);
        if !(lo.is_finite() && lo > 0.0) {
            return bad("min_rate_m_s", lo, "> 0 m/s");
        }
        if !(hi.is_finite() && hi > lo && hi <= 50.0) {
            return bad("max_rate_m_s", hi, "above min_rate_m_s, at most 50 m/s");
        }
        let r = self.rate_resolution_m_s;
        if !(r.is_finite() && r > 0.0) {
            return bad("rate_resolution_m_s", r, "> 0 m/s");
        }
        if !(2..=1000).contains(&self.max_lift_offs) {
            return bad("max_lift_offs", self.max_lift_offs as f64, "in 2..=1000");
        }
        Ok(())
    }
}

/// The schedule found and what it gives.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OptimizedPayout {
    /// The best schedule found (the string form, `Display`, flies it again).
    pub schedule: PayoutSchedule,
    /// Its lift-off: the peak, the climb's duration, the balloons' climb rates.
    pub ascent: DynamicAscent,
    /// The constant default's lift-off, where the search started.
    pub default_ascent: DynamicAscent,
    /// The settings the schedule's lift-off was flown with (the winch's rate limit the
    /// optimiser's `max_rate_m_s`, the schedule set): fly these to reproduce it.
    pub settings: DynamicLiftoffSettings,
    /// Lift-offs flown.
    pub lift_offs: usize,
}

/// Why the search could not run.
#[derive(Debug, Error)]
pub enum OptimizeError {
    /// Bad optimiser settings.
    #[error(transparent)]
    Settings(#[from] OptimizerError),
    /// A lift-off could not be flown.
    #[error(transparent)]
    Liftoff(#[from] DynamicLiftoffError),
}

/// The first step of a band's rate, m/s (then 1, 0.5, 0.25 …).
pub const INITIAL_RATE_STEP_M_S: f64 = 2.0;
/// The first step of an edge between bands, m (then 1,000, 500 …).
pub const INITIAL_EDGE_STEP_M: f64 = 2_000.0;

/// The peak of `ascent` as the search sees it: infinite if it failed.
fn cost(ascent: &DynamicAscent) -> f64 {
    match (&ascent.failure, &ascent.peak) {
        (None, Some(p)) => p.tension_n,
        _ => f64::INFINITY,
    }
}

/// The search's point: band rates and the edges between bands.
#[derive(Debug, Clone, PartialEq)]
struct Point {
    rates: Vec<f64>,
    edges: Vec<f64>,
}

/// The schedule that minimises the peak tension of the lift-off of `launch`, searched as the
/// module notes say; `settings` give everything else (the start, the mesh, the integration, the
/// acceleration limit; their schedule is replaced, their rate is the constant start).
pub fn optimize_payout<W: WindField + Sync>(
    launch: &Launch<'_, W>,
    settings: &DynamicLiftoffSettings,
    optimizer: &PayoutOptimizer,
) -> Result<OptimizedPayout, OptimizeError> {
    let (ground_m, target_m) = (launch.ground_m, launch.target_m);
    optimizer.validate()?;
    settings.validate_all()?;
    let o = optimizer;
    let base = DynamicLiftoffSettings {
        winch: super::winch::Winch { max_rate_m_s: o.max_rate_m_s, ..settings.winch },
        schedule: None,
        ..*settings
    };
    let start_m = ground_m + settings.start_height_m;
    let rate0 = settings.payout_rate_at_m_s(start_m).clamp(o.min_rate_m_s, o.max_rate_m_s);
    let span = target_m - start_m;
    // Edges on a 100 m grid, rates on the grid of the rate step from the start rate: schedules an
    // operator can read.
    let edges = (1..o.bands).map(|k| ((start_m + span * k as f64 / o.bands as f64) / 100.0).round() * 100.0).collect();
    let mut point = Point { rates: vec![rate0; o.bands], edges };
    // A point whose bands share one rate is the constant schedule, one band to the target: the
    // same lift-off as no schedule at that rate.
    let schedule_of = |p: &Point| -> Result<PayoutSchedule, OptimizeError> {
        if p.rates.iter().all(|&r| r == p.rates[0]) {
            return PayoutSchedule::constant(p.rates[0], target_m).map_err(|e| OptimizeError::Liftoff(e.into()));
        }
        let mut bands: Vec<PayoutBand> =
            p.edges.iter().zip(&p.rates).map(|(&z, &r)| PayoutBand { top_altitude_m: z, rate_m_s: r }).collect();
        bands.push(PayoutBand { top_altitude_m: target_m, rate_m_s: p.rates[p.rates.len() - 1] });
        PayoutSchedule::new(&bands).map_err(|e| OptimizeError::Liftoff(e.into()))
    };
    let fly = |p: &Point| -> Result<(DynamicAscent, PayoutSchedule), OptimizeError> {
        let schedule = schedule_of(p)?;
        let s = DynamicLiftoffSettings { schedule: Some(schedule), ..base };
        Ok((dynamic_lift_off_in(launch, &s, None)?, schedule))
    };
    let (default_ascent, mut schedule) = fly(&point)?;
    let mut best = (cost(&default_ascent), default_ascent);
    let mut lift_offs = 1;
    let mut rate_step = INITIAL_RATE_STEP_M_S;
    let mut edge_step = INITIAL_EDGE_STEP_M;
    let min_gap = 0.02 * span;
    while rate_step >= o.rate_resolution_m_s && lift_offs + 2 <= o.max_lift_offs {
        let mut improved = false;
        for coordinate in 0..(o.bands + o.bands - 1) {
            if lift_offs + 2 > o.max_lift_offs {
                break;
            }
            let neighbours: Vec<Point> = [-1.0, 1.0]
                .iter()
                .filter_map(|&sign| {
                    let mut q = point.clone();
                    if coordinate < o.bands {
                        let r = (q.rates[coordinate] + sign * rate_step).clamp(o.min_rate_m_s, o.max_rate_m_s);
                        if r == q.rates[coordinate] {
                            return None;
                        }
                        q.rates[coordinate] = r;
                    } else {
                        let k = coordinate - o.bands;
                        let low = if k == 0 { start_m } else { q.edges[k - 1] } + min_gap;
                        let high = if k + 1 == q.edges.len() { target_m } else { q.edges[k + 1] } - min_gap;
                        let z = (q.edges[k] + sign * edge_step).clamp(low, high);
                        if z == q.edges[k] || low >= high {
                            return None;
                        }
                        q.edges[k] = z;
                    }
                    Some(q)
                })
                .collect();
            let flown: Vec<Result<(DynamicAscent, PayoutSchedule), OptimizeError>> = match neighbours.as_slice() {
                [a, b] => {
                    let (x, y) = crate::numerics::parallel::join(|| fly(a), || fly(b));
                    vec![x, y]
                }
                [a] => vec![fly(a)],
                _ => Vec::new(),
            };
            lift_offs += flown.len();
            for (q, result) in neighbours.into_iter().zip(flown) {
                let (ascent, s) = result?;
                if cost(&ascent) < best.0 {
                    best = (cost(&ascent), ascent);
                    schedule = s;
                    point = q;
                    improved = true;
                }
            }
        }
        if !improved {
            rate_step *= 0.5;
            edge_step *= 0.5;
        }
    }
    let settings = DynamicLiftoffSettings { schedule: Some(schedule), ..base };
    Ok(OptimizedPayout { schedule, ascent: best.1, default_ascent, settings, lift_offs })
}
