//! The paper's Tables 2 and 3 beside this model (Zhang et al., §4; docs/model.md §10).
//!
//! Table 3: each system solved at the envelope's 70, 80, 90 and 100 % winds, its ground angle
//! θ(h_gnd) (Eq. 17) and its maximum tension at the maximum wind. Table 2: each design input
//! designed by the constant-K_SF method (Eqs. 18–19) at the envelope's maximum wind. The paper's
//! numbers below are quoted from its Tables 2 and 3 as published (reference values, not results);
//! every "model" value is computed from the inputs given.

use crate::design::method::{design_system, DesignError, DesignOutcome, DesignSpec, Infeasibility};
use crate::physics::atmosphere::STANDARD_GRAVITY_M_S2 as G;
use crate::physics::environment::{DensitySource, Environment, EnvironmentError};
use crate::physics::equilibrium::{solve_equilibrium, SolveError, SolveOutcome, SolverSettings, TetherSystem};
use crate::physics::wind::WindProfile;
use serde::Serialize;
use thiserror::Error;

/// Table 3 of the paper: system, max tension kgf, θ(h_gnd) at 70/80/90/100 % wind (None: fails).
pub const PAPER_TABLE_3: [(&str, f64, [Option<f64>; 4]); 4] = [
    ("s1", 5211.5, [Some(56.4), Some(47.5), Some(35.5), None]),
    ("s2", 5211.6, [Some(64.1), Some(53.9), Some(38.5), None]),
    ("t1", 5211.6, [Some(71.4), Some(63.7), Some(52.2), Some(28.5)]),
    ("t2", 4615.9, [Some(66.6), Some(57.3), Some(43.7), Some(13.9)]),
];

/// Middle balloon of Table 2: V₂ m³, middle mass kg, L₁₂ m.
pub type PaperMiddle = Option<(f64, f64, f64)>;

/// Table 2 of the paper: design, V₁ m³, top mass with payload kg, and its middle balloon.
pub const PAPER_TABLE_2: [(&str, f64, f64, PaperMiddle); 3] = [
    ("s1-design", 57_612.0, 933.0, None),
    ("t1-design", 452_062.0, 2195.0, Some((14_147.0, 172.9, 10_174.0))),
    ("t2-design", 407_589.0, 2082.0, Some((14_209.0, 173.4, 10_200.0))),
];

/// The envelope levels of Table 3's columns, in order.
pub const LEVELS: [&str; 4] = ["p70", "p80", "p90", "max"];

/// A model value beside the paper's (`None`: the system fails there, or there is no such value).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Pair {
    /// This model.
    pub model: Option<f64>,
    /// The paper.
    pub paper: Option<f64>,
}

/// One system's row of Table 3.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SystemRow {
    /// The scenario's name.
    pub system: String,
    /// θ(h_gnd), degrees, at each level of [`LEVELS`].
    pub theta_ground_deg: Vec<(String, Pair)>,
    /// Max tension at the maximum wind, kgf.
    pub max_tension_kgf: Pair,
    /// Why the system cannot hold at the maximum wind, if it cannot.
    pub max_wind_failure: Option<String>,
}

/// One design's row of Table 2.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DesignRow {
    /// The scenario's name.
    pub design: String,
    /// V₁, m³.
    pub top_volume_m3: Pair,
    /// Top balloon envelope and payload, kg.
    pub top_mass_with_payload_kg: Pair,
    /// V₂, m³.
    pub middle_volume_m3: Pair,
    /// Middle balloon envelope, kg.
    pub middle_mass_kg: Pair,
    /// L₁₂, m.
    pub middle_tether_length_m: Pair,
    /// θ(h_gnd) of the design at the maximum wind, degrees.
    pub theta_ground_deg_max_wind: Option<f64>,
    /// Tether paid out, m.
    pub tether_length_m: Option<f64>,
}

/// Why a comparison row could not be computed.
#[derive(Debug, Error)]
pub enum CompareError {
    /// Bad system or altitudes.
    #[error(transparent)]
    Solve(#[from] SolveError),
    /// Profile density without temperature and pressure.
    #[error(transparent)]
    Environment(#[from] EnvironmentError),
    /// Bad design inputs.
    #[error(transparent)]
    Design(#[from] DesignError),
    /// The design has no solution in this wind.
    #[error("the design is infeasible in this envelope: {0}")]
    Infeasible(Infeasibility),
}

/// A system flown: what Table 3 solves.
#[derive(Debug, Clone, Copy)]
pub struct FlownSystem<'a> {
    /// The scenario's name.
    pub name: &'a str,
    /// The system.
    pub system: &'a TetherSystem,
    /// Altitude the winch holds the top balloon at, m.
    pub top_altitude_m: f64,
    /// Winch altitude, m.
    pub ground_altitude_m: f64,
    /// Density source.
    pub density: DensitySource,
    /// Solver settings.
    pub solver: &'a SolverSettings,
}

/// Table 3's row of `flown`: solved in each of `winds` (the profiles of [`LEVELS`], in order),
/// beside the paper's `paper_tension_kgf` and `paper_theta_deg`.
pub fn system_row(
    flown: &FlownSystem<'_>,
    winds: &[WindProfile],
    paper_tension_kgf: f64,
    paper_theta_deg: [Option<f64>; 4],
) -> Result<SystemRow, CompareError> {
    let mut thetas = Vec::new();
    let mut max_tension = None;
    let mut failure = None;
    for ((level, paper), wind) in LEVELS.iter().zip(paper_theta_deg).zip(winds) {
        let environment = Environment::new(wind, flown.density)?;
        let outcome =
            solve_equilibrium(flown.system, &environment, flown.top_altitude_m, flown.ground_altitude_m, flown.solver)?;
        let model = match &outcome {
            SolveOutcome::Held(s) => {
                if *level == "max" {
                    max_tension = Some(s.max_tension_n / G);
                }
                Some(s.ground_angle_deg())
            }
            SolveOutcome::CannotHold(f) => {
                if *level == "max" {
                    failure = Some(f.to_string());
                }
                None
            }
        };
        thetas.push((level.to_string(), Pair { model, paper }));
    }
    Ok(SystemRow {
        system: flown.name.to_string(),
        theta_ground_deg: thetas,
        max_tension_kgf: Pair { model: max_tension, paper: Some(paper_tension_kgf) },
        max_wind_failure: failure,
    })
}

/// Table 2's row of the design `spec` named `name`, designed in `max_wind` (the envelope's
/// maximum curve), beside the paper's V₁ `paper_top_volume_m3`, top mass with payload
/// `paper_top_mass_kg` and middle balloon `paper_middle`.
///
/// # Example
/// ```
/// use stratotether::prelude::*;
/// use stratotether::studies::compare::{design_row, PAPER_TABLE_2};
///
/// let scenario = Scenario::load("scenarios/t1-design.toml".as_ref())?;
/// let envelope = read_envelope_path("scenarios/wind/siziwangqi-2019-07-envelope.csv".as_ref())?;
/// let (_, v1, m1, middle) = PAPER_TABLE_2[1];
/// let spec = scenario.require_design()?;
/// let max_wind = envelope.envelope.max_profile();
/// let row = design_row(&scenario.name, spec, max_wind, scenario.density, &scenario.solver, (v1, m1, middle))?;
/// let (model, paper) = (row.top_volume_m3.model.unwrap(), row.top_volume_m3.paper.unwrap());
/// assert!((model / paper - 1.0).abs() < 5e-4, "V₁ {model} m³ against the paper's {paper} m³");
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn design_row(
    name: &str,
    spec: &DesignSpec,
    max_wind: &WindProfile,
    density: DensitySource,
    solver: &SolverSettings,
    (paper_top_volume_m3, paper_top_mass_kg, paper_middle): (f64, f64, PaperMiddle),
) -> Result<DesignRow, CompareError> {
    let environment = Environment::new(max_wind, density)?;
    let d = match design_system(spec, &environment, solver)? {
        DesignOutcome::Feasible(d) => d,
        DesignOutcome::Infeasible(why) => return Err(CompareError::Infeasible(why)),
    };
    let m = d.system.middle;
    Ok(DesignRow {
        design: name.to_string(),
        top_volume_m3: Pair { model: Some(d.system.top.volume_m3), paper: Some(paper_top_volume_m3) },
        top_mass_with_payload_kg: Pair {
            model: Some(d.system.top.structural_mass_kg()),
            paper: Some(paper_top_mass_kg),
        },
        middle_volume_m3: Pair { model: m.map(|m| m.balloon.volume_m3), paper: paper_middle.map(|x| x.0) },
        middle_mass_kg: Pair { model: m.map(|m| m.balloon.envelope_mass_kg), paper: paper_middle.map(|x| x.1) },
        middle_tether_length_m: Pair {
            model: m.map(|m| m.tether_length_below_top_m),
            paper: paper_middle.map(|x| x.2),
        },
        theta_ground_deg_max_wind: Some(d.solution.ground_angle_deg()),
        tether_length_m: Some(d.solution.tether_length_m),
    })
}
