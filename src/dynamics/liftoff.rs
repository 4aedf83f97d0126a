//! One lift-off in time: the dynamic counterpart of the quasi-static ascent of
//! [`crate::launch::liftoff`] (§5.3, Figs. 33–34; docs/model.md "Dynamic lift-off").
//!
//! Start: the top balloon on [`DynamicLiftoffSettings::start_height_m`] of tether above the winch,
//! at rest on its elastic static solution (the middle balloon still at the winch), the winch at
//! rest. The winch then pays out toward an unbounded length under its rate and acceleration limits
//! (the scenario's `[launch]` payout keys) and the top balloon climbs as the cable lets it. The
//! middle balloon leaves the winch when its attachment point, L₁₂ below the top, is one segment
//! above it: from then on its body rides on the node at L₁₂ with the cable's velocity there. When
//! the top balloon reaches the target altitude the winch brakes to a stop (at its acceleration
//! limit) and the run goes on for [`DynamicLiftoffSettings::settle_s`]. The peak is the largest
//! segment tension over the whole run.
//!
//! The mesh follows the paid-out cable: segments are at most
//! [`DynamicLiftoffSettings::max_segment_length_m`] long (N ≈ L/l_max to 2·L/l_max at the end). The
//! payout stretches the segments below the middle balloon in their material coordinate
//! ([`crate::dynamics::model`]); when they grow beyond l_max each is split at its midpoint, which
//! keeps every strain, tension and velocity exactly (the segments are straight). The time step
//! follows the shortest segment at the Courant number of [`crate::dynamics::integrator`],
//! re-chosen every second of simulated time. Memory is O(N), no history is kept.
//!
//! Assumptions: a zero-pressure balloon above its fill altitude loses the lift of the helium it
//! cannot hold (the balloon's load) but does not vent for good (the ascent is monotone, so this
//! differs from the quasi-static ascent's venting only if the top balloon overshoots and sinks
//! back). A node other than the winch's below the ground means the cable lies on the ground: the
//! launch fails there, like a quasi-static step that cannot be held.

use super::bodies::BalloonBody;
use super::field::SteadyWind;
use super::integrator::{IntegrationSettings, Simulation};
use super::line::LineProperties;
use super::model::{check, DynamicState, DynamicSystem, DynamicsError, MiddleBody, TopEnd};
use super::winch::Winch;
use crate::physics::environment::Environment;
use crate::physics::equilibrium::{solve_equilibrium, Failure, SolveError, SolveOutcome, SolverSettings, TetherSystem};
use nalgebra::Vector3;
use thiserror::Error;

/// Settings of one dynamic lift-off.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DynamicLiftoffSettings {
    /// The winch's payout limits (`[launch] payout_rate_m_s`, `payout_acceleration_m_s2`).
    pub winch: Winch,
    /// Longest tether segment, m (default 1,000 m: 33 to 66 segments on T1 at the target).
    pub max_segment_length_m: f64,
    /// Tether paid out at the start, as the top balloon's height above the winch, m (default 200).
    pub start_height_m: f64,
    /// Courant number of the axial wave for the time step (default 0.5).
    pub courant_number: f64,
    /// Simulated time after the winch has stopped at the target, s (default 120).
    pub settle_s: f64,
    /// Solver settings of the starting static solution.
    pub solver: SolverSettings,
}

impl Default for DynamicLiftoffSettings {
    fn default() -> Self {
        Self {
            winch: Winch {
                max_rate_m_s: DEFAULT_PAYOUT_RATE_M_S,
                max_acceleration_m_s2: DEFAULT_PAYOUT_ACCELERATION_M_S2,
            },
            max_segment_length_m: 1000.0,
            start_height_m: 200.0,
            courant_number: 0.5,
            settle_s: 120.0,
            solver: SolverSettings::default(),
        }
    }
}

/// Default payout rate, m/s: the ascent rate of a free zero-pressure scientific balloon (about
/// 5 m/s, 300 m/min), so the top balloon climbs about as fast as it would untethered.
pub const DEFAULT_PAYOUT_RATE_M_S: f64 = 5.0;
/// Default payout acceleration limit, m/s² (the dynamic model's winch default: 50 s to 5 m/s).
pub const DEFAULT_PAYOUT_ACCELERATION_M_S2: f64 = 0.1;

/// The largest tension of a dynamic lift-off.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DynamicPeak {
    /// |T|, N.
    pub tension_n: f64,
    /// When, s after the start.
    pub time_s: f64,
    /// Top balloon altitude then, m.
    pub top_altitude_m: f64,
    /// Unstretched arc length below the top of the segment, m.
    pub arc_length_m: f64,
    /// Tether paid out then, m.
    pub tether_length_m: f64,
}

/// Why a dynamic lift-off did not reach the target.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum DynamicFailure {
    /// The starting static solution cannot be held.
    Start(Failure),
    /// The cable came down to the ground (a node other than the winch's below it).
    TetherOnGround {
        /// When, s.
        time_s: f64,
        /// Top balloon altitude then, m.
        top_altitude_m: f64,
    },
    /// The winch paid out the solver's longest tether without the top balloon reaching the target.
    TargetNotReached {
        /// Highest top altitude, m.
        top_altitude_m: f64,
    },
}

impl DynamicFailure {
    /// A short machine-readable code.
    pub fn code(&self) -> &'static str {
        match self {
            Self::Start(f) => f.reason.code(),
            Self::TetherOnGround { .. } => "tether_on_ground",
            Self::TargetNotReached { .. } => "target_not_reached",
        }
    }

    /// Top altitude at which the lift-off stopped, m (`None` at the start).
    pub fn top_altitude_m(&self) -> Option<f64> {
        match self {
            Self::Start(_) => None,
            Self::TetherOnGround { top_altitude_m, .. } | Self::TargetNotReached { top_altitude_m } => {
                Some(*top_altitude_m)
            }
        }
    }
}

/// The result of one dynamic lift-off.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DynamicAscent {
    /// The largest tension (`None` if the start could not be held).
    pub peak: Option<DynamicPeak>,
    /// The largest tension once the middle balloon is on the tether (`None` before it joins, and
    /// for a single balloon).
    pub peak_with_middle: Option<DynamicPeak>,
    /// Why it stopped short, if it did.
    pub failure: Option<DynamicFailure>,
    /// Top altitude at which the middle balloon left the winch, m.
    pub middle_join_top_altitude_m: Option<f64>,
    /// Highest top altitude, m.
    pub highest_top_altitude_m: f64,
    /// Simulated time, s.
    pub duration_s: f64,
    /// Time steps taken.
    pub steps: u64,
    /// Segments at the end.
    pub segments: usize,
}

/// Why a dynamic lift-off could not run.
#[derive(Debug, Error)]
pub enum DynamicLiftoffError {
    /// A setting is NaN, negative or out of range, or the motion diverged.
    #[error(transparent)]
    Dynamics(#[from] DynamicsError),
    /// The system or its altitudes are invalid.
    #[error(transparent)]
    Solve(#[from] SolveError),
}

impl DynamicLiftoffSettings {
    /// Checks every setting, naming the bad one.
    pub fn validate(&self) -> Result<(), DynamicsError> {
        let w = &self.winch;
        check("payout_rate_m_s", w.max_rate_m_s, "> 0", w.max_rate_m_s > 0.0)?;
        check("payout_acceleration_m_s2", w.max_acceleration_m_s2, "> 0", w.max_acceleration_m_s2 > 0.0)?;
        let l = self.max_segment_length_m;
        check("max_segment_length_m", l, "in [10, 10000]", (10.0..=10_000.0).contains(&l))?;
        let h = self.start_height_m;
        check("start_height_m", h, "in [10, 5000]", (10.0..=5_000.0).contains(&h))?;
        let c = self.courant_number;
        check("courant_number", c, "in (0, 1]", c > 0.0 && c <= 1.0)?;
        check("settle_s", self.settle_s, ">= 0", self.settle_s >= 0.0)
    }
}

/// The middle balloon leaves the winch once this much cable is paid out below it, m (within the
/// next second of payout). Short, so that it joins within a few metres of L₁₂ as the quasi-static
/// ascent has it; the time step shrinks with the short segment below it for a few seconds.
const JOIN_LENGTH_M: f64 = 2.0;

/// Simulated time between checks of the ground, the target, the mesh and the time step, s.
const CHUNK_S: f64 = 1.0;

/// The lift-off of `system` (fresh balloons) from a winch at `ground_m` to a top altitude
/// `target_m` through the steady wind of `environment`.
pub fn dynamic_lift_off(
    system: &TetherSystem,
    ground_m: f64,
    target_m: f64,
    environment: &Environment<'_>,
    settings: &DynamicLiftoffSettings,
) -> Result<DynamicAscent, DynamicLiftoffError> {
    settings.validate()?;
    check("target_altitude_m", target_m, "above the start", target_m > ground_m + settings.start_height_m)?;
    let system = *system;
    let alone = TetherSystem { middle: None, ..system };
    let start_m = ground_m + settings.start_height_m;
    let max_step_m = settings.start_height_m / 20.0;
    let solver = SolverSettings { elastic_tether: true, record_profile: true, max_step_m, ..settings.solver };
    let start = match solve_equilibrium(&alone, environment, start_m, ground_m, &solver)? {
        SolveOutcome::Held(s) => s,
        SolveOutcome::CannotHold(f) => {
            return Ok(DynamicAscent {
                peak: None,
                peak_with_middle: None,
                failure: Some(DynamicFailure::Start(f)),
                middle_join_top_altitude_m: None,
                highest_top_altitude_m: ground_m,
                duration_s: 0.0,
                steps: 0,
                segments: 0,
            })
        }
    };
    let mut segments = 2;
    while start.tether_length_m / segments as f64 > settings.max_segment_length_m {
        segments *= 2;
    }
    let model = DynamicSystem {
        line: LineProperties::new(system.tether),
        top: TopEnd::Balloon(BalloonBody::new(system.top)),
        middle: None,
        winch: settings.winch,
        segments,
    };
    let mut state = model.state_from_static(&start)?;
    state.winch.target_length_m = settings.solver.max_tether_length_m;
    let wind = SteadyWind { environment };
    Run { system: &system, target_m, settings, wind: &wind, ground_m }.go(model, state)
}

struct Run<'a, 'e> {
    system: &'a TetherSystem,
    target_m: f64,
    settings: &'a DynamicLiftoffSettings,
    wind: &'a SteadyWind<'e>,
    ground_m: f64,
}

impl<'a, 'e> Run<'a, 'e> {
    fn simulation(
        &self,
        system: DynamicSystem,
        state: DynamicState,
    ) -> Result<Simulation<'a, SteadyWind<'e>>, DynamicsError> {
        let length = state.winch.length_m;
        let shortest = (0..system.segments).map(|j| system.segment_length_m(j, length)).fold(f64::INFINITY, f64::min);
        let dt = self.settings.courant_number * shortest / system.line.axial_wave_speed_m_s();
        Simulation::new(system, state, self.wind, &IntegrationSettings { time_step_s: Some(dt), ..Default::default() })
    }

    fn go(&self, mut system: DynamicSystem, state: DynamicState) -> Result<DynamicAscent, DynamicLiftoffError> {
        let s = self.settings;
        let target_m = self.target_m;
        let longest_m = s.solver.max_tether_length_m;
        let mut sim = self.simulation(system, state)?;
        let mut peak: Option<DynamicPeak> = None;
        let mut peak_with_middle: Option<DynamicPeak> = None;
        let mut steps = 0;
        let mut highest_m = self.ground_m;
        let mut join_m = None;
        let mut stop_at_s: Option<f64> = None;
        let mut failure = None;
        record(&sim, &mut peak);
        loop {
            let chunk_end_s = sim.state().time_s + CHUNK_S;
            while sim.state().time_s < chunk_end_s {
                let before = sim.peak().tension_n;
                sim.step()?;
                if sim.peak().tension_n > before {
                    record(&sim, &mut peak);
                    if system.middle.is_some() {
                        record(&sim, &mut peak_with_middle);
                    }
                }
            }
            let st = sim.state();
            let (time_s, top_m, length_m) = (st.time_s, st.positions_m[0].z, st.winch.length_m);
            highest_m = highest_m.max(top_m);
            if st.positions_m[..system.segments].iter().any(|r| r.z < self.ground_m) {
                failure = Some(DynamicFailure::TetherOnGround { time_s, top_altitude_m: top_m });
                break;
            }
            match stop_at_s {
                None if top_m >= target_m => {
                    let rate = st.winch.rate_m_s;
                    let braking_m = rate * rate / (2.0 * s.winch.max_acceleration_m_s2);
                    sim.set_winch_target_m(length_m + braking_m);
                    stop_at_s = Some(time_s + rate / s.winch.max_acceleration_m_s2);
                }
                None if length_m >= longest_m => {
                    failure = Some(DynamicFailure::TargetNotReached { top_altitude_m: highest_m });
                    break;
                }
                Some(stop) if time_s >= stop + s.settle_s => break,
                _ => {}
            }
            // Remesh (split the growing segments, or put the middle balloon on), and re-time.
            let (next, joined) = self.remeshed(&system, length_m);
            let length_now = |sys: &DynamicSystem| {
                (0..sys.segments).map(|j| sys.segment_length_m(j, length_m)).fold(f64::INFINITY, f64::min)
            };
            let wanted_dt = s.courant_number * length_now(&next) / next.line.axial_wave_speed_m_s();
            if next != system || wanted_dt > 1.02 * sim.time_step_s() {
                if joined {
                    join_m = Some(top_m);
                }
                steps += sim.steps();
                let mut state = remesh_state(&system, sim.state(), &next);
                if joined {
                    to_material_velocities(&next, &mut state);
                    hand_over_to_the_cable(&next, &mut state, self.wind);
                }
                system = next;
                sim = self.simulation(system, state)?;
            }
        }
        let st = sim.state();
        Ok(DynamicAscent {
            peak,
            peak_with_middle,
            failure,
            middle_join_top_altitude_m: join_m,
            highest_top_altitude_m: highest_m,
            duration_s: st.time_s,
            steps: steps + sim.steps(),
            segments: system.segments,
        })
    }

    /// The mesh for `length_m` paid out: the segments below the middle balloon (all, before it
    /// joins) doubled while longer than the limit, and the middle balloon on once its point is a
    /// segment above the winch. Also whether the middle balloon joins now.
    fn remeshed(&self, system: &DynamicSystem, length_m: f64) -> (DynamicSystem, bool) {
        let limit = self.settings.max_segment_length_m;
        let mut next = *system;
        match (&system.middle, &self.system.middle) {
            (None, Some(m)) if length_m - m.tether_length_below_top_m >= JOIN_LENGTH_M => {
                let node = next.segments;
                next.middle = Some(MiddleBody {
                    body: BalloonBody::new(m.balloon),
                    node,
                    arc_length_m: m.tether_length_below_top_m,
                });
                next.segments += 1;
                (next, true)
            }
            (None, _) => {
                while length_m / next.segments as f64 > limit {
                    next.segments *= 2;
                }
                (next, false)
            }
            (Some(m), _) => {
                let mut below = next.segments - m.node;
                while (length_m - m.arc_length_m) / below as f64 > limit {
                    below *= 2;
                }
                next.segments = m.node + below;
                (next, false)
            }
        }
    }
}

/// Before the join every node is a point at a fixed fraction of the paid-out length, spreading
/// as the winch pays out (the material-coordinate stretch of [`crate::dynamics::model`]); after
/// it the nodes above the middle balloon are material points of the cable. A point at arc length
/// s below the top of the spreading mesh moves at v − (∂r/∂s)·L̇·s/L relative to the material
/// there, so the material moves at v + t·(1 + ε)·L̇·s/L (t the unit tangent upward): the cable
/// above the winch streams out at the payout speed, as it does off a drum. Nodes 1…n get that
/// velocity; the top (s = 0) keeps its own.
fn to_material_velocities(system: &DynamicSystem, state: &mut DynamicState) {
    let Some(m) = system.middle else { return };
    let length = state.winch.length_m;
    let rate = state.winch.rate_m_s;
    for i in 1..=m.node {
        let up = state.positions_m[i - 1] - state.positions_m[i];
        let l = system.segment_length_m(i - 1, length);
        let s = system.node_arc_length_m(i, length);
        // t·(1 + ε) is the stretched-over-unstretched chord of the segment above.
        state.velocities_m_s[i] += up * (rate * s / (length * l));
    }
}

/// The middle balloon's lift handed to the cable below it without a shock: the balloon on node n
/// held by the short segment to the winch, that segment stretched to carry the pull of the
/// segment above plus the balloon's force (so node n starts in equilibrium), and the tether
/// above moved with node n (its strains unchanged). The balloon starts with the cable's velocity.
fn hand_over_to_the_cable(system: &DynamicSystem, state: &mut DynamicState, wind: &SteadyWind<'_>) {
    use super::field::WindField;
    let Some(m) = system.middle else { return };
    let n = m.node;
    let (r, v) = (&state.positions_m, &state.velocities_m_s);
    let length = state.winch.length_m;
    let l_above = system.segment_length_m(n - 1, length);
    let above = super::line::segment_state(&system.line, l_above, 0.0, &r[n - 1], &r[n], &v[n - 1], &v[n]);
    let z = r[n].z;
    let balloon = m.body.force_n(&wind.air(z), &wind.wind_m_s(z, 0.0), &Vector3::zeros(), &v[n]);
    let pull = above.tension_vector_n() + balloon;
    let winch = r[system.segments];
    if pull.norm() == 0.0 || pull.z <= 0.0 {
        return;
    }
    let l_below = system.segment_length_m(n, length);
    let stretch = 1.0 + pull.norm() / system.line.tether.axial_stiffness_n;
    let shift = winch + pull.normalize() * (l_below * stretch) - r[n];
    for p in &mut state.positions_m[..=n] {
        *p += shift;
    }
}

/// Keeps the simulation's peak in `peak` if it is a new largest, with the state at that instant.
fn record(sim: &Simulation<'_, SteadyWind<'_>>, peak: &mut Option<DynamicPeak>) {
    let p = sim.peak();
    if peak.is_none_or(|q| p.tension_n > q.tension_n) {
        let st = sim.state();
        *peak = Some(DynamicPeak {
            tension_n: p.tension_n,
            time_s: st.time_s,
            top_altitude_m: st.positions_m[0].z,
            arc_length_m: p.arc_length_m,
            tether_length_m: st.winch.length_m,
        });
    }
}

/// The state of `old` moved onto the mesh of `new` (same paid-out length): every new node where
/// the old polyline is at its unstretched arc length, with the velocity interpolated alike.
pub fn remesh_state(old: &DynamicSystem, state: &DynamicState, new: &DynamicSystem) -> DynamicState {
    let length = state.winch.length_m;
    let arcs: Vec<f64> = (0..=old.segments).map(|i| old.node_arc_length_m(i, length)).collect();
    let mut k = 0;
    let mut positions_m = Vec::with_capacity(new.segments + 1);
    let mut velocities_m_s = Vec::with_capacity(new.segments + 1);
    for i in 0..=new.segments {
        let s = if i == new.segments { length } else { new.node_arc_length_m(i, length).min(length) };
        while k + 2 < arcs.len() && arcs[k + 1] < s {
            k += 1;
        }
        let span = arcs[k + 1] - arcs[k];
        let f = if span > 0.0 { ((s - arcs[k]) / span).clamp(0.0, 1.0) } else { 1.0 };
        let lerp = |v: &[Vector3<f64>]| v[k] + (v[k + 1] - v[k]) * f;
        positions_m.push(lerp(&state.positions_m));
        velocities_m_s.push(lerp(&state.velocities_m_s));
    }
    DynamicState { time_s: state.time_s, positions_m, velocities_m_s, winch: state.winch }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bad_settings_name_the_key() {
        let bad = DynamicLiftoffSettings {
            winch: Winch { max_rate_m_s: -1.0, max_acceleration_m_s2: 0.1 },
            ..Default::default()
        };
        let e = bad.validate().unwrap_err().to_string();
        assert!(e.contains("payout_rate_m_s") && e.contains("-1"), "{e}");
        let nan = DynamicLiftoffSettings {
            winch: Winch { max_rate_m_s: 5.0, max_acceleration_m_s2: f64::NAN },
            ..Default::default()
        };
        assert!(nan.validate().unwrap_err().to_string().contains("payout_acceleration_m_s2"));
        assert!(DynamicLiftoffSettings::default().validate().is_ok());
    }

    #[test]
    fn splitting_at_midpoints_keeps_positions_on_the_line() {
        let line = LineProperties::new(crate::physics::tether::Tether::from_catalogue(12.0, 1.17).unwrap());
        let old = DynamicSystem { line, top: TopEnd::Fixed, middle: None, winch: Winch::default(), segments: 2 };
        let positions = vec![Vector3::new(0.0, 0.0, 200.0), Vector3::new(30.0, 0.0, 100.0), Vector3::zeros()];
        let mut state = DynamicState::at_rest(positions, 220.0);
        state.velocities_m_s[1] = Vector3::new(2.0, 0.0, 0.0);
        let new = DynamicSystem { segments: 4, ..old };
        let moved = remesh_state(&old, &state, &new);
        assert_eq!(moved.positions_m.len(), 5);
        assert_eq!(moved.positions_m[2], state.positions_m[1]);
        assert_eq!(moved.positions_m[1], Vector3::new(15.0, 0.0, 150.0));
        assert_eq!(moved.velocities_m_s[3], Vector3::new(1.0, 0.0, 0.0));
        assert_eq!(moved.positions_m[4], Vector3::zeros());
    }
}
