//! General numerical methods the physics stands on: ODE stepping and scalar root finding.

pub mod ode;
pub mod roots;
