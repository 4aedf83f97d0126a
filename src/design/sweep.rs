//! Sensitivity studies (§3.2 Fig. 13, §5.1–5.2 Figs. 15–28, Table 4): one parameter swept, the
//! rest of a scenario fixed, each point evaluated independently (rayon, results in input order).
//!
//! Design stage: the design method is re-run at every point (tether diameter over the Table 1
//! catalogue, K_SF, C_n, C_bd, C_bl, the operating altitude), giving the balloon volumes, L₁₂ and
//! θ(h_gnd) at the point's K_SF and max K_SF (θ(h_gnd) = 10°). The altitude sweep gives max K_SF
//! of the tandem design and of its single-balloon counterpart (Fig. 13), in the design wind with
//! its mean direction or with a constant direction. Flight stage: a fixed system (T1) is re-solved
//! at the envelope maximum with C_n, C_bd or C_bl changed (Figs. 19–20, 23–24, 27–28), giving
//! tension, length, θ(h_gnd) and the tether profile. Infeasible points carry their reason.

use super::method::{design_system, max_safety_factor, DesignOutcome, DesignSpec};
use crate::numerics::parallel::*;
use crate::physics::atmosphere::STANDARD_GRAVITY_M_S2 as G;
use crate::physics::environment::{DensitySource, Environment};
use crate::physics::equilibrium::{solve_equilibrium, SolveOutcome, SolverSettings, TetherSystem};
use crate::physics::tether::{Tether, UnknownCable};
use crate::physics::wind::{wind_components_m_s, WindProfile};
use crate::weather::envelope::WindEnvelope;
use serde::Serialize;
use thiserror::Error;

/// The swept parameter.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum SweepParameter {
    /// Tether diameter, mm (a Table 1 cable).
    Diameter,
    /// K_SF designed for.
    SafetyFactor,
    /// Tether normal drag coefficient C_n.
    TetherDrag,
    /// Balloon drag coefficient C_bd.
    BalloonDrag,
    /// Balloon lift coefficient C_bl.
    BalloonLift,
    /// Operating (target) altitude, m.
    Altitude,
}

impl SweepParameter {
    /// Every parameter, in the order of [`name`](Self::name)'s list.
    pub const ALL: [Self; 6] =
        [Self::Diameter, Self::SafetyFactor, Self::TetherDrag, Self::BalloonDrag, Self::BalloonLift, Self::Altitude];

    /// The parameter called `name` (one of [`name`](Self::name)'s), if any.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|p| p.name() == name)
    }

    /// Its short name (`diameter`, `ksf`, `cn`, `cbd`, `cbl`, `altitude`), as in outputs.
    pub fn name(self) -> &'static str {
        match self {
            Self::Diameter => "diameter",
            Self::SafetyFactor => "ksf",
            Self::TetherDrag => "cn",
            Self::BalloonDrag => "cbd",
            Self::BalloonLift => "cbl",
            Self::Altitude => "altitude",
        }
    }

    /// The swept value's column name, with its unit.
    pub fn column(self) -> &'static str {
        match self {
            Self::Diameter => "tether_diameter_mm",
            Self::SafetyFactor => "ksf_design",
            Self::TetherDrag => "cn",
            Self::BalloonDrag => "cbd",
            Self::BalloonLift => "cbl",
            Self::Altitude => "target_altitude_m",
        }
    }

    /// The values of the paper's figures, when the user gives none.
    pub fn default_values(self) -> Vec<f64> {
        let range = |lo: f64, hi: f64, step: f64| {
            let n = ((hi - lo) / step).round() as usize;
            (0..=n).map(|k| lo + k as f64 * step).collect::<Vec<f64>>()
        };
        match self {
            Self::Diameter => vec![6.0, 8.0, 10.0, 12.0, 15.0],
            Self::SafetyFactor => range(2.0, 4.0, 0.1),
            Self::TetherDrag => range(0.8, 1.6, 0.05),
            Self::BalloonDrag => range(0.2, 1.2, 0.05),
            Self::BalloonLift => range(0.0, 0.3, 0.02),
            Self::Altitude => range(18_000.0, 30_000.0, 500.0),
        }
    }
}

/// Where a sweep's points are evaluated.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Stage {
    /// The design method re-run at each point.
    Design,
    /// A fixed system re-solved at each point.
    Flight,
}

/// The direction of the design wind.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum WindDirection {
    /// The envelope's mean direction at each altitude.
    Actual,
    /// This direction (degrees FROM) at every altitude, with the envelope's maximum speeds.
    Constant(f64),
}

/// What every point shares.
#[derive(Debug, Clone, Copy)]
pub struct SweepBase<'a> {
    /// The design inputs (design stage).
    pub design: Option<DesignSpec>,
    /// Winch altitude, m.
    pub ground_altitude_m: f64,
    /// The fixed system and its target altitude (flight stage).
    pub flight: Option<(TetherSystem, f64)>,
    /// The envelope; its maximum curve is the design and flight wind.
    pub envelope: &'a WindEnvelope,
    /// The wind's direction.
    pub direction: WindDirection,
    /// Density source.
    pub density: DensitySource,
    /// Solver settings.
    pub solver: SolverSettings,
    /// θ(h_gnd) defining max K_SF, degrees.
    pub max_ksf_ground_angle_deg: f64,
}

/// Why a sweep cannot run.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum SweepError {
    /// The parameter has no meaning at this stage.
    #[error("`{parameter}` cannot be swept at the {stage} stage (flight: cn, cbd, cbl)")]
    Unsupported {
        /// Parameter name.
        parameter: &'static str,
        /// Stage name.
        stage: &'static str,
    },
    /// The flight stage needs a fixed system.
    #[error("the flight stage needs a fixed flight system")]
    NoFlightSystem,
    /// The design stage needs design inputs.
    #[error("the design stage needs design inputs")]
    NoDesign,
    /// A value that is not a number the parameter can take.
    #[error("{parameter} = {value} is not a valid value")]
    BadValue {
        /// Parameter name.
        parameter: &'static str,
        /// The value.
        value: f64,
    },
    /// A tether diameter of a grid that is not in the DM20 catalogue.
    #[error("no {diameter_mm} mm cable in the DM20 catalogue")]
    Cable {
        /// The diameter asked for, mm.
        diameter_mm: f64,
        /// The catalogue's answer.
        source: UnknownCable,
    },
}

/// One evaluated point: the swept value and every output with its unit (`None`: not computed at
/// this stage, or infeasible — then `reason` says why).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SweepPoint {
    /// The swept value.
    pub value: f64,
    /// Tether diameter, mm.
    pub tether_diameter_mm: f64,
    /// K_SF the design is made for (design stage).
    pub ksf_design: Option<f64>,
    /// `ok` or `infeasible`.
    pub status: &'static str,
    /// Why infeasible.
    pub reason: Option<String>,
    /// Top balloon volume, m³.
    pub top_volume_m3: Option<f64>,
    /// Middle balloon volume, m³.
    pub middle_volume_m3: Option<f64>,
    /// Tether length from the top to the middle balloon, m.
    pub middle_tether_length_m: Option<f64>,
    /// θ(h_gnd), degrees.
    pub theta_ground_deg: Option<f64>,
    /// Tether length, m.
    pub tether_length_m: Option<f64>,
    /// Largest tension, kgf.
    pub max_tension_kgf: Option<f64>,
    /// K_SF of the solution.
    pub ksf: Option<f64>,
    /// max K_SF (θ(h_gnd) = 10°) of the design.
    pub max_ksf: Option<f64>,
    /// Why there is no max K_SF.
    pub max_ksf_reason: Option<String>,
    /// Top balloon volume at max K_SF, m³.
    pub max_ksf_top_volume_m3: Option<f64>,
    /// Middle balloon volume at max K_SF, m³.
    pub max_ksf_middle_volume_m3: Option<f64>,
    /// max K_SF of the single-balloon counterpart (altitude sweep).
    pub max_ksf_single: Option<f64>,
    /// Top balloon offset from the winch, m (flight stage).
    pub top_offset_m: Option<f64>,
    /// Middle balloon altitude, m (flight stage).
    pub middle_altitude_m: Option<f64>,
    /// Tether profile east of the winch, m (flight stage).
    pub profile_east_m: Option<Vec<f64>>,
    /// Tether profile north of the winch, m (flight stage).
    pub profile_north_m: Option<Vec<f64>>,
    /// Tether profile altitude, m (flight stage).
    pub profile_altitude_m: Option<Vec<f64>>,
}

impl SweepPoint {
    fn new(value: f64, diameter_mm: f64) -> Self {
        Self {
            value,
            tether_diameter_mm: diameter_mm,
            ksf_design: None,
            status: "ok",
            reason: None,
            top_volume_m3: None,
            middle_volume_m3: None,
            middle_tether_length_m: None,
            theta_ground_deg: None,
            tether_length_m: None,
            max_tension_kgf: None,
            ksf: None,
            max_ksf: None,
            max_ksf_reason: None,
            max_ksf_top_volume_m3: None,
            max_ksf_middle_volume_m3: None,
            max_ksf_single: None,
            top_offset_m: None,
            middle_altitude_m: None,
            profile_east_m: None,
            profile_north_m: None,
            profile_altitude_m: None,
        }
    }

    fn infeasible(&mut self, reason: String) {
        self.status = "infeasible";
        self.reason = Some(reason);
    }
}

/// The design wind: the envelope's maximum curve with its mean or a constant direction.
pub fn design_wind(envelope: &WindEnvelope, direction: WindDirection) -> WindProfile {
    match direction {
        WindDirection::Actual => envelope.max_profile().clone(),
        WindDirection::Constant(deg) => {
            let (u, v) = envelope.max_speeds_m_s().iter().map(|&s| wind_components_m_s(s, deg)).unzip();
            // The envelope's altitudes are validated; its speeds are finite.
            WindProfile::new(envelope.altitudes_m().to_vec(), u, v).unwrap_or_else(|_| envelope.max_profile().clone())
        }
    }
}

fn diameter_mm(tether: &Tether) -> f64 {
    (tether.diameter_m * 1e3 * 1e6).round() / 1e6
}

/// The design inputs with `parameter` set to `value`.
fn varied_spec(base: &DesignSpec, parameter: SweepParameter, value: f64) -> Result<DesignSpec, SweepError> {
    let bad = || SweepError::BadValue { parameter: parameter.name(), value };
    if !value.is_finite() {
        return Err(bad());
    }
    let mut spec = *base;
    match parameter {
        SweepParameter::Diameter => {
            spec.tether = Tether::from_catalogue(value, base.tether.normal_drag_coefficient).map_err(|_| bad())?;
        }
        SweepParameter::SafetyFactor if value > 0.0 => spec.safety_factor = value,
        SweepParameter::TetherDrag if value >= 0.0 => spec.tether.normal_drag_coefficient = value,
        SweepParameter::BalloonDrag if value >= 0.0 => spec.drag_coefficient = value,
        SweepParameter::BalloonLift => spec.lift_coefficient = value,
        SweepParameter::Altitude if value > base.ground_altitude_m => spec.target_altitude_m = value,
        _ => return Err(bad()),
    }
    Ok(spec)
}

fn design_point(
    base: &SweepBase<'_>,
    parameter: SweepParameter,
    value: f64,
    wind: &WindProfile,
) -> Result<SweepPoint, SweepError> {
    let spec = varied_spec(&base.design.ok_or(SweepError::NoDesign)?, parameter, value)?;
    let mut point = SweepPoint::new(value, diameter_mm(&spec.tether));
    point.ksf_design = Some(spec.safety_factor);
    let Ok(environment) = Environment::new(wind, base.density) else {
        point.infeasible("density from the profile needs temperature and pressure".into());
        return Ok(point);
    };
    let quiet = SolverSettings { record_profile: false, ..base.solver };
    let max_ksf = |spec: &DesignSpec| max_safety_factor(spec, &environment, base.max_ksf_ground_angle_deg, &quiet);
    if parameter == SweepParameter::Altitude && spec.middle_altitude_m.is_some() {
        // Fig. 13 compares with the single-balloon system of the same inputs.
        point.max_ksf_single = max_ksf(&DesignSpec { middle_altitude_m: None, ..spec }).ok().map(|m| m.safety_factor);
    }
    if let Some(middle) = spec.middle_altitude_m {
        if middle >= spec.target_altitude_m {
            point.infeasible(format!("the middle balloon's altitude {middle} m is not below the target altitude"));
            return Ok(point);
        }
    }
    match design_system(&spec, &environment, &quiet) {
        Ok(DesignOutcome::Feasible(d)) => {
            point.top_volume_m3 = Some(d.system.top.volume_m3);
            point.middle_volume_m3 = d.system.middle.map(|m| m.balloon.volume_m3);
            point.middle_tether_length_m = d.system.middle.map(|m| m.tether_length_below_top_m);
            point.theta_ground_deg = Some(d.solution.ground_angle_deg());
            point.tether_length_m = Some(d.solution.tether_length_m);
            point.max_tension_kgf = Some(d.solution.max_tension_n / G);
            point.ksf = Some(d.solution.safety_factor());
        }
        Ok(DesignOutcome::Infeasible(why)) => point.infeasible(why.to_string()),
        Err(e) => point.infeasible(e.to_string()),
    }
    if parameter != SweepParameter::SafetyFactor {
        match max_ksf(&spec) {
            Ok(m) => {
                point.max_ksf = Some(m.safety_factor);
                point.max_ksf_top_volume_m3 = Some(m.design.system.top.volume_m3);
                point.max_ksf_middle_volume_m3 = m.design.system.middle.map(|b| b.balloon.volume_m3);
            }
            Err(e) => point.max_ksf_reason = Some(e.to_string()),
        }
    }
    Ok(point)
}

fn flight_point(
    base: &SweepBase<'_>,
    parameter: SweepParameter,
    value: f64,
    wind: &WindProfile,
) -> Result<SweepPoint, SweepError> {
    let (mut system, target_m) = base.flight.ok_or(SweepError::NoFlightSystem)?;
    let bad = SweepError::BadValue { parameter: parameter.name(), value };
    match parameter {
        SweepParameter::TetherDrag if value >= 0.0 => system.tether.normal_drag_coefficient = value,
        SweepParameter::BalloonDrag if value >= 0.0 => {
            system.top.drag_coefficient = value;
            if let Some(m) = system.middle.as_mut() {
                m.balloon.drag_coefficient = value;
            }
        }
        SweepParameter::BalloonLift if value.is_finite() => {
            system.top.lift_coefficient = value;
            if let Some(m) = system.middle.as_mut() {
                m.balloon.lift_coefficient = value;
            }
        }
        SweepParameter::TetherDrag | SweepParameter::BalloonDrag | SweepParameter::BalloonLift => return Err(bad),
        other => return Err(SweepError::Unsupported { parameter: other.name(), stage: "flight" }),
    }
    let mut point = SweepPoint::new(value, diameter_mm(&system.tether));
    let Ok(environment) = Environment::new(wind, base.density) else {
        point.infeasible("density from the profile needs temperature and pressure".into());
        return Ok(point);
    };
    match solve_equilibrium(&system, &environment, target_m, base.ground_altitude_m, &base.solver) {
        Ok(SolveOutcome::Held(s)) => {
            point.theta_ground_deg = Some(s.ground_angle_deg());
            point.tether_length_m = Some(s.tether_length_m);
            point.max_tension_kgf = Some(s.max_tension_n / G);
            point.ksf = Some(s.safety_factor());
            point.top_offset_m = Some(s.top_offset_m.norm());
            point.middle_altitude_m = s.middle.map(|m| m.altitude_m);
            point.profile_east_m = Some(s.nodes.iter().map(|n| n.position_enu_m.x).collect());
            point.profile_north_m = Some(s.nodes.iter().map(|n| n.position_enu_m.y).collect());
            point.profile_altitude_m = Some(s.nodes.iter().map(|n| n.position_enu_m.z).collect());
        }
        Ok(SolveOutcome::CannotHold(f)) => point.infeasible(f.to_string()),
        Err(e) => point.infeasible(e.to_string()),
    }
    Ok(point)
}

/// Evaluates `parameter` at each of `values`; `progress` is called once per finished point.
///
/// # Example
/// ```
/// use stratotether::prelude::*;
///
/// let scenario = Scenario::load("scenarios/t1.toml".as_ref())?;
/// let envelope = read_envelope_path("scenarios/wind/siziwangqi-2019-07-envelope.csv".as_ref())?;
/// let base = SweepBase {
///     design: scenario.design,
///     ground_altitude_m: scenario.site.ground_altitude_m,
///     flight: None,
///     envelope: &envelope.envelope,
///     direction: WindDirection::Actual,
///     density: scenario.density,
///     solver: scenario.solver,
///     max_ksf_ground_angle_deg: scenario.max_ksf_ground_angle_deg,
/// };
/// let points = sweep(&base, SweepParameter::SafetyFactor, Stage::Design, &[2.5, 3.5], &|| ())?;
/// // A larger K_SF means a smaller allowed pull, so the ground angle falls (Fig. 15).
/// let theta_deg: Vec<f64> = points.iter().map(|p| p.theta_ground_deg.unwrap()).collect();
/// assert!(theta_deg[1] < theta_deg[0]);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn sweep(
    base: &SweepBase<'_>,
    parameter: SweepParameter,
    stage: Stage,
    values: &[f64],
    progress: &(dyn Fn() + Sync),
) -> Result<Vec<SweepPoint>, SweepError> {
    let wind = design_wind(base.envelope, base.direction);
    values
        .par_iter()
        .map(|&value| {
            let point = match stage {
                Stage::Design => design_point(base, parameter, value, &wind),
                Stage::Flight => flight_point(base, parameter, value, &wind),
            };
            progress();
            point
        })
        .collect()
}

/// The grid of `sweep` over `values` at each tether diameter of `diameters_mm` (the Table 1
/// catalogue's cables, the design's drag coefficient): Fig. 15's K_SF × diameter study, one
/// diameter after the other.
pub fn sweep_diameters(
    base: &SweepBase<'_>,
    parameter: SweepParameter,
    stage: Stage,
    values: &[f64],
    diameters_mm: &[f64],
    progress: &(dyn Fn() + Sync),
) -> Result<Vec<SweepPoint>, SweepError> {
    let spec = base.design.ok_or(SweepError::NoDesign)?;
    let mut points = Vec::with_capacity(values.len() * diameters_mm.len());
    for &diameter_mm in diameters_mm {
        let tether = Tether::from_catalogue(diameter_mm, spec.tether.normal_drag_coefficient)
            .map_err(|source| SweepError::Cable { diameter_mm, source })?;
        let grid_base = SweepBase { design: Some(DesignSpec { tether, ..spec }), ..*base };
        points.extend(sweep(&grid_base, parameter, stage, values, progress)?);
    }
    Ok(points)
}
