//! The time integration: semi-implicit (symplectic) Euler at a step bounded by the axial wave's
//! Courant condition, and the run with its peaks.
//!
//! Scheme, per step Δt: every force is evaluated at (rₙ, vₙ, tₙ); then vₙ₊₁ = vₙ + Δt·aₙ and
//! rₙ₊₁ = rₙ + Δt·vₙ₊₁ (symplectic Euler: first order, but it keeps the energy of an undamped
//! system bounded instead of drifting, and costs one force evaluation a step). The stiffest mode is
//! the axial one: a segment's spring EA/l against its node mass λ·l has ω ≈ 2·c/l with
//! c = √(EA/λ) the axial wave speed, and symplectic Euler is stable for ω·Δt < 2, i.e. the Courant
//! number c·Δt/l below 1. The default step is 0.5·l_min/c (Courant number 0.5, leaving room for
//! the damping and drag terms, which are explicit too): 0.021 s for T1's 12 mm cable on 100
//! segments of 335 m (c = 7,870 m/s). The heavy balloons and the transverse waves (√(T/λ) ≈
//! 740 m/s) are far slower. An implicit axial spring would allow longer steps but not much: the
//! drag and the gusts want steps of a fraction of a second anyway.
//!
//! Memory is O(N): positions, velocities, forces and the segment states, allocated once.

use super::field::WindField;
use super::line::{segment_load_n, segment_state, SegmentState};
use super::model::{check, DynamicState, DynamicSystem, DynamicsError, TopEnd};
use crate::physics::atmosphere::STANDARD_GRAVITY_M_S2;
use nalgebra::Vector3;

/// Settings of the time integration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IntegrationSettings {
    /// Time step, s (default: `courant_number`·l_min/√(EA/λ)).
    pub time_step_s: Option<f64>,
    /// Courant number of the axial wave for the default step, dimensionless (default 0.5).
    pub courant_number: f64,
}

impl Default for IntegrationSettings {
    fn default() -> Self {
        Self { time_step_s: None, courant_number: 0.5 }
    }
}

/// The largest value of the tension over a run and where it happened.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TensionPeak {
    /// |T|, N.
    pub tension_n: f64,
    /// When, s.
    pub time_s: f64,
    /// Unstretched arc length of the segment's midpoint below the top, m.
    pub arc_length_m: f64,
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
    /// Largest segment tension, N.
    pub max_tension_n: f64,
    /// Tension at the winch (the bottom segment), N, ENU.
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

/// A running simulation of `system` in the wind field `W`.
pub struct Simulation<'w, W: WindField + ?Sized> {
    system: DynamicSystem,
    state: DynamicState,
    wind: &'w W,
    time_step_s: f64,
    forces_n: Vec<Vector3<f64>>,
    masses_kg: Vec<f64>,
    segments: Vec<SegmentState>,
    peak: TensionPeak,
    steps: u64,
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
        check(
            "courant_number",
            settings.courant_number,
            "in (0, 1]",
            settings.courant_number > 0.0 && settings.courant_number <= 1.0,
        )?;
        check("damping_ratio", system.line.damping_ratio, ">= 0", system.line.damping_ratio >= 0.0)?;
        let length = state.winch.length_m;
        let shortest = (0..n).map(|j| system.segment_length_m(j, length)).fold(f64::INFINITY, f64::min);
        check("segment length m", shortest, "> 0", shortest > 0.0)?;
        let time_step_s = match settings.time_step_s {
            Some(dt) => {
                check("time_step_s", dt, "> 0", dt > 0.0)?;
                dt
            }
            None => settings.courant_number * shortest / system.line.axial_wave_speed_m_s(),
        };
        let mut simulation = Self {
            system,
            state,
            wind,
            time_step_s,
            forces_n: vec![Vector3::zeros(); n + 1],
            masses_kg: vec![0.0; n + 1],
            segments: Vec::with_capacity(n),
            peak: TensionPeak { tension_n: 0.0, time_s: 0.0, arc_length_m: 0.0 },
            steps: 0,
        };
        simulation.evaluate();
        simulation.track_peak();
        Ok(simulation)
    }

    /// The time step, s.
    pub fn time_step_s(&self) -> f64 {
        self.time_step_s
    }

    /// The current state.
    pub fn state(&self) -> &DynamicState {
        &self.state
    }

    /// The system.
    pub fn system(&self) -> &DynamicSystem {
        &self.system
    }

    /// The segments' tension and geometry at the current state, top first.
    pub fn segment_states(&self) -> &[SegmentState] {
        &self.segments
    }

    /// The largest tension since the start.
    pub fn peak(&self) -> TensionPeak {
        self.peak
    }

    /// Steps taken.
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// Sets the length the winch drives toward, m.
    pub fn set_winch_target_m(&mut self, target_length_m: f64) {
        self.state.winch.target_length_m = target_length_m;
    }

    /// Forces and masses at the current state (and the segment states).
    fn evaluate(&mut self) {
        let system = &self.system;
        let tether = &system.line.tether;
        let n = system.segments;
        let t = self.state.time_s;
        let length = self.state.winch.length_m;
        let r = &self.state.positions_m;
        let v = &self.state.velocities_m_s;
        self.segments.clear();
        for f in self.forces_n.iter_mut() {
            *f = Vector3::zeros();
        }
        for m in self.masses_kg.iter_mut() {
            *m = 0.0;
        }
        for j in 0..n {
            let l = system.segment_length_m(j, length);
            let damping = system.line.internal_damping_n_s(l);
            let seg = segment_state(&system.line, l, damping, &r[j], &r[j + 1], &v[j], &v[j + 1]);
            let mid_z = 0.5 * (r[j].z + r[j + 1].z);
            let relative = self.wind.wind_m_s(mid_z, t) - (v[j] + v[j + 1]) * 0.5;
            let load = segment_load_n(tether, l, &seg.tangent, &relative, self.wind.air_density_kg_m3(mid_z));
            let pull = seg.tension_vector_n();
            self.forces_n[j] += load * 0.5 - pull;
            self.forces_n[j + 1] += load * 0.5 + pull;
            let half_mass = 0.5 * tether.linear_density_kg_m * l;
            self.masses_kg[j] += half_mass;
            self.masses_kg[j + 1] += half_mass;
            self.segments.push(seg);
        }
        let mut add_body = |i: usize, body: &super::bodies::BalloonBody| {
            let air = self.wind.air(r[i].z);
            let wind = self.wind.wind_m_s(r[i].z, t);
            let wind_acceleration = self.wind.wind_acceleration_m_s2(r[i].z, t);
            self.forces_n[i] += body.force_n(&air, &wind, &wind_acceleration, &v[i]);
            self.masses_kg[i] += body.inertial_mass_kg(&air);
        };
        if let TopEnd::Balloon(body) = &system.top {
            add_body(0, body);
        }
        if let Some(m) = &system.middle {
            add_body(m.node, &m.body);
        }
    }

    fn track_peak(&mut self) {
        let length = self.state.winch.length_m;
        for (j, seg) in self.segments.iter().enumerate() {
            if seg.tension_n > self.peak.tension_n {
                let arc =
                    0.5 * (self.system.node_arc_length_m(j, length) + self.system.node_arc_length_m(j + 1, length));
                self.peak = TensionPeak { tension_n: seg.tension_n, time_s: self.state.time_s, arc_length_m: arc };
            }
        }
    }

    /// One step of Δt.
    pub fn step(&mut self) -> Result<(), DynamicsError> {
        let dt = self.time_step_s;
        let n = self.system.segments;
        let first = if matches!(self.system.top, TopEnd::Fixed) { 1 } else { 0 };
        let mut finite = true;
        for i in first..n {
            let a = self.forces_n[i] / self.masses_kg[i];
            self.state.velocities_m_s[i] += a * dt;
            let v = self.state.velocities_m_s[i];
            self.state.positions_m[i] += v * dt;
            let r = &self.state.positions_m[i];
            // A runaway (a step too long for the axial mode) grows without bound before it
            // turns NaN; stop at the first absurd position.
            finite &= r.x.abs() < 1e9 && r.y.abs() < 1e9 && r.z.abs() < 1e9;
        }
        self.state.winch.advance(&self.system.winch, dt);
        self.state.time_s += dt;
        self.steps += 1;
        if !finite || !self.state.winch.length_m.is_finite() {
            return Err(DynamicsError::Diverged { time_s: self.state.time_s, time_step_s: dt });
        }
        self.evaluate();
        self.track_peak();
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
        let max_tension_n = self.segments.iter().map(|g| g.tension_n).fold(0.0, f64::max);
        let ground_tension_n = self.segments.last().map_or(Vector3::zeros(), SegmentState::tension_vector_n);
        let max_node_speed_m_s = s.velocities_m_s.iter().map(|v| v.norm()).fold(0.0, f64::max);
        Snapshot {
            time_s: s.time_s,
            top_position_m: s.positions_m[0],
            top_velocity_m_s: s.velocities_m_s[0],
            middle_position_m: self.system.middle.map(|m| s.positions_m[m.node]),
            max_tension_n,
            ground_tension_n,
            tether_length_m: s.winch.length_m,
            stretched_length_m: self.segments.iter().map(|g| g.stretched_length_m).sum(),
            winch_rate_m_s: s.winch.rate_m_s,
            max_node_speed_m_s,
        }
    }

    /// Mechanical energy of the tether, J: kinetic (every node's mass, balloons included),
    /// gravitational potential of the tether's nodes and elastic energy ½·EA·l·ε² of the
    /// stretched segments. Conserved without drag, damping and balloons (the verification test).
    pub fn tether_energy_j(&self) -> f64 {
        let s = &self.state;
        let kinetic: f64 = self.masses_kg.iter().zip(&s.velocities_m_s).map(|(m, v)| 0.5 * m * v.norm_squared()).sum();
        let tether = &self.system.line.tether;
        let mut potential = 0.0;
        for j in 0..self.system.segments {
            let l = self.system.segment_length_m(j, s.winch.length_m);
            let weight = tether.linear_density_kg_m * l * STANDARD_GRAVITY_M_S2;
            potential += 0.5 * weight * (s.positions_m[j].z + s.positions_m[j + 1].z);
            let strain = self.segments[j].stretched_length_m / l - 1.0;
            if strain > 0.0 {
                potential += 0.5 * tether.axial_stiffness_n * l * strain * strain;
            }
        }
        kinetic + potential
    }
}
