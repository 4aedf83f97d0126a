//! The report's document: the figures and tables of a [`ReportStudy`] drawn as the XHTML
//! report ([`crate::report::html`], [`crate::report::figures`]): the tether under the envelope
//! winds (Figs. 9–12), the month in flight (Figs. 29–30), the launch windows (Figs. 33–34), the
//! design and the tandem-versus-single comparison (Tables 2–3), and the provenance of every input.
//! Each table cell carries its full-precision value and the key cells an id.

use super::envelope::EnvelopeScenario;
use super::flight::Flight;
use crate::design::method::{Design, DesignOutcome};
use crate::launch::screen::LaunchClass;
use crate::numerics::text::grouped as num;
use crate::physics::atmosphere::STANDARD_GRAVITY_M_S2 as G;
use crate::physics::balloon::{diameter_m, height_m};
use crate::physics::equilibrium::{Solution, SolveOutcome, TetherSystem};
use crate::report::figures::{bar_chart, line_chart, Bar, FigureError, Series};
use crate::report::html::{Cell, Figure, Report, Section, Table};
use crate::studies::report::{MonthQuantity, ReportStudy, MARGINAL_FACTOR};
use crate::weather::series::WindSeries;
use crate::weather::time::utc_text;
use chrono::{DateTime, Utc};
use nalgebra::Vector3;

/// A flight with its series, as the report draws it.
type FlightSeries = Flight<WindSeries>;

/// A row of the design table: id suffix, label, decimals, and the value of a system.
type DesignRow = (&'static str, &'static str, usize, fn(&TetherSystem) -> Option<f64>);

/// The label of each level of [`crate::studies::report::REPORT_LEVELS`].
const LEVEL_LABELS: [&str; 4] = ["70 % wind", "80 % wind", "90 % wind", "maximum wind"];

fn km(points: impl Iterator<Item = (f64, f64)>) -> Vec<(f64, f64)> {
    points.map(|(x, y)| (x / 1000.0, y / 1000.0)).collect()
}

fn figure(id: &str, caption: &str, svg: Result<String, FigureError>) -> Result<Figure, FigureError> {
    Ok(Figure { id: id.into(), caption: caption.into(), svg: svg? })
}

fn theta_cell(outcome: &SolveOutcome, id: String) -> Cell {
    match outcome.solution() {
        Some(s) => Cell::number(s.ground_angle_deg(), format!("{:.1}", s.ground_angle_deg())).with_id(id),
        None => Cell::text("cannot hold").with_id(id),
    }
}

/// The document of `study` of the flight `f` (with `envelope`'s notices and provenance).
pub fn document(study: &ReportStudy, f: &FlightSeries, envelope: &EnvelopeScenario) -> Result<Report, FigureError> {
    let mut notices = envelope.notices().to_vec();
    notices.extend(f.notices.iter().cloned());
    Ok(Report {
        title: format!("{} — stratotether report", f.scenario.name),
        notices,
        sections: vec![
            envelope_section(study, f)?,
            month_section(study, f)?,
            launch_section(study, f)?,
            tables_section(study, f),
        ],
        provenance: provenance(f, &envelope.envelope_path),
    })
}

/// Every figure the report can have, by id (its file names in `--svg-dir` and `--png-dir`), so
/// that the figure files can be checked before any work.
pub const FIGURE_IDS: [&str; 12] = [
    "fig-profiles",
    "fig-plan",
    "fig-tension",
    "fig-month-tension",
    "fig-month-ksf",
    "fig-month-theta",
    "fig-month-length",
    "fig-month-middle",
    "fig-displacement-east",
    "fig-displacement-north",
    "fig-launch",
    "fig-ascent",
];

/// Figs. 9–12: the tether profiles, plan view and tension at the envelope levels.
fn envelope_section(study: &ReportStudy, f: &FlightSeries) -> Result<Section, FigureError> {
    let held: Vec<(usize, &str, &Solution)> = study
        .levels
        .iter()
        .zip(LEVEL_LABELS)
        .enumerate()
        .filter_map(|(k, (level, label))| level.tandem.solution().map(|s| (k, label, s)))
        .collect();
    let series = |pick: fn(&Vector3<f64>) -> f64| -> Vec<Series> {
        held.iter()
            .map(|(k, label, s)| {
                Series::new(*label, km(s.nodes.iter().map(|n| (n.position_enu_m.x, pick(&n.position_enu_m)))), *k)
            })
            .collect()
    };
    // Which levels held, and why the others did not (a tether past F_break is never "held").
    let failed: Vec<String> = study
        .levels
        .iter()
        .zip(LEVEL_LABELS)
        .filter_map(|(level, label)| level.tandem.failure().map(|why| format!("in the {label}: {why}")))
        .collect();
    let target = num(f.mission.target_altitude_m, 0);
    let paragraph = if failed.is_empty() {
        format!("The system held at {target} m in the envelope's 70, 80, 90 and 100 % wind curves with the mean direction. East is the main displacement direction (the paper's figures call it Y).")
    } else {
        let held: Vec<&str> = held.iter().map(|(_, label, _)| *label).collect();
        let held = if held.is_empty() {
            "in none of the envelope's curves".to_string()
        } else {
            format!("in the {}", held.join(", "))
        };
        format!("The system held at {target} m {held} with the mean direction; it cannot hold {}.", failed.join("; "))
    };
    let mut section = Section {
        heading: "Tether under the envelope winds (Figs. 9–12)".into(),
        paragraphs: vec![paragraph],
        ..Section::default()
    };
    section.figures.push(figure(
        "fig-profiles",
        "Tether profiles in the main displacement plane: altitude against distance east of the winch.",
        line_chart(
            "Tether profile, main displacement plane",
            "east of the winch (km)",
            "altitude (km)",
            &series(|p| p.z),
            false,
        ),
    )?);
    section.figures.push(figure(
        "fig-plan",
        "Plan view of the tether: north against east of the winch, equal scales.",
        line_chart(
            "Tether profile, plan view",
            "east of the winch (km)",
            "north of the winch (km)",
            &series(|p| p.y),
            true,
        ),
    )?);
    if let Some(max) = study.max_level().tandem.solution() {
        let component = |label: &str, k: usize, pick: fn(&Vector3<f64>) -> f64| {
            Series::new(
                label,
                max.nodes.iter().map(|n| (pick(&n.tension_n) / G, n.position_enu_m.z / 1000.0)).collect(),
                k,
            )
        };
        let series = vec![
            component("T", 5, |t| t.norm()),
            component("T_x (east)", 0, |t| t.x),
            component("T_y (north)", 1, |t| t.y),
            component("T_z (up)", 2, |t| t.z),
        ];
        section.figures.push(figure(
            "fig-tension",
            "Tension and its components along the tether at the maximum wind (the jump is the middle balloon).",
            line_chart("Tether tension at the maximum wind", "tension (kgf)", "altitude (km)", &series, false),
        )?);
    }
    Ok(section)
}

/// How a month quantity is shown: JSON key, table label, decimals, figure id, title, unit, colour,
/// and the divisor from SI to the unit shown.
struct Shown {
    key: &'static str,
    name: &'static str,
    decimals: usize,
    figure: &'static str,
    title: &'static str,
    unit: &'static str,
    color: usize,
    divisor: f64,
}

fn shown(q: MonthQuantity) -> Shown {
    let s = |key, name, decimals, figure, title, unit, color, divisor| Shown {
        key,
        name,
        decimals,
        figure,
        title,
        unit,
        color,
        divisor,
    };
    match q {
        MonthQuantity::MaxTensionN => {
            s("max_tension_kgf", "max tension (kgf)", 1, "fig-month-tension", "Maximum tension", "tension (kgf)", 3, G)
        }
        MonthQuantity::SafetyFactor => s("ksf", "K_SF", 3, "fig-month-ksf", "Safety factor K_SF", "K_SF", 0, 1.0),
        MonthQuantity::GroundAngleDeg => {
            s("theta_ground_deg", "θ(h_gnd) (°)", 2, "fig-month-theta", "Ground angle θ(h_gnd)", "θ(h_gnd) (°)", 2, 1.0)
        }
        MonthQuantity::TetherLengthM => s(
            "tether_length_m",
            "tether length (m)",
            0,
            "fig-month-length",
            "Tether length",
            "tether length (m)",
            1,
            1.0,
        ),
        MonthQuantity::MiddleAltitudeM => s(
            "middle_altitude_m",
            "middle balloon altitude (m)",
            0,
            "fig-month-middle",
            "Middle balloon altitude",
            "altitude (m)",
            4,
            1.0,
        ),
    }
}

/// Figs. 29–30: the month's time series, displacement envelopes and table.
fn month_section(study: &ReportStudy, f: &FlightSeries) -> Result<Section, FigureError> {
    let start = f.wind.start();
    let mut month = Section {
        heading: "The month in flight (Figs. 29–30)".into(),
        paragraphs: vec![format!(
            "{} profiles from {} replayed with the winch holding the top balloon at {} m and the helium leaking; {} could not be held.",
            study.records.len(),
            f.wind_path.display(),
            num(f.mission.target_altitude_m, 0),
            study.failed_instants()
        )],
        ..Section::default()
    };
    for q in MonthQuantity::ALL {
        let s = shown(q);
        let points: Vec<(f64, f64)> =
            study.month_series(q, start).into_iter().map(|(day, v)| (day, v / s.divisor)).collect();
        month.figures.push(figure(
            s.figure,
            &format!("{} at each profile of the series.", s.title),
            line_chart(
                s.title,
                &format!("days since {}", utc_text(start)),
                s.unit,
                &[Series::new(s.title, points, s.color)],
                false,
            ),
        )?);
    }
    for (id, axis, caption, pick) in [
        (
            "fig-displacement-east",
            "east of the winch (km)",
            "east",
            (|p: &Vector3<f64>| p.x) as fn(&Vector3<f64>) -> f64,
        ),
        ("fig-displacement-north", "north of the winch (km)", "north", |p: &Vector3<f64>| p.y),
    ] {
        let line = |s: &Solution| km(s.nodes.iter().map(|n| (pick(&n.position_enu_m), n.position_enu_m.z)));
        let mut series: Vec<Series> =
            study.records.iter().filter_map(|r| r.solution()).map(|s| Series::background(line(s))).collect();
        if let Some(max) = study.max_level().tandem.solution() {
            series.push(Series::new("envelope maximum", line(max), 5));
        }
        month.figures.push(figure(
            id,
            &format!("Tether displacement {caption} of the winch at every profile (grey), and at the envelope's maximum wind (black)."),
            line_chart(&format!("Displacement envelope, {caption}"), axis, "altitude (km)", &series, false),
        )?);
    }
    month.tables.push(month_table(study));
    Ok(month)
}

fn month_table(study: &ReportStudy) -> Table {
    let mut table = Table {
        id: "table-replay".into(),
        caption: "The month in numbers".into(),
        header: vec!["quantity".into(), "min".into(), "max".into()],
        rows: vec![],
    };
    for q in MonthQuantity::ALL {
        let s = shown(q);
        let r = study.month_range(q);
        let cell = |v: Option<f64>, end: &str| match v {
            Some(v) => {
                Cell::number(v / s.divisor, num(v / s.divisor, s.decimals)).with_id(format!("replay-{}-{end}", s.key))
            }
            None => Cell::text("—"),
        };
        table.rows.push(vec![Cell::text(s.name), cell(r.map(|r| r.min), "min"), cell(r.map(|r| r.max), "max")]);
    }
    table
}

/// Figs. 33–34: every profile's lift-off peak, one ascent, the screen's counts and window.
fn launch_section(study: &ReportStudy, f: &FlightSeries) -> Result<Section, FigureError> {
    let start = f.wind.start();
    let allowable_kgf = study.allowable_tension_n / G;
    let bars: Vec<Bar> = study
        .launches
        .iter()
        .map(|l| Bar {
            x: (l.time - start).num_seconds() as f64 / 86_400.0,
            y: l.ascent.peak().map_or(0.0, |p| p.max_tension_n / G),
            color: match l.class {
                LaunchClass::Safe => 2,
                LaunchClass::Marginal => 1,
                LaunchClass::Dangerous => 3,
            },
        })
        .collect();
    let spacing = if bars.len() > 1 { (bars[bars.len() - 1].x - bars[0].x) / (bars.len() - 1) as f64 } else { 1.0 };
    let mut launch = Section {
        heading: "Launch windows (Figs. 33–34)".into(),
        paragraphs: vec![format!(
            "Quasi-static lift-off through every profile in {} m steps; the peak tension is classed against F_break/K_SF_design = {} kgf: safe (green), marginal up to 1.2 × (orange), dangerous above or when the ascent fails (red).",
            num(study.liftoff.step_m, 0),
            num(allowable_kgf, 1)
        )],
        ..Section::default()
    };
    launch.figures.push(figure(
        "fig-launch",
        "Maximum lift-off tension at each profile, with the allowable and marginal limits.",
        bar_chart(
            "Maximum tension during lift-off",
            &format!("days since {}", utc_text(start)),
            "tension (kgf)",
            &bars,
            spacing * 0.8,
            &[
                ("allowable".into(), allowable_kgf, 5),
                ("1.2 × allowable".into(), MARGINAL_FACTOR * study.allowable_tension_n / G, 3),
            ],
        ),
    )?);
    let tension: Vec<(f64, f64)> =
        study.ascent.steps.iter().map(|s| (s.top_altitude_m / 1000.0, s.max_tension_n / G)).collect();
    let span = tension.first().map_or(0.0, |p| p.0)..=tension.last().map_or(30.0, |p| p.0);
    launch.figures.push(figure(
        "fig-ascent",
        &format!(
            "Maximum tension during the lift-off through the profile of {} ({}).",
            utc_text(study.chosen.time),
            study.chosen.class.name()
        ),
        line_chart(
            "Tension during one lift-off",
            "top balloon altitude (km)",
            "maximum tension (kgf)",
            &[
                Series::new("max tension", tension, 0),
                Series::new("allowable", vec![(*span.start(), allowable_kgf), (*span.end(), allowable_kgf)], 3),
            ],
            false,
        ),
    )?);
    launch.tables.push(launch_table(study));
    Ok(launch)
}

fn launch_table(study: &ReportStudy) -> Table {
    let mut table = Table {
        id: "table-launch".into(),
        caption: "Launch screen".into(),
        header: vec!["class".into(), "profiles".into()],
        rows: vec![],
    };
    for class in [LaunchClass::Safe, LaunchClass::Marginal, LaunchClass::Dangerous] {
        let (n, name) = (study.launch_count(class), class.name());
        table
            .rows
            .push(vec![Cell::text(name), Cell::number(n as f64, n.to_string()).with_id(format!("launch-{name}"))]);
    }
    if let Some(w) = study.windows.first() {
        table.rows.push(vec![
            Cell::text("longest window"),
            Cell::text(format!("{} → {} ({} profiles)", utc_text(w.start), utc_text(w.end), w.instants))
                .with_id("launch-window"),
        ]);
    }
    table
}

/// Tables 2–3: the system beside its design, and tandem against single balloon.
fn tables_section(study: &ReportStudy, f: &FlightSeries) -> Section {
    let mut tables = Section { heading: "Design and comparison (Tables 2–3)".into(), ..Section::default() };
    let design = match &study.design {
        Some(DesignOutcome::Feasible(d)) => Some(d),
        Some(DesignOutcome::Infeasible(why)) => {
            tables.paragraphs.push(format!("The [design] section has no feasible design: {why}."));
            None
        }
        None => None,
    };
    tables.tables.push(design_table(study, f, design));
    let mut table3 = Table {
        id: "table-comparison".into(),
        caption: "Tandem against single balloon (Table 3 style): θ(h_gnd) in degrees".into(),
        header: vec!["wind".into(), "this system".into(), "without the middle balloon".into()],
        rows: vec![],
    };
    for (level, label) in study.levels.iter().zip(LEVEL_LABELS) {
        table3.rows.push(vec![
            Cell::text(label),
            theta_cell(&level.tandem, format!("theta-{}", level.level)),
            theta_cell(&level.single, format!("theta-single-{}", level.level)),
        ]);
    }
    let max_tension = |o: &SolveOutcome, id: &str| {
        o.solution().map_or(Cell::text("cannot hold"), |s| {
            Cell::number(s.max_tension_n / G, num(s.max_tension_n / G, 1)).with_id(id)
        })
    };
    table3.rows.push(vec![
        Cell::text("max tension at the maximum wind (kgf)"),
        max_tension(&study.max_level().tandem, "max-tension"),
        max_tension(&study.max_level().single, "max-tension-single"),
    ]);
    tables.tables.push(table3);
    tables
}

const DESIGN_ROWS: [DesignRow; 9] = [
    ("top_volume_m3", "top balloon volume (m³)", 0, |s| Some(s.top.volume_m3)),
    ("top_diameter_m", "top balloon diameter (m)", 1, |s| Some(diameter_m(s.top.volume_m3))),
    ("top_height_m", "top balloon height (m)", 1, |s| Some(height_m(s.top.volume_m3))),
    ("top_mass_kg", "top balloon mass with payload (kg)", 1, |s| Some(s.top.structural_mass_kg())),
    ("middle_volume_m3", "middle balloon volume (m³)", 0, |s| s.middle.map(|m| m.balloon.volume_m3)),
    ("middle_diameter_m", "middle balloon diameter (m)", 2, |s| s.middle.map(|m| diameter_m(m.balloon.volume_m3))),
    ("middle_mass_kg", "middle balloon mass (kg)", 1, |s| s.middle.map(|m| m.balloon.envelope_mass_kg)),
    ("middle_tether_length_m", "tether between the balloons L₁₂ (m)", 0, |s| {
        s.middle.map(|m| m.tether_length_below_top_m)
    }),
    ("tether_diameter_mm", "tether diameter (mm)", 0, |s| Some(s.tether.diameter_m * 1000.0)),
];

/// Table 2 style: the flight system beside its design (when the scenario has a feasible one).
fn design_table(study: &ReportStudy, f: &FlightSeries, design: Option<&Design>) -> Table {
    let system = f.mission.system;
    let mut header = vec!["quantity".to_string(), "the flight system".to_string()];
    if design.is_some() {
        header.push(format!("designed at K_SF {}", f.scenario.design.map_or(0.0, |d| d.safety_factor)));
    }
    let mut table =
        Table { id: "table-design".into(), caption: "The system (Table 2 style)".into(), header, rows: vec![] };
    let systems: Vec<(&str, TetherSystem)> =
        std::iter::once(("system", system)).chain(design.map(|d| ("design", d.system))).collect();
    for (key, name, decimals, pick) in DESIGN_ROWS {
        let mut row = vec![Cell::text(name)];
        for (which, s) in &systems {
            row.push(
                pick(s)
                    .map_or(Cell::text("—"), |v| Cell::number(v, num(v, decimals)).with_id(format!("{which}-{key}"))),
            );
        }
        table.rows.push(row);
    }
    let breaking =
        |s: &TetherSystem| Cell::number(s.tether.breaking_force_n / G, num(s.tether.breaking_force_n / G, 0));
    let mut extra = vec![Cell::text("tether breaking force (kgf)"), breaking(&system)];
    extra.extend(design.map(|d| breaking(&d.system)));
    table.rows.push(extra);
    if let Some(d) = design {
        let max = &study.max_level().tandem;
        let theta = d.solution.ground_angle_deg();
        let length = d.solution.tether_length_m;
        table.rows.push(vec![
            Cell::text("θ(h_gnd) at the maximum wind (°)"),
            theta_cell(max, "system-theta_max".into()),
            Cell::number(theta, format!("{theta:.1}")).with_id("design-theta_ground_deg"),
        ]);
        table.rows.push(vec![
            Cell::text("tether length at the maximum wind (m)"),
            max.solution().map_or(Cell::text("—"), |s| Cell::number(s.tether_length_m, num(s.tether_length_m, 0))),
            Cell::number(length, num(length, 0)).with_id("design-tether_length_m"),
        ]);
    }
    table
}

fn provenance(f: &FlightSeries, envelope_path: &std::path::Path) -> Vec<(String, String)> {
    let span = |start: DateTime<Utc>, end: DateTime<Utc>| {
        format!("{} … {} ({})", utc_text(start), utc_text(end), num(f.wind.len() as f64, 0))
    };
    vec![
        ("program".into(), format!("stratotether {}", env!("CARGO_PKG_VERSION"))),
        (
            "scenario".into(),
            format!("{} ({})", f.scenario.path.display(), f.scenario.description.clone().unwrap_or_default()),
        ),
        ("wind series".into(), f.wind_path.display().to_string()),
        ("wind series SHA-256".into(), f.wind_sha256.clone()),
        ("wind envelope".into(), envelope_path.display().to_string()),
        ("profiles".into(), span(f.wind.start(), f.wind.end())),
    ]
}
