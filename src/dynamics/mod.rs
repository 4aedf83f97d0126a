//! Tether dynamics in time: a 3-D lumped-mass model of the tether with the balloons as point
//! bodies and a ground winch, beyond the quasi-static equilibria of
//! [`crate::physics::equilibrium`].
//!
//! The tether is cut into segments of unstretched length l_j joined at nodes that carry half of
//! each neighbouring segment's mass λ·l_j, weight and normal drag (Eq. 7 on the wind relative to the
//! moving segment); a segment pulls with T = EA·ε + BA·ε̇ when stretched (ε > 0) and not at all when
//! slack. The top balloon sits on the first node, the middle balloon on the node at its arc length
//! L₁₂, the winch holds the last node at the ground and pays out or hauls in under rate and
//! acceleration limits. The equations are in `docs/model.md`; the lift-off, the time schemes and
//! their measured accuracy and speed in `docs/guide/dynamics.md`.
//!
//! Files: [`line`](mod@line) (segments, tension, drag), [`bodies`] (balloons as point bodies with added mass),
//! [`winch`] (the payout controller, exact in continuous time), [`schedule`] (payout rate by
//! top-balloon altitude), [`field`] (wind in time: steady, a change between profiles, a series
//! interpolated in time), [`gust`] (the 1-cosine gust), [`turbulence`] (seeded MIL-F-8785C
//! gusts), [`model`] (the assembled system and its state, from a static solution; the bounds of
//! every run), `implicit` (the ROS2 step's block-tridiagonal algebra), [`integrator`] (the
//! time step, implicit or explicit, and the run), [`run`] (a run from a static solution,
//! observed, with its extremes: what `simulate` makes), [`liftoff`] (one lift-off in time, and
//! through turbulence), [`optimize`] (the payout schedule that minimises a lift-off's peak).

pub mod bodies;
pub mod field;
pub mod gust;
pub(crate) mod implicit;
pub mod integrator;
pub mod liftoff;
pub mod line;
pub mod model;
pub mod optimize;
pub mod run;
pub mod schedule;
pub mod turbulence;
pub mod winch;
