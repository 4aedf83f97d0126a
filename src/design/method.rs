//! The constant-K_SF design method (§4, Fig. 14; docs/model.md §6) and max K_SF (§3.2, Fig. 13).
//!
//! Given the design wind, the target altitude, the middle balloon's altitude h_mid, the payload,
//! the tether and K_SF: T_max = F_break/K_SF (Eq. 16); the top volume V₁ solves
//! |F(top, V₁)| = T_max at the target altitude (Eq. 18, the envelope mass following V₁ by the
//! shape law, the helium just filling it there); the tether is integrated down to h_mid, which
//! fixes L₁₂; the middle volume V₂ solves |T(h_mid) + F(middle, V₂)| = T_max (Eq. 19); the
//! integration goes on to the ground, where θ(h_gnd) measures the wind resistance. Without a
//! middle altitude the method designs a single-balloon system. max K_SF is the K_SF at which
//! θ(h_gnd) = 10°, a root in K_SF. A K_SF below 1 designs a tether pulled past its breaking
//! force: infeasible, [`FailureReason::TetherBreaks`].

use crate::numerics::roots::brent;
use crate::physics::atmosphere::STANDARD_GRAVITY_M_S2;
use crate::physics::balloon::{envelope_mass_kg, Balloon};
use crate::physics::environment::Environment;
use crate::physics::equilibrium::{
    start_load, validate_altitudes, validate_tether, Failure, FailureReason, MiddleBalloon, Solution, SolveError,
    SolverSettings, TetherMarch, TetherSystem,
};
use crate::physics::tether::Tether;
use thiserror::Error;

/// What the designer fixes (the inputs of Fig. 14).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DesignSpec {
    /// Operating altitude of the top balloon, m.
    pub target_altitude_m: f64,
    /// Operating altitude of the middle balloon, m; `None` designs a single-balloon system.
    pub middle_altitude_m: Option<f64>,
    /// Altitude of the winch, m.
    pub ground_altitude_m: f64,
    /// Payload on the top balloon, kg.
    pub payload_mass_kg: f64,
    /// Tether safety factor K_SF to design for, dimensionless.
    pub safety_factor: f64,
    /// The tether.
    pub tether: Tether,
    /// Balloon drag coefficient C_bd, dimensionless (both balloons).
    pub drag_coefficient: f64,
    /// Balloon lift coefficient C_bl, dimensionless (both balloons).
    pub lift_coefficient: f64,
}

/// A designed system with its equilibrium in the design wind.
#[derive(Debug, Clone, PartialEq)]
pub struct Design {
    /// The system: balloons sized and filled just full at their design altitudes.
    pub system: TetherSystem,
    /// Allowed tension T_max = F_break/K_SF, N.
    pub allowed_tension_n: f64,
    /// The equilibrium in the design wind.
    pub solution: Solution,
}

/// Why no system meets the specification.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Infeasibility {
    /// No top balloon pulls with exactly T_max upward (the drag alone exceeds it, or the payload
    /// cannot be lifted within the volumes searched).
    TopBalloon {
        /// The allowed tension, N.
        allowed_tension_n: f64,
    },
    /// No middle balloon brings the tension back to T_max at h_mid.
    MiddleBalloon {
        /// Tension magnitude arriving at h_mid, N.
        tension_at_middle_n: f64,
    },
    /// The tether cannot be carried down to the middle altitude or the ground.
    Tether(Failure),
}

impl std::fmt::Display for Infeasibility {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let kgf = |n: f64| n / STANDARD_GRAVITY_M_S2;
        match self {
            Self::TopBalloon { allowed_tension_n } => {
                write!(f, "no top balloon pulls upward with the allowed {:.1} kgf", kgf(*allowed_tension_n))
            }
            Self::MiddleBalloon { tension_at_middle_n } => write!(
                f,
                "no middle balloon restores the allowed tension (already {:.1} kgf at the middle altitude)",
                kgf(*tension_at_middle_n)
            ),
            Self::Tether(failure) => write!(f, "{failure}"),
        }
    }
}

/// Result of the design method.
// The feasible variant is the common one; boxing it would cost every design an allocation.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone, PartialEq)]
pub enum DesignOutcome {
    /// A system meeting the specification.
    Feasible(Design),
    /// None exists, and why.
    Infeasible(Infeasibility),
}

/// Input errors of the design method.
#[derive(Debug, Clone, Copy, PartialEq, Error)]
pub enum DesignError {
    /// Bad altitudes or tether.
    #[error(transparent)]
    Solve(#[from] SolveError),
    /// A design parameter out of range.
    #[error("design parameter `{name}` = {value} is not valid ({expected})")]
    InvalidParameter {
        /// Its name with unit.
        name: &'static str,
        /// Its value.
        value: f64,
        /// What is expected.
        expected: &'static str,
    },
    /// θ(h_gnd) stays above the asked angle for every K_SF tried.
    #[error("θ(h_gnd) stays above {target_deg}° up to K_SF = {safety_factor}: no max K_SF below it")]
    AngleNotReached {
        /// The largest K_SF tried.
        safety_factor: f64,
        /// The ground angle asked for, degrees.
        target_deg: f64,
    },
    /// No K_SF from 1 up gives the asked ground angle.
    #[error("even K_SF = {safety_factor} gives θ(h_gnd) below {target_deg}°")]
    NoMaxSafetyFactor {
        /// The smallest K_SF tried.
        safety_factor: f64,
        /// The ground angle asked for, degrees.
        target_deg: f64,
    },
}

impl DesignError {
    /// Whether this is a physical no-go (no K_SF from 1 up reaches the asked ground angle: the
    /// wind is too strong for any design), to be reported like an infeasible design (exit 1),
    /// rather than an input error.
    pub fn is_no_go(&self) -> bool {
        matches!(self, Self::NoMaxSafetyFactor { .. })
    }
}

/// Largest balloon volume the root searches consider, m³.
const MAX_VOLUME_M3: f64 = 1e9;

fn check(name: &'static str, value: f64, expected: &'static str, ok: bool) -> Result<(), DesignError> {
    if value.is_finite() && ok {
        Ok(())
    } else {
        Err(DesignError::InvalidParameter { name, value, expected })
    }
}

impl DesignSpec {
    fn validate(&self) -> Result<(), DesignError> {
        validate_altitudes(self.target_altitude_m, self.ground_altitude_m)?;
        validate_tether(&self.tether)?;
        check("safety_factor", self.safety_factor, "> 0", self.safety_factor > 0.0)?;
        check("payload_mass_kg", self.payload_mass_kg, ">= 0", self.payload_mass_kg >= 0.0)?;
        check("drag_coefficient", self.drag_coefficient, ">= 0", self.drag_coefficient >= 0.0)?;
        check("lift_coefficient", self.lift_coefficient, "finite", true)?;
        if let Some(h) = self.middle_altitude_m {
            let inside = h > self.ground_altitude_m && h < self.target_altitude_m;
            check("middle_altitude_m", h, "between the ground and the target altitude", inside)?;
        }
        Ok(())
    }

    /// A balloon of design volume `volume_m3` filled just full at `altitude_m`, with the shape
    /// law's envelope mass.
    fn balloon(&self, environment: &Environment<'_>, volume_m3: f64, altitude_m: f64, payload_mass_kg: f64) -> Balloon {
        let (cbd, cbl) = (self.drag_coefficient, self.lift_coefficient);
        Balloon::filled(volume_m3, envelope_mass_kg(volume_m3), payload_mass_kg, &environment.air(altitude_m), cbd, cbl)
    }

    /// The same specification at another K_SF.
    pub fn with_safety_factor(self, safety_factor: f64) -> Self {
        Self { safety_factor, ..self }
    }
}

/// The smallest volume in [1 m³, 1e9 m³] at which `excess(V)` ≥ 0, bracketed by doubling and
/// refined by Brent's method; `None` if there is none.
fn volume_root(mut excess: impl FnMut(f64) -> f64) -> Option<f64> {
    let mut low = 1.0;
    if excess(low) >= 0.0 {
        return None;
    }
    let mut high = 2.0;
    while excess(high) < 0.0 {
        low = high;
        high *= 2.0;
        if high > MAX_VOLUME_M3 {
            return None;
        }
    }
    brent(excess, low, high, 1e-9 * high).ok()
}

/// Runs the design method for `spec` in the design wind `environment`.
///
/// # Example
/// ```
/// use stratotether::prelude::*;
///
/// let scenario = Scenario::load("scenarios/t1-design.toml".as_ref())?;
/// let envelope = read_envelope_path("scenarios/wind/siziwangqi-2019-07-envelope.csv".as_ref())?;
/// let environment = Environment::new(envelope.envelope.max_profile(), scenario.density)?;
/// let DesignOutcome::Feasible(design) = design_system(scenario.require_design()?, &environment, &scenario.solver)?
/// else {
///     panic!("T1 has a design");
/// };
/// // The paper's T1 top balloon is 452,062 m³ (Table 2; docs/model.md §10 allows 0.05 %).
/// assert!((design.system.top.volume_m3 / 452_062.0 - 1.0).abs() < 5e-4);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn design_system(
    spec: &DesignSpec,
    environment: &Environment<'_>,
    settings: &SolverSettings,
) -> Result<DesignOutcome, DesignError> {
    spec.validate()?;
    let allowed_tension_n = spec.tether.breaking_force_n / spec.safety_factor;
    let top_m = spec.target_altitude_m;
    let top_air = environment.air(top_m);
    let top_wind = environment.wind_m_s(top_m);

    // Eq. 18. Below the volume that lifts the payload the pull points down: count it as short.
    let top_excess = |v: f64| {
        let force = spec.balloon(environment, v, top_m, spec.payload_mass_kg).load(&top_air, &top_wind).force_n;
        if force.z > 0.0 {
            force.norm() - allowed_tension_n
        } else {
            -allowed_tension_n
        }
    };
    let Some(top_volume_m3) = volume_root(top_excess) else {
        return Ok(DesignOutcome::Infeasible(Infeasibility::TopBalloon { allowed_tension_n }));
    };
    let top = spec.balloon(environment, top_volume_m3, top_m, spec.payload_mass_kg);
    let top_load = match start_load(&top, environment, top_m) {
        Ok(load) if (load.force_n.norm() - allowed_tension_n).abs() <= 1e-6 * allowed_tension_n => load,
        Ok(_) => return Ok(DesignOutcome::Infeasible(Infeasibility::TopBalloon { allowed_tension_n })),
        Err(failure) => return Ok(DesignOutcome::Infeasible(Infeasibility::Tether(failure))),
    };

    let mut march = TetherMarch::new(&spec.tether, environment, top_m, top_load.force_n, *settings);
    let mut middle = None;
    let mut middle_state = None;
    if let Some(middle_m) = spec.middle_altitude_m {
        // With no arc-length stop the segment ends on h_mid or fails.
        if let Err(failure) = march.run(middle_m, f64::INFINITY) {
            return Ok(DesignOutcome::Infeasible(Infeasibility::Tether(failure)));
        }
        let tension = march.tension_n();
        let air = environment.air(middle_m);
        let wind = environment.wind_m_s(middle_m);
        // Eq. 19.
        let middle_excess = |v: f64| {
            (tension + spec.balloon(environment, v, middle_m, 0.0).load(&air, &wind).force_n).norm() - allowed_tension_n
        };
        let Some(middle_volume_m3) = volume_root(middle_excess) else {
            return Ok(DesignOutcome::Infeasible(Infeasibility::MiddleBalloon { tension_at_middle_n: tension.norm() }));
        };
        let balloon = spec.balloon(environment, middle_volume_m3, middle_m, 0.0);
        middle = Some(MiddleBalloon { balloon, tether_length_below_top_m: march.arc_length_m() });
        middle_state = Some(march.attach(&balloon));
    }
    if let Err(failure) = march.run(spec.ground_altitude_m, f64::INFINITY) {
        return Ok(DesignOutcome::Infeasible(Infeasibility::Tether(failure)));
    }
    let solution = march.finish(top_load, middle_state);
    // T_max = F_break/K_SF by construction (to the 1e-6 of the top balloon's root), so the tether
    // is pulled past F_break exactly when K_SF < 1; judged on K_SF, not on the rounded tension, so
    // that K_SF = 1 (where max K_SF's search starts) stays a design.
    if spec.safety_factor < 1.0 {
        let failure = Failure {
            reason: FailureReason::TetherBreaks {
                tension_n: solution.max_tension_n,
                breaking_force_n: spec.tether.breaking_force_n,
            },
            altitude_m: solution.max_tension_altitude_m,
            arc_length_m: solution.max_tension_arc_length_m,
        };
        return Ok(DesignOutcome::Infeasible(Infeasibility::Tether(failure)));
    }
    Ok(DesignOutcome::Feasible(Design {
        system: TetherSystem { top, middle, tether: spec.tether },
        allowed_tension_n,
        solution,
    }))
}

/// The K_SF at which the design's θ(h_gnd) equals `ground_angle_deg` (10° in the paper).
#[derive(Debug, Clone, PartialEq)]
pub struct MaxSafetyFactor {
    /// max K_SF, dimensionless.
    pub safety_factor: f64,
    /// The design at that K_SF.
    pub design: Design,
}

/// max K_SF (§3.2): the K_SF whose design has θ(h_gnd) = `ground_angle_deg`.
pub fn max_safety_factor(
    spec: &DesignSpec,
    environment: &Environment<'_>,
    ground_angle_deg: f64,
    settings: &SolverSettings,
) -> Result<MaxSafetyFactor, DesignError> {
    spec.validate()?;
    let quiet = SolverSettings { record_profile: false, ..*settings };
    let mut error = None;
    // θ − target, with an infeasible design counted as θ = 0 (the limit it approaches).
    let mut excess = |k: f64| match design_system(&spec.with_safety_factor(k), environment, &quiet) {
        Ok(DesignOutcome::Feasible(d)) => d.solution.ground_angle_deg() - ground_angle_deg,
        Ok(DesignOutcome::Infeasible(_)) => -ground_angle_deg,
        Err(e) => {
            error = Some(e);
            f64::NAN
        }
    };
    let low = 1.0;
    let at_low = excess(low);
    if at_low.is_nan() || at_low <= 0.0 {
        return Err(
            error.unwrap_or(DesignError::NoMaxSafetyFactor { safety_factor: low, target_deg: ground_angle_deg })
        );
    }
    let mut high = 1.5;
    while excess(high) > 0.0 {
        high *= 1.5;
        if high > 1000.0 {
            return Err(DesignError::AngleNotReached { safety_factor: high, target_deg: ground_angle_deg });
        }
    }
    let safety_factor = brent(&mut excess, low, high, 1e-7)
        .map_err(|_| DesignError::NoMaxSafetyFactor { safety_factor: low, target_deg: ground_angle_deg })?;
    match design_system(&spec.with_safety_factor(safety_factor), environment, settings)? {
        DesignOutcome::Feasible(design) => Ok(MaxSafetyFactor { safety_factor, design }),
        DesignOutcome::Infeasible(_) => {
            Err(DesignError::NoMaxSafetyFactor { safety_factor, target_deg: ground_angle_deg })
        }
    }
}
