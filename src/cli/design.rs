//! `stratotether design`: the constant-K_SF design method on a scenario's [design] section.

use super::args::{DesignArgs, Format, GlobalArgs};
use super::common::Loaded;
use super::output::outln;
use super::output::{key_values, num, print_json};
use super::Outcome;
use anyhow::{bail, Result};
use serde::Serialize;
use stratotether::design::method::{design_system, max_safety_factor, Design, DesignOutcome};
use stratotether::physics::atmosphere::STANDARD_GRAVITY_M_S2 as G;
use stratotether::physics::balloon::{diameter_m, height_m};
use stratotether::physics::environment::Environment;

/// The JSON form of a design.
#[derive(Serialize)]
pub struct DesignJson {
    pub scenario: String,
    pub status: &'static str,
    pub reason: Option<String>,
    pub safety_factor_design: f64,
    pub max_ksf: Option<f64>,
    pub allowed_tension_kgf: f64,
    pub top_volume_m3: Option<f64>,
    pub top_diameter_m: Option<f64>,
    pub top_height_m: Option<f64>,
    pub top_envelope_mass_kg: Option<f64>,
    /// Envelope plus payload, kg.
    pub top_mass_kg: Option<f64>,
    pub top_helium_mass_kg: Option<f64>,
    pub middle_volume_m3: Option<f64>,
    pub middle_diameter_m: Option<f64>,
    pub middle_height_m: Option<f64>,
    pub middle_mass_kg: Option<f64>,
    pub middle_helium_mass_kg: Option<f64>,
    pub middle_tether_length_m: Option<f64>,
    pub tether_length_m: Option<f64>,
    pub theta_ground_deg: Option<f64>,
    pub max_tension_kgf: Option<f64>,
    pub ksf: Option<f64>,
    pub notices: Vec<String>,
}

impl DesignJson {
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

pub fn run(args: &DesignArgs, global: &GlobalArgs) -> Result<Outcome> {
    let loaded = Loaded::from_args(&args.scenario)?;
    let scenario = &loaded.scenario;
    let mut spec = *scenario.require_design()?;
    if let Some(k) = args.ksf {
        if !(k.is_finite() && k > 1.0) {
            bail!("--ksf {k}: K_SF must be a number above 1 (at or below 1 the tether's working tension reaches its breaking force)");
        }
        spec.safety_factor = k;
    }
    let wind = loaded.level(&args.envelope)?;
    let environment = Environment::new(&wind.profile, scenario.density)?;
    let notices = loaded.envelope.notices.clone();

    let (report, design) = if args.max_ksf {
        match max_safety_factor(&spec, &environment, scenario.max_ksf_ground_angle_deg, &scenario.solver) {
            Ok(max) => {
                let allowed = max.design.allowed_tension_n / G;
                let mut report =
                    DesignJson::new(&scenario.name, max.safety_factor, allowed, Some(&max.design), notices);
                report.max_ksf = Some(max.safety_factor);
                (report, Some(max.design))
            }
            // A physical no-go, like an infeasible design: exit 1 with its reason.
            Err(why) if why.is_no_go() => {
                let allowed = spec.tether.breaking_force_n / spec.safety_factor / G;
                let mut report = DesignJson::new(&scenario.name, spec.safety_factor, allowed, None, notices);
                report.reason = Some(why.to_string());
                (report, None)
            }
            Err(error) => return Err(error.into()),
        }
    } else {
        let allowed = spec.tether.breaking_force_n / spec.safety_factor / G;
        match design_system(&spec, &environment, &scenario.solver)? {
            DesignOutcome::Feasible(d) => {
                (DesignJson::new(&scenario.name, spec.safety_factor, allowed, Some(&d), notices), Some(d))
            }
            DesignOutcome::Infeasible(why) => {
                let mut report = DesignJson::new(&scenario.name, spec.safety_factor, allowed, None, notices);
                report.reason = Some(why.to_string());
                (report, None)
            }
        }
    };

    match global.format {
        Format::Json => print_json(&report)?,
        Format::Table => {
            outln!("{} — {}", scenario.name, scenario.description.as_deref().unwrap_or(""));
            outln!("design wind: envelope {} (×{:.3}) from {}", wind.level, wind.scale, loaded.envelope_path.display());
            for notice in &report.notices {
                outln!("note: {notice}");
            }
            outln!();
            outln!("{}", design_table(&report));
        }
    }
    Ok(if design.is_some() { Outcome::Done } else { Outcome::NoGo })
}

fn opt(value: Option<f64>, decimals: usize, unit: &str) -> String {
    value.map_or("—".into(), |v| format!("{} {unit}", num(v, decimals)).trim_end().to_string())
}

fn design_table(r: &DesignJson) -> String {
    let mut pairs = vec![(
        "status",
        if r.status == "ok" {
            "feasible".to_string()
        } else {
            format!("INFEASIBLE: {}", r.reason.as_deref().unwrap_or(""))
        },
    )];
    if let Some(k) = r.max_ksf {
        pairs.push(("max K_SF", format!("{k:.3} (θ(h_gnd) = {:.1}°)", r.theta_ground_deg.unwrap_or(f64::NAN))));
    }
    pairs.extend([
        ("K_SF designed for", format!("{:.3}", r.safety_factor_design)),
        ("allowed tension T_max", format!("{} kgf", num(r.allowed_tension_kgf, 1))),
        ("top balloon volume", opt(r.top_volume_m3, 0, "m³")),
        (
            "top balloon diameter / height",
            format!("{} / {}", opt(r.top_diameter_m, 2, "m"), opt(r.top_height_m, 2, "m")),
        ),
        (
            "top balloon mass / with payload",
            format!("{} / {}", opt(r.top_envelope_mass_kg, 1, "kg"), opt(r.top_mass_kg, 1, "kg")),
        ),
        ("top helium", opt(r.top_helium_mass_kg, 1, "kg")),
    ]);
    if r.middle_volume_m3.is_some() || r.status == "ok" && r.middle_tether_length_m.is_some() {
        pairs.extend([
            ("middle balloon volume", opt(r.middle_volume_m3, 0, "m³")),
            (
                "middle balloon diameter / height",
                format!("{} / {}", opt(r.middle_diameter_m, 2, "m"), opt(r.middle_height_m, 2, "m")),
            ),
            ("middle balloon mass", opt(r.middle_mass_kg, 1, "kg")),
            ("middle helium", opt(r.middle_helium_mass_kg, 1, "kg")),
            ("tether top → middle L₁₂", opt(r.middle_tether_length_m, 1, "m")),
        ]);
    }
    pairs.extend([
        ("tether length", opt(r.tether_length_m, 1, "m")),
        ("θ(h_gnd) in the design wind", r.theta_ground_deg.map_or("—".into(), |t| format!("{t:.2}°"))),
        ("max tension", opt(r.max_tension_kgf, 1, "kgf")),
        ("K_SF", r.ksf.map_or("—".into(), |k| format!("{k:.3}"))),
    ]);
    key_values(&pairs)
}
