//! The assembled dynamic system — tether nodes, balloons, winch — and its state, built from a
//! static solution or from given positions.
//!
//! Nodes are numbered from the top: node 0 carries the top balloon (or is held fixed, for tests of
//! a taut segment), node N is held by the winch where it is, and segment j joins nodes j and j+1.
//! With a middle balloon at L₁₂ below the top, the n₁ segments above it have the fixed length
//! L₁₂/n₁, so the balloon sits on node n₁ at its arc length; the n₂ = N − n₁ segments below share
//! L − L₁₂, which is what the winch changes (the cable nearest the winch stretches or shortens in
//! its material coordinate instead of running over a drum: exact for a winch that holds its length,
//! an approximation while it pays out). Without a middle balloon all N segments share L.

use super::bodies::BalloonBody;
use super::line::LineProperties;
use super::winch::{Winch, WinchState};
use crate::physics::equilibrium::{Solution, TetherSystem};
use nalgebra::Vector3;
use thiserror::Error;

/// What the top node is.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum TopEnd {
    /// The top balloon.
    Balloon(BalloonBody),
    /// Held fixed where it starts (a taut segment between two fixed points, for verification).
    Fixed,
}

/// The middle balloon on its node.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MiddleBody {
    /// The balloon.
    pub body: BalloonBody,
    /// Its node, counted from the top (n₁).
    pub node: usize,
    /// Unstretched arc length below the top, L₁₂, m.
    pub arc_length_m: f64,
}

/// A tether system as the dynamic model sees it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DynamicSystem {
    /// The cable and its internal damping.
    pub line: LineProperties,
    /// The top node.
    pub top: TopEnd,
    /// The middle balloon, if any.
    pub middle: Option<MiddleBody>,
    /// The winch's limits.
    pub winch: Winch,
    /// Number of segments N.
    pub segments: usize,
}

/// The state at one instant.
#[derive(Debug, Clone, PartialEq)]
pub struct DynamicState {
    /// Time since the start, s.
    pub time_s: f64,
    /// Node positions, m, ENU (x east and y north of the winch, z geometric altitude), top first.
    pub positions_m: Vec<Vector3<f64>>,
    /// Node velocities, m/s, ENU.
    pub velocities_m_s: Vec<Vector3<f64>>,
    /// The winch: paid-out length and speed.
    pub winch: WinchState,
}

/// The most tether segments a run may have.
pub const MAX_SEGMENTS: usize = 2000;

/// The longest simulated time of a run, s (11.6 days).
pub const MAX_DURATION_S: f64 = 1e6;

/// The most time steps a run may take.
pub const MAX_STEPS: f64 = 1e7;

/// The most segment-steps (steps × segments) a run may take: about a minute of one core at the
/// explicit step's ≈ 25 ns a segment.
pub const MAX_SEGMENT_STEPS: f64 = 2e9;

/// The largest static strain |T|/EA the dynamic model accepts, dimensionless (10 %: a DM20 braid
/// breaks at 2.8 %, so a larger strain means an axial stiffness no cable has).
pub const MAX_STRAIN: f64 = 0.1;

/// The smallest static strain |T|/EA the dynamic model accepts, dimensionless (10⁻⁴; T1's 12 mm
/// DM20 takes 0.9 %, a steel rope of its size 0.25 %). A cable stiffer than that for its tension
/// loses to the implicit step's linearisation: a node moving sideways by δ in a step stretches
/// its segment by δ²/2l, which the step sees only at its second stage, and which passes the static
/// strain for δ ≳ l·√(2·T/EA) (at 10⁻⁴ that is 4 m of a 300 m segment, ten times a step's motion).
pub const MIN_STRAIN: f64 = 1e-4;

/// The largest axial stiffness EA the dynamic model accepts, N (10⁵ times the 12 mm DM20
/// estimate, 5.57 MN; a 12 mm steel rope has 2·10⁷ N): beyond it the strains of any tension are
/// lost in the rounding of the positions.
pub const MAX_AXIAL_STIFFNESS_N: f64 = 1e12;

/// A dynamic system that cannot be built or run.
#[derive(Debug, Clone, Copy, PartialEq, Error)]
pub enum DynamicsError {
    /// Too few segments for the system.
    #[error("{segments} tether segments are too few: at least {minimum} are needed")]
    TooFewSegments {
        /// Segments asked for.
        segments: usize,
        /// The least that works (2, or 4 with a middle balloon).
        minimum: usize,
    },
    /// Too many segments.
    #[error("`segments` = {segments} is too many: at most {maximum} tether segments")]
    TooManySegments {
        /// Segments asked for.
        segments: usize,
        /// [`MAX_SEGMENTS`].
        maximum: usize,
    },
    /// The run would take more steps than the work limit allows.
    #[error(
        "`{setting}` = {value} gives {steps:.3e} time steps of {time_step_s:.3e} s on {segments} segments \
         ({segment_steps:.3e} segment-steps): above the limit of {max_steps:.0e} steps and {max_segment_steps:.0e} \
         segment-steps",
        value = shown(*value)
    )]
    TooMuchWork {
        /// The setting that makes the work (its name and unit).
        setting: &'static str,
        /// Its value.
        value: f64,
        /// Estimated steps.
        steps: f64,
        /// The time step, s.
        time_step_s: f64,
        /// Segments.
        segments: usize,
        /// steps × segments.
        segment_steps: f64,
        /// [`MAX_STEPS`].
        max_steps: f64,
        /// [`MAX_SEGMENT_STEPS`].
        max_segment_steps: f64,
    },
    /// The time step is longer than the run.
    #[error(
        "`time_step_s` = {} s is longer than the run's `duration_s` = {} s",
        shown(*time_step_s),
        shown(*duration_s)
    )]
    TimeStepBeyondDuration {
        /// The step, s.
        time_step_s: f64,
        /// The duration, s.
        duration_s: f64,
    },
    /// The tether's static strain is outside [[`MIN_STRAIN`], [`MAX_STRAIN`]].
    #[error(
        "the tether's axial stiffness EA ([tether] axial_stiffness_n) = {ea} N stretches it by \
         {percent} % under its static tension of {tension_n:.0} N: {min_percent} % to {max_percent} % is accepted",
        ea = shown(*axial_stiffness_n),
        percent = shown(100.0 * strain),
        min_percent = 100.0 * min,
        max_percent = 100.0 * max
    )]
    StrainOutOfRange {
        /// |T|/EA.
        strain: f64,
        /// The static tension, N.
        tension_n: f64,
        /// EA, N.
        axial_stiffness_n: f64,
        /// [`MIN_STRAIN`].
        min: f64,
        /// [`MAX_STRAIN`].
        max: f64,
    },
    /// The lift-off would take longer than the limit.
    #[error(
        "`{setting}` = {value} m/s would take about {duration} s ({hours} h) to lift off: at most \
         {limit_s} s ({limit_hours:.0} h) is accepted",
        value = shown(*value),
        duration = shown(*duration_s),
        hours = shown(duration_s / 3600.0),
        limit_hours = limit_s / 3600.0
    )]
    LiftoffTooLong {
        /// The setting (a payout rate).
        setting: &'static str,
        /// Its value, m/s.
        value: f64,
        /// Estimated duration, s.
        duration_s: f64,
        /// The limit, s.
        limit_s: f64,
    },
    /// The static solution has no tether profile to start from.
    #[error("the static solution has no tether profile (solve with record_profile)")]
    NoProfile,
    /// The middle balloon is not on the paid-out tether.
    #[error("the middle balloon at {arc_length_m:.0} m below the top is not on a tether of {tether_length_m:.0} m")]
    MiddleOffTether {
        /// L₁₂, m.
        arc_length_m: f64,
        /// Paid-out length, m.
        tether_length_m: f64,
    },
    /// A parameter is NaN, infinite or out of range.
    #[error("`{name}` = {} is not valid ({expected})", shown(*value))]
    InvalidParameter {
        /// The parameter with its unit.
        name: &'static str,
        /// The value.
        value: f64,
        /// What is expected.
        expected: &'static str,
    },
    /// The state became non-finite: the time step is too long for the system.
    #[error("the motion diverged at t = {time_s:.3} s (time step {time_step_s} s too long?)")]
    Diverged {
        /// When, s.
        time_s: f64,
        /// The step, s.
        time_step_s: f64,
    },
}

/// A number for a message: plain when it reads well (|v| in [10⁻³, 10⁷), or 0), else in
/// scientific notation (1e-300, not three hundred zeros).
pub fn shown(v: f64) -> String {
    let a = v.abs();
    if v == 0.0 || !v.is_finite() || (1e-3..1e7).contains(&a) {
        let plain = format!("{v}");
        if plain.len() <= 10 {
            return plain;
        }
        let rounded = if a >= 100.0 { format!("{v:.1}") } else { format!("{v:.4}") };
        return rounded.trim_end_matches('0').trim_end_matches('.').to_string();
    }
    let scientific = format!("{v:.3e}");
    match scientific.split_once('e') {
        Some((mantissa, exponent)) => {
            format!("{}e{exponent}", mantissa.trim_end_matches('0').trim_end_matches('.'))
        }
        None => scientific,
    }
}

pub(crate) fn check(name: &'static str, value: f64, expected: &'static str, ok: bool) -> Result<(), DynamicsError> {
    if value.is_finite() && ok {
        Ok(())
    } else {
        Err(DynamicsError::InvalidParameter { name, value, expected })
    }
}

/// EA in (0, [`MAX_AXIAL_STIFFNESS_N`]].
pub(crate) fn check_axial_stiffness(ea: f64) -> Result<(), DynamicsError> {
    check("axial_stiffness_n", ea, "in (0, 1e12] N", ea > 0.0 && ea <= MAX_AXIAL_STIFFNESS_N)
}

/// The static strain `tension_n`/EA within [[`MIN_STRAIN`], [`MAX_STRAIN`]].
pub fn check_strain(tension_n: f64, axial_stiffness_n: f64) -> Result<(), DynamicsError> {
    let strain = tension_n / axial_stiffness_n;
    if strain.is_finite() && (MIN_STRAIN..=MAX_STRAIN).contains(&strain) {
        Ok(())
    } else {
        Err(DynamicsError::StrainOutOfRange { strain, tension_n, axial_stiffness_n, min: MIN_STRAIN, max: MAX_STRAIN })
    }
}

/// A run of `steps` steps of `time_step_s` on `segments` segments within [`MAX_STEPS`] and
/// [`MAX_SEGMENT_STEPS`]; `setting` = `value` names what made it.
pub fn check_work(
    setting: &'static str,
    value: f64,
    steps: f64,
    time_step_s: f64,
    segments: usize,
) -> Result<(), DynamicsError> {
    let segment_steps = steps * segments as f64;
    if steps.is_finite() && steps <= MAX_STEPS && segment_steps <= MAX_SEGMENT_STEPS {
        Ok(())
    } else {
        Err(DynamicsError::TooMuchWork {
            setting,
            value,
            steps,
            time_step_s,
            segments,
            segment_steps,
            max_steps: MAX_STEPS,
            max_segment_steps: MAX_SEGMENT_STEPS,
        })
    }
}

impl DynamicSystem {
    /// The system of `system` on `segments` segments, with the middle balloon's node placed for a
    /// paid-out length `tether_length_m` (n₁ = round(N·L₁₂/L), at least 1 and at most N − 1).
    pub fn from_tether_system(
        system: &TetherSystem,
        segments: usize,
        tether_length_m: f64,
        winch: Winch,
    ) -> Result<Self, DynamicsError> {
        let minimum = if system.middle.is_some() { 4 } else { 2 };
        if segments < minimum {
            return Err(DynamicsError::TooFewSegments { segments, minimum });
        }
        if segments > MAX_SEGMENTS {
            return Err(DynamicsError::TooManySegments { segments, maximum: MAX_SEGMENTS });
        }
        check("tether_length_m", tether_length_m, "> 0", tether_length_m > 0.0)?;
        check_axial_stiffness(system.tether.axial_stiffness_n)?;
        let middle = match &system.middle {
            None => None,
            Some(m) => {
                let l12 = m.tether_length_below_top_m;
                if l12 >= tether_length_m {
                    return Err(DynamicsError::MiddleOffTether { arc_length_m: l12, tether_length_m });
                }
                let node = ((segments as f64 * l12 / tether_length_m).round() as usize).clamp(1, segments - 1);
                Some(MiddleBody { body: BalloonBody::new(m.balloon), node, arc_length_m: l12 })
            }
        };
        Ok(Self {
            line: LineProperties::new(system.tether),
            top: TopEnd::Balloon(BalloonBody::new(system.top)),
            middle,
            winch,
            segments,
        })
    }

    /// Unstretched length of segment `j`, m, when `tether_length_m` is paid out.
    #[inline]
    pub fn segment_length_m(&self, j: usize, tether_length_m: f64) -> f64 {
        match &self.middle {
            Some(m) if j < m.node => m.arc_length_m / m.node as f64,
            Some(m) => (tether_length_m - m.arc_length_m) / (self.segments - m.node) as f64,
            None => tether_length_m / self.segments as f64,
        }
    }

    /// Rate of growth of segment `j`'s unstretched length, m/s, when the winch pays out at
    /// `payout_rate_m_s`: its share of the payout if it is below the middle balloon (all
    /// segments without one), else 0.
    #[inline]
    pub fn segment_length_rate_m_s(&self, j: usize, payout_rate_m_s: f64) -> f64 {
        match &self.middle {
            Some(m) if j < m.node => 0.0,
            Some(m) => payout_rate_m_s / (self.segments - m.node) as f64,
            None => payout_rate_m_s / self.segments as f64,
        }
    }

    /// Unstretched arc length of node `i` below the top, m.
    pub fn node_arc_length_m(&self, i: usize, tether_length_m: f64) -> f64 {
        match &self.middle {
            Some(m) if i <= m.node => m.arc_length_m * i as f64 / m.node as f64,
            Some(m) => m.arc_length_m + (i - m.node) as f64 * self.segment_length_m(i - 1, tether_length_m),
            None => tether_length_m * i as f64 / self.segments as f64,
        }
    }

    /// The state at rest on the static solution `solution` (elastic, for an equilibrium start):
    /// each node where the static tether is at the node's unstretched arc length (linear
    /// interpolation between the solution's profile nodes; solve with a short `max_step_m`).
    pub fn state_from_static(&self, solution: &Solution) -> Result<DynamicState, DynamicsError> {
        let profile = &solution.nodes;
        if profile.len() < 2 {
            return Err(DynamicsError::NoProfile);
        }
        let length = solution.tether_length_m;
        let mut k = 0;
        let positions_m = (0..=self.segments)
            .map(|i| {
                let s = self.node_arc_length_m(i, length).min(length);
                while k + 2 < profile.len() && profile[k + 1].arc_length_m < s {
                    k += 1;
                }
                let (a, b) = (&profile[k], &profile[k + 1]);
                let span = b.arc_length_m - a.arc_length_m;
                let f = if span > 0.0 { ((s - a.arc_length_m) / span).clamp(0.0, 1.0) } else { 1.0 };
                a.position_enu_m + (b.position_enu_m - a.position_enu_m) * f
            })
            .collect();
        Ok(DynamicState::at_rest(positions_m, length))
    }
}

impl DynamicState {
    /// Nodes at rest at `positions_m` (top first) with `tether_length_m` paid out and held.
    pub fn at_rest(positions_m: Vec<Vector3<f64>>, tether_length_m: f64) -> Self {
        let velocities_m_s = vec![Vector3::zeros(); positions_m.len()];
        Self { time_s: 0.0, positions_m, velocities_m_s, winch: WinchState::holding(tether_length_m) }
    }
}
