//! The system a scenario flies, and what one equilibrium of it shows (docs/model.md §5–§6).
//!
//! A scenario flies its flight system when it has one; a design-only scenario flies the system
//! its `DesignSpec` designs by the constant-K_SF method (Eqs. 18–19) at the envelope's maximum
//! wind. `solve`, `compare` and `simulate` all start from this system. The only other fact of a
//! solve the tables add is whether the middle balloon is on the tether at all (the winch may pay
//! out less than the L₁₂ it hangs below the top balloon).

use crate::design::method::{design_system, DesignError, DesignOutcome, DesignSpec, Infeasibility};
use crate::physics::environment::{DensitySource, Environment, EnvironmentError};
use crate::physics::equilibrium::{Solution, SolverSettings, TetherSystem};
use crate::physics::wind::WindProfile;
use thiserror::Error;

/// Why there is no system to fly.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum FlownSystemError {
    /// Neither a flight system nor a design.
    #[error("no flight system and no design")]
    Nothing,
    /// The design has no feasible system.
    #[error("the design has no feasible system: {0}")]
    Infeasible(Infeasibility),
    /// The design method failed.
    #[error(transparent)]
    Design(#[from] DesignError),
    /// The maximum wind makes no environment.
    #[error(transparent)]
    Environment(#[from] EnvironmentError),
}

/// The system flown and the altitude its winch holds the top balloon at, m: `flight` when given,
/// or else the design of `design` at `max_wind`.
pub fn flown_system(
    flight: Option<(TetherSystem, f64)>,
    design: Option<&DesignSpec>,
    max_wind: &WindProfile,
    density: DensitySource,
    solver: &SolverSettings,
) -> Result<(TetherSystem, f64), FlownSystemError> {
    if let Some(flight) = flight {
        return Ok(flight);
    }
    let spec = design.ok_or(FlownSystemError::Nothing)?;
    match design_system(spec, &Environment::new(max_wind, density)?, solver)? {
        DesignOutcome::Feasible(d) => Ok((d.system, spec.target_altitude_m)),
        DesignOutcome::Infeasible(why) => Err(FlownSystemError::Infeasible(why)),
    }
}

/// When `system` has a middle balloon that `solution` leaves off the tether (L₁₂ longer than the
/// tether paid out): its L₁₂ and the tether length, m.
pub fn middle_off_tether(system: &TetherSystem, solution: &Solution) -> Option<(f64, f64)> {
    match (&system.middle, &solution.middle) {
        (Some(m), None) => Some((m.tether_length_below_top_m, solution.tether_length_m)),
        _ => None,
    }
}
