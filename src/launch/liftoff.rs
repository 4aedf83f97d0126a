//! The quasi-static lift-off of a tethered system through one wind profile (§5.3, Figs. 33–34;
//! MODEL.md §8).
//!
//! The top balloon's altitude rises from ground + Δh to the target in steps of Δh (100 m by
//! default); at each step the static solve of MODEL.md §5 holds it there. Below their fill
//! altitudes the balloons are slack — their gas volume, and so their drag area, is the helium's
//! zero-pressure volume — and the middle balloon is on the tether only once the paid-out length
//! exceeds L₁₂ (before that it still lies at the winch). The result is the largest tension over
//! the ascent, where it happened, the tension against the top balloon's altitude, and the first
//! step that cannot be held (T_z ≤ 0), after which the ascent stops.

use crate::mission::replay::Mission;
use crate::physics::environment::Environment;
use crate::physics::equilibrium::{solve_equilibrium, Failure, Solution, SolveError, SolveOutcome, SolverSettings};
use thiserror::Error;

/// Settings of the lift-off.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LiftoffSettings {
    /// Altitude step of the top balloon, m (default 100 m).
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
    /// The equilibrium, if kept.
    pub solution: Option<Solution>,
}

/// The whole ascent.
#[derive(Debug, Clone, PartialEq)]
pub struct Ascent {
    /// Every held step, from the lowest.
    pub steps: Vec<AscentStep>,
    /// The step that could not be held, with its top altitude, m; the ascent stopped there.
    pub failure: Option<(f64, Failure)>,
}

impl Ascent {
    /// The step with the largest tension.
    pub fn peak(&self) -> Option<&AscentStep> {
        self.steps.iter().max_by(|a, b| a.max_tension_n.total_cmp(&b.max_tension_n))
    }

    /// Top altitude at which the middle balloon joined the tether, m.
    pub fn middle_join_altitude_m(&self) -> Option<f64> {
        self.steps.iter().find(|s| s.middle_attached).map(|s| s.top_altitude_m)
    }
}

/// Settings that make no ascent.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum LiftoffError {
    /// A step that is not a positive length, or that makes too many steps.
    #[error("lift-off step {step_m} m must be positive and give at most 100,000 steps")]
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
    if !(step.is_finite() && step > 0.0 && span / step <= 100_000.0) {
        return Err(LiftoffError::Step { step_m: step });
    }
    let solver = SolverSettings { record_profile: settings.keep_solutions, ..settings.solver };
    let count = (span / step).ceil() as usize;
    let mut steps = Vec::with_capacity(count);
    // The gas model of the flight (issue #13): helium a zero-pressure balloon vents on the way up
    // is gone for the rest of the ascent.
    let mut system = mission.system;
    for k in 1..=count {
        let top_m = (mission.ground_altitude_m + k as f64 * step).min(mission.target_altitude_m);
        match solve_equilibrium(&system, environment, top_m, mission.ground_altitude_m, &solver)? {
            SolveOutcome::Held(s) => {
                system.top = system.top.vented(&environment.air(top_m)).0;
                if let (Some(m), Some(at)) = (system.middle.as_mut(), s.middle) {
                    m.balloon = m.balloon.vented(&environment.air(at.altitude_m)).0;
                }
                steps.push(AscentStep {
                    top_altitude_m: top_m,
                    tether_length_m: s.tether_length_m,
                    max_tension_n: s.max_tension_n,
                    max_tension_arc_length_m: s.max_tension_arc_length_m,
                    middle_attached: s.middle.is_some(),
                    solution: settings.keep_solutions.then_some(s),
                })
            }
            SolveOutcome::CannotHold(f) => return Ok(Ascent { steps, failure: Some((top_m, f)) }),
        }
    }
    Ok(Ascent { steps, failure: None })
}
