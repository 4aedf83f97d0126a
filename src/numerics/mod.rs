//! General numerical methods the physics stands on: ODE stepping, scalar root finding, and numbers as text.

pub mod ode;
pub mod roots;
pub mod text;
