//! Tether dynamics in time: a 3-D lumped-mass model of the tether with the balloons as point
//! bodies and a ground winch (issue #14), beyond the quasi-static equilibria of
//! [`crate::physics::equilibrium`].
//!
//! The tether is cut into segments of unstretched length l_j joined at nodes that carry half of
//! each neighbouring segment's mass λ·l_j, weight and normal drag (Eq. 7 on the wind relative to the
//! moving segment); a segment pulls with T = EA·ε + BA·ε̇ when stretched (ε > 0) and not at all when
//! slack. The top balloon sits on the first node, the middle balloon on the node at its arc length
//! L₁₂, the winch holds the last node at the ground and pays out or hauls in under rate and
//! acceleration limits. The equations, the time scheme and their verification are in
//! `docs/model.md`.
//!
//! Files: [`line`] (segments, tension, drag), [`bodies`] (balloons as point bodies with added mass),
//! [`winch`] (the payout controller), [`field`] (wind in time: steady, a change between profiles),
//! [`gust`] (the 1-cosine gust), [`model`] (the assembled system and its state, from a static
//! solution), [`integrator`] (the time step and the run), [`run`] (a run from a static solution,
//! observed, with its extremes: what `simulate` makes).

pub mod bodies;
pub mod field;
pub mod gust;
pub mod implicit;
pub mod integrator;
pub mod liftoff;
pub mod line;
pub mod model;
pub mod run;
pub mod schedule;
pub mod winch;
