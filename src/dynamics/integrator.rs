//! The time integration: a linearly implicit step (the default) or semi-implicit Euler at the
//! axial Courant step, and the run with its peaks and the tether's first break.
//!
//! **Implicit** ([`Scheme::Implicit`], `super::implicit`): the two-stage Rosenbrock method ROS2
//! with the tension's stiffness and damping, the drag's and the balloons' velocity derivatives in
//! its block-tridiagonal Jacobian. Second order and L-stable, so the axial wave (c = √(EA/λ) =
//! 7,870 m/s on the 12 mm cable) no longer bounds the step: the default step is set by the
//! transverse wave, `transverse_courant_number`·l_max/√(T_max/λ) with l_max the longest segment
//! and T_max the largest segment tension at the start (1.4 s for a T1 lift-off at 1,000 m
//! segments at Courant number 1), at most [`MAX_IMPLICIT_STEP_S`]. Two force evaluations, one
//! factorisation and two block-tridiagonal solves a step.
//!
//! **Explicit** ([`Scheme::Explicit`]), kept for cross-checks: every force is evaluated at
//! (rₙ, vₙ, tₙ); then vₙ₊₁ = vₙ + Δt·aₙ and rₙ₊₁ = rₙ + Δt·vₙ₊₁ (symplectic Euler: first order,
//! but it keeps the energy of an undamped system bounded instead of drifting, and costs one force
//! evaluation a step). The stiffest mode is the axial one: a segment's spring EA/l against its
//! node mass λ·l has ω ≈ 2·c/l, and symplectic Euler is stable for ω·Δt < 2, i.e. the Courant
//! number c·Δt/l below 1. The default step is 0.5·l_min/c: 0.021 s for T1's 12 mm cable on 100
//! segments of 335 m.
//!
//! The largest tension is the largest *end* tension of any segment (see [`super::line`]), tracked
//! every step with where and when; the first time it passes the cable's breaking force F_break the
//! run records a [`TetherBreak`]. Memory is O(N): positions, velocities, forces, the segment states
//! and (implicit) the Jacobian's blocks, allocated once.

use super::bodies::BalloonBody;
use super::field::WindField;
use super::implicit::{stiffness_times, BlockTridiagonal, SegmentJacobian, GAMMA};
use super::line::{segment_drag_derivative_n_s_m, segment_load_n, segment_state, SegmentState};
use super::model::{check, DynamicState, DynamicSystem, DynamicsError, TopEnd};
use super::winch::WinchState;
use crate::physics::atmosphere::STANDARD_GRAVITY_M_S2;
use nalgebra::{Matrix3, Vector3};

/// The time scheme.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Scheme {
    /// Linearly implicit ROS2 on the block-tridiagonal Jacobian (default).
    #[default]
    Implicit,
    /// Symplectic Euler at the axial Courant step (for cross-checks).
    Explicit,
}

impl Scheme {
    /// Its name: `implicit` or `explicit`.
    pub fn name(self) -> &'static str {
        match self {
            Self::Implicit => "implicit",
            Self::Explicit => "explicit",
        }
    }
}

/// The longest default implicit step, s.
pub const MAX_IMPLICIT_STEP_S: f64 = 4.0;

/// Settings of the time integration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IntegrationSettings {
    /// The scheme (default implicit).
    pub scheme: Scheme,
    /// Time step, s (default: by the scheme, see the fields below).
    pub time_step_s: Option<f64>,
    /// Explicit scheme: Courant number of the axial wave for the default step,
    /// `courant_number`·l_min/√(EA/λ), dimensionless, in (0, 1] (default 0.5).
    pub courant_number: f64,
    /// Implicit scheme: Courant number of the transverse wave for the default step,
    /// `transverse_courant_number`·l_max/√(T_max/λ) (at most [`MAX_IMPLICIT_STEP_S`]),
    /// dimensionless, in (0, 10] (default 1).
    pub transverse_courant_number: f64,
    /// Either scheme: the largest fraction by which a segment's unstretched length may grow in
    /// one default step while the winch pays out, dimensionless, in (0, 1] (default 0.05): the
    /// short segment below the middle balloon just after it joins (2 m, growing at the payout
    /// rate) is otherwise stretched to slack within one implicit step.
    pub max_growth_per_step: f64,
}

impl Default for IntegrationSettings {
    fn default() -> Self {
        Self {
            scheme: Scheme::Implicit,
            time_step_s: None,
            courant_number: 0.5,
            transverse_courant_number: 1.0,
            max_growth_per_step: 0.05,
        }
    }
}

impl IntegrationSettings {
    /// The explicit scheme with its default Courant number.
    pub fn explicit() -> Self {
        Self { scheme: Scheme::Explicit, ..Self::default() }
    }

    /// Checks the Courant numbers and a given step, naming the bad one.
    pub fn validate(&self) -> Result<(), DynamicsError> {
        let c = self.courant_number;
        check("courant_number", c, "in (0, 1]", c > 0.0 && c <= 1.0)?;
        let t = self.transverse_courant_number;
        check("transverse_courant_number", t, "in (0, 10]", t > 0.0 && t <= 10.0)?;
        let g = self.max_growth_per_step;
        check("max_growth_per_step", g, "in (0, 1]", g > 0.0 && g <= 1.0)?;
        if let Some(dt) = self.time_step_s {
            check("time_step_s", dt, "> 0 s", dt > 0.0)?;
        }
        Ok(())
    }

    /// The step for `system` with `winch`'s length paid out at its rate and `max_tension_n` the
    /// largest segment tension, s: the given one, or the scheme's default, at most the step in
    /// which a segment grows by `max_growth_per_step` of its length.
    pub fn time_step_for(&self, system: &DynamicSystem, winch: &WinchState, max_tension_n: f64) -> f64 {
        if let Some(dt) = self.time_step_s {
            return dt;
        }
        let length = winch.length_m;
        let lengths = (0..system.segments).map(|j| system.segment_length_m(j, length));
        let dt = match self.scheme {
            Scheme::Explicit => {
                let shortest = lengths.clone().fold(f64::INFINITY, f64::min);
                self.courant_number * shortest / system.line.axial_wave_speed_m_s()
            }
            Scheme::Implicit => {
                let longest = lengths.clone().fold(0.0, f64::max);
                let wave_m_s = (max_tension_n / system.line.tether.linear_density_kg_m).sqrt();
                let dt = self.transverse_courant_number * longest / wave_m_s;
                if dt.is_finite() && dt > 0.0 {
                    dt.min(MAX_IMPLICIT_STEP_S)
                } else {
                    MAX_IMPLICIT_STEP_S
                }
            }
        };
        let growth = lengths
            .enumerate()
            .map(|(j, l)| (l, system.segment_length_rate_m_s(j, winch.rate_m_s).abs()))
            .filter(|&(_, rate)| rate > 0.0)
            .map(|(l, rate)| self.max_growth_per_step * l / rate)
            .fold(f64::INFINITY, f64::min);
        dt.min(growth)
    }
}

/// The largest value of the tension over a run and where it happened: the largest end tension
/// of any segment ([`SegmentState::max_end_tension_n`]), at a node.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TensionPeak {
    /// |T|, N.
    pub tension_n: f64,
    /// When, s.
    pub time_s: f64,
    /// Unstretched arc length of the node below the top, m.
    pub arc_length_m: f64,
    /// Altitude of the node, m.
    pub altitude_m: f64,
}

/// The first time the tether's tension passed its breaking force.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TetherBreak {
    /// When, s.
    pub time_s: f64,
    /// Unstretched arc length below the top of the node where it parts, m.
    pub arc_length_m: f64,
    /// Altitude of that node, m.
    pub altitude_m: f64,
    /// The tension there, N.
    pub tension_n: f64,
    /// The cable's breaking force F_break, N.
    pub breaking_force_n: f64,
}

impl std::fmt::Display for TetherBreak {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        use crate::numerics::text::grouped;
        write!(
            f,
            "the tether breaks at t = {} s, {} m below the top (altitude {} m): {} kgf above F_break {} kgf",
            grouped(self.time_s, 1),
            grouped(self.arc_length_m, 0),
            grouped(self.altitude_m, 0),
            grouped(self.tension_n / STANDARD_GRAVITY_M_S2, 0),
            grouped(self.breaking_force_n / STANDARD_GRAVITY_M_S2, 0)
        )
    }
}

/// What a run gives at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Snapshot {
    /// Time, s.
    pub time_s: f64,
    /// Top balloon position, m, ENU.
    pub top_position_m: Vector3<f64>,
    /// Top balloon velocity, m/s.
    pub top_velocity_m_s: Vector3<f64>,
    /// Middle balloon position, m, ENU.
    pub middle_position_m: Option<Vector3<f64>>,
    /// Middle balloon velocity, m/s, ENU.
    pub middle_velocity_m_s: Option<Vector3<f64>>,
    /// Largest tension, N: the largest end tension of any segment.
    pub max_tension_n: f64,
    /// Tension at the winch (the bottom segment's lower end), N, ENU.
    pub ground_tension_n: Vector3<f64>,
    /// Unstretched paid-out length, m.
    pub tether_length_m: f64,
    /// Stretched length Σℓ, m.
    pub stretched_length_m: f64,
    /// Payout speed, m/s.
    pub winch_rate_m_s: f64,
    /// Fastest node, m/s.
    pub max_node_speed_m_s: f64,
}

impl Snapshot {
    /// θ at the winch, degrees (Eq. 17 on the bottom segment's tension).
    pub fn ground_angle_deg(&self) -> f64 {
        let t = &self.ground_tension_n;
        t.z.atan2(t.x.hypot(t.y)).to_degrees()
    }
}

/// Forces, masses and segment states of one state.
#[derive(Debug, Clone, Default)]
struct Evaluation {
    forces_n: Vec<Vector3<f64>>,
    masses_kg: Vec<f64>,
    segments: Vec<SegmentState>,
}

impl Evaluation {
    fn new(nodes: usize) -> Self {
        Self {
            forces_n: vec![Vector3::zeros(); nodes],
            masses_kg: vec![0.0; nodes],
            segments: Vec::with_capacity(nodes.saturating_sub(1)),
        }
    }
}

/// The implicit step's storage.
#[derive(Debug, Clone, Default)]
struct ImplicitWork {
    jacobians: Vec<SegmentJacobian>,
    /// ∂F/∂v of the balloons, by node.
    balloons: Vec<(usize, Matrix3<f64>)>,
    matrix: BlockTridiagonal,
    stage: Evaluation,
    stage_positions_m: Vec<Vector3<f64>>,
    stage_velocities_m_s: Vec<Vector3<f64>>,
    k1: [Vec<Vector3<f64>>; 2],
    k2: [Vec<Vector3<f64>>; 2],
    product: Vec<Vector3<f64>>,
    /// ∂F/∂t at fixed positions and velocities, by node.
    force_rate_n_s: Vec<Vector3<f64>>,
    rhs: Vec<Vector3<f64>>,
}

/// A running simulation of `system` in the wind field `W`.
pub struct Simulation<'w, W: WindField + ?Sized> {
    system: DynamicSystem,
    state: DynamicState,
    wind: &'w W,
    scheme: Scheme,
    time_step_s: f64,
    now: Evaluation,
    implicit: Option<Box<ImplicitWork>>,
    peak: TensionPeak,
    tether_break: Option<TetherBreak>,
    steps: u64,
}

/// The first node the integration moves (the top is held when it is [`TopEnd::Fixed`]).
fn first_free(system: &DynamicSystem) -> usize {
    usize::from(matches!(system.top, TopEnd::Fixed))
}

/// The forces and masses of `system` at positions `r`, velocities `v`, time `t` and winch `winch`
/// into `out`; with `jacobians`, the segments' derivatives for the implicit step too.
#[allow(clippy::too_many_arguments)]
fn evaluate<W: WindField + ?Sized>(
    system: &DynamicSystem,
    wind: &W,
    r: &[Vector3<f64>],
    v: &[Vector3<f64>],
    t: f64,
    winch: &WinchState,
    out: &mut Evaluation,
    mut jacobians: Option<&mut ImplicitWork>,
) {
    let tether = &system.line.tether;
    let ea = tether.axial_stiffness_n;
    let n = system.segments;
    let (length, rate) = (winch.length_m, winch.rate_m_s);
    out.segments.clear();
    out.forces_n.iter_mut().for_each(|f| *f = Vector3::zeros());
    out.masses_kg.iter_mut().for_each(|m| *m = 0.0);
    for j in 0..n {
        let l = system.segment_length_m(j, length);
        let damping = system.line.internal_damping_n_s(l);
        let growth = system.segment_length_rate_m_s(j, rate);
        let mut seg = segment_state(&system.line, l, growth, damping, &r[j], &r[j + 1], &v[j], &v[j + 1]);
        let mid_z = 0.5 * (r[j].z + r[j + 1].z);
        let relative = wind.wind_m_s(mid_z, t) - (v[j] + v[j + 1]) * 0.5;
        let density = wind.air_density_at_kg_m3(mid_z, t);
        seg.load_n = segment_load_n(tether, l, &seg.tangent, &relative, density);
        let pull = seg.tension_vector_n();
        out.forces_n[j] += seg.load_n * 0.5 - pull;
        out.forces_n[j + 1] += seg.load_n * 0.5 + pull;
        let half_mass = 0.5 * tether.linear_density_kg_m * l;
        out.masses_kg[j] += half_mass;
        out.masses_kg[j + 1] += half_mass;
        if let Some(work) = jacobians.as_deref_mut() {
            let t_out = seg.tangent * seg.tangent.transpose();
            let strain = seg.stretched_length_m / l - 1.0;
            let mut stiffness = Matrix3::zeros();
            let mut axial_damping = Matrix3::zeros();
            // A segment within reach of taut keeps its axial part: one that snaps taut within
            // the step is then still treated implicitly.
            if strain > -1e-4 {
                stiffness += t_out * (ea / l);
                axial_damping = t_out * (damping / l);
            }
            let mut tension_rate_n_s = 0.0;
            if seg.tension_n > 0.0 {
                stiffness += (Matrix3::identity() - t_out) * (seg.tension_n / seg.stretched_length_m);
                tension_rate_n_s = -ea * seg.stretched_length_m * growth / (l * l);
            }
            work.jacobians[j] = SegmentJacobian {
                stiffness_n_m: stiffness,
                damping_n_s_m: axial_damping,
                drag_n_s_m: segment_drag_derivative_n_s_m(tether, l, &seg.tangent, &relative, density),
                tension_rate_n_s,
            };
        }
        out.segments.push(seg);
    }
    if let Some(work) = jacobians.as_deref_mut() {
        work.balloons.clear();
    }
    let mut add_body = |i: usize, body: &BalloonBody| {
        let air = wind.air_at(r[i].z, t);
        let w = wind.wind_m_s(r[i].z, t);
        let wind_acceleration = wind.wind_acceleration_m_s2(r[i].z, t);
        out.forces_n[i] += body.force_n(&air, &w, &wind_acceleration, &v[i]);
        out.masses_kg[i] += body.inertial_mass_kg(&air);
        if let Some(work) = jacobians.as_deref_mut() {
            work.balloons.push((i, body.velocity_derivative_n_s_m(&air, &w, &v[i])));
        }
    };
    if let TopEnd::Balloon(body) = &system.top {
        add_body(0, body);
    }
    if let Some(m) = &system.middle {
        add_body(m.node, &m.body);
    }
}

/// Whether every moved node is at a sane place: a runaway (a step too long for the axial mode)
/// grows without bound before it turns NaN.
fn sane(positions_m: &[Vector3<f64>]) -> bool {
    positions_m.iter().all(|r| r.x.abs() < 1e9 && r.y.abs() < 1e9 && r.z.abs() < 1e9)
}

impl<'w, W: WindField + ?Sized> Simulation<'w, W> {
    /// A simulation from `state` (its node count must be the system's N + 1).
    pub fn new(
        system: DynamicSystem,
        state: DynamicState,
        wind: &'w W,
        settings: &IntegrationSettings,
    ) -> Result<Self, DynamicsError> {
        let n = system.segments;
        if state.positions_m.len() != n + 1 || state.velocities_m_s.len() != n + 1 {
            let nodes = state.positions_m.len() as f64;
            return Err(DynamicsError::InvalidParameter {
                name: "node count",
                value: nodes,
                expected: "segments + 1 positions and velocities",
            });
        }
        settings.validate()?;
        check("damping_ratio", system.line.damping_ratio, ">= 0", system.line.damping_ratio >= 0.0)?;
        let length = state.winch.length_m;
        let shortest = (0..n).map(|j| system.segment_length_m(j, length)).fold(f64::INFINITY, f64::min);
        check("segment length m", shortest, "> 0", shortest > 0.0)?;
        let implicit = match settings.scheme {
            Scheme::Explicit => None,
            Scheme::Implicit => {
                let free = n + 1 - first_free(&system) - 1;
                Some(Box::new(ImplicitWork {
                    jacobians: vec![SegmentJacobian::default(); n],
                    balloons: Vec::with_capacity(2),
                    matrix: BlockTridiagonal::new(free),
                    stage: Evaluation::new(n + 1),
                    stage_positions_m: vec![Vector3::zeros(); n + 1],
                    stage_velocities_m_s: vec![Vector3::zeros(); n + 1],
                    k1: [vec![Vector3::zeros(); n + 1], vec![Vector3::zeros(); n + 1]],
                    k2: [vec![Vector3::zeros(); n + 1], vec![Vector3::zeros(); n + 1]],
                    product: vec![Vector3::zeros(); n + 1],
                    force_rate_n_s: vec![Vector3::zeros(); n + 1],
                    rhs: vec![Vector3::zeros(); free],
                }))
            }
        };
        let mut simulation = Self {
            system,
            state,
            wind,
            scheme: settings.scheme,
            time_step_s: 0.0,
            now: Evaluation::new(n + 1),
            implicit,
            peak: TensionPeak { tension_n: 0.0, time_s: 0.0, arc_length_m: 0.0, altitude_m: 0.0 },
            tether_break: None,
            steps: 0,
        };
        simulation.evaluate_now();
        let max_tension = simulation.now.segments.iter().map(|s| s.tension_n).fold(0.0, f64::max);
        simulation.time_step_s = settings.time_step_for(&simulation.system, &simulation.state.winch, max_tension);
        simulation.track_peak();
        Ok(simulation)
    }

    /// The time step, s.
    pub fn time_step_s(&self) -> f64 {
        self.time_step_s
    }

    /// Sets the time step, s (> 0; the caller keeps it within the scheme's limits).
    pub fn set_time_step_s(&mut self, time_step_s: f64) {
        if time_step_s.is_finite() && time_step_s > 0.0 {
            self.time_step_s = time_step_s;
        }
    }

    /// The step the settings choose for the current state, s ([`IntegrationSettings::time_step_for`]).
    pub fn wanted_time_step_s(&self, settings: &IntegrationSettings) -> f64 {
        let max_tension = self.now.segments.iter().map(|s| s.tension_n).fold(0.0, f64::max);
        settings.time_step_for(&self.system, &self.state.winch, max_tension)
    }

    /// The scheme.
    pub fn scheme(&self) -> Scheme {
        self.scheme
    }

    /// The current state.
    pub fn state(&self) -> &DynamicState {
        &self.state
    }

    /// The system.
    pub fn system(&self) -> &DynamicSystem {
        &self.system
    }

    /// The wind field.
    pub fn wind(&self) -> &'w W {
        self.wind
    }

    /// The segments' tension and geometry at the current state, top first.
    pub fn segment_states(&self) -> &[SegmentState] {
        &self.now.segments
    }

    /// The largest tension since the start.
    pub fn peak(&self) -> TensionPeak {
        self.peak
    }

    /// The first time the tension passed the cable's breaking force, if it has.
    pub fn tether_break(&self) -> Option<TetherBreak> {
        self.tether_break
    }

    /// Steps taken.
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// Sets the length the winch drives toward, m.
    pub fn set_winch_target_m(&mut self, target_length_m: f64) {
        self.state.winch.target_length_m = target_length_m;
    }

    /// Sets the winch's rate limit, m/s (a payout schedule's rate for the band reached).
    pub fn set_winch_rate_limit_m_s(&mut self, max_rate_m_s: f64) {
        self.system.winch.max_rate_m_s = max_rate_m_s;
    }

    /// Forces and masses at the current state (and the segment states, and the Jacobian when
    /// the scheme is implicit).
    fn evaluate_now(&mut self) {
        let s = &self.state;
        evaluate(
            &self.system,
            self.wind,
            &s.positions_m,
            &s.velocities_m_s,
            s.time_s,
            &s.winch,
            &mut self.now,
            self.implicit.as_deref_mut(),
        );
    }

    fn track_peak(&mut self) {
        let length = self.state.winch.length_m;
        let before = self.peak.tension_n;
        for (j, seg) in self.now.segments.iter().enumerate() {
            // A segment's end tension exceeds its own by at most half its load.
            if seg.tension_n + 0.5 * seg.load_n.norm() <= self.peak.tension_n {
                continue;
            }
            let (tension_n, upper) = seg.max_end_tension_n();
            if tension_n > self.peak.tension_n {
                let node = if upper { j } else { j + 1 };
                let arc_length_m = self.system.node_arc_length_m(node, length);
                let altitude_m = self.state.positions_m[node].z;
                self.peak = TensionPeak { tension_n, time_s: self.state.time_s, arc_length_m, altitude_m };
            }
        }
        let breaking_force_n = self.system.line.tether.breaking_force_n;
        if self.tether_break.is_none() && self.peak.tension_n > breaking_force_n && self.peak.tension_n > before {
            let p = &self.peak;
            self.tether_break = Some(TetherBreak {
                time_s: p.time_s,
                arc_length_m: p.arc_length_m,
                altitude_m: p.altitude_m,
                tension_n: p.tension_n,
                breaking_force_n,
            });
        }
    }

    /// One step of Δt.
    pub fn step(&mut self) -> Result<(), DynamicsError> {
        match self.scheme {
            Scheme::Explicit => self.step_explicit()?,
            Scheme::Implicit => self.step_implicit()?,
        }
        self.steps += 1;
        self.evaluate_now();
        self.track_peak();
        Ok(())
    }

    fn diverged(&self) -> DynamicsError {
        DynamicsError::Diverged { time_s: self.state.time_s, time_step_s: self.time_step_s }
    }

    fn step_explicit(&mut self) -> Result<(), DynamicsError> {
        let dt = self.time_step_s;
        let n = self.system.segments;
        for i in first_free(&self.system)..n {
            let a = self.now.forces_n[i] / self.now.masses_kg[i];
            self.state.velocities_m_s[i] += a * dt;
            let v = self.state.velocities_m_s[i];
            self.state.positions_m[i] += v * dt;
        }
        self.state.winch.advance(&self.system.winch, dt);
        self.state.time_s += dt;
        if !sane(&self.state.positions_m) || !self.state.winch.length_m.is_finite() {
            return Err(self.diverged());
        }
        Ok(())
    }

    /// One ROS2 step (see [`super::implicit`]); the Jacobian is the one evaluated with the
    /// current state. A step that would pass a change of the winch's acceleration (reaching its
    /// rate, braking, stopping) ends on it instead, so that the payout is smooth within each step.
    fn step_implicit(&mut self) -> Result<(), DynamicsError> {
        let dt = self.time_step_s;
        let phase_left = self.state.winch.phase_left_s(&self.system.winch);
        let h = if phase_left < dt && phase_left > 0.01 * dt { phase_left } else { dt };
        let gh = GAMMA * h;
        let gh2 = gh * gh;
        let n = self.system.segments;
        let first = first_free(&self.system);
        let Some(work) = self.implicit.as_deref_mut() else { return Ok(()) };
        let state = &mut self.state;
        let now = &self.now;
        // The matrix M − γh·C − γ²h²·K over the free nodes first..n − 1 (node n is the winch).
        {
            let masses = &now.masses_kg;
            for (b, d) in work.matrix.diagonal_mut().iter_mut().enumerate() {
                *d = Matrix3::identity() * masses[first + b];
            }
            for (j, jac) in work.jacobians.iter().enumerate() {
                let damping = jac.damping_n_s_m * gh;
                let drag = jac.drag_n_s_m * (0.25 * gh);
                let stiffness = jac.stiffness_n_m * gh2;
                let own = damping + drag + stiffness;
                let (above, below) = (j, j + 1);
                if above >= first {
                    work.matrix.diagonal_mut()[above - first] += own;
                }
                if below < n {
                    work.matrix.diagonal_mut()[below - first] += own;
                    if above >= first {
                        work.matrix.upper_mut()[above - first] = -(damping - drag + stiffness);
                    }
                }
            }
            for (node, derivative) in &work.balloons {
                if *node >= first && *node < n {
                    work.matrix.diagonal_mut()[node - first] -= derivative * gh;
                }
            }
        }
        if !work.matrix.factor() {
            return Err(DynamicsError::Diverged { time_s: state.time_s, time_step_s: h });
        }
        // ∂F/∂t of the growing segments.
        work.force_rate_n_s.iter_mut().for_each(|f| *f = Vector3::zeros());
        for (j, (jac, seg)) in work.jacobians.iter().zip(&now.segments).enumerate() {
            let rate = seg.tangent * jac.tension_rate_n_s;
            work.force_rate_n_s[j] -= rate;
            work.force_rate_n_s[j + 1] += rate;
        }
        // Stage 1: g_r = vₙ, g_v = (Fₙ + γh·F_t)/M; right-hand side Fₙ + γh·F_t + γh·K·vₙ.
        stiffness_times(&work.jacobians, &state.velocities_m_s, &mut work.product);
        for (b, x) in work.rhs.iter_mut().enumerate() {
            let i = first + b;
            *x = now.forces_n[i] + (work.force_rate_n_s[i] + work.product[i]) * gh;
        }
        work.matrix.solve(&mut work.rhs);
        let [k1r, k1v] = &mut work.k1;
        for i in 0..=n {
            let free = i >= first && i < n;
            k1v[i] = if free { work.rhs[i - first] } else { Vector3::zeros() };
            k1r[i] = if free { state.velocities_m_s[i] + k1v[i] * gh } else { Vector3::zeros() };
            work.stage_positions_m[i] = state.positions_m[i] + k1r[i] * h;
            work.stage_velocities_m_s[i] = state.velocities_m_s[i] + k1v[i] * h;
        }
        // Stage 2 at tₙ + h with the winch's next state.
        let mut winch_next = state.winch;
        winch_next.advance(&self.system.winch, h);
        evaluate(
            &self.system,
            self.wind,
            &work.stage_positions_m,
            &work.stage_velocities_m_s,
            state.time_s + h,
            &winch_next,
            &mut work.stage,
            None,
        );
        // g_r = v* − 2·k₁ᵣ, g_v = F*/M* − 2·k₁ᵥ − γh·F_t/M.
        let [k2r, k2v] = &mut work.k2;
        for i in 0..=n {
            let free = i >= first && i < n;
            k2r[i] = if free { work.stage_velocities_m_s[i] - k1r[i] * 2.0 } else { Vector3::zeros() };
        }
        stiffness_times(&work.jacobians, k2r, &mut work.product);
        for (b, x) in work.rhs.iter_mut().enumerate() {
            let i = first + b;
            let gv = work.stage.forces_n[i] / work.stage.masses_kg[i] - k1v[i] * 2.0;
            *x = gv * now.masses_kg[i] + (work.product[i] - work.force_rate_n_s[i]) * gh;
        }
        work.matrix.solve(&mut work.rhs);
        k2v[first..n].copy_from_slice(&work.rhs);
        for i in first..n {
            k2r[i] += k2v[i] * gh;
            state.positions_m[i] += (k1r[i] * 1.5 + k2r[i] * 0.5) * h;
            state.velocities_m_s[i] += (k1v[i] * 1.5 + k2v[i] * 0.5) * h;
        }
        state.winch = winch_next;
        state.time_s += h;
        let finite = state.velocities_m_s.iter().all(|v| v.iter().all(|x| x.is_finite()));
        if !finite || !sane(&state.positions_m) || !state.winch.length_m.is_finite() {
            return Err(self.diverged());
        }
        Ok(())
    }

    /// Steps until `time_s` (the last step may end up to Δt past it), calling `observe` every
    /// `every_s` of simulated time (and at the end).
    pub fn run_until(
        &mut self,
        time_s: f64,
        every_s: f64,
        mut observe: impl FnMut(&Snapshot),
    ) -> Result<(), DynamicsError> {
        let mut next = self.state.time_s + every_s;
        while self.state.time_s < time_s - 0.5 * self.time_step_s {
            self.step()?;
            if self.state.time_s >= next - 0.5 * self.time_step_s {
                observe(&self.snapshot());
                next += every_s;
            }
        }
        Ok(())
    }

    /// What the system looks like now.
    pub fn snapshot(&self) -> Snapshot {
        let s = &self.state;
        let segments = &self.now.segments;
        let max_tension_n = segments.iter().map(|g| g.max_end_tension_n().0).fold(0.0, f64::max);
        let ground_tension_n = segments.last().map_or(Vector3::zeros(), SegmentState::lower_end_tension_n);
        let max_node_speed_m_s = s.velocities_m_s.iter().map(|v| v.norm()).fold(0.0, f64::max);
        Snapshot {
            time_s: s.time_s,
            top_position_m: s.positions_m[0],
            top_velocity_m_s: s.velocities_m_s[0],
            middle_position_m: self.system.middle.map(|m| s.positions_m[m.node]),
            middle_velocity_m_s: self.system.middle.map(|m| s.velocities_m_s[m.node]),
            max_tension_n,
            ground_tension_n,
            tether_length_m: s.winch.length_m,
            stretched_length_m: segments.iter().map(|g| g.stretched_length_m).sum(),
            winch_rate_m_s: s.winch.rate_m_s,
            max_node_speed_m_s,
        }
    }

    /// Mechanical energy of the tether, J: kinetic (every node's mass, balloons included),
    /// gravitational potential of the tether's nodes and elastic energy ½·EA·l·ε² of the
    /// stretched segments. Conserved without drag, damping and balloons (the verification test).
    pub fn tether_energy_j(&self) -> f64 {
        let s = &self.state;
        let kinetic: f64 =
            self.now.masses_kg.iter().zip(&s.velocities_m_s).map(|(m, v)| 0.5 * m * v.norm_squared()).sum();
        let tether = &self.system.line.tether;
        let mut potential = 0.0;
        for j in 0..self.system.segments {
            let l = self.system.segment_length_m(j, s.winch.length_m);
            let weight = tether.linear_density_kg_m * l * STANDARD_GRAVITY_M_S2;
            potential += 0.5 * weight * (s.positions_m[j].z + s.positions_m[j + 1].z);
            let strain = self.now.segments[j].stretched_length_m / l - 1.0;
            if strain > 0.0 {
                potential += 0.5 * tether.axial_stiffness_n * l * strain * strain;
            }
        }
        kinetic + potential
    }
}
