//! The quasi-static lift-off of a tethered system through one wind profile (§5.3, Figs. 33–34;
//! docs/model.md §8).
//!
//! The top balloon's altitude rises from ground + Δh to the target in steps of Δh (100 m by
//! default); at each step the static solve of docs/model.md §5 holds it there. Below their fill
//! altitudes the balloons are slack — their gas volume, and so their drag area, is the helium's
//! zero-pressure volume — and the middle balloon is on the tether only once the paid-out length
//! exceeds L₁₂ (before that it still lies at the winch). The result is the largest tension over
//! the ascent, where it happened, the tension against the top balloon's altitude, and the first
//! step that cannot be held (T_z ≤ 0), after which the ascent stops.
//!
//! The peak is located, not sampled: the fixed steps are a coarse scan (at most
//! [`MAX_STEP_M`] apart), and the largest tension is then searched for around every coarse local
//! maximum within [`PEAK_SEARCH_FRACTION`] of the largest. The tension against the top altitude
//! has kinks where the top balloon crosses a seam of the wind profile or the density law (most
//! peaks of the bundled month sit on one) and jumps where the middle balloon joins, so the
//! search solves on those seams, finds the join by bisection, and runs a golden-section maximum
//! search on each smooth interval next to the best sample, to [`PEAK_ALTITUDE_TOLERANCE_M`] in
//! top altitude. The classes on the bundled month then equal those of a 10 m scan for any step.
//!
//! The gas is that of the replay ([`crate::physics::gas`], issue #13): a balloon is slack until it
//! fills; a superpressure balloon that overshoots is reported with its overpressure
//! ([`AscentStep::top_gas`]); a zero-pressure balloon vents what does not fit, for good. The vented
//! helium is carried up the ascent although the peak search solves out of order: the helium a
//! zero-pressure balloon holds at top altitude h is min(m_filled, the smallest capacity it met on
//! the way up to h), and that smallest capacity is kept as a running minimum over the coarse scan
//! (which is solved in order). A solve at any h — scan or search — starts from the running minimum
//! of the last coarse step below h; its own altitude's capacity is then applied by the balloon's
//! load (the helium it cannot hold gives no lift), so the result is exact provided each balloon's
//! capacity between two coarse steps is smallest at one of the two ends (its altitude monotone
//! within a step where it can vent; the top balloon's altitude *is* the top altitude, so for it
//! this always holds). The middle balloon's altitude is not monotone everywhere (on the bundled
//! month it sinks by about a metre near 7 km, slack there); the test
//! `middle_balloon_altitude_rises_with_the_top` checks that it is wherever it can vent.

use crate::mission::flight::Mission;
use crate::physics::balloon::Balloon;
use crate::physics::environment::Environment;
use crate::physics::equilibrium::{solve_equilibrium, Failure, Solution, SolveError, SolveOutcome, SolverSettings};
use crate::physics::gas::{GasModel, GasState};
use thiserror::Error;

/// Longest coarse step of the ascent, m: the scan must see every hump of the tension curve.
pub const MAX_STEP_M: f64 = 1000.0;
/// The peak's top altitude is located to this, m (golden section and the join's bisection).
pub const PEAK_ALTITUDE_TOLERANCE_M: f64 = 0.05;
/// Coarse local maxima within this fraction of the largest are searched around.
pub const PEAK_SEARCH_FRACTION: f64 = 0.9;

/// Settings of the lift-off.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LiftoffSettings {
    /// Altitude step of the coarse scan of the top balloon, m (default 100 m, at most
    /// [`MAX_STEP_M`]); the peak is then located exactly.
    pub step_m: f64,
    /// Solver settings.
    pub solver: SolverSettings,
    /// Keep every step's solution (tether profile) for logging; default off.
    pub keep_solutions: bool,
}

impl Default for LiftoffSettings {
    fn default() -> Self {
        Self {
            step_m: 100.0,
            solver: SolverSettings { record_profile: false, ..SolverSettings::default() },
            keep_solutions: false,
        }
    }
}

/// One step of the ascent.
#[derive(Debug, Clone, PartialEq)]
pub struct AscentStep {
    /// Top balloon altitude, m.
    pub top_altitude_m: f64,
    /// Tether paid out, m.
    pub tether_length_m: f64,
    /// Largest tension along the tether, N.
    pub max_tension_n: f64,
    /// Arc length below the top of that largest tension, m.
    pub max_tension_arc_length_m: f64,
    /// Whether the middle balloon is on the tether.
    pub middle_attached: bool,
    /// The top balloon's gas at the top altitude after any venting on the way up (helium held,
    /// fill fraction, overpressure of a superpressure balloon that overshoots its fill altitude).
    pub top_gas: GasState,
    /// The middle balloon's gas at its altitude, when it is on the tether.
    pub middle_gas: Option<GasState>,
    /// The equilibrium, if kept.
    pub solution: Option<Solution>,
}

/// The whole ascent.
#[derive(Debug, Clone, PartialEq)]
pub struct Ascent {
    /// Every held step of the coarse scan, from the lowest.
    pub steps: Vec<AscentStep>,
    /// The step that could not be held, with its top altitude, m; the ascent stopped there.
    pub failure: Option<(f64, Failure)>,
    /// The located peak (see the module notes); `None` when no step held.
    pub located_peak: Option<AscentStep>,
    /// The top altitude at which the middle balloon joins, located to
    /// [`PEAK_ALTITUDE_TOLERANCE_M`] (the first altitude found with it on the tether), m.
    pub located_join_m: Option<f64>,
    /// Static solves the whole ascent took (scan and search).
    pub solves: usize,
}

impl Ascent {
    /// The step with the largest tension: the located peak, or the largest of the steps.
    pub fn peak(&self) -> Option<&AscentStep> {
        self.located_peak
            .as_ref()
            .or_else(|| self.steps.iter().max_by(|a, b| a.max_tension_n.total_cmp(&b.max_tension_n)))
    }

    /// Top altitude at which the middle balloon joined the tether, m.
    pub fn middle_join_altitude_m(&self) -> Option<f64> {
        self.located_join_m.or_else(|| self.steps.iter().find(|s| s.middle_attached).map(|s| s.top_altitude_m))
    }
}

/// Settings that make no ascent.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum LiftoffError {
    /// A step that is not a positive length up to [`MAX_STEP_M`], or that makes too many steps.
    #[error("lift-off step {step_m} m must be positive, at most 1000 m (a coarse scan: the peak is then located) and give at most 100,000 steps")]
    Step {
        /// The step, m.
        step_m: f64,
    },
    /// The system or altitudes are invalid.
    #[error(transparent)]
    Solve(#[from] SolveError),
}

/// The lift-off of `mission` (fresh balloons) through `environment`.
pub fn lift_off(
    mission: &Mission,
    environment: &Environment<'_>,
    settings: &LiftoffSettings,
) -> Result<Ascent, LiftoffError> {
    let span = mission.target_altitude_m - mission.ground_altitude_m;
    let step = settings.step_m;
    if !(step.is_finite() && step > 0.0 && step <= MAX_STEP_M && span / step <= 100_000.0) {
        return Err(LiftoffError::Step { step_m: step });
    }
    let solver = SolverSettings { record_profile: settings.keep_solutions, ..settings.solver };
    let mut at = Solver { mission, environment, solver, solves: 0, floors: Vec::new() };
    let count = (span / step).ceil() as usize;
    let mut steps = Vec::with_capacity(count);
    let mut failure = None;
    for k in 1..=count {
        let top_m = (mission.ground_altitude_m + k as f64 * step).min(mission.target_altitude_m);
        match at.solve(top_m)? {
            Ok(s) => {
                at.reached(&s);
                steps.push(s);
            }
            Err(f) => {
                failure = Some((top_m, f));
                break;
            }
        }
    }
    let (located_peak, located_join_m) = locate_peak(&mut at, &steps)?;
    Ok(Ascent { steps, failure, located_peak, located_join_m, solves: at.solves })
}

/// The smallest helium capacity each balloon has met up to a coarse step (zero-pressure venting).
#[derive(Debug, Clone, Copy)]
struct Floor {
    /// Top altitude of the coarse step, m.
    top_altitude_m: f64,
    /// Smallest capacity of the top balloon so far, kg.
    top_kg: f64,
    /// Smallest capacity of the middle balloon so far, kg (∞ before it joins).
    middle_kg: f64,
}

/// Static solves of one ascent at given top altitudes, counted.
struct Solver<'a, 'e> {
    mission: &'a Mission,
    environment: &'a Environment<'e>,
    solver: SolverSettings,
    solves: usize,
    /// Running minimum of the capacities after every held coarse step, in order of altitude.
    floors: Vec<Floor>,
}

/// `balloon` holding at most `floor_kg` if it vents (zero-pressure); unchanged otherwise.
fn vented_to(balloon: Balloon, floor_kg: f64) -> Balloon {
    match balloon.gas {
        GasModel::ZeroPressure => Balloon { helium_mass_kg: balloon.helium_mass_kg.min(floor_kg), ..balloon },
        GasModel::Superpressure { .. } => balloon,
    }
}

impl Solver<'_, '_> {
    /// Records the capacities met at the coarse step `s` (solved in order of altitude).
    fn reached(&mut self, s: &AscentStep) {
        let last = self.floors.last().copied();
        self.floors.push(Floor {
            top_altitude_m: s.top_altitude_m,
            top_kg: last.map_or(f64::INFINITY, |f| f.top_kg).min(s.top_gas.capacity_kg),
            middle_kg: last
                .map_or(f64::INFINITY, |f| f.middle_kg)
                .min(s.middle_gas.map_or(f64::INFINITY, |g| g.capacity_kg)),
        });
    }

    fn solve(&mut self, top_m: f64) -> Result<Result<AscentStep, Failure>, SolveError> {
        self.solves += 1;
        let m = self.mission;
        // The helium left after the venting below `top_m` (the last coarse step strictly below).
        let below = self.floors.partition_point(|f| f.top_altitude_m < top_m);
        let mut system = m.system;
        if let Some(f) = below.checked_sub(1).map(|k| self.floors[k]) {
            system.top = vented_to(system.top, f.top_kg);
            if let Some(mid) = system.middle.as_mut() {
                mid.balloon = vented_to(mid.balloon, f.middle_kg);
            }
        }
        Ok(match solve_equilibrium(&system, self.environment, top_m, m.ground_altitude_m, &self.solver)? {
            SolveOutcome::Held(s) => {
                let top_gas = system.top.vented(&self.environment.air(top_m)).0.gas_state(&self.environment.air(top_m));
                let middle_gas = s.middle.zip(system.middle).map(|(state, mid)| {
                    let air = self.environment.air(state.altitude_m);
                    mid.balloon.vented(&air).0.gas_state(&air)
                });
                Ok(AscentStep {
                    top_altitude_m: top_m,
                    tether_length_m: s.tether_length_m,
                    max_tension_n: s.max_tension_n,
                    max_tension_arc_length_m: s.max_tension_arc_length_m,
                    middle_attached: s.middle.is_some(),
                    top_gas,
                    middle_gas,
                    solution: self.solver.record_profile.then_some(s),
                })
            }
            SolveOutcome::CannotHold(f) => Err(f),
        })
    }

    /// The solve at `top_m` if it holds; a step that cannot be held is no peak candidate.
    fn held(&mut self, top_m: f64) -> Result<Option<AscentStep>, SolveError> {
        Ok(self.solve(top_m)?.ok())
    }
}

/// Golden-section ratio (√5 − 1)/2.
const GOLDEN: f64 = 0.618_033_988_749_894_9;

/// The peak of the ascent located from the coarse `steps`, and the located middle-balloon join.
fn locate_peak(at: &mut Solver<'_, '_>, steps: &[AscentStep]) -> Result<(Option<AscentStep>, Option<f64>), SolveError> {
    let Some(last) = steps.last() else { return Ok((None, None)) };
    let ground_m = at.mission.ground_altitude_m;
    let mut samples: Vec<AscentStep> = steps.iter().map(|s| AscentStep { solution: None, ..s.clone() }).collect();
    let tension = |s: &AscentStep| s.max_tension_n;

    // The middle balloon's join: bisection between the last step without it and the first with.
    let mut join_m = None;
    if let Some(j) = samples.iter().position(|s| s.middle_attached) {
        let (mut lo, mut hi) =
            if j == 0 { (None, samples[0].clone()) } else { (Some(samples[j - 1].clone()), samples[j].clone()) };
        let mut lo_m = lo.as_ref().map_or(ground_m, |s| s.top_altitude_m);
        while hi.top_altitude_m - lo_m > PEAK_ALTITUDE_TOLERANCE_M {
            let mid_m = 0.5 * (lo_m + hi.top_altitude_m);
            match at.held(mid_m)? {
                Some(s) if s.middle_attached => hi = s,
                Some(s) => {
                    lo_m = mid_m;
                    lo = Some(s);
                }
                None => break,
            }
        }
        join_m = Some(hi.top_altitude_m);
        samples.push(hi);
        samples.extend(lo);
    }

    // The top balloon on every seam of the wind and the density (where the curve has kinks).
    for seam_m in at.environment.breakpoints_m() {
        if seam_m > ground_m && seam_m < last.top_altitude_m && !samples.iter().any(|s| s.top_altitude_m == seam_m) {
            samples.extend(at.held(seam_m)?);
        }
    }
    samples.sort_by(|a, b| a.top_altitude_m.total_cmp(&b.top_altitude_m));
    samples.dedup_by(|a, b| a.top_altitude_m == b.top_altitude_m);

    // Golden section on both smooth intervals beside every local maximum near the largest.
    let best = samples.iter().map(tension).fold(f64::NEG_INFINITY, f64::max);
    let mut found = Vec::new();
    for k in 0..samples.len() {
        let s = &samples[k];
        let below = k.checked_sub(1).map(|j| &samples[j]);
        let above = samples.get(k + 1);
        let local_max =
            below.is_none_or(|b| tension(s) >= tension(b)) && above.is_none_or(|a| tension(s) >= tension(a));
        if !local_max || tension(s) < PEAK_SEARCH_FRACTION * best {
            continue;
        }
        // Never across the middle balloon's join, where the curve jumps.
        let lower_m = match below {
            None => Some(ground_m),
            Some(b) => Some(b.top_altitude_m).filter(|_| b.middle_attached == s.middle_attached),
        };
        let upper_m = above.filter(|a| a.middle_attached == s.middle_attached).map(|a| a.top_altitude_m);
        for end_m in [lower_m, upper_m].into_iter().flatten() {
            found.extend(golden_maximum(at, s, end_m)?);
        }
    }
    samples.extend(found);
    let peak = samples.into_iter().max_by(|a, b| tension(a).total_cmp(&tension(b)));
    Ok((peak, join_m))
}

/// The largest tension between the sample `from` and the top altitude `to_m` (a smooth interval),
/// by golden section to [`PEAK_ALTITUDE_TOLERANCE_M`]; `None` if nothing beats `from`.
fn golden_maximum(at: &mut Solver<'_, '_>, from: &AscentStep, to_m: f64) -> Result<Option<AscentStep>, SolveError> {
    let (mut a, mut b) = (from.top_altitude_m, to_m);
    let mut best: Option<AscentStep> = None;
    let keep = |s: AscentStep, best: &mut Option<AscentStep>| {
        let t = s.max_tension_n;
        if t > from.max_tension_n && best.as_ref().is_none_or(|b| t > b.max_tension_n) {
            *best = Some(s.clone());
        }
        t
    };
    let mut x1 = b - GOLDEN * (b - a);
    let mut x2 = a + GOLDEN * (b - a);
    let Some(s1) = at.held(x1)? else { return Ok(None) };
    let Some(s2) = at.held(x2)? else { return Ok(None) };
    let (mut f1, mut f2) = (keep(s1, &mut best), keep(s2, &mut best));
    while (b - a).abs() > PEAK_ALTITUDE_TOLERANCE_M {
        if f1 >= f2 {
            b = x2;
            x2 = x1;
            f2 = f1;
            x1 = b - GOLDEN * (b - a);
            let Some(s) = at.held(x1)? else { break };
            f1 = keep(s, &mut best);
        } else {
            a = x1;
            x1 = x2;
            f1 = f2;
            x2 = a + GOLDEN * (b - a);
            let Some(s) = at.held(x2)? else { break };
            f2 = keep(s, &mut best);
        }
    }
    Ok(best)
}
