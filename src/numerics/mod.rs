//! General numerical methods the physics stands on: ODE stepping, scalar root finding, numbers as
//! text, and parallel loops (rayon with the `parallel` feature, in order without).

pub(crate) mod ode;
pub(crate) mod parallel;
pub(crate) mod roots;
pub mod text;

/// a·b + c, rounded once (`f64::mul_add`) when `FUSED`, else rounded twice. `FUSED` only in code
/// compiled for a CPU with fused multiply-add (a software `fma` call otherwise): the right-hand
/// sides of [`ode`] steps on such CPUs, where the fused form shortens the chain of latencies.
#[inline(always)]
pub(crate) fn mul_add<const FUSED: bool>(a: f64, b: f64, c: f64) -> f64 {
    if FUSED {
        a.mul_add(b, c)
    } else {
        a * b + c
    }
}
