//! `stratotether sweep` and `stratotether table4`: the paper's sensitivity studies.

use super::args::{Format, GlobalArgs, SweepArgs, Table4Args};
use super::common::{load_scenario, scenario_plan, write_atomically, Loaded};
use super::output::outln;
use super::output::{num, print_json, Table};
use super::progress::bar;
use super::Outcome;
use anyhow::{anyhow, bail, Result};
use serde::Serialize;
use serde_json::Value;
use stratotether::design::sweep::{
    sweep, sweep_diameters, Stage, SweepBase, SweepError, SweepParameter, SweepPoint, WindDirection,
};
use stratotether::design::table4::{table4 as measure_table4, table4_points, EffectRow};

fn parameter(name: &str) -> Result<SweepParameter> {
    SweepParameter::from_name(name).ok_or_else(|| anyhow!("--param {name}: not a sweep parameter"))
}

fn parse_list(text: &str, flag: &str) -> Result<Vec<f64>> {
    text.split(',')
        .map(|v| {
            v.trim()
                .parse::<f64>()
                .ok()
                .filter(|x| x.is_finite())
                .ok_or_else(|| anyhow!("{flag}: `{v}` is not a number"))
        })
        .collect()
}

fn parse_range(text: &str) -> Result<Vec<f64>> {
    let parts = parse_list(&text.replace(':', ","), "--range")?;
    let [lo, hi, step] = parts[..] else { bail!("--range {text}: expected LO:HI:STEP") };
    if !(step > 0.0 && hi >= lo && (hi - lo) / step <= 10_000.0) {
        bail!("--range {text}: needs HI ≥ LO and a positive STEP giving at most 10,000 points");
    }
    let n = ((hi - lo) / step + 1e-9).floor() as usize;
    Ok((0..=n).map(|k| lo + k as f64 * step).collect())
}

/// Refuses sweep values outside the physical range of the parameter, with the range.
fn check_values(parameter: SweepParameter, values: &[f64]) -> Result<()> {
    let (lo, hi, unit) = match parameter {
        SweepParameter::Diameter => (0.5, 100.0, " mm"),
        SweepParameter::SafetyFactor => (1.0, 100.0, ""),
        SweepParameter::TetherDrag => (0.0, 10.0, ""),
        SweepParameter::BalloonDrag => (0.0, 10.0, ""),
        SweepParameter::BalloonLift => (0.0, 10.0, ""),
        SweepParameter::Altitude => (1_000.0, 50_000.0, " m"),
    };
    for &v in values {
        let inside = if parameter == SweepParameter::SafetyFactor { v > lo && v <= hi } else { v >= lo && v <= hi };
        if !inside {
            bail!(
                "--param {}: the value {v} is outside {}{lo} … {hi}{unit}",
                parameter.column(),
                if parameter == SweepParameter::SafetyFactor { "(excluded) " } else { "" }
            );
        }
    }
    Ok(())
}

fn direction(text: &str) -> Result<WindDirection> {
    match text.strip_prefix("constant:") {
        None if text == "actual" => Ok(WindDirection::Actual),
        Some(deg) => {
            let d: f64 = deg
                .parse()
                .ok()
                .filter(|d: &f64| d.is_finite())
                .ok_or_else(|| anyhow!("--direction {text}: `{deg}` is not a number of degrees"))?;
            Ok(WindDirection::Constant(d))
        }
        None => bail!("--direction {text}: use `actual` or `constant:DEG`"),
    }
}

fn base<'a>(loaded: &'a Loaded, direction: WindDirection) -> SweepBase<'a> {
    let s = &loaded.scenario;
    SweepBase {
        design: s.design,
        ground_altitude_m: s.site.ground_altitude_m,
        flight: s.flight.as_ref().map(|f| (f.system, f.target_altitude_m)),
        envelope: &loaded.envelope.envelope,
        direction,
        density: s.density,
        solver: s.solver,
        max_ksf_ground_angle_deg: s.max_ksf_ground_angle_deg,
    }
}

#[derive(Serialize)]
struct SweepJson<'a> {
    scenario: String,
    parameter: &'static str,
    value_column: &'static str,
    stage: &'a str,
    direction: &'a str,
    notices: Vec<String>,
    points: Vec<SweepPoint>,
}

pub fn run(args: &SweepArgs, global: &GlobalArgs) -> Result<Outcome> {
    let mut plan = scenario_plan(&args.scenario)?;
    if let Some(path) = &args.csv {
        plan.output("--csv", path);
    }
    plan.check()?;
    let loaded = Loaded::from_args(&args.scenario)?;
    let parameter = parameter(&args.param)?;
    let stage = if args.stage == "flight" { Stage::Flight } else { Stage::Design };
    let values = match (&args.values, &args.range) {
        (Some(v), _) => parse_list(v, "--values")?,
        (None, Some(r)) => parse_range(r)?,
        (None, None) => parameter.default_values(),
    };
    check_values(parameter, &values)?;
    let direction = direction(&args.direction)?;
    let diameters = match &args.diameters {
        Some(list) if parameter == SweepParameter::SafetyFactor => parse_list(list, "--diameters")?,
        Some(_) => bail!("--diameters goes with --param ksf (a K_SF × diameter grid)"),
        None => vec![],
    };
    let base = base(&loaded, direction);
    let total = values.len() * diameters.len().max(1);
    let progress = bar(total as u64, "sweep", global.quiet);
    let points = if diameters.is_empty() {
        sweep(&base, parameter, stage, &values, &|| progress.inc(1)).map_err(sweep_error)?
    } else {
        sweep_diameters(&base, parameter, stage, &values, &diameters, &|| progress.inc(1)).map_err(|e| match e {
            SweepError::NoDesign => anyhow!("{}: needs a [design] section", loaded.scenario.path.display()),
            SweepError::Cable { diameter_mm, source } => {
                anyhow::Error::new(source).context(format!("--diameters {diameter_mm}"))
            }
            other => sweep_error(other),
        })?
    };
    progress.finish_and_clear();

    if let Some(path) = &args.csv {
        write_csv(path, parameter, &points)?;
    }
    let report = SweepJson {
        scenario: loaded.scenario.name.clone(),
        parameter: parameter.name(),
        value_column: parameter.column(),
        stage: &args.stage,
        direction: &args.direction,
        notices: loaded.envelope.notices.clone(),
        points,
    };
    match global.format {
        Format::Json => print_json(&report)?,
        Format::Table => print_points(&report, parameter, stage)?,
    }
    Ok(Outcome::Done)
}

/// A sweep's error with the scenario sections it needs named.
fn sweep_error(error: SweepError) -> anyhow::Error {
    match error {
        SweepError::NoFlightSystem => anyhow!("the flight stage needs a flight system ([mission] and [top_balloon])"),
        SweepError::NoDesign => anyhow!("the design stage needs a [design] section"),
        other => other.into(),
    }
}

/// The scalar fields of the points (profiles are JSON only), the swept value first.
fn write_csv(path: &std::path::Path, parameter: SweepParameter, points: &[SweepPoint]) -> Result<()> {
    write_atomically(path, |w| write_csv_to(w, parameter, points))
}

fn write_csv_to(w: impl std::io::Write, parameter: SweepParameter, points: &[SweepPoint]) -> Result<()> {
    let mut csv = csv::Writer::from_writer(w);
    let rows: Vec<serde_json::Map<String, Value>> = points
        .iter()
        .map(|p| match serde_json::to_value(p) {
            Ok(Value::Object(map)) => {
                map.into_iter().filter(|(k, v)| !v.is_array() && !k.starts_with("profile_")).collect()
            }
            _ => serde_json::Map::new(),
        })
        .collect();
    let keys: Vec<String> =
        rows.first().map(|r| r.keys().filter(|k| *k != "value").cloned().collect()).unwrap_or_default();
    let mut header = vec![parameter.column().to_string()];
    header.extend(keys.iter().cloned());
    csv.write_record(&header)?;
    for row in &rows {
        let cell = |v: Option<&Value>| match v {
            Some(Value::Null) | None => String::new(),
            Some(Value::String(s)) => s.clone(),
            Some(other) => other.to_string(),
        };
        let mut record = vec![cell(row.get("value"))];
        record.extend(keys.iter().map(|k| cell(row.get(k))));
        csv.write_record(&record)?;
    }
    csv.flush()?;
    Ok(())
}

fn opt(v: Option<f64>, decimals: usize) -> String {
    v.map_or("—".into(), |x| num(x, decimals))
}

fn print_points(r: &SweepJson<'_>, parameter: SweepParameter, stage: Stage) -> Result<()> {
    outln!("{} — sweep of {} ({} stage, wind direction {})", r.scenario, r.value_column, r.stage, r.direction);
    for n in &r.notices {
        outln!("note: {n}");
    }
    outln!();
    let decimals = match parameter {
        SweepParameter::Altitude => 0,
        SweepParameter::Diameter => 0,
        _ => 2,
    };
    let table = match stage {
        Stage::Design => {
            let mut header = vec![
                r.value_column,
                "d mm",
                "K_SF",
                "V₁ m³",
                "V₂ m³",
                "L₁₂ m",
                "θ(h_gnd) °",
                "max K_SF",
                "V₁ at max m³",
            ];
            if parameter == SweepParameter::Altitude {
                header.push("max K_SF single");
            }
            let mut t = Table::new(&header);
            for p in &r.points {
                let mut row = vec![
                    num(p.value, decimals),
                    num(p.tether_diameter_mm, 0),
                    opt(p.ksf_design, 2),
                    opt(p.top_volume_m3, 0),
                    opt(p.middle_volume_m3, 0),
                    opt(p.middle_tether_length_m, 0),
                    opt(p.theta_ground_deg, 1),
                    opt(p.max_ksf, 3),
                    opt(p.max_ksf_top_volume_m3, 0),
                ];
                if parameter == SweepParameter::Altitude {
                    row.push(opt(p.max_ksf_single, 3));
                }
                t.row(row);
            }
            t
        }
        Stage::Flight => {
            let mut t = Table::new(&[
                r.value_column,
                "max tension kgf",
                "K_SF",
                "θ(h_gnd) °",
                "tether m",
                "top offset m",
                "middle alt m",
            ]);
            for p in &r.points {
                t.row(vec![
                    num(p.value, decimals),
                    opt(p.max_tension_kgf, 1),
                    opt(p.ksf, 3),
                    opt(p.theta_ground_deg, 2),
                    opt(p.tether_length_m, 0),
                    opt(p.top_offset_m, 0),
                    opt(p.middle_altitude_m, 0),
                ]);
            }
            t
        }
    };
    outln!("{}", table.render());
    for p in &r.points {
        if let Some(reason) = &p.reason {
            outln!("infeasible: {} = {}: {reason}", r.value_column, num(p.value, decimals));
        }
    }
    Ok(())
}

#[derive(Serialize)]
struct Table4Json {
    scenario: String,
    notices: Vec<String>,
    rows: Vec<EffectRow>,
}

pub fn table4(args: &Table4Args, global: &GlobalArgs) -> Result<Outcome> {
    let loaded = load_scenario(&args.scenario, args.wind_envelope.as_deref())?;
    if loaded.scenario.flight.is_none() || loaded.scenario.design.is_none() {
        bail!("{}: table4 needs both a flight system and a [design] section", args.scenario.display());
    }
    let progress = bar(table4_points() as u64, "sweeps", global.quiet);
    let rows = measure_table4(&base(&loaded, WindDirection::Actual), &|| progress.inc(1))?;
    progress.finish_and_clear();
    let report = Table4Json { scenario: loaded.scenario.name.clone(), notices: loaded.envelope.notices.clone(), rows };
    match global.format {
        Format::Json => print_json(&report)?,
        Format::Table => {
            outln!("Table 4 and Fig. 13 — the direction of each effect, measured on {} by the sweeps", report.scenario);
            for n in &report.notices {
                outln!("note: {n}");
            }
            outln!();
            let mut t = Table::new(&["where", "parameter", "output", "this model", "paper", "agrees"]).left(6);
            for row in &report.rows {
                t.row(vec![
                    row.source.into(),
                    row.parameter.into(),
                    row.output.into(),
                    row.model_trend.words().into(),
                    row.paper_trend.words().into(),
                    if row.agrees { "yes" } else { "NO" }.into(),
                ]);
            }
            outln!("{}", t.render());
            outln!();
            for row in &report.rows {
                outln!("- {} / {} / {}: the paper: \"{}\"", row.source, row.parameter, row.output, row.paper);
            }
        }
    }
    Ok(Outcome::Done)
}
