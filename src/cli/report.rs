//! `stratotether report`: the figures and tables of a study in one self-contained HTML file.

use super::args::{FlightArgs, Format, GlobalArgs, ReportArgs};
use super::common::{flight_plan, load_flight_series, load_scenario, parse_utc, write_atomically, FlightSeries};
use super::output::{num, print_json};
use super::progress::bar;
use super::Outcome;
use anyhow::{anyhow, Context, Result};
use std::io::Write;
use std::sync::atomic::AtomicBool;
use stratotether::design::method::{design_system, DesignOutcome};
use stratotether::io::utc::utc_text;
use stratotether::launch::liftoff::{lift_off, LiftoffSettings};
use stratotether::launch::screen::{launch_windows, screen_launches, LaunchClass, Thresholds};
use stratotether::mission::replay::{replay, InstantRecord, ObserverError, Range, ReplayObserver, ReplaySettings};
use stratotether::physics::atmosphere::STANDARD_GRAVITY_M_S2 as G;
use stratotether::physics::balloon::{diameter_m, height_m};
use stratotether::physics::environment::Environment;
use stratotether::physics::equilibrium::{solve_equilibrium, Solution, SolveOutcome, TetherSystem};
use stratotether::physics::wind::WindProfile;
use stratotether::report::figures::{bar_chart, line_chart, Bar, PngRenderer, Series};
use stratotether::report::html::{Cell, Figure, Report, Section, Table};

/// A row of the design table: id suffix, label, decimals, and the value of a system.
type DesignRow = (&'static str, &'static str, usize, fn(&TetherSystem) -> Option<f64>);

struct Keep(Vec<InstantRecord>);

impl ReplayObserver for Keep {
    fn record(&mut self, record: &InstantRecord, _wind: &WindProfile) -> Result<(), ObserverError> {
        self.0.push(record.clone());
        Ok(())
    }
}

const LEVELS: [(&str, &str); 4] =
    [("p70", "70 % wind"), ("p80", "80 % wind"), ("p90", "90 % wind"), ("max", "maximum wind")];

fn km(points: impl Iterator<Item = (f64, f64)>) -> Vec<(f64, f64)> {
    points.map(|(x, y)| (x / 1000.0, y / 1000.0)).collect()
}

fn figure(id: &str, caption: &str, svg: Result<String, stratotether::report::figures::FigureError>) -> Result<Figure> {
    Ok(Figure { id: id.into(), caption: caption.into(), svg: svg? })
}

fn solve(system: &TetherSystem, profile: &WindProfile, f: &FlightSeries) -> Result<SolveOutcome> {
    let environment = Environment::new(profile, f.scenario.density)?;
    Ok(solve_equilibrium(
        system,
        &environment,
        f.mission.target_altitude_m,
        f.mission.ground_altitude_m,
        &f.scenario.solver,
    )?)
}

fn theta_cell(outcome: &SolveOutcome, id: String) -> Cell {
    match outcome.solution() {
        Some(s) => Cell::number(s.ground_angle_deg(), format!("{:.1}", s.ground_angle_deg())).with_id(id),
        None => Cell::text("cannot hold").with_id(id),
    }
}

pub fn run(args: &ReportArgs, global: &GlobalArgs) -> Result<Outcome> {
    let flight_args = FlightArgs {
        scenario: args.scenario.clone(),
        wind: args.wind.clone(),
        from: None,
        to: None,
        read: Default::default(),
    };
    let mut plan = flight_plan(&flight_args)?;
    plan.output("-o", &args.output);
    if let Some(dir) = &args.svg_dir {
        plan.output_folder("--svg-dir", dir);
    }
    if let Some(dir) = &args.png_dir {
        plan.output_folder("--png-dir", dir);
    }
    plan.check()?;
    let f = load_flight_series(&flight_args)?;
    let loaded = load_scenario(&args.scenario, None)?;
    let envelope = &loaded.envelope.envelope;
    let system = f.mission.system;
    let progress = bar(4, "report", global.quiet);
    let mut notices = loaded.envelope.notices.clone();
    notices.extend(f.notices.iter().cloned());

    // 1. The envelope levels (Figs. 9–12).
    let mut level_solutions: Vec<(&str, Option<Solution>, SolveOutcome)> = Vec::new();
    let mut single_outcomes = Vec::new();
    let single = TetherSystem { middle: None, ..system };
    for (level, label) in LEVELS {
        let scale = loaded.level(level)?.scale;
        let profile = envelope.profile(scale);
        let outcome = solve(&system, &profile, &f)?;
        single_outcomes.push(solve(&single, &profile, &f)?);
        level_solutions.push((label, outcome.solution().cloned(), outcome));
    }
    let held: Vec<(usize, &str, &Solution)> = level_solutions
        .iter()
        .enumerate()
        .filter_map(|(k, (label, s, _))| s.as_ref().map(|s| (k, *label, s)))
        .collect();
    let profile_series: Vec<Series> = held
        .iter()
        .map(|(k, label, s)| {
            Series::new(*label, km(s.nodes.iter().map(|n| (n.position_enu_m.x, n.position_enu_m.z))), *k)
        })
        .collect();
    let plan_series: Vec<Series> = held
        .iter()
        .map(|(k, label, s)| {
            Series::new(*label, km(s.nodes.iter().map(|n| (n.position_enu_m.x, n.position_enu_m.y))), *k)
        })
        .collect();
    let mut envelope_section = Section {
        heading: "Tether under the envelope winds (Figs. 9–12)".into(),
        paragraphs: vec![format!(
            "The system held at {} m in the envelope's 70, 80, 90 and 100 % wind curves with the mean direction. East is the main displacement direction (the paper's figures call it Y).",
            num(f.mission.target_altitude_m, 0)
        )],
        ..Section::default()
    };
    envelope_section.figures.push(figure(
        "fig-profiles",
        "Tether profiles in the main displacement plane: altitude against distance east of the winch.",
        line_chart(
            "Tether profile, main displacement plane",
            "east of the winch (km)",
            "altitude (km)",
            &profile_series,
            false,
        ),
    )?);
    envelope_section.figures.push(figure(
        "fig-plan",
        "Plan view of the tether: north against east of the winch, equal scales.",
        line_chart(
            "Tether profile, plan view",
            "east of the winch (km)",
            "north of the winch (km)",
            &plan_series,
            true,
        ),
    )?);
    if let Some(max) = level_solutions[3].1.as_ref() {
        let component = |label: &str, k: usize, pick: fn(&nalgebra::Vector3<f64>) -> f64| {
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
        envelope_section.figures.push(figure(
            "fig-tension",
            "Tension and its components along the tether at the maximum wind (the jump is the middle balloon).",
            line_chart("Tether tension at the maximum wind", "tension (kgf)", "altitude (km)", &series, false),
        )?);
    }
    progress.inc(1);

    // 2. The replay (Figs. 29–30).
    let mut keep = Keep(Vec::new());
    {
        let settings =
            ReplaySettings { density: f.scenario.density, solver: f.scenario.solver, ..ReplaySettings::default() };
        let mut observers: Vec<&mut dyn ReplayObserver> = vec![&mut keep];
        replay(&f.mission, &f.series, &settings, &mut observers, &AtomicBool::new(false))?;
    }
    let records = keep.0;
    let start = f.series.start();
    let day = |r: &InstantRecord| (r.time - start).num_seconds() as f64 / 86_400.0;
    let month_figure = |id: &str, title: &str, unit: &str, k: usize, pick: &dyn Fn(&Solution) -> Option<f64>| {
        let points: Vec<(f64, f64)> = records.iter().filter_map(|r| Some((day(r), pick(r.solution()?)?))).collect();
        figure(
            id,
            &format!("{title} at each profile of the series."),
            line_chart(
                title,
                &format!("days since {}", utc_text(start)),
                unit,
                &[Series::new(title, points, k)],
                false,
            ),
        )
    };
    let mut month = Section {
        heading: "The month in flight (Figs. 29–30)".into(),
        paragraphs: vec![format!(
            "{} profiles from {} replayed with the winch holding the top balloon at {} m and the helium leaking; {} could not be held.",
            records.len(),
            f.wind_path.display(),
            num(f.mission.target_altitude_m, 0),
            records.iter().filter(|r| r.solution().is_none()).count()
        )],
        ..Section::default()
    };
    month.figures.push(month_figure("fig-month-tension", "Maximum tension", "tension (kgf)", 3, &|s| {
        Some(s.max_tension_n / G)
    })?);
    month.figures.push(month_figure("fig-month-ksf", "Safety factor K_SF", "K_SF", 0, &|s| Some(s.safety_factor()))?);
    month.figures.push(month_figure("fig-month-theta", "Ground angle θ(h_gnd)", "θ(h_gnd) (°)", 2, &|s| {
        Some(s.ground_angle_deg())
    })?);
    month
        .figures
        .push(month_figure("fig-month-length", "Tether length", "tether length (m)", 1, &|s| Some(s.tether_length_m))?);
    month.figures.push(month_figure("fig-month-middle", "Middle balloon altitude", "altitude (m)", 4, &|s| {
        s.middle.map(|m| m.altitude_m)
    })?);
    for (id, axis, caption, pick) in [
        (
            "fig-displacement-east",
            "east of the winch (km)",
            "east",
            (|p: &nalgebra::Vector3<f64>| p.x) as fn(&nalgebra::Vector3<f64>) -> f64,
        ),
        ("fig-displacement-north", "north of the winch (km)", "north", |p: &nalgebra::Vector3<f64>| p.y),
    ] {
        let mut series: Vec<Series> = records
            .iter()
            .filter_map(|r| r.solution())
            .map(|s| Series::background(km(s.nodes.iter().map(|n| (pick(&n.position_enu_m), n.position_enu_m.z)))))
            .collect();
        if let Some(max) = level_solutions[3].1.as_ref() {
            series.push(Series::new(
                "envelope maximum",
                km(max.nodes.iter().map(|n| (pick(&n.position_enu_m), n.position_enu_m.z))),
                5,
            ));
        }
        month.figures.push(figure(
            id,
            &format!("Tether displacement {caption} of the winch at every profile (grey), and at the envelope's maximum wind (black)."),
            line_chart(&format!("Displacement envelope, {caption}"), axis, "altitude (km)", &series, false),
        )?);
    }
    let range = |pick: &dyn Fn(&Solution) -> Option<f64>| {
        let values: Vec<f64> = records.iter().filter_map(|r| pick(r.solution()?)).collect();
        values.iter().copied().fold(None, |acc: Option<Range>, v| {
            Some(acc.map_or(Range { min: v, max: v }, |r| Range { min: r.min.min(v), max: r.max.max(v) }))
        })
    };
    let mut replay_table = Table {
        id: "table-replay".into(),
        caption: "The month in numbers".into(),
        header: vec!["quantity".into(), "min".into(), "max".into()],
        rows: vec![],
    };
    for (key, name, decimals, pick) in [
        (
            "max_tension_kgf",
            "max tension (kgf)",
            1,
            (|s: &Solution| Some(s.max_tension_n / G)) as fn(&Solution) -> Option<f64>,
        ),
        ("ksf", "K_SF", 3, |s: &Solution| Some(s.safety_factor())),
        ("theta_ground_deg", "θ(h_gnd) (°)", 2, |s: &Solution| Some(s.ground_angle_deg())),
        ("tether_length_m", "tether length (m)", 0, |s: &Solution| Some(s.tether_length_m)),
        ("middle_altitude_m", "middle balloon altitude (m)", 0, |s: &Solution| s.middle.map(|m| m.altitude_m)),
    ] {
        let r = range(&pick);
        let cell = |v: Option<f64>, end: &str| match v {
            Some(v) => Cell::number(v, num(v, decimals)).with_id(format!("replay-{key}-{end}")),
            None => Cell::text("—"),
        };
        replay_table.rows.push(vec![Cell::text(name), cell(r.map(|r| r.min), "min"), cell(r.map(|r| r.max), "max")]);
    }
    month.tables.push(replay_table);
    progress.inc(1);

    // 3. Launch (Figs. 33–34).
    let design_ksf = f.design_safety_factor.ok_or_else(|| {
        anyhow!("{}: the launch screen needs `mission.design_safety_factor`", args.scenario.display())
    })?;
    let allowable_n = system.tether.breaking_force_n / design_ksf;
    let thresholds = Thresholds { allowable_tension_n: allowable_n, safe_factor: 1.0, marginal_factor: 1.2 };
    // The scenario's [solver] section, as every other stage of the report.
    let liftoff = LiftoffSettings { solver: f.scenario.solver, ..LiftoffSettings::default() };
    let launches = screen_launches(&f.mission, &f.series, f.scenario.density, &liftoff, &thresholds, &|| {})?;
    let bars: Vec<Bar> = launches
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
            num(liftoff.step_m, 0),
            num(allowable_n / G, 1)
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
            &[("allowable".into(), allowable_n / G, 5), ("1.2 × allowable".into(), 1.2 * allowable_n / G, 3)],
        ),
    )?);
    let chosen = match &args.ascent {
        Some(t) => {
            let t = parse_utc(t).context("--ascent")?;
            launches
                .iter()
                .find(|l| l.time == t)
                .ok_or_else(|| anyhow!("--ascent {t}: no profile at that valid time"))?
        }
        None => launches
            .iter()
            .min_by(|a, b| {
                let peak = |l: &&stratotether::launch::screen::ScreenedLaunch| {
                    l.ascent.peak().map_or(f64::INFINITY, |p| p.max_tension_n)
                };
                peak(a).total_cmp(&peak(b))
            })
            .ok_or_else(|| anyhow!("no launch screened"))?,
    };
    let chosen_index = f.series.instants().iter().position(|i| i.time == chosen.time).unwrap_or(0);
    let environment = Environment::new(&f.series.instants()[chosen_index].profile, f.scenario.density)?;
    let ascent = lift_off(&f.mission, &environment, &liftoff)?;
    let tension: Vec<(f64, f64)> =
        ascent.steps.iter().map(|s| (s.top_altitude_m / 1000.0, s.max_tension_n / G)).collect();
    let span = tension.first().map_or(0.0, |p| p.0)..=tension.last().map_or(30.0, |p| p.0);
    launch.figures.push(figure(
        "fig-ascent",
        &format!(
            "Maximum tension during the lift-off through the profile of {} ({}).",
            utc_text(chosen.time),
            chosen.class.name()
        ),
        line_chart(
            "Tension during one lift-off",
            "top balloon altitude (km)",
            "maximum tension (kgf)",
            &[
                Series::new("max tension", tension, 0),
                Series::new("allowable", vec![(*span.start(), allowable_n / G), (*span.end(), allowable_n / G)], 3),
            ],
            false,
        ),
    )?);
    let count = |c: LaunchClass| launches.iter().filter(|l| l.class == c).count();
    let windows = launch_windows(&launches);
    let mut launch_table = Table {
        id: "table-launch".into(),
        caption: "Launch screen".into(),
        header: vec!["class".into(), "profiles".into()],
        rows: vec![],
    };
    for (class, name) in
        [(LaunchClass::Safe, "safe"), (LaunchClass::Marginal, "marginal"), (LaunchClass::Dangerous, "dangerous")]
    {
        let n = count(class);
        launch_table
            .rows
            .push(vec![Cell::text(name), Cell::number(n as f64, n.to_string()).with_id(format!("launch-{name}"))]);
    }
    if let Some(w) = windows.first() {
        launch_table.rows.push(vec![
            Cell::text("longest window"),
            Cell::text(format!("{} → {} ({} profiles)", utc_text(w.start), utc_text(w.end), w.instants))
                .with_id("launch-window"),
        ]);
    }
    launch.tables.push(launch_table);
    progress.inc(1);

    // 4. Tables 2 and 3.
    let mut tables = Section { heading: "Design and comparison (Tables 2–3)".into(), ..Section::default() };
    let design = match &f.scenario.design {
        Some(spec) => match design_system(
            spec,
            &Environment::new(envelope.max_profile(), f.scenario.density)?,
            &f.scenario.solver,
        )? {
            DesignOutcome::Feasible(d) => Some(d),
            DesignOutcome::Infeasible(why) => {
                tables.paragraphs.push(format!("The [design] section has no feasible design: {why}."));
                None
            }
        },
        None => None,
    };
    let mut header = vec!["quantity".to_string(), "the flight system".to_string()];
    if design.is_some() {
        header.push(format!("designed at K_SF {}", f.scenario.design.map_or(0.0, |d| d.safety_factor)));
    }
    let mut table2 =
        Table { id: "table-design".into(), caption: "The system (Table 2 style)".into(), header, rows: vec![] };
    let systems: Vec<(&str, TetherSystem)> =
        std::iter::once(("system", system)).chain(design.as_ref().map(|d| ("design", d.system))).collect();
    let rows: [DesignRow; 9] = [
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
    for (key, name, decimals, pick) in rows {
        let mut row = vec![Cell::text(name)];
        for (which, s) in &systems {
            row.push(
                pick(s)
                    .map_or(Cell::text("—"), |v| Cell::number(v, num(v, decimals)).with_id(format!("{which}-{key}"))),
            );
        }
        table2.rows.push(row);
    }
    let mut extra = vec![
        Cell::text("tether breaking force (kgf)"),
        Cell::number(system.tether.breaking_force_n / G, num(system.tether.breaking_force_n / G, 0)),
    ];
    if let Some(d) = &design {
        extra.push(Cell::number(d.system.tether.breaking_force_n / G, num(d.system.tether.breaking_force_n / G, 0)));
    }
    table2.rows.push(extra);
    if let Some(d) = &design {
        let theta = d.solution.ground_angle_deg();
        let length = d.solution.tether_length_m;
        table2.rows.push(vec![
            Cell::text("θ(h_gnd) at the maximum wind (°)"),
            theta_cell(&level_solutions[3].2, "system-theta_max".into()),
            Cell::number(theta, format!("{theta:.1}")).with_id("design-theta_ground_deg"),
        ]);
        table2.rows.push(vec![
            Cell::text("tether length at the maximum wind (m)"),
            level_solutions[3]
                .1
                .as_ref()
                .map_or(Cell::text("—"), |s| Cell::number(s.tether_length_m, num(s.tether_length_m, 0))),
            Cell::number(length, num(length, 0)).with_id("design-tether_length_m"),
        ]);
    }
    tables.tables.push(table2);
    let mut table3 = Table {
        id: "table-comparison".into(),
        caption: "Tandem against single balloon (Table 3 style): θ(h_gnd) in degrees".into(),
        header: vec!["wind".into(), "this system".into(), "without the middle balloon".into()],
        rows: vec![],
    };
    for (k, (level, label)) in LEVELS.iter().enumerate() {
        table3.rows.push(vec![
            Cell::text(*label),
            theta_cell(&level_solutions[k].2, format!("theta-{level}")),
            theta_cell(&single_outcomes[k], format!("theta-single-{level}")),
        ]);
    }
    let max_tension = |o: &SolveOutcome, id: &str| {
        o.solution().map_or(Cell::text("cannot hold"), |s| {
            Cell::number(s.max_tension_n / G, num(s.max_tension_n / G, 1)).with_id(id)
        })
    };
    table3.rows.push(vec![
        Cell::text("max tension at the maximum wind (kgf)"),
        max_tension(&level_solutions[3].2, "max-tension"),
        max_tension(&single_outcomes[3], "max-tension-single"),
    ]);
    tables.tables.push(table3);
    progress.inc(1);
    progress.finish_and_clear();

    let report = Report {
        title: format!("{} — stratotether report", f.scenario.name),
        notices,
        sections: vec![envelope_section, month, launch, tables],
        provenance: vec![
            ("program".into(), format!("stratotether {}", env!("CARGO_PKG_VERSION"))),
            (
                "scenario".into(),
                format!("{} ({})", f.scenario.path.display(), f.scenario.description.clone().unwrap_or_default()),
            ),
            ("wind series".into(), f.wind_path.display().to_string()),
            ("wind series SHA-256".into(), f.wind_sha256.clone()),
            ("wind envelope".into(), loaded.envelope_path.display().to_string()),
            (
                "profiles".into(),
                format!(
                    "{} … {} ({})",
                    utc_text(f.series.start()),
                    utc_text(f.series.end()),
                    num(f.series.len() as f64, 0)
                ),
            ),
        ],
    };
    let html = report.render();
    write_atomically(&args.output, |w| Ok(w.write_all(html.as_bytes())?))?;
    if let Some(dir) = &args.svg_dir {
        std::fs::create_dir_all(dir).with_context(|| format!("{}: cannot create", dir.display()))?;
        for figure in report.sections.iter().flat_map(|s| &s.figures) {
            let path = dir.join(format!("{}.svg", figure.id));
            plan.check_inside("--svg-dir", &path)?;
            write_atomically(&path, |w| Ok(w.write_all(figure.svg.as_bytes())?))?;
        }
    }
    if let Some(dir) = &args.png_dir {
        std::fs::create_dir_all(dir).with_context(|| format!("{}: cannot create", dir.display()))?;
        let renderer = PngRenderer::new();
        if !renderer.has_fonts() {
            eprintln!("warning: no system fonts found: the PNG figures will have no text (install fonts-dejavu-core)");
        }
        for figure in report.sections.iter().flat_map(|s| &s.figures) {
            let png = renderer.png(&figure.id, &figure.svg)?;
            let path = dir.join(format!("{}.png", figure.id));
            plan.check_inside("--png-dir", &path)?;
            write_atomically(&path, |w| Ok(w.write_all(&png)?))?;
        }
    }
    if global.format == Format::Json {
        print_json(&report_json(&report, args))?;
    } else if !global.quiet {
        eprintln!(
            "wrote {} ({} figures)",
            args.output.display(),
            report.sections.iter().map(|s| s.figures.len()).sum::<usize>()
        );
    }
    Ok(Outcome::Done)
}

/// `report --format json`: every number of the report's tables (each cell's text, value and id),
/// the figures' captions and the files written.
fn report_json(report: &Report, args: &ReportArgs) -> serde_json::Value {
    use serde_json::json;
    let sections: Vec<_> = report
        .sections
        .iter()
        .map(|section| {
            json!({
                "heading": section.heading,
                "paragraphs": section.paragraphs,
                "figures": section.figures.iter().map(|f| json!({ "id": f.id, "caption": f.caption })).collect::<Vec<_>>(),
                "tables": section.tables.iter().map(|t| json!({
                    "id": t.id,
                    "caption": t.caption,
                    "header": t.header,
                    "rows": t.rows.iter().map(|row| row.iter().map(|c| json!({
                        "text": c.text, "value": c.value, "id": c.id,
                    })).collect::<Vec<_>>()).collect::<Vec<_>>(),
                })).collect::<Vec<_>>(),
            })
        })
        .collect();
    json!({
        "title": report.title,
        "output": args.output,
        "svg_dir": args.svg_dir,
        "png_dir": args.png_dir,
        "notices": report.notices,
        "sections": sections,
        "provenance": report.provenance.iter().map(|(k, v)| (k.clone(), json!(v))).collect::<serde_json::Map<_, _>>(),
    })
}
