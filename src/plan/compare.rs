//! The compare plan: the paper's Tables 2 and 3 beside this model ([`crate::studies::compare`])
//! for the bundled systems S1, S2, T1, T2 and the designs of S1, T1, T2, read from one folder.
//!
//! Every scenario and its envelope are read and checked (the system each flies, the four levels
//! of Table 3, each design section) before any solve.
//!
//! # Example
//! ```
//! use stratotether::plan::compare::{CompareOverrides, ComparePlan};
//!
//! let report = ComparePlan::new(CompareOverrides::default())?.run()?;
//! assert_eq!((report.table_3.len(), report.table_2.len()), (4, 3));
//! // T1 at the maximum wind: the paper's θ(h_gnd) 28.5° within a degree.
//! let t1 = &report.table_3[2].theta_ground_deg[3].1;
//! assert!((t1.model.unwrap() - t1.paper.unwrap()).abs() < 1.0);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use super::envelope::EnvelopeScenario;
use super::PlanError;
use crate::design::method::DesignSpec;
use crate::physics::equilibrium::TetherSystem;
use crate::physics::wind::WindProfile;
use crate::scenario::load::Scenario;
use crate::studies::compare::{
    design_row, system_row, CompareError, DesignRow, FlownSystem, PaperMiddle, SystemRow, LEVELS, PAPER_TABLE_2,
    PAPER_TABLE_3,
};
use serde::Serialize;
use std::path::PathBuf;

/// What the comparison takes.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct CompareOverrides {
    /// The folder with s1.toml, s2.toml, t1.toml, t2.toml, s1-design.toml, t1-design.toml and
    /// t2-design.toml (`--scenario-dir DIR`; default `scenarios`).
    pub scenario_dir: PathBuf,
    /// An envelope file instead of each scenario's (`--wind-envelope FILE`; default none).
    pub envelope_file: Option<PathBuf>,
}

impl Default for CompareOverrides {
    fn default() -> Self {
        Self { scenario_dir: PathBuf::from("scenarios"), envelope_file: None }
    }
}

/// A system of Table 3, ready to solve.
#[derive(Debug, Clone)]
struct Table3System {
    envelope: EnvelopeScenario,
    system: TetherSystem,
    top_altitude_m: f64,
    winds: Vec<WindProfile>,
    paper_tension_kgf: f64,
    paper_theta_deg: [Option<f64>; 4],
}

/// A design of Table 2, ready to design.
#[derive(Debug, Clone)]
struct Table2Design {
    envelope: EnvelopeScenario,
    spec: DesignSpec,
    paper: (f64, f64, PaperMiddle),
}

/// The comparison ready to run.
#[derive(Debug, Clone)]
pub struct ComparePlan {
    systems: Vec<Table3System>,
    designs: Vec<Table2Design>,
}

impl ComparePlan {
    /// Reads every scenario of the folder and its envelope; resolves each system and level.
    pub fn new(overrides: CompareOverrides) -> Result<Self, PlanError> {
        let load = |name: &str| -> Result<EnvelopeScenario, PlanError> {
            let scenario = Scenario::load(&overrides.scenario_dir.join(format!("{name}.toml")))?;
            EnvelopeScenario::load(&scenario, overrides.envelope_file.as_deref())
        };
        let mut systems = Vec::new();
        for (name, paper_tension_kgf, paper_theta_deg) in PAPER_TABLE_3 {
            let envelope = load(name)?;
            let (system, top_altitude_m) = envelope.flown_system()?;
            let winds =
                LEVELS.iter().map(|level| Ok(envelope.level(level)?.profile)).collect::<Result<_, PlanError>>()?;
            systems.push(Table3System { envelope, system, top_altitude_m, winds, paper_tension_kgf, paper_theta_deg });
        }
        let mut designs = Vec::new();
        for (name, v1, m1, middle) in PAPER_TABLE_2 {
            let envelope = load(name)?;
            let spec = *envelope.scenario.require_design()?;
            designs.push(Table2Design { envelope, spec, paper: (v1, m1, middle) });
        }
        Ok(Self { systems, designs })
    }

    /// Solves Table 3's systems and designs Table 2's inputs.
    pub fn run(self) -> Result<CompareReport, PlanError> {
        let mut notices = Vec::new();
        let mut table_3 = Vec::new();
        for s in &self.systems {
            notices.extend(s.envelope.notices().iter().cloned());
            let scenario = &s.envelope.scenario;
            let flown = FlownSystem {
                name: &scenario.name,
                system: &s.system,
                top_altitude_m: s.top_altitude_m,
                ground_altitude_m: scenario.site.ground_altitude_m,
                density: scenario.density,
                solver: &scenario.solver,
            };
            table_3.push(system_row(&flown, &s.winds, s.paper_tension_kgf, s.paper_theta_deg)?);
        }
        let mut table_2 = Vec::new();
        for d in &self.designs {
            let scenario = &d.envelope.scenario;
            let max_wind = d.envelope.wind_envelope().max_profile();
            match design_row(&scenario.name, &d.spec, max_wind, scenario.density, &scenario.solver, d.paper) {
                Err(CompareError::Infeasible(_)) => {
                    return Err(PlanError::Infeasible {
                        scenario: scenario.path.clone(),
                        what: "the design is infeasible in this envelope".into(),
                    })
                }
                row => table_2.push(row?),
            }
        }
        notices.sort();
        notices.dedup();
        Ok(CompareReport { table_3, table_2, notices })
    }
}

/// Tables 2 and 3 beside the paper (`compare --format json`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CompareReport {
    /// Table 3: each system at the four levels.
    pub table_3: Vec<SystemRow>,
    /// Table 2: each design.
    pub table_2: Vec<DesignRow>,
    /// The envelopes' notices, each once.
    pub notices: Vec<String>,
}
