//! The sweep plans: one parameter swept at the design or the flight stage (the paper's Figs. 13,
//! 15–28; [`crate::design::sweep`]), optionally over a K_SF × tether-diameter grid, and Table 4's
//! measured trends ([`crate::design::table4`]).
//!
//! Checked before any point is solved: the envelope, the values (inside the parameter's physical
//! range; a range `LO:HI:STEP` with HI ≥ LO, a positive step and at most 10,000 points), a grid
//! only with `ksf` and only of catalogue cables; `table4` needs a flight system and a design.
//! What the stage needs (a `[design]` section, a flight system, a parameter it can vary) is the
//! sweep's own rule, reported with the section to add.
//!
//! # Example
//! ```
//! use stratotether::design::sweep::SweepParameter;
//! use stratotether::plan::sweep::{SweepOverrides, SweepPlan, SweepValues};
//! use stratotether::scenario::load::Scenario;
//!
//! let scenario = Scenario::load("scenarios/t1.toml".as_ref())?;
//! let overrides = SweepOverrides {
//!     parameter: SweepParameter::SafetyFactor,
//!     values: SweepValues::List(vec![2.5, 3.5]),
//!     ..SweepOverrides::default()
//! };
//! let report = SweepPlan::new(&scenario, overrides)?.run(&|| ())?.report();
//! // A larger K_SF allows a smaller pull: the ground angle falls (Fig. 15).
//! let theta: Vec<f64> = report.points.iter().map(|p| p.theta_ground_deg.unwrap()).collect();
//! assert!(theta[1] < theta[0]);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use super::envelope::EnvelopeScenario;
use super::PlanError;
use crate::design::sweep::{
    sweep, sweep_diameters, Stage, SweepBase, SweepError, SweepParameter, SweepPoint, WindDirection,
};
use crate::design::table4::{table4, table4_points, EffectRow};
use crate::physics::tether::Tether;
use crate::scenario::load::Scenario;
use serde::Serialize;
use std::path::PathBuf;

/// The values a sweep evaluates.
#[derive(Debug, Clone, PartialEq, Default)]
pub enum SweepValues {
    /// The paper's values for the parameter (the default).
    #[default]
    Paper,
    /// These values (`--values A,B,C`).
    List(Vec<f64>),
    /// From `lo` to `hi` (included, to 1e-9 of a step) in steps of `step` (`--range LO:HI:STEP`).
    Range {
        /// First value.
        lo: f64,
        /// Last value.
        hi: f64,
        /// Step, > 0.
        step: f64,
    },
}

/// The most points a range gives.
const MAX_RANGE_POINTS: f64 = 10_000.0;

impl SweepValues {
    /// The values of `parameter`, the range checked.
    fn values(&self, parameter: SweepParameter) -> Result<Vec<f64>, PlanError> {
        match *self {
            Self::Paper => Ok(parameter.default_values()),
            Self::List(ref values) => Ok(values.clone()),
            Self::Range { lo, hi, step } => {
                if !(step > 0.0 && hi >= lo && (hi - lo) / step <= MAX_RANGE_POINTS) {
                    return Err(PlanError::SweepRange { lo, hi, step });
                }
                let n = ((hi - lo) / step + 1e-9).floor() as usize;
                Ok((0..=n).map(|k| lo + k as f64 * step).collect())
            }
        }
    }
}

/// What a sweep takes besides the scenario.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepOverrides {
    /// An envelope file instead of the scenario's `[wind] envelope` (`--wind-envelope FILE`;
    /// default none).
    pub envelope_file: Option<PathBuf>,
    /// The parameter swept (`--param`; the command line requires it; default `ksf`).
    pub parameter: SweepParameter,
    /// Its values (`--values`, `--range`; default the paper's).
    pub values: SweepValues,
    /// Design stage (the design re-run) or flight stage (the fixed system re-solved)
    /// (`--stage`; default design).
    pub stage: Stage,
    /// The design wind's direction (`--direction actual|constant:DEG`; default actual).
    pub direction: WindDirection,
    /// Tether diameters of a K_SF × diameter grid, mm, catalogue cables (`--diameters D1,D2`;
    /// only with `ksf`; default none: no grid).
    pub diameters_mm: Vec<f64>,
}

impl Default for SweepOverrides {
    fn default() -> Self {
        Self {
            envelope_file: None,
            parameter: SweepParameter::SafetyFactor,
            values: SweepValues::Paper,
            stage: Stage::Design,
            direction: WindDirection::Actual,
            diameters_mm: Vec::new(),
        }
    }
}

/// Refuses `values` outside the physical range of `parameter`, with the range.
fn check_values(parameter: SweepParameter, values: &[f64]) -> Result<(), PlanError> {
    let (lo, hi, unit) = match parameter {
        SweepParameter::Diameter => (0.5, 100.0, " mm"),
        SweepParameter::SafetyFactor => (1.0, 100.0, ""),
        SweepParameter::TetherDrag | SweepParameter::BalloonDrag | SweepParameter::BalloonLift => (0.0, 10.0, ""),
        SweepParameter::Altitude => (1_000.0, 50_000.0, " m"),
    };
    // K_SF 1 is excluded: the working tension would be the breaking force.
    let excluded = parameter == SweepParameter::SafetyFactor;
    for &value in values {
        let inside = if excluded { value > lo && value <= hi } else { value >= lo && value <= hi };
        if !inside {
            return Err(PlanError::SweepValue { column: parameter.column(), value, lo, hi, excluded, unit });
        }
    }
    Ok(())
}

/// What every point of a sweep shares, from the scenario and its envelope.
fn base(envelope: &EnvelopeScenario, direction: WindDirection) -> SweepBase<'_> {
    let s = &envelope.scenario;
    SweepBase {
        design: s.design,
        ground_altitude_m: s.site.ground_altitude_m,
        flight: s.flight.as_ref().map(|f| (f.system, f.target_altitude_m)),
        envelope: envelope.wind_envelope(),
        direction,
        density: s.density,
        solver: s.solver,
        max_ksf_ground_angle_deg: s.max_ksf_ground_angle_deg,
    }
}

/// A sweep's error with the scenario section it needs named.
fn sweep_error(error: SweepError) -> PlanError {
    match error {
        SweepError::NoFlightSystem => {
            PlanError::StageNeeds { stage: "flight", needs: "a flight system ([mission] and [top_balloon])" }
        }
        SweepError::NoDesign => PlanError::StageNeeds { stage: "design", needs: "a [design] section" },
        other => other.into(),
    }
}

/// A sweep ready to run.
#[derive(Debug, Clone)]
pub struct SweepPlan {
    envelope: EnvelopeScenario,
    parameter: SweepParameter,
    values: Vec<f64>,
    stage: Stage,
    direction: WindDirection,
    diameters_mm: Vec<f64>,
}

impl SweepPlan {
    /// Reads the envelope and checks the values and the grid.
    pub fn new(scenario: &Scenario, overrides: SweepOverrides) -> Result<Self, PlanError> {
        let envelope = EnvelopeScenario::load(scenario, overrides.envelope_file.as_deref())?;
        let SweepOverrides { parameter, stage, direction, diameters_mm, .. } = overrides;
        let values = overrides.values.values(parameter)?;
        check_values(parameter, &values)?;
        if !diameters_mm.is_empty() {
            if parameter != SweepParameter::SafetyFactor {
                return Err(PlanError::DiametersWithoutKsf);
            }
            let spec = scenario.design.ok_or_else(|| PlanError::Missing {
                scenario: scenario.path.clone(),
                what: "needs a [design] section".into(),
            })?;
            for &diameter_mm in &diameters_mm {
                Tether::from_catalogue(diameter_mm, spec.tether.normal_drag_coefficient)
                    .map_err(|source| PlanError::Cable { diameter_mm, source })?;
            }
        }
        Ok(Self { envelope, parameter, values, stage, direction, diameters_mm })
    }

    /// The points it will solve.
    pub fn points(&self) -> usize {
        self.values.len() * self.diameters_mm.len().max(1)
    }

    /// Evaluates every point (in parallel); `progress` is called once per finished point.
    pub fn run(self, progress: &(dyn Fn() + Sync)) -> Result<SweepDone, PlanError> {
        let base = base(&self.envelope, self.direction);
        let (parameter, stage) = (self.parameter, self.stage);
        let points = if self.diameters_mm.is_empty() {
            sweep(&base, parameter, stage, &self.values, progress)
        } else {
            sweep_diameters(&base, parameter, stage, &self.values, &self.diameters_mm, progress)
        }
        .map_err(sweep_error)?;
        Ok(SweepDone { plan: self, points })
    }
}

/// A finished sweep.
#[derive(Debug, Clone)]
pub struct SweepDone {
    plan: SweepPlan,
    /// Every point, in the order of the values (diameter after diameter for a grid).
    pub points: Vec<SweepPoint>,
}

/// A sweep in the units a user reads (`sweep --format json`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SweepReport {
    /// Scenario name.
    pub scenario: String,
    /// The parameter's short name (`ksf`, `cn`).
    pub parameter: &'static str,
    /// Its column, with the unit (`ksf_design`, `target_altitude_m`).
    pub value_column: &'static str,
    /// `design` or `flight`.
    pub stage: &'static str,
    /// `actual` or `constant:DEG`.
    pub direction: String,
    /// The envelope's notices.
    pub notices: Vec<String>,
    /// Every point.
    pub points: Vec<SweepPoint>,
}

impl SweepDone {
    /// The parameter swept.
    pub fn parameter(&self) -> SweepParameter {
        self.plan.parameter
    }

    /// The stage.
    pub fn stage(&self) -> Stage {
        self.plan.stage
    }

    /// The report.
    pub fn report(&self) -> SweepReport {
        let plan = &self.plan;
        SweepReport {
            scenario: plan.envelope.scenario.name.clone(),
            parameter: plan.parameter.name(),
            value_column: plan.parameter.column(),
            stage: match plan.stage {
                Stage::Design => "design",
                Stage::Flight => "flight",
            },
            direction: match plan.direction {
                WindDirection::Actual => "actual".into(),
                WindDirection::Constant(deg) => format!("constant:{deg}"),
            },
            notices: plan.envelope.notices().to_vec(),
            points: self.points.clone(),
        }
    }
}

/// What Table 4 takes besides the scenario.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct Table4Overrides {
    /// An envelope file instead of the scenario's `[wind] envelope` (`--wind-envelope FILE`;
    /// default none).
    pub envelope_file: Option<PathBuf>,
}

/// Table 4 ready to run: a scenario with both a flight system and a design, and its envelope.
///
/// # Example
/// ```
/// use stratotether::plan::sweep::{Table4Overrides, Table4Plan};
/// use stratotether::scenario::load::Scenario;
///
/// let scenario = Scenario::load("scenarios/t1.toml".as_ref())?;
/// let report = Table4Plan::new(&scenario, Table4Overrides::default())?.run(&|| ())?;
/// // Table 4's columns (the design and the flight stage): each effect's direction is the paper's.
/// let table_4: Vec<_> = report.rows.iter().filter(|row| row.source.ends_with("stage")).collect();
/// assert!(!table_4.is_empty() && table_4.iter().all(|row| row.agrees));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone)]
pub struct Table4Plan {
    envelope: EnvelopeScenario,
}

impl Table4Plan {
    /// Reads the envelope and checks that the scenario has both a flight system and a `[design]`
    /// section.
    pub fn new(scenario: &Scenario, overrides: Table4Overrides) -> Result<Self, PlanError> {
        let envelope = EnvelopeScenario::load(scenario, overrides.envelope_file.as_deref())?;
        if scenario.flight.is_none() || scenario.design.is_none() {
            return Err(PlanError::Missing {
                scenario: scenario.path.clone(),
                what: "table4 needs both a flight system and a [design] section".into(),
            });
        }
        Ok(Self { envelope })
    }

    /// The sweep points it will solve.
    pub fn points(&self) -> usize {
        table4_points()
    }

    /// Runs the sweeps; `progress` is called once per finished point.
    pub fn run(self, progress: &(dyn Fn() + Sync)) -> Result<Table4Report, PlanError> {
        let rows = table4(&base(&self.envelope, WindDirection::Actual), progress).map_err(sweep_error)?;
        let scenario = self.envelope.scenario.name.clone();
        Ok(Table4Report { scenario, notices: self.envelope.notices().to_vec(), rows })
    }
}

/// Table 4 and Fig. 13's findings measured on the model (`table4 --format json`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Table4Report {
    /// Scenario name.
    pub scenario: String,
    /// The envelope's notices.
    pub notices: Vec<String>,
    /// Each effect: the paper's statement and the trend measured.
    pub rows: Vec<EffectRow>,
}
