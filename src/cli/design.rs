//! `stratotether design`: the constant-K_SF design method on a scenario's [design] section
//! ([`stratotether::plan::design`]), a table or JSON.

use super::args::{DesignArgs, Format, GlobalArgs};
use super::output::outln;
use super::output::{key_values, num, print_json};
use super::Outcome;
use anyhow::Result;
use stratotether::plan::design::{DesignOverrides, DesignPlan, DesignReport};
use stratotether::scenario::load::Scenario;

pub fn run(args: &DesignArgs, global: &GlobalArgs) -> Result<Outcome> {
    let overrides = DesignOverrides {
        envelope_file: args.scenario.wind_envelope.clone(),
        level: args.envelope.clone(),
        ksf: args.ksf,
        max_ksf: args.max_ksf,
    };
    let done = DesignPlan::new(&Scenario::load(&args.scenario.scenario)?, overrides)?.run()?;
    let report = done.report();
    match global.format {
        Format::Json => print_json(&report)?,
        Format::Table => {
            let scenario = &done.envelope.scenario;
            outln!("{} — {}", scenario.name, scenario.description.as_deref().unwrap_or(""));
            let (level, scale, path) = (&done.wind.level, done.wind.scale, done.envelope.envelope_path.display());
            outln!("design wind: envelope {level} (×{scale:.3}) from {path}");
            for notice in &report.notices {
                outln!("note: {notice}");
            }
            outln!();
            outln!("{}", design_table(&report));
        }
    }
    Ok(if done.design.is_some() { Outcome::Done } else { Outcome::NoGo })
}

fn opt(value: Option<f64>, decimals: usize, unit: &str) -> String {
    value.map_or("—".into(), |v| format!("{} {unit}", num(v, decimals)).trim_end().to_string())
}

fn design_table(r: &DesignReport) -> String {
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
