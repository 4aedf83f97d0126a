//! The design plan: the constant-K_SF design method (Eqs. 18–19) on a scenario's `[design]`
//! section in one level of its wind envelope, or the largest K_SF whose design still keeps
//! θ(h_gnd) at `design.max_ksf_ground_angle_deg` (max K_SF).
//!
//! Checked before the design: the `[design]` section, `--ksf` (above 1: at or below 1 the working
//! tension reaches the breaking force), the envelope and the level. An infeasible design is a
//! result (the report's `status` is `infeasible`, with the reason), not an error.
//!
//! # Example
//! ```
//! use stratotether::plan::design::{DesignOverrides, DesignPlan};
//! use stratotether::scenario::load::Scenario;
//!
//! let scenario = Scenario::load("scenarios/t1-design.toml".as_ref())?;
//! let report = DesignPlan::new(&scenario, DesignOverrides::default())?.run()?.report();
//! assert_eq!(report.status, "ok");
//! // Table 2's T1: the top balloon is about 452,000 m³.
//! assert!((report.top_volume_m3.unwrap() / 452_062.0 - 1.0).abs() < 0.01);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use super::envelope::{EnvelopeScenario, LevelWind};
use super::PlanError;
use crate::design::method::{design_system, max_safety_factor, Design, DesignOutcome, DesignSpec};
use crate::physics::atmosphere::STANDARD_GRAVITY_M_S2 as G;
use crate::physics::balloon::{diameter_m, height_m};
use crate::physics::environment::Environment;
use crate::scenario::load::Scenario;
use serde::Serialize;
use std::path::PathBuf;

/// What a design takes besides the scenario.
#[derive(Debug, Clone, PartialEq)]
pub struct DesignOverrides {
    /// An envelope file instead of the scenario's `[wind] envelope` (`--wind-envelope FILE`;
    /// default none).
    pub envelope_file: Option<PathBuf>,
    /// The design wind's envelope level (`--envelope LEVEL`; default `max`, as in the paper).
    pub level: String,
    /// Design for this K_SF instead of `design.safety_factor` (`--ksf K`; default none). Above 1.
    pub ksf: Option<f64>,
    /// Find max K_SF instead (`--max-ksf`; default false): the K_SF whose design has θ(h_gnd) =
    /// `design.max_ksf_ground_angle_deg`.
    pub max_ksf: bool,
}

impl Default for DesignOverrides {
    fn default() -> Self {
        Self { envelope_file: None, level: "max".into(), ksf: None, max_ksf: false }
    }
}

/// A design ready to run.
#[derive(Debug, Clone)]
pub struct DesignPlan {
    envelope: EnvelopeScenario,
    spec: DesignSpec,
    wind: LevelWind,
    max_ksf: bool,
}

impl DesignPlan {
    /// Checks the design section and `--ksf`, reads the envelope and resolves the level.
    pub fn new(scenario: &Scenario, overrides: DesignOverrides) -> Result<Self, PlanError> {
        let envelope = EnvelopeScenario::load(scenario, overrides.envelope_file.as_deref())?;
        let mut spec = *scenario.require_design()?;
        if let Some(k) = overrides.ksf {
            if !(k.is_finite() && k > 1.0) {
                return Err(PlanError::Ksf { value: k });
            }
            spec.safety_factor = k;
        }
        let wind = envelope.level(&overrides.level)?;
        Environment::new(&wind.profile, scenario.density)?;
        Ok(Self { envelope, spec, wind, max_ksf: overrides.max_ksf })
    }

    /// Designs the system (or finds max K_SF).
    pub fn run(self) -> Result<DesignDone, PlanError> {
        let Self { envelope, spec, wind, max_ksf } = self;
        let scenario = &envelope.scenario;
        let environment = Environment::new(&wind.profile, scenario.density)?;
        let notices = envelope.notices().to_vec();
        let (report, design) = if max_ksf {
            match max_safety_factor(&spec, &environment, scenario.max_ksf_ground_angle_deg, &scenario.solver) {
                Ok(max) => {
                    let allowed = max.design.allowed_tension_n / G;
                    let mut report =
                        DesignReport::new(&scenario.name, max.safety_factor, allowed, Some(&max.design), notices);
                    report.max_ksf = Some(max.safety_factor);
                    (report, Some(max.design))
                }
                // A physical no-go, like an infeasible design: a report with its reason.
                Err(why) if why.is_no_go() => {
                    let allowed = spec.tether.breaking_force_n / spec.safety_factor / G;
                    let mut report = DesignReport::new(&scenario.name, spec.safety_factor, allowed, None, notices);
                    report.reason = Some(why.to_string());
                    (report, None)
                }
                Err(error) => return Err(error.into()),
            }
        } else {
            let allowed = spec.tether.breaking_force_n / spec.safety_factor / G;
            match design_system(&spec, &environment, &scenario.solver)? {
                DesignOutcome::Feasible(d) => {
                    (DesignReport::new(&scenario.name, spec.safety_factor, allowed, Some(&d), notices), Some(d))
                }
                DesignOutcome::Infeasible(why) => {
                    let mut report = DesignReport::new(&scenario.name, spec.safety_factor, allowed, None, notices);
                    report.reason = Some(why.to_string());
                    (report, None)
                }
            }
        };
        Ok(DesignDone { envelope, wind, design, report })
    }
}

/// A finished design.
#[derive(Debug, Clone)]
pub struct DesignDone {
    /// The scenario and its envelope.
    pub envelope: EnvelopeScenario,
    /// The design wind.
    pub wind: LevelWind,
    /// The design (none: infeasible).
    pub design: Option<Design>,
    report: DesignReport,
}

impl DesignDone {
    /// The report.
    pub fn report(&self) -> DesignReport {
        self.report.clone()
    }
}

/// A design in the units a user reads (`design --format json`; `None` where infeasible).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DesignReport {
    /// Scenario name.
    pub scenario: String,
    /// `ok` or `infeasible`.
    pub status: &'static str,
    /// Why infeasible.
    pub reason: Option<String>,
    /// K_SF designed for.
    pub safety_factor_design: f64,
    /// max K_SF, when asked for.
    pub max_ksf: Option<f64>,
    /// Allowed tension F_break / K_SF, kgf.
    pub allowed_tension_kgf: f64,
    /// Top balloon volume, m³.
    pub top_volume_m3: Option<f64>,
    /// Its diameter, m.
    pub top_diameter_m: Option<f64>,
    /// Its height, m.
    pub top_height_m: Option<f64>,
    /// Its envelope mass, kg.
    pub top_envelope_mass_kg: Option<f64>,
    /// Envelope plus payload, kg.
    pub top_mass_kg: Option<f64>,
    /// Helium aboard, kg.
    pub top_helium_mass_kg: Option<f64>,
    /// Middle balloon volume, m³.
    pub middle_volume_m3: Option<f64>,
    /// Its diameter, m.
    pub middle_diameter_m: Option<f64>,
    /// Its height, m.
    pub middle_height_m: Option<f64>,
    /// Its envelope mass, kg.
    pub middle_mass_kg: Option<f64>,
    /// Helium aboard, kg.
    pub middle_helium_mass_kg: Option<f64>,
    /// Tether between the balloons L₁₂, m.
    pub middle_tether_length_m: Option<f64>,
    /// Tether length paid out in the design wind, m.
    pub tether_length_m: Option<f64>,
    /// θ(h_gnd) in the design wind, degrees.
    pub theta_ground_deg: Option<f64>,
    /// Largest tension, kgf.
    pub max_tension_kgf: Option<f64>,
    /// K_SF of the solution.
    pub ksf: Option<f64>,
    /// Notices (reconstructed envelope).
    pub notices: Vec<String>,
}

impl DesignReport {
    /// The report of `design` (none: infeasible) made for `safety_factor`.
    pub fn new(
        scenario: &str,
        safety_factor: f64,
        allowed_tension_kgf: f64,
        design: Option<&Design>,
        notices: Vec<String>,
    ) -> Self {
        let top = design.map(|d| d.system.top);
        let middle = design.and_then(|d| d.system.middle);
        let solution = design.map(|d| &d.solution);
        Self {
            scenario: scenario.to_string(),
            status: if design.is_some() { "ok" } else { "infeasible" },
            reason: None,
            safety_factor_design: safety_factor,
            max_ksf: None,
            allowed_tension_kgf,
            top_volume_m3: top.map(|b| b.volume_m3),
            top_diameter_m: top.map(|b| diameter_m(b.volume_m3)),
            top_height_m: top.map(|b| height_m(b.volume_m3)),
            top_envelope_mass_kg: top.map(|b| b.envelope_mass_kg),
            top_mass_kg: top.map(|b| b.structural_mass_kg()),
            top_helium_mass_kg: top.map(|b| b.helium_mass_kg),
            middle_volume_m3: middle.map(|m| m.balloon.volume_m3),
            middle_diameter_m: middle.map(|m| diameter_m(m.balloon.volume_m3)),
            middle_height_m: middle.map(|m| height_m(m.balloon.volume_m3)),
            middle_mass_kg: middle.map(|m| m.balloon.envelope_mass_kg),
            middle_helium_mass_kg: middle.map(|m| m.balloon.helium_mass_kg),
            middle_tether_length_m: middle.map(|m| m.tether_length_below_top_m),
            tether_length_m: solution.map(|s| s.tether_length_m),
            theta_ground_deg: solution.map(|s| s.ground_angle_deg()),
            max_tension_kgf: solution.map(|s| s.max_tension_n / G),
            ksf: solution.map(|s| s.safety_factor()),
            notices,
        }
    }
}
