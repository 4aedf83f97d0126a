//! `stratotether simulate`: the tether dynamics of a scenario's system in time, released at rest
//! from its elastic static solution, under a wind that changes or a 1-cosine gust.

use super::args::{Format, GlobalArgs, SimulateArgs};
use super::common::Loaded;
use super::output::{key_values, num, print_json};
use super::progress::bar;
use super::solve::flight_system;
use super::Outcome;
use anyhow::{bail, Context, Result};
use serde::Serialize;
use std::io::Write;
use stratotether::dynamics::field::{ProfileChange, SteadyWind, WindField};
use stratotether::dynamics::gust::{Gust, Gusty};
use stratotether::dynamics::integrator::{IntegrationSettings, Simulation, Snapshot};
use stratotether::dynamics::model::DynamicSystem;
use stratotether::dynamics::winch::Winch;
use stratotether::physics::atmosphere::STANDARD_GRAVITY_M_S2 as G;
use stratotether::physics::environment::Environment;
use stratotether::physics::equilibrium::{solve_equilibrium, Solution, SolveOutcome, SolverSettings, TetherSystem};
use stratotether::physics::wind::{wind_direction_deg, WindProfile};

/// A node speed below which the system counts as settled, m/s.
const SETTLED_SPEED_M_S: f64 = 0.05;

#[derive(Serialize)]
struct StateJson {
    time_s: f64,
    max_tension_kgf: f64,
    theta_ground_deg: f64,
    top_altitude_m: f64,
    top_offset_m: [f64; 2],
    middle_altitude_m: Option<f64>,
    tether_length_m: f64,
    stretched_tether_length_m: f64,
    max_node_speed_m_s: f64,
    settled: bool,
}

#[derive(Serialize)]
struct PeaksJson {
    max_tension_kgf: f64,
    max_tension_time_s: f64,
    max_tension_arc_length_m: f64,
    min_theta_ground_deg: f64,
    top_altitude_range_m: [f64; 2],
    max_top_offset_m: f64,
    max_winch_rate_m_s: f64,
}

#[derive(Serialize)]
struct QuasiStaticJson {
    wind: String,
    max_tension_kgf: f64,
    theta_ground_deg: f64,
    tether_length_m: f64,
}

#[derive(Serialize)]
struct SimulateJson {
    scenario: String,
    envelope_level: String,
    to_envelope_level: Option<String>,
    gust: Option<String>,
    duration_s: f64,
    segments: usize,
    time_step_s: f64,
    steps: u64,
    end: StateJson,
    peaks: PeaksJson,
    quasi_static: Vec<QuasiStaticJson>,
    dynamic_over_quasi_static: f64,
}

fn parse_gust(spec: &str, base: &dyn WindField) -> Result<Gust> {
    let parts: Vec<f64> = spec
        .split(',')
        .map(|p| p.trim().parse::<f64>().with_context(|| format!("--gust: `{p}` is not a number")))
        .collect::<Result<_>>()?;
    if !(4..=6).contains(&parts.len()) {
        bail!("--gust wants AMPLITUDE_M_S,DURATION_S,BOTTOM_M,TOP_M[,START_S[,FROM_DEG]], got `{spec}`");
    }
    let (amplitude, duration, bottom, top) = (parts[0], parts[1], parts[2], parts[3]);
    let valid = amplitude.is_finite() && duration.is_finite() && duration > 0.0 && bottom < top && top.is_finite();
    if !valid {
        bail!("--gust `{spec}`: the amplitude must be finite, the duration > 0 and the band's bottom below its top");
    }
    let start_s = parts.get(4).copied().unwrap_or(10.0);
    let direction_deg = match parts.get(5) {
        Some(&d) => d,
        None => {
            let w = base.wind_m_s(0.5 * (bottom + top), 0.0);
            wind_direction_deg(w.x, w.y)
        }
    };
    if !start_s.is_finite() || !direction_deg.is_finite() {
        bail!("--gust `{spec}`: start and direction must be finite");
    }
    Ok(Gust {
        amplitude_m_s: amplitude,
        direction_deg,
        start_s,
        duration_s: duration,
        bottom_m: bottom,
        top_m: top,
        edge_m: 500.0,
    })
}

/// The wind of `field` at `time_s` as a profile (every 100 m and at `profile`'s samples).
fn frozen_profile(field: &dyn WindField, profile: &WindProfile, time_s: f64) -> Result<WindProfile> {
    let mut altitudes: Vec<f64> = profile.altitudes_m().to_vec();
    let (lo, hi) = (profile.bottom_altitude_m(), profile.top_altitude_m());
    let mut z = lo;
    while z < hi {
        altitudes.push(z);
        z += 100.0;
    }
    altitudes.sort_by(f64::total_cmp);
    altitudes.dedup_by(|a, b| (*a - *b).abs() < 1e-6);
    let winds: Vec<_> = altitudes.iter().map(|&z| field.wind_m_s(z, time_s)).collect();
    Ok(WindProfile::new(altitudes, winds.iter().map(|w| w.x).collect(), winds.iter().map(|w| w.y).collect())?)
}

fn static_solution(system: &TetherSystem, profile: &WindProfile, loaded: &Loaded, top_m: f64) -> Result<SolveOutcome> {
    let scenario = &loaded.scenario;
    let environment = Environment::new(profile, scenario.density)?;
    let settings = SolverSettings { elastic_tether: true, max_step_m: 25.0, ..scenario.solver };
    Ok(solve_equilibrium(system, &environment, top_m, scenario.site.ground_altitude_m, &settings)?)
}

fn state_json(s: &Snapshot) -> StateJson {
    StateJson {
        time_s: s.time_s,
        max_tension_kgf: s.max_tension_n / G,
        theta_ground_deg: s.ground_angle_deg(),
        top_altitude_m: s.top_position_m.z,
        top_offset_m: [s.top_position_m.x, s.top_position_m.y],
        middle_altitude_m: s.middle_position_m.map(|m| m.z),
        tether_length_m: s.tether_length_m,
        stretched_tether_length_m: s.stretched_length_m,
        max_node_speed_m_s: s.max_node_speed_m_s,
        settled: s.max_node_speed_m_s < SETTLED_SPEED_M_S,
    }
}

fn check_positive(name: &str, value: f64) -> Result<()> {
    if !(value.is_finite() && value > 0.0) {
        bail!("{name} = {value} must be a finite number > 0");
    }
    Ok(())
}

pub fn run(args: &SimulateArgs, global: &GlobalArgs) -> Result<Outcome> {
    check_positive("--duration-s", args.duration_s)?;
    check_positive("--every-s", args.every_s)?;
    check_positive("--winch-rate-m-s", args.winch_rate_m_s)?;
    check_positive("--winch-acceleration-m-s2", args.winch_acceleration_m_s2)?;
    check_positive("--change-at-s", args.change_at_s + 1.0)?;
    let valid = args.change_over_s.is_finite() && args.change_over_s >= 0.0 && args.payout_m.is_finite();
    if !valid {
        bail!("--change-over-s must be >= 0 and --payout-m finite");
    }
    let loaded = Loaded::from_args(&args.scenario)?;
    let scenario = &loaded.scenario;
    let (system, top_m) = flight_system(&loaded)?;
    let start_wind = loaded.level(&args.envelope)?;
    let end_wind = args.to_envelope.as_deref().map(|l| loaded.level(l)).transpose()?;

    let start = match static_solution(&system, &start_wind.profile, &loaded, top_m)? {
        SolveOutcome::Held(s) => s,
        SolveOutcome::CannotHold(f) => {
            println!("{}: the system cannot hold at the start wind ({}): {f}", scenario.name, start_wind.level);
            return Ok(Outcome::NoGo);
        }
    };
    let winch = Winch { max_rate_m_s: args.winch_rate_m_s, max_acceleration_m_s2: args.winch_acceleration_m_s2 };
    let model = DynamicSystem::from_tether_system(&system, args.segments, start.tether_length_m, winch)?;
    let state = model.state_from_static(&start)?;

    let start_env = Environment::new(&start_wind.profile, scenario.density)?;
    let end_env = end_wind.as_ref().map(|w| Environment::new(&w.profile, scenario.density)).transpose()?;
    let steady = SteadyWind { environment: &start_env };
    let change = end_env.as_ref().map(|after| ProfileChange {
        before: &start_env,
        after,
        start_s: args.change_at_s,
        ramp_s: args.change_over_s,
    });
    let base: &dyn WindField = match &change {
        Some(c) => c,
        None => &steady,
    };
    let gust = args.gust.as_deref().map(|spec| parse_gust(spec, base)).transpose()?;
    let gusty = gust.map(|gust| Gusty { base, gust });
    let wind: &dyn WindField = match &gusty {
        Some(g) => g,
        None => base,
    };

    // Quasi-static references: the elastic static solutions (top at the target) in the start wind,
    // the end wind and the wind at the gust's peak.
    let mut references: Vec<(String, Solution)> = vec![(format!("envelope {}", start_wind.level), start.clone())];
    if let Some(w) = &end_wind {
        if let SolveOutcome::Held(s) = static_solution(&system, &w.profile, &loaded, top_m)? {
            references.push((format!("envelope {}", w.level), s));
        }
    }
    if let Some(g) = &gust {
        let peak_profile = frozen_profile(wind, &start_wind.profile, g.start_s + 0.5 * g.duration_s)?;
        if let SolveOutcome::Held(s) = static_solution(&system, &peak_profile, &loaded, top_m)? {
            references.push(("gust peak, frozen".into(), s));
        }
    }

    let settings = IntegrationSettings { time_step_s: args.time_step_s, ..IntegrationSettings::default() };
    let mut sim = Simulation::new(model, state, wind, &settings)?;
    sim.set_winch_target_m(start.tether_length_m + args.payout_m);
    let mut csv = match &args.csv {
        Some(path) => {
            let file = std::fs::File::create(path).with_context(|| format!("{}: cannot create", path.display()))?;
            let mut w = std::io::BufWriter::new(file);
            writeln!(w, "time_s,max_tension_kgf,theta_ground_deg,top_x_m,top_y_m,top_z_m,middle_z_m,tether_length_m,stretched_length_m,winch_rate_m_s,max_node_speed_m_s")?;
            Some(w)
        }
        None => None,
    };
    let progress = bar(args.duration_s.ceil() as u64, "simulating (s)", global.quiet);
    let mut min_theta = f64::INFINITY;
    let mut top_range = [f64::INFINITY, f64::NEG_INFINITY];
    let mut max_offset: f64 = 0.0;
    let mut max_rate: f64 = 0.0;
    let mut write_error = None;
    let every = args.every_s.min(args.duration_s);
    sim.run_until(args.duration_s, every, |s| {
        min_theta = min_theta.min(s.ground_angle_deg());
        top_range = [top_range[0].min(s.top_position_m.z), top_range[1].max(s.top_position_m.z)];
        max_offset = max_offset.max(s.top_position_m.x.hypot(s.top_position_m.y));
        max_rate = max_rate.max(s.winch_rate_m_s.abs());
        progress.set_position(s.time_s as u64);
        if let Some(w) = csv.as_mut() {
            let middle = s.middle_position_m.map_or(String::new(), |m| format!("{:.3}", m.z));
            if let Err(e) = writeln!(
                w,
                "{:.3},{:.3},{:.4},{:.3},{:.3},{:.3},{middle},{:.3},{:.3},{:.4},{:.4}",
                s.time_s,
                s.max_tension_n / G,
                s.ground_angle_deg(),
                s.top_position_m.x,
                s.top_position_m.y,
                s.top_position_m.z,
                s.tether_length_m,
                s.stretched_length_m,
                s.winch_rate_m_s,
                s.max_node_speed_m_s
            ) {
                write_error.get_or_insert(e);
            }
        }
    })?;
    progress.finish_and_clear();
    if let Some(e) = write_error {
        return Err(e).context("--csv: cannot write");
    }
    if let Some(mut w) = csv {
        w.flush().context("--csv: cannot write")?;
    }
    let end = sim.snapshot();
    let peak = sim.peak();
    let quasi_static: Vec<QuasiStaticJson> = references
        .iter()
        .map(|(wind, s)| QuasiStaticJson {
            wind: wind.clone(),
            max_tension_kgf: s.max_tension_n / G,
            theta_ground_deg: s.ground_angle_deg(),
            tether_length_m: s.tether_length_m,
        })
        .collect();
    let quasi_peak = quasi_static.iter().map(|q| q.max_tension_kgf).fold(0.0, f64::max);
    let report = SimulateJson {
        scenario: scenario.name.clone(),
        envelope_level: start_wind.level.to_string(),
        to_envelope_level: end_wind.as_ref().map(|w| w.level.to_string()),
        gust: args.gust.clone(),
        duration_s: args.duration_s,
        segments: args.segments,
        time_step_s: sim.time_step_s(),
        steps: sim.steps(),
        end: state_json(&end),
        peaks: PeaksJson {
            max_tension_kgf: peak.tension_n / G,
            max_tension_time_s: peak.time_s,
            max_tension_arc_length_m: peak.arc_length_m,
            min_theta_ground_deg: min_theta.min(end.ground_angle_deg()),
            top_altitude_range_m: top_range,
            max_top_offset_m: max_offset,
            max_winch_rate_m_s: max_rate,
        },
        dynamic_over_quasi_static: peak.tension_n / G / quasi_peak,
        quasi_static,
    };
    match global.format {
        Format::Json => print_json(&report)?,
        Format::Table => print_table(&report),
    }
    Ok(Outcome::Done)
}

fn print_table(r: &SimulateJson) {
    let mut wind = format!("envelope {}", r.envelope_level);
    if let Some(to) = &r.to_envelope_level {
        wind.push_str(&format!(" → {to}"));
    }
    if let Some(g) = &r.gust {
        wind.push_str(&format!(", gust {g}"));
    }
    println!(
        "{} — dynamics over {} s ({}), {} segments, Δt {:.4} s, {} steps",
        r.scenario,
        num(r.duration_s, 0),
        wind,
        r.segments,
        r.time_step_s,
        num(r.steps as f64, 0)
    );
    println!();
    let e = &r.end;
    println!("at the end ({}):", if e.settled { "settled" } else { "still moving" });
    let mut pairs = vec![
        ("max tension", format!("{} kgf", num(e.max_tension_kgf, 1))),
        ("θ(h_gnd)", format!("{:.2}°", e.theta_ground_deg)),
        (
            "top balloon",
            format!(
                "{} m, offset E, N {}, {} m",
                num(e.top_altitude_m, 1),
                num(e.top_offset_m[0], 0),
                num(e.top_offset_m[1], 0)
            ),
        ),
        (
            "tether length",
            format!("{} m unstretched, {} m stretched", num(e.tether_length_m, 1), num(e.stretched_tether_length_m, 1)),
        ),
        ("fastest node", format!("{:.3} m/s", e.max_node_speed_m_s)),
    ];
    if let Some(m) = e.middle_altitude_m {
        pairs.insert(3, ("middle balloon altitude", format!("{} m", num(m, 1))));
    }
    println!("{}", key_values(&pairs));
    println!();
    let p = &r.peaks;
    println!("peaks over the run:");
    println!(
        "{}",
        key_values(&[
            (
                "max tension",
                format!(
                    "{} kgf at t = {:.1} s, {} m below the top",
                    num(p.max_tension_kgf, 1),
                    p.max_tension_time_s,
                    num(p.max_tension_arc_length_m, 0)
                )
            ),
            ("min θ(h_gnd)", format!("{:.2}°", p.min_theta_ground_deg)),
            (
                "top altitude",
                format!("{} … {} m", num(p.top_altitude_range_m[0], 1), num(p.top_altitude_range_m[1], 1))
            ),
            ("largest top offset", format!("{} m", num(p.max_top_offset_m, 0))),
            ("fastest winch", format!("{:.2} m/s", p.max_winch_rate_m_s)),
        ])
    );
    println!();
    println!("quasi-static (elastic, top at the target):");
    for q in &r.quasi_static {
        println!(
            "  {}: max tension {} kgf, θ(h_gnd) {:.2}°, tether {} m",
            q.wind,
            num(q.max_tension_kgf, 1),
            q.theta_ground_deg,
            num(q.tether_length_m, 0)
        );
    }
    println!("dynamic peak / quasi-static peak: {:.4}", r.dynamic_over_quasi_static);
}
