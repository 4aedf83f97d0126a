//! The quasi-static lift-off of a tethered system through one wind profile (§5.3, Figs. 33–34;
//! docs/model.md §8).
//!
//! The top balloon's altitude rises from ground + Δh to the target in steps of Δh (100 m by
//! default, 500 m in the CLI); at each step the static solve of docs/model.md §5 holds it there. Below their fill
//! altitudes the balloons are slack — their gas volume, and so their drag area, is the helium's
//! zero-pressure volume — and the middle balloon is on the tether only once the paid-out length
//! exceeds L₁₂ (before that it still lies at the winch). The result is the largest tension over
//! the ascent, where it happened, the tension against the top balloon's altitude, and the first
//! step that cannot be held (T_z ≤ 0), after which the ascent stops.
//!
//! The peak is located, not sampled: the fixed steps are a coarse scan (at most [`MAX_STEP_M`]
//! apart), and the largest tension is then searched for near the largest coarse ones. The
//! tension against the top altitude has kinks where the top balloon crosses a seam of the wind
//! profile or the density law (121 of the bundled month's 124 peaks sit on one) and jumps where
//! the middle balloon joins. So the search finds the join (Brent's root of the paid-out length
//! less L₁₂, to [`PEAK_ALTITUDE_TOLERANCE_M`]), solves on the seams inside every coarse interval
//! with an end within [`PEAK_SEARCH_FRACTION`] of the largest tension, and then, beside every
//! local maximum within that fraction, probes each smooth interval one tolerance away: where the
//! curve falls (a peak on a seam) that side is done; where it rises, Brent's parabolic maximum
//! search locates the maximum inside to [`PEAK_ALTITUDE_TOLERANCE_M`] in top altitude (each
//! smooth interval is taken as unimodal, as a golden section would). On the bundled month that is
//! about 19 solves per ascent besides the scan (114 with bisection, every seam and golden
//! sections on both sides), the peak is the same at any step and the classes equal those of a
//! 10 m scan (`launch_classes_do_not_depend_on_the_step`, every profile at 100, 500 and 1000 m).
//! The static solve is one integration from the top down, with nothing to start warm.
//!
//! A tether pulled past its breaking force F_break parts, and the ascent ends there: the first
//! top altitude whose largest tension passes F_break is located (the step that broke, or the
//! search solve that did, scanned every [`BREAK_SCAN_M`] down to the last held step for the first
//! crossing, then Brent's root to [`PEAK_ALTITUDE_TOLERANCE_M`]), so that where it breaks does
//! not depend on the step; that breaking step is the ascent's peak. The solves themselves run
//! with an unbreakable tether (the march does not use F_break), so that a search solve past it
//! still gives its tension. 22 ascents of the bundled month break T1's 12 mm tether in the jet.
//!
//! The gas is that of the replay ([`crate::physics::gas`]): a balloon is slack until it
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
use crate::numerics::roots;
use crate::physics::balloon::Balloon;
use crate::physics::environment::Environment;
use crate::physics::equilibrium::{solve_equilibrium, Failure, Solution, SolveError, SolveOutcome, SolverSettings};
use crate::physics::gas::{GasModel, GasState};
use thiserror::Error;

/// Longest coarse step of the ascent, m: the scan must see every hump of the tension curve.
pub const MAX_STEP_M: f64 = 1000.0;
/// The peak's top altitude is located to this, m (the maximum search and the join's root).
pub const PEAK_ALTITUDE_TOLERANCE_M: f64 = 0.05;
/// Seams are solved in the coarse intervals with an end within this fraction of the largest
/// tension, and the local maxima within it are searched around (on the bundled month at a 1000 m
/// step the interval holding the peak has an end within 5.5 % of the largest for T1, 6 % for T2).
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
    /// The equilibrium, if kept (coarse steps only: the search's solves keep no tether profile).
    pub solution: Option<Solution>,
}

impl AscentStep {
    /// The largest tension in kilograms-force, for display (the paper's unit).
    pub fn max_tension_kgf(&self) -> f64 {
        self.max_tension_n / crate::physics::atmosphere::STANDARD_GRAVITY_M_S2
    }
}

/// The whole ascent.
#[derive(Debug, Clone, PartialEq)]
pub struct Ascent {
    /// Every held step of the coarse scan, from the lowest.
    pub steps: Vec<AscentStep>,
    /// The step that could not be held, with its top altitude, m; the ascent stopped there. A
    /// tether pulled past F_break ([`crate::physics::equilibrium::FailureReason::TetherBreaks`]) is such a step too, also when
    /// only the peak search between two held coarse steps found it (the lowest such top altitude).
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
    /// A profile with more samples than a lift-off takes ([`MAX_LIFTOFF_PROFILE_SAMPLES`]).
    #[error(
        "the wind profile{} has {count} altitude samples: a lift-off takes at most {max} (its ~80 solves per ascent \
         and the peak search on every sample near the peak cost ≈ N² solve steps: 1,000 samples ≈ 1 s a profile, \
         10,000 ≈ 100 s)",
        time.map_or(String::new(), |t| format!(" at {}", crate::weather::time::utc_text(t)))
    )]
    TooManySamples {
        /// The profile's valid time, when known.
        time: Option<chrono::DateTime<chrono::Utc>>,
        /// Its samples.
        count: usize,
        /// The bound, [`MAX_LIFTOFF_PROFILE_SAMPLES`].
        max: usize,
    },
    /// The system or altitudes are invalid.
    #[error(transparent)]
    Solve(#[from] SolveError),
}

/// The most altitude samples a profile may have for a lift-off (a profile in general may have
/// [`crate::physics::wind::MAX_PROFILE_SAMPLES`]): the peak search solves on the samples near the
/// peak, each solve landing on every sample, so the work grows as the square of the count
/// (measured on one profile of T1 under a 10 m/s wind: 1,000 samples 0.93 s, 2,000 4.7 s, 10,000
/// 104 s). ERA5 has 37 pressure or 137 model levels.
pub const MAX_LIFTOFF_PROFILE_SAMPLES: usize = 1_000;

/// Refuses, before any work, a series with a profile a lift-off does not take
/// ([`MAX_LIFTOFF_PROFILE_SAMPLES`]).
pub fn check_liftoff_profiles(instants: &[crate::weather::series::WindInstant]) -> Result<(), LiftoffError> {
    let max = MAX_LIFTOFF_PROFILE_SAMPLES;
    match instants.iter().find(|i| i.profile.altitudes_m().len() > max) {
        Some(i) => Err(LiftoffError::TooManySamples { time: Some(i.time), count: i.profile.altitudes_m().len(), max }),
        None => Ok(()),
    }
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
    let count = environment.wind().altitudes_m().len();
    if count > MAX_LIFTOFF_PROFILE_SAMPLES {
        return Err(LiftoffError::TooManySamples { time: None, count, max: MAX_LIFTOFF_PROFILE_SAMPLES });
    }
    let solver = SolverSettings { record_profile: settings.keep_solutions, ..settings.solver };
    let mut at = Solver { mission, environment, solver, solves: 0, floors: Vec::new(), broken: None };
    let count = (span / step).ceil() as usize;
    let mut steps = Vec::with_capacity(count);
    let mut failure = None;
    let mut broken_step = None;
    for k in 1..=count {
        let top_m = (mission.ground_altitude_m + k as f64 * step).min(mission.target_altitude_m);
        match at.solve(top_m, true)? {
            Ok((s, None)) => {
                at.reached(&s);
                steps.push(s);
            }
            // The tether parts at this step: where, between it and the last held step, is located.
            Ok((s, Some(f))) => {
                let below_m = steps.last().map(|h: &AscentStep| h.top_altitude_m);
                let (at_m, step, f) = locate_break(&mut at, below_m, (top_m, s, f))?;
                broken_step = Some(step);
                failure = Some((at_m, f));
                break;
            }
            // The system cannot hold this step: the ascent ends there.
            Err(f) => {
                failure = Some((top_m, f));
                break;
            }
        }
    }
    let (mut located_peak, located_join_m) = locate_peak(&mut at, &steps)?;
    // A search solve between two held coarse steps that pulls the tether past F_break: the
    // located peak breaks it, so the ascent does, where it first passes F_break below that solve
    // (located as for a coarse step), or at the coarse step's break if that is lower.
    if let Some(search) = at.broken.take() {
        let below_m = steps.iter().rev().map(|s| s.top_altitude_m).find(|&h| h < search.0);
        let (at_m, step, f) = locate_break(&mut at, below_m, search)?;
        if failure.is_none_or(|(coarse_m, _)| at_m < coarse_m) {
            failure = Some((at_m, f));
            broken_step = Some(step);
        }
    }
    // The ascent ends where the tether breaks: the steps above are not flown, and the breaking
    // step (at F_break, above everything held below it) is the ascent's peak.
    if let (Some(step), Some((break_m, _))) = (broken_step, failure) {
        steps.retain(|s| s.top_altitude_m < break_m);
        located_peak = Some(step);
    }
    Ok(Ascent { steps, failure, located_peak, located_join_m, solves: at.solves })
}

/// The spacing at which a coarse step that breaks the tether is scanned for the first crossing of
/// F_break, m (see `locate_break`).
pub const BREAK_SCAN_M: f64 = 10.0;

/// Where the tether breaks between the held top altitude `below_m` (`None`: the first coarse step
/// broke, and the search starts just above the winch) and the coarse step `broken` (its top
/// altitude, step and break): the first top altitude whose largest tension passes F_break, by
/// Brent's root of (tension − F_break) to [`PEAK_ALTITUDE_TOLERANCE_M`], so that the break does
/// not depend on the coarse step. Returns that top altitude, its step and the break.
fn locate_break(
    at: &mut Solver<'_, '_>,
    below_m: Option<f64>,
    broken: (f64, AscentStep, Failure),
) -> Result<(f64, AscentStep, Failure), SolveError> {
    let breaking_force_n = at.mission.system.tether.breaking_force_n;
    // Just above the winch when nothing held (a solve needs the top above it).
    let low_m = below_m.unwrap_or(at.mission.ground_altitude_m + PEAK_ALTITUDE_TOLERANCE_M).min(broken.0);
    let (mut high_m, mut high, mut failure) = broken;
    // The first crossing: the tension may pass F_break, fall back (at a kink, or where the middle
    // balloon joins) and pass it again within one coarse step, so the step is scanned every
    // [`BREAK_SCAN_M`] (on the grid of a scan at that step from the winch) and Brent's root taken
    // in the first interval whose upper end breaks.
    let ground_m = at.mission.ground_altitude_m;
    let first = ((low_m - ground_m) / BREAK_SCAN_M).floor() as i64 + 1;
    let mut seams: Vec<f64> = (first..)
        .map(|k| ground_m + k as f64 * BREAK_SCAN_M)
        .take_while(|&h| h < high_m)
        .filter(|&h| h > low_m)
        .collect();
    seams.push(high_m);
    let mut solve_error = None;
    let mut excess = |h: f64| match at.solve(h, false) {
        Ok(Ok((s, _))) => s.max_tension_n - breaking_force_n,
        // A step that cannot be held is no break; one that errs stops the search.
        Ok(Err(_)) => -breaking_force_n,
        Err(e) => {
            solve_error = Some(e);
            f64::NAN
        }
    };
    let root = match excess(low_m) {
        e if e < 0.0 => {
            let mut left_m = low_m;
            let mut found = None;
            for right_m in seams {
                if excess(right_m) >= 0.0 {
                    found = roots::brent(&mut excess, left_m, right_m, PEAK_ALTITUDE_TOLERANCE_M).ok();
                    break;
                }
                left_m = right_m;
            }
            found
        }
        // Broken from the winch up: it parts at lift-off.
        e if e >= 0.0 && below_m.is_none() => Some(low_m),
        _ => None,
    };
    if let Some(e) = solve_error {
        return Err(e);
    }
    // The first altitude found past F_break: the root or just above it (Brent's answer may sit a
    // hair below), else the coarse step itself.
    for h in root.into_iter().flat_map(|r| [r, r + 0.5 * PEAK_ALTITUDE_TOLERANCE_M]) {
        if h >= high_m {
            break;
        }
        if let Ok((s, Some(f))) = at.solve(h, false)? {
            (high_m, high, failure) = (h, s, f);
            break;
        }
    }
    Ok((high_m, high, failure))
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
    /// The lowest search solve whose tether broke: its top altitude, m, its step and the break.
    broken: Option<(f64, AscentStep, Failure)>,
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

    /// The solve at `top_m`, with its tether profile if `record` (and the settings keep them), and
    /// the tether's break if its tension passes F_break there. The solve itself runs with an
    /// unbreakable tether (the march does not use F_break), so that a step past F_break still
    /// gives its tension: the peak search needs it, and the located peak is then the breaking one.
    fn solve(
        &mut self,
        top_m: f64,
        record: bool,
    ) -> Result<Result<(AscentStep, Option<Failure>), Failure>, SolveError> {
        self.solves += 1;
        let settings = SolverSettings { record_profile: record && self.solver.record_profile, ..self.solver };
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
        let breaking_force_n = system.tether.breaking_force_n;
        system.tether.breaking_force_n = f64::MAX;
        Ok(match solve_equilibrium(&system, self.environment, top_m, m.ground_altitude_m, &settings)? {
            SolveOutcome::Held(s) => {
                let s = Solution { breaking_force_n, ..s };
                let broken = s.tether_break();
                let top_gas = system.top.vented(&self.environment.air(top_m)).0.gas_state(&self.environment.air(top_m));
                let middle_gas = s.middle.zip(system.middle).map(|(state, mid)| {
                    let air = self.environment.air(state.altitude_m);
                    mid.balloon.vented(&air).0.gas_state(&air)
                });
                let step = AscentStep {
                    top_altitude_m: top_m,
                    tether_length_m: s.tether_length_m,
                    max_tension_n: s.max_tension_n,
                    max_tension_arc_length_m: s.max_tension_arc_length_m,
                    middle_attached: s.middle.is_some(),
                    top_gas,
                    middle_gas,
                    solution: settings.record_profile.then_some(s),
                };
                Ok((step, broken))
            }
            SolveOutcome::CannotHold(f) => Err(f),
        })
    }

    /// The solve at `top_m` if it holds (no tether profile: a search solve is not logged); a step
    /// that cannot be held is no peak candidate. One past F_break is, and its break is kept.
    fn held(&mut self, top_m: f64) -> Result<Option<AscentStep>, SolveError> {
        match self.solve(top_m, false)? {
            Ok((step, broken)) => {
                if let Some(f) = broken.filter(|_| self.broken.as_ref().is_none_or(|(h, _, _)| top_m < *h)) {
                    self.broken = Some((top_m, step.clone(), f));
                }
                Ok(Some(step))
            }
            Err(_) => Ok(None),
        }
    }
}

/// The peak of the ascent located from the coarse `steps`, and the located middle-balloon join.
fn locate_peak(at: &mut Solver<'_, '_>, steps: &[AscentStep]) -> Result<(Option<AscentStep>, Option<f64>), SolveError> {
    let Some(last) = steps.last() else { return Ok((None, None)) };
    let ground_m = at.mission.ground_altitude_m;
    let mut samples: Vec<AscentStep> = steps.iter().map(|s| AscentStep { solution: None, ..s.clone() }).collect();
    let tension = |s: &AscentStep| s.max_tension_n;
    let join_m = locate_join(at, &mut samples)?;
    samples.sort_by(|a, b| a.top_altitude_m.total_cmp(&b.top_altitude_m));

    // The top balloon on the seams of the wind and the density (where the curve has kinks) inside
    // every interval between the samples so far with an end near the largest: the curve is
    // continuous inside one, so an interval whose ends are both far below the largest holds no
    // peak unless it rises and falls by that much within the step ([`PEAK_SEARCH_FRACTION`]).
    let anchors_best = samples.iter().map(tension).fold(f64::NEG_INFINITY, f64::max);
    let mut seams = Vec::new();
    for seam_m in at.environment.breakpoints_m() {
        if seam_m <= ground_m || seam_m >= last.top_altitude_m {
            continue;
        }
        let k = samples.partition_point(|s| s.top_altitude_m < seam_m);
        if samples[k].top_altitude_m == seam_m {
            continue;
        }
        let near = k.checked_sub(1).map_or(tension(&samples[k]), |j| tension(&samples[j]).max(tension(&samples[k])));
        if near >= PEAK_SEARCH_FRACTION * anchors_best {
            seams.extend(at.held(seam_m)?);
        }
    }
    samples.extend(seams);
    samples.sort_by(|a, b| a.top_altitude_m.total_cmp(&b.top_altitude_m));
    samples.dedup_by(|a, b| a.top_altitude_m == b.top_altitude_m);

    // On both smooth intervals beside every local maximum near the largest, the maximum inside.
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
        let lower = match below {
            None => Some((ground_m, None)),
            Some(b) => Some((b.top_altitude_m, Some(tension(b)))).filter(|_| b.middle_attached == s.middle_attached),
        };
        let upper =
            above.filter(|a| a.middle_attached == s.middle_attached).map(|a| (a.top_altitude_m, Some(tension(a))));
        for (end_m, end_n) in [lower, upper].into_iter().flatten() {
            found.extend(side_maximum(at, s, end_m, end_n)?);
        }
    }
    samples.extend(found);
    let peak = samples.into_iter().max_by(|a, b| tension(a).total_cmp(&tension(b)));
    Ok((peak, join_m))
}

/// The top altitude at which the middle balloon joins, to [`PEAK_ALTITUDE_TOLERANCE_M`]: Brent's
/// root of (tether paid out − L₁₂) between the last sample without it and the first with it
/// (the length is smooth in the top altitude on either side and L₁₂ at the join, so a few solves
/// do what bisection needs fourteen for). Both ends of the final bracket join `samples`.
fn locate_join(at: &mut Solver<'_, '_>, samples: &mut Vec<AscentStep>) -> Result<Option<f64>, SolveError> {
    let Some(l12_m) = at.mission.system.middle.map(|m| m.tether_length_below_top_m) else { return Ok(None) };
    let Some(j) = samples.iter().position(|s| s.middle_attached) else { return Ok(None) };
    // Negative without the middle balloon, positive with it (never zero: the side stays known).
    let side = |s: &AscentStep| {
        let excess_m = s.tether_length_m - l12_m;
        if s.middle_attached {
            excess_m.max(f64::MIN_POSITIVE)
        } else {
            excess_m.min(-f64::MIN_POSITIVE)
        }
    };
    let mut hi = samples[j].clone();
    let mut lo = j.checked_sub(1).map(|k| samples[k].clone());
    // The top at the ground pays out nothing.
    let (lo_m, lo_excess) = lo.as_ref().map_or((at.mission.ground_altitude_m, -l12_m), |s| (s.top_altitude_m, side(s)));
    let (hi_m, hi_excess) = (hi.top_altitude_m, side(&hi));
    let mut error = None;
    // An ascent that cannot be held inside the bracket stops the search (NaN ends Brent's).
    let _ = roots::brent(
        |h_m| {
            if h_m == lo_m {
                return lo_excess;
            }
            if h_m == hi_m {
                return hi_excess;
            }
            match at.held(h_m) {
                Ok(Some(s)) => {
                    let excess = side(&s);
                    if s.middle_attached && s.top_altitude_m < hi.top_altitude_m {
                        hi = s;
                    } else if !s.middle_attached && lo.as_ref().is_none_or(|l| s.top_altitude_m > l.top_altitude_m) {
                        lo = Some(s);
                    }
                    excess
                }
                Ok(None) => f64::NAN,
                Err(e) => {
                    error = Some(e);
                    f64::NAN
                }
            }
        },
        lo_m,
        hi_m,
        JOIN_ROOT_TOLERANCE_M,
    );
    if let Some(e) = error {
        return Err(e);
    }
    let join_m = hi.top_altitude_m;
    samples.push(hi);
    samples.extend(lo);
    samples.sort_by(|a, b| a.top_altitude_m.total_cmp(&b.top_altitude_m));
    samples.dedup_by(|a, b| a.top_altitude_m == b.top_altitude_m);
    Ok(Some(join_m))
}

/// Tolerance handed to Brent's root for the join: its final bracket is within
/// [`PEAK_ALTITUDE_TOLERANCE_M`] (Brent's own bracket may exceed the tolerance by rounding).
const JOIN_ROOT_TOLERANCE_M: f64 = 0.9 * PEAK_ALTITUDE_TOLERANCE_M;

/// The largest tension between the sample `from` and the top altitude `to_m` (a smooth interval;
/// `to_n` the tension there, if solved), to [`PEAK_ALTITUDE_TOLERANCE_M`]; `None` if nothing
/// beats `from`. One solve a tolerance from `from` tells whether the curve rises into the
/// interval: if it does not, the interval's maximum (unimodal, as a golden section assumes) is
/// within the tolerance of `from` — most peaks sit on a seam, where the curve falls on both
/// sides. If it does, Brent's parabolic maximum search on the interval.
fn side_maximum(
    at: &mut Solver<'_, '_>,
    from: &AscentStep,
    to_m: f64,
    to_n: Option<f64>,
) -> Result<Option<AscentStep>, SolveError> {
    let tol = PEAK_ALTITUDE_TOLERANCE_M;
    let (from_m, from_n) = (from.top_altitude_m, from.max_tension_n);
    if (to_m - from_m).abs() <= tol {
        return Ok(None);
    }
    let Some(probe) = at.held(from_m + tol.copysign(to_m - from_m))? else { return Ok(None) };
    if probe.max_tension_n <= from_n {
        return Ok(None);
    }
    let known = [(from_m, from_n), (to_m, to_n.unwrap_or(f64::NEG_INFINITY))];
    brent_maximum(at, probe, (from_m.min(to_m), from_m.max(to_m)), known)
}

/// Golden-section ratio (3 − √5)/2 of Brent's minimisation.
const CGOLD: f64 = 0.381_966_011_250_105_1;

/// Brent's maximum search (golden section with parabolic steps; Brent 1973, ch. 5) of the tension
/// on the open interval `(a, b)` from the solved `best` inside it, with the tensions `known` at
/// the ends (−∞ when not solved) as the first parabola's other points. Located to
/// [`PEAK_ALTITUDE_TOLERANCE_M`]: it stops when the maximum is within that of the best solve.
fn brent_maximum(
    at: &mut Solver<'_, '_>,
    best: AscentStep,
    (mut a, mut b): (f64, f64),
    known: [(f64, f64); 2],
) -> Result<Option<AscentStep>, SolveError> {
    let tol1 = 0.5 * PEAK_ALTITUDE_TOLERANCE_M;
    // Minimise −T: x the best point, w the second best, v the one before.
    let (mut x, mut fx) = (best.top_altitude_m, -best.max_tension_n);
    let [(w0, fw0), (v0, fv0)] = known;
    let (mut w, mut fw, mut v, mut fv) = (w0, -fw0, v0, -fv0);
    if !fv.is_finite() {
        (v, fv) = (w, fw);
    }
    let mut best = best;
    // The first step may be parabolic, through the seeds.
    let (mut d, mut e): (f64, f64) = (0.0, b - a);
    for _ in 0..MAX_SEARCH_SOLVES {
        let xm = 0.5 * (a + b);
        let tol2 = 2.0 * tol1;
        if (x - xm).abs() <= tol2 - 0.5 * (b - a) {
            break;
        }
        let mut golden = true;
        if e.abs() > tol1 {
            let r = (x - w) * (fx - fv);
            let mut q = (x - v) * (fx - fw);
            let mut p = (x - v) * q - (x - w) * r;
            q = 2.0 * (q - r);
            if q > 0.0 {
                p = -p;
            }
            q = q.abs();
            // A parabolic step shorter than half the step before last, inside the bracket.
            if q != 0.0 && p.abs() < (0.5 * q * e).abs() && p > q * (a - x) && p < q * (b - x) {
                e = d;
                d = p / q;
                let u = x + d;
                if u - a < tol2 || b - u < tol2 {
                    d = tol1.copysign(xm - x);
                }
                golden = false;
            }
        }
        if golden {
            e = if x >= xm { a - x } else { b - x };
            d = CGOLD * e;
        }
        let u = if d.abs() >= tol1 { x + d } else { x + tol1.copysign(d) };
        let Some(s) = at.held(u)? else { break };
        let fu = -s.max_tension_n;
        if fu <= fx {
            if u >= x {
                a = x;
            } else {
                b = x;
            }
            (v, fv, w, fw, x, fx) = (w, fw, x, fx, u, fu);
            best = s;
        } else {
            if u < x {
                a = u;
            } else {
                b = u;
            }
            if fu <= fw || w == x {
                (v, fv, w, fw) = (w, fw, u, fu);
            } else if fu <= fv || v == x || v == w {
                (v, fv) = (u, fu);
            }
        }
    }
    Ok(Some(best))
}

/// A bound on the solves of one maximum search (it needs about ten).
const MAX_SEARCH_SOLVES: usize = 100;
