//! One run of the dynamic model as `simulate` makes it: the system released at rest on its
//! elastic static solution, stepped to a duration with the winch moving toward a target, observed
//! at a fixed interval, with the run's extremes tracked (docs/model.md, "Elastic tether and tether
//! dynamics").
//!
//! The observer sees a [`Frame`]: the [`Snapshot`] plus every node position and segment tension, so
//! that a CSV row, an MCAP message of the whole tether or a plot can be made from it without the
//! caller stepping the integrator itself. The quasi-static references a run is compared with are
//! elastic static solutions ([`elastic_static`], top at the target altitude, a 25 m integration
//! step so that the nodes can be interpolated onto the lumped masses) in the start wind, the end
//! wind and the wind [`frozen_profile`] at a gust's peak. No I/O here.

use super::field::WindField;
use super::integrator::{IntegrationSettings, Scheme, Simulation, Snapshot, TensionPeak, TetherBreak};
use super::line::SegmentState;
use super::model::{
    check, check_strain, check_work, DynamicState, DynamicSystem, DynamicsError, MAX_DURATION_S, MAX_SEGMENTS,
};
use super::winch::Winch;
use crate::physics::environment::Environment;
use crate::physics::equilibrium::{solve_equilibrium, SolveError, SolveOutcome, SolverSettings, TetherSystem};
use crate::physics::wind::{WindProfile, WindProfileError};
use thiserror::Error;

/// Integration step of the static solutions a run starts from and is compared with, m.
pub const STATIC_STEP_M: f64 = 25.0;

/// A node speed below which the system counts as settled, m/s.
pub const SETTLED_SPEED_M_S: f64 = 0.05;

/// How a run is made. Every bound is checked before any step ([`RunSettings::validate`], and the
/// work estimate of [`run_from_static`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunSettings {
    /// Tether segments N, 2 (4 with a middle balloon) to [`MAX_SEGMENTS`] (the CLI's default 100).
    pub segments: usize,
    /// The scheme, its time step and Courant numbers (default implicit).
    pub integration: IntegrationSettings,
    /// The winch's limits.
    pub winch: Winch,
    /// Tether paid out (positive) or hauled in (negative) from the start length, m (finite).
    pub payout_m: f64,
    /// Simulated time, s, in (0, [`MAX_DURATION_S`]]; the run takes at most
    /// [`super::model::MAX_STEPS`] steps and [`super::model::MAX_SEGMENT_STEPS`] segment-steps.
    pub duration_s: f64,
    /// Interval between observations, s (> 0); also the longest time step (every frame is a
    /// state of the run).
    pub every_s: f64,
}

impl RunSettings {
    /// Checks every setting but the work (which needs the system), naming the bad one and its bound.
    pub fn validate(&self) -> Result<(), DynamicsError> {
        let d = self.duration_s;
        check("duration_s", d, "in (0, 1e6] s", d > 0.0 && d <= MAX_DURATION_S)?;
        check("every_s", self.every_s, "> 0 s", self.every_s > 0.0)?;
        check("payout_m", self.payout_m, "finite", true)?;
        let w = &self.winch;
        check("winch max_rate_m_s", w.max_rate_m_s, "> 0 m/s", w.max_rate_m_s > 0.0)?;
        check("winch max_acceleration_m_s2", w.max_acceleration_m_s2, "> 0 m/s²", w.max_acceleration_m_s2 > 0.0)?;
        if self.segments > MAX_SEGMENTS {
            return Err(DynamicsError::TooManySegments { segments: self.segments, maximum: MAX_SEGMENTS });
        }
        self.integration.validate()?;
        if let Some(dt) = self.integration.time_step_s {
            if dt > d {
                return Err(DynamicsError::TimeStepBeyondDuration { time_step_s: dt, duration_s: d });
            }
        }
        Ok(())
    }
}

/// What an observer sees at one instant.
#[derive(Debug, Clone, Copy)]
pub struct Frame<'a> {
    /// The summary of the instant.
    pub snapshot: Snapshot,
    /// Node positions and velocities, top first.
    pub state: &'a DynamicState,
    /// Segment tensions and tangents, top first.
    pub segments: &'a [SegmentState],
    /// The system (node arc lengths, the middle balloon's node).
    pub system: &'a DynamicSystem,
}

/// The extremes of a run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunExtremes {
    /// The largest segment tension, when and where.
    pub tension: TensionPeak,
    /// Smallest θ(h_gnd), degrees.
    pub min_theta_ground_deg: f64,
    /// Lowest and highest top-balloon altitude, m.
    pub top_altitude_range_m: [f64; 2],
    /// Largest horizontal distance of the top balloon from the winch, m.
    pub max_top_offset_m: f64,
    /// Fastest payout or haul-in, m/s.
    pub max_winch_rate_m_s: f64,
}

impl RunExtremes {
    fn starting_at(s: &Snapshot) -> Self {
        Self {
            tension: TensionPeak { tension_n: 0.0, time_s: 0.0, arc_length_m: 0.0, altitude_m: 0.0 },
            min_theta_ground_deg: s.ground_angle_deg(),
            top_altitude_range_m: [s.top_position_m.z; 2],
            max_top_offset_m: s.top_position_m.x.hypot(s.top_position_m.y),
            max_winch_rate_m_s: s.winch_rate_m_s.abs(),
        }
    }

    /// Includes the current state of `sim` (O(1): the top node, the bottom segment, the winch).
    fn include<W: WindField + ?Sized>(&mut self, sim: &Simulation<'_, W>) {
        let state = sim.state();
        let top = state.positions_m[0];
        if let Some(t) = sim.segment_states().last().map(SegmentState::lower_end_tension_n) {
            self.min_theta_ground_deg = self.min_theta_ground_deg.min(t.z.atan2(t.x.hypot(t.y)).to_degrees());
        }
        let [lo, hi] = self.top_altitude_range_m;
        self.top_altitude_range_m = [lo.min(top.z), hi.max(top.z)];
        self.max_top_offset_m = self.max_top_offset_m.max(top.x.hypot(top.y));
        self.max_winch_rate_m_s = self.max_winch_rate_m_s.max(state.winch.rate_m_s.abs());
    }
}

/// What a run gives.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunResult {
    /// The state at the end.
    pub end: Snapshot,
    /// The extremes over the run, every step.
    pub extremes: RunExtremes,
    /// The time step used, s.
    pub time_step_s: f64,
    /// Steps taken.
    pub steps: u64,
    /// The scheme used.
    pub scheme: Scheme,
    /// The first time the tension passed the cable's breaking force: the run stops there (the
    /// tether has parted; `end` is the state then).
    pub tether_break: Option<TetherBreak>,
}

impl RunResult {
    /// Whether every node is slower than [`SETTLED_SPEED_M_S`] at the end.
    pub fn settled(&self) -> bool {
        self.end.max_node_speed_m_s < SETTLED_SPEED_M_S
    }
}

/// A run that cannot be made.
#[derive(Debug, Error)]
pub enum RunError {
    /// The dynamic model's error.
    #[error(transparent)]
    Dynamics(#[from] DynamicsError),
    /// The static solve's error.
    #[error(transparent)]
    Solve(#[from] SolveError),
    /// A wind profile that cannot be built.
    #[error(transparent)]
    Profile(#[from] WindProfileError),
}

/// The elastic static solution of `system` with the top at `top_m` (the scenario's solver
/// settings, elastic, a [`STATIC_STEP_M`] step).
pub fn elastic_static(
    system: &TetherSystem,
    environment: &Environment<'_>,
    top_m: f64,
    ground_m: f64,
    solver: &SolverSettings,
) -> Result<SolveOutcome, SolveError> {
    let settings = SolverSettings { elastic_tether: true, max_step_m: STATIC_STEP_M, ..*solver };
    solve_equilibrium(system, environment, top_m, ground_m, &settings)
}

/// The wind of `field` at `time_s` as a profile: at `profile`'s samples and every 100 m between
/// its bottom and top.
pub fn frozen_profile(field: &dyn WindField, profile: &WindProfile, time_s: f64) -> Result<WindProfile, RunError> {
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

/// The frame of `sim`'s current state.
pub(crate) fn frame<'s, W: WindField + ?Sized>(sim: &'s Simulation<'_, W>) -> Frame<'s> {
    Frame { snapshot: sim.snapshot(), state: sim.state(), segments: sim.segment_states(), system: sim.system() }
}

/// Runs `system` released at rest on the static solution `start` in `wind`, calling `observe`
/// every `settings.every_s` (and at the end). Refused before any step: a bad setting, a static
/// strain above [`super::model::MAX_STRAIN`], a step longer than the run, or more work than the
/// limits. The run stops at the tether's first break.
pub fn run_from_static<W: WindField + ?Sized>(
    system: &TetherSystem,
    start: &crate::physics::equilibrium::Solution,
    wind: &W,
    settings: &RunSettings,
    mut observe: impl FnMut(&Frame<'_>),
) -> Result<RunResult, DynamicsError> {
    settings.validate()?;
    let d = settings.duration_s;
    let model = DynamicSystem::from_tether_system(system, settings.segments, start.tether_length_m, settings.winch)?;
    check_strain(start.max_tension_n, system.tether.axial_stiffness_n)?;
    let integration = &settings.integration;
    let winch = super::winch::WinchState::holding(start.tether_length_m);
    // The step is at most the observation interval, so that every frame is a state of the run.
    let dt = integration.time_step_for(&model, &winch, start.max_tension_n).min(settings.every_s);
    if dt > d {
        return Err(DynamicsError::TimeStepBeyondDuration { time_step_s: dt, duration_s: d });
    }
    let (setting, value) = match (integration.time_step_s, integration.scheme) {
        (Some(dt), _) => ("time_step_s", dt),
        (None, Scheme::Explicit) => ("axial_stiffness_n", system.tether.axial_stiffness_n),
        (None, Scheme::Implicit) => ("duration_s", d),
    };
    check_work(setting, value, (d / dt).ceil(), dt, settings.segments)?;
    let state = model.state_from_static(start)?;
    let integration = IntegrationSettings { time_step_s: Some(dt), ..*integration };
    let mut sim = Simulation::new(model, state, wind, &integration)?;
    sim.set_winch_target_m(start.tether_length_m + settings.payout_m);
    let mut extremes = RunExtremes::starting_at(&sim.snapshot());
    observe(&frame(&sim));
    let every = settings.every_s.min(d);
    let half_step = 0.5 * sim.time_step_s();
    let mut next = every;
    while sim.state().time_s < d - half_step {
        sim.step()?;
        extremes.include(&sim);
        let t = sim.state().time_s;
        let broken = sim.tether_break().is_some();
        if t >= next - half_step || t >= d - half_step || broken {
            observe(&frame(&sim));
            next = ((t + half_step) / every).floor() * every + every;
        }
        if broken {
            break;
        }
    }
    let end = sim.snapshot();
    extremes.tension = sim.peak();
    Ok(RunResult {
        end,
        extremes,
        time_step_s: sim.time_step_s(),
        steps: sim.steps(),
        scheme: sim.scheme(),
        tether_break: sim.tether_break(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dynamics::field::SteadyWind;

    #[test]
    fn observes_at_the_interval_and_tracks_the_extremes() {
        let profile = WindProfile::new(vec![0.0, 31_000.0], vec![5.0; 2], vec![0.0; 2]).unwrap();
        let environment = Environment::standard(&profile);
        let system = TetherSystem {
            top: crate::physics::balloon::tests::t1_top(),
            middle: None,
            tether: crate::physics::tether::Tether::from_catalogue(12.0, 1.17).unwrap(),
        };
        let start = match elastic_static(&system, &environment, 30_000.0, 1440.0, &SolverSettings::default()).unwrap() {
            SolveOutcome::Held(s) => s,
            SolveOutcome::CannotHold(f) => panic!("{f}"),
        };
        let settings = RunSettings {
            segments: 20,
            integration: IntegrationSettings::default(),
            winch: Winch::default(),
            payout_m: 10.0,
            duration_s: 20.0,
            every_s: 2.0,
        };
        let mut times = Vec::new();
        let wind = SteadyWind { environment: &environment };
        let result = run_from_static(&system, &start, &wind, &settings, |f| {
            assert_eq!(f.state.positions_m.len(), 21);
            assert_eq!(f.segments.len(), 20);
            times.push(f.snapshot.time_s);
        })
        .unwrap();
        // t = 0, 2, …, 20: eleven frames, the last at the end.
        assert_eq!(times.len(), 11, "{times:?}");
        assert!((times[10] - 20.0).abs() <= result.time_step_s);
        // The winch paid out: 10 m at 0.1 m/s² reaches at most 1 m/s in 20 s.
        assert!(result.extremes.max_winch_rate_m_s > 0.3 && result.extremes.max_winch_rate_m_s <= 2.0);
        assert!(result.end.tether_length_m > start.tether_length_m + 5.0);
        assert!(result.extremes.tension.tension_n >= result.end.max_tension_n);
        let [lo, hi] = result.extremes.top_altitude_range_m;
        assert!(lo <= result.end.top_position_m.z && result.end.top_position_m.z <= hi);
    }
}
