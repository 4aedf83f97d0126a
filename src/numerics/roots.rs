//! Scalar root finding on a bracket: Brent's method (inverse quadratic interpolation, secant and
//! bisection), as in Brent, *Algorithms for Minimization without Derivatives* (1973), ch. 4.
//!
//! Used for the design roots of Eqs. 18–19, for max K_SF and for the pressure altitude (events on
//! the solve's dense output are located by `numerics::ode::Dense::crossing`).

use thiserror::Error;

/// Why no root was found (each variant says what did not happen).
#[allow(clippy::enum_variant_names)]
#[derive(Debug, Clone, Copy, PartialEq, Error)]
pub enum RootError {
    /// f(a) and f(b) have the same sign.
    #[error("no sign change on [{a}, {b}]: f(a) = {fa}, f(b) = {fb}")]
    NotBracketed {
        /// Left end.
        a: f64,
        /// Right end.
        b: f64,
        /// f at the left end.
        fa: f64,
        /// f at the right end.
        fb: f64,
    },
    /// The iteration limit was reached before the bracket shrank to the tolerance.
    #[error("no convergence after {iterations} iterations: the root lies in [{low}, {high}]")]
    NotConverged {
        /// Iterations made.
        iterations: usize,
        /// Lower end of the last bracket.
        low: f64,
        /// Upper end of the last bracket.
        high: f64,
    },
    /// f returned NaN.
    #[error("the function is not finite at x = {x}")]
    NotFinite {
        /// Where.
        x: f64,
    },
}

/// Iterations [`brent`] makes before it gives up with [`RootError::NotConverged`].
pub const MAX_ITERATIONS: usize = 200;

/// A root of `f` in [a, b] to within `x_tolerance` (absolute), given f(a)·f(b) ≤ 0.
pub fn brent(f: impl FnMut(f64) -> f64, a: f64, b: f64, x_tolerance: f64) -> Result<f64, RootError> {
    brent_within(f, a, b, x_tolerance, MAX_ITERATIONS)
}

/// [`brent`] with at most `max_iterations` iterations.
pub fn brent_within(
    mut f: impl FnMut(f64) -> f64,
    a: f64,
    b: f64,
    x_tolerance: f64,
    max_iterations: usize,
) -> Result<f64, RootError> {
    let (mut a, mut b) = (a, b);
    let (mut fa, mut fb) = (f(a), f(b));
    if !fa.is_finite() {
        return Err(RootError::NotFinite { x: a });
    }
    if !fb.is_finite() {
        return Err(RootError::NotFinite { x: b });
    }
    if fa == 0.0 {
        return Ok(a);
    }
    if fb == 0.0 {
        return Ok(b);
    }
    if fa.signum() == fb.signum() {
        return Err(RootError::NotBracketed { a, b, fa, fb });
    }
    let (mut c, mut fc) = (a, fa);
    let mut d = b - a;
    let mut e = d;
    for _ in 0..max_iterations {
        if fb.signum() == fc.signum() {
            c = a;
            fc = fa;
            d = b - a;
            e = d;
        }
        if fc.abs() < fb.abs() {
            a = b;
            b = c;
            c = a;
            fa = fb;
            fb = fc;
            fc = fa;
        }
        let tol = 2.0 * f64::EPSILON * b.abs() + 0.5 * x_tolerance;
        let m = 0.5 * (c - b);
        if m.abs() <= tol || fb == 0.0 {
            return Ok(b);
        }
        if e.abs() >= tol && fa.abs() > fb.abs() {
            let s = fb / fa;
            let (mut p, mut q);
            if a == c {
                p = 2.0 * m * s;
                q = 1.0 - s;
            } else {
                let qa = fa / fc;
                let r = fb / fc;
                p = s * (2.0 * m * qa * (qa - r) - (b - a) * (r - 1.0));
                q = (qa - 1.0) * (r - 1.0) * (s - 1.0);
            }
            if p > 0.0 {
                q = -q;
            } else {
                p = -p;
            }
            if 2.0 * p < (3.0 * m * q - (tol * q).abs()).min((e * q).abs()) {
                e = d;
                d = p / q;
            } else {
                d = m;
                e = m;
            }
        } else {
            d = m;
            e = m;
        }
        a = b;
        fa = fb;
        b += if d.abs() > tol { d } else { tol.copysign(m) };
        fb = f(b);
        if !fb.is_finite() {
            return Err(RootError::NotFinite { x: b });
        }
    }
    let partner = if fb.signum() == fc.signum() { a } else { c };
    Err(RootError::NotConverged { iterations: max_iterations, low: b.min(partner), high: b.max(partner) })
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn finds_roots_to_tolerance() {
        let r = brent(|x| x * x - 2.0, 0.0, 2.0, 1e-14).unwrap();
        assert_relative_eq!(r, 2f64.sqrt(), epsilon = 1e-13);
        let r = brent(|x| x.cos() - x, 0.0, 1.0, 1e-14).unwrap();
        assert_relative_eq!(r, 0.739_085_133_215_160_6, epsilon = 1e-13);
        // A step function still converges (bisection fallback).
        let r = brent(|x| if x < 0.3 { -1.0 } else { 1.0 }, 0.0, 1.0, 1e-12).unwrap();
        assert_relative_eq!(r, 0.3, epsilon = 1e-11);
    }

    #[test]
    fn reports_a_missing_bracket() {
        assert!(matches!(brent(|x| x * x + 1.0, -1.0, 1.0, 1e-9), Err(RootError::NotBracketed { .. })));
        assert!(matches!(brent(|_| f64::NAN, -1.0, 1.0, 1e-9), Err(RootError::NotFinite { .. })));
    }

    #[test]
    fn reports_no_convergence_at_the_iteration_limit() {
        // Three iterations cannot shrink [0, 1] to 1e-14 around the root of cos x − x.
        let error = brent_within(|x| x.cos() - x, 0.0, 1.0, 1e-14, 3).unwrap_err();
        let RootError::NotConverged { iterations, low, high } = error else { panic!("{error}") };
        assert_eq!(iterations, 3);
        assert!(low <= 0.739_085_133 && 0.739_085_133 <= high, "[{low}, {high}] brackets the root");
        assert!(high - low > 1e-14);
        // The same problem converges within the default limit.
        assert!(brent(|x| x.cos() - x, 0.0, 1.0, 1e-14).is_ok());
    }
}
