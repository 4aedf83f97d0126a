//! Adaptive Dormand–Prince 5(4) steps with dense output, for event location.
//!
//! The classic embedded pair of Dormand & Prince (1980) with Hairer's fourth-order continuous
//! extension (Hairer, Nørsett & Wanner, *Solving ODEs I*, §II.6). The caller drives the
//! integration one accepted step at a time, so that it can look for events inside each step on
//! the dense output and then land exactly on them with [`Dopri5::exact_step`]. The first-same-as-
//! last property is kept by passing the derivative at the step's end back in. The stepper knows
//! nothing of tethers.

use thiserror::Error;

/// A system y' = f(s, y) of `N` first-order equations.
pub trait OdeSystem<const N: usize> {
    /// The derivative f(s, y).
    fn derivative(&self, s: f64, y: &[f64; N]) -> [f64; N];
}

/// Error tolerances of the step-size control.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tolerances {
    /// Relative tolerance, dimensionless.
    pub relative: f64,
    /// Absolute tolerance, in the units of each state component.
    pub absolute: f64,
}

/// Why a step could not be taken.
#[derive(Debug, Clone, Copy, PartialEq, Error)]
pub enum OdeError {
    /// The step size fell below the smallest useful step: the solution is singular or not finite.
    #[error("step size underflow at s = {s} (step {step})")]
    StepUnderflow {
        /// Independent variable where the integration stopped.
        s: f64,
        /// The last step size tried.
        step: f64,
    },
}

/// One accepted step with its continuous extension.
#[derive(Debug, Clone, Copy)]
pub struct Step<const N: usize> {
    /// Start of the step.
    pub s0: f64,
    /// Length of the step.
    pub h: f64,
    /// State at the start.
    pub y0: [f64; N],
    /// State at the end.
    pub y1: [f64; N],
    /// Derivative at the end (the next step's first stage).
    pub dy1: [f64; N],
    dense: [[f64; N]; 4],
}

impl<const N: usize> Step<N> {
    /// Component `i` of the dense output at fraction `theta` ∈ [0, 1] of the step.
    #[inline]
    pub fn dense_component(&self, i: usize, theta: f64) -> f64 {
        let [r2, r3, r4, r5] = &self.dense;
        let t1 = 1.0 - theta;
        self.y0[i] + theta * (r2[i] + t1 * (r3[i] + theta * (r4[i] + t1 * r5[i])))
    }

    /// The dense-output state at fraction `theta` ∈ [0, 1] of the step.
    pub fn dense(&self, theta: f64) -> [f64; N] {
        std::array::from_fn(|i| self.dense_component(i, theta))
    }
}

// Butcher tableau of DOPRI5.
const C2: f64 = 1.0 / 5.0;
const C3: f64 = 3.0 / 10.0;
const C4: f64 = 4.0 / 5.0;
const C5: f64 = 8.0 / 9.0;
const A21: f64 = 1.0 / 5.0;
const A31: f64 = 3.0 / 40.0;
const A32: f64 = 9.0 / 40.0;
const A41: f64 = 44.0 / 45.0;
const A42: f64 = -56.0 / 15.0;
const A43: f64 = 32.0 / 9.0;
const A51: f64 = 19372.0 / 6561.0;
const A52: f64 = -25360.0 / 2187.0;
const A53: f64 = 64448.0 / 6561.0;
const A54: f64 = -212.0 / 729.0;
const A61: f64 = 9017.0 / 3168.0;
const A62: f64 = -355.0 / 33.0;
const A63: f64 = 46732.0 / 5247.0;
const A64: f64 = 49.0 / 176.0;
const A65: f64 = -5103.0 / 18656.0;
const A71: f64 = 35.0 / 384.0;
const A73: f64 = 500.0 / 1113.0;
const A74: f64 = 125.0 / 192.0;
const A75: f64 = -2187.0 / 6784.0;
const A76: f64 = 11.0 / 84.0;
const E1: f64 = 71.0 / 57600.0;
const E3: f64 = -71.0 / 16695.0;
const E4: f64 = 71.0 / 1920.0;
const E5: f64 = -17253.0 / 339200.0;
const E6: f64 = 22.0 / 525.0;
const E7: f64 = -1.0 / 40.0;
const D1: f64 = -12715105075.0 / 11282082432.0;
const D3: f64 = 87487479700.0 / 32700410799.0;
const D4: f64 = -10690763975.0 / 1880347072.0;
const D5: f64 = 701980252875.0 / 199316789632.0;
const D6: f64 = -1453857185.0 / 822651844.0;
const D7: f64 = 69997945.0 / 29380423.0;

/// Safety factor of the step-size controller.
const SAFETY: f64 = 0.9;
/// Largest growth of the step in one go.
const MAX_GROWTH: f64 = 10.0;
/// Largest shrink of the step in one go.
const MAX_SHRINK: f64 = 0.2;

/// The adaptive Dormand–Prince stepper: tolerances and the step size to try next.
#[derive(Debug, Clone, Copy)]
pub struct Dopri5 {
    tolerances: Tolerances,
    next_step: f64,
}

impl Dopri5 {
    /// A stepper with `tolerances`, trying `initial_step` first.
    pub fn new(tolerances: Tolerances, initial_step: f64) -> Self {
        Self { tolerances, next_step: initial_step }
    }

    /// The step size the controller will try next.
    pub fn next_step(&self) -> f64 {
        self.next_step
    }

    /// One step of exactly `h` from (s, y) with derivative `dy`, without error control: used to
    /// land on an event located inside an accepted (hence accurate) longer step.
    pub fn exact_step<S: OdeSystem<N>, const N: usize>(
        system: &S,
        s: f64,
        y: &[f64; N],
        dy: &[f64; N],
        h: f64,
    ) -> Step<N> {
        Self::attempt(system, s, y, dy, h).0
    }

    /// Takes one accepted step from (s, y), where `dy` = f(s, y), of at most `max_step`.
    pub fn advance<S: OdeSystem<N>, const N: usize>(
        &mut self,
        system: &S,
        s: f64,
        y: &[f64; N],
        dy: &[f64; N],
        max_step: f64,
    ) -> Result<Step<N>, OdeError> {
        let mut h = self.next_step.min(max_step);
        let mut rejected = false;
        loop {
            let min_step = 1e-12 * s.abs().max(1.0);
            if h.is_nan() || h <= min_step {
                return Err(OdeError::StepUnderflow { s, step: h });
            }
            let (step, error) = Self::attempt(system, s, y, dy, h);
            let err = self.error_norm(&step, &error);
            let finite = err.is_finite() && step.y1.iter().all(|v| v.is_finite());
            if finite && err <= 1.0 {
                let growth =
                    if err == 0.0 { MAX_GROWTH } else { (SAFETY * err.powf(-0.2)).clamp(MAX_SHRINK, MAX_GROWTH) };
                let growth = if rejected { growth.min(1.0) } else { growth };
                // A step cut short by `max_step` says nothing about the step the controller wants.
                self.next_step = if h < self.next_step { self.next_step.max(h * growth) } else { h * growth };
                return Ok(step);
            }
            rejected = true;
            let shrink = if finite { (SAFETY * err.powf(-0.2)).clamp(MAX_SHRINK, 1.0) } else { MAX_SHRINK };
            h *= shrink;
            self.next_step = h;
        }
    }

    /// One Runge–Kutta step of `h`; returns the step and its local error estimate per component.
    fn attempt<S: OdeSystem<N>, const N: usize>(
        system: &S,
        s: f64,
        y: &[f64; N],
        k1: &[f64; N],
        h: f64,
    ) -> (Step<N>, [f64; N]) {
        let stage = |coeffs: &[(f64, &[f64; N])]| -> [f64; N] {
            std::array::from_fn(|i| y[i] + h * coeffs.iter().map(|(a, k)| a * k[i]).sum::<f64>())
        };
        let k2 = system.derivative(s + C2 * h, &stage(&[(A21, k1)]));
        let k3 = system.derivative(s + C3 * h, &stage(&[(A31, k1), (A32, &k2)]));
        let k4 = system.derivative(s + C4 * h, &stage(&[(A41, k1), (A42, &k2), (A43, &k3)]));
        let k5 = system.derivative(s + C5 * h, &stage(&[(A51, k1), (A52, &k2), (A53, &k3), (A54, &k4)]));
        let k6 = system.derivative(s + h, &stage(&[(A61, k1), (A62, &k2), (A63, &k3), (A64, &k4), (A65, &k5)]));
        let y1 = stage(&[(A71, k1), (A73, &k3), (A74, &k4), (A75, &k5), (A76, &k6)]);
        let k7 = system.derivative(s + h, &y1);

        let mut error = [0.0; N];
        let mut dense = [[0.0; N]; 4];
        for i in 0..N {
            error[i] = h * (E1 * k1[i] + E3 * k3[i] + E4 * k4[i] + E5 * k5[i] + E6 * k6[i] + E7 * k7[i]);
            let r2 = y1[i] - y[i];
            let r3 = h * k1[i] - r2;
            dense[0][i] = r2;
            dense[1][i] = r3;
            dense[2][i] = r2 - h * k7[i] - r3;
            dense[3][i] = h * (D1 * k1[i] + D3 * k3[i] + D4 * k4[i] + D5 * k5[i] + D6 * k6[i] + D7 * k7[i]);
        }
        (Step { s0: s, h, y0: *y, y1, dy1: k7, dense }, error)
    }

    /// RMS of the error relative to atol + rtol·max(|y0|, |y1|).
    fn error_norm<const N: usize>(&self, step: &Step<N>, error: &[f64; N]) -> f64 {
        let sum: f64 = (0..N)
            .map(|i| {
                let scale =
                    self.tolerances.absolute + self.tolerances.relative * step.y0[i].abs().max(step.y1[i].abs());
                (error[i] / scale).powi(2)
            })
            .sum();
        (sum / N as f64).sqrt()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    /// y'' = −y as a first-order system: y = (sin s, cos s).
    struct Oscillator;
    impl OdeSystem<2> for Oscillator {
        fn derivative(&self, _s: f64, y: &[f64; 2]) -> [f64; 2] {
            [y[1], -y[0]]
        }
    }

    fn integrate(relative: f64, end: f64) -> ([f64; 2], usize) {
        let mut stepper = Dopri5::new(Tolerances { relative, absolute: relative }, 0.1);
        let (mut s, mut y) = (0.0, [0.0, 1.0]);
        let mut dy = Oscillator.derivative(s, &y);
        let mut steps = 0;
        while s < end {
            let step = stepper.advance(&Oscillator, s, &y, &dy, end - s).unwrap();
            s = step.s0 + step.h;
            y = step.y1;
            dy = step.dy1;
            steps += 1;
        }
        (y, steps)
    }

    #[test]
    fn matches_closed_form_and_converges() {
        let end = 10.0;
        let (coarse, coarse_steps) = integrate(1e-6, end);
        let (fine, fine_steps) = integrate(1e-10, end);
        assert!(fine_steps > coarse_steps);
        let error = |y: [f64; 2]| (y[0] - end.sin()).abs().max((y[1] - end.cos()).abs());
        assert!(error(coarse) < 1e-5, "coarse error {}", error(coarse));
        assert!(error(fine) < 1e-9, "fine error {}", error(fine));
    }

    #[test]
    fn dense_output_is_fourth_order_inside_a_step() {
        let y0 = [0.0, 1.0];
        let dy0 = Oscillator.derivative(0.0, &y0);
        let error = |h: f64| {
            let step = Dopri5::exact_step(&Oscillator, 0.0, &y0, &dy0, h);
            [0.25, 0.5, 0.9]
                .iter()
                .map(|&theta| {
                    (step.dense_component(0, theta) - (h * theta).sin())
                        .abs()
                        .max((step.dense(theta)[1] - (h * theta).cos()).abs())
                })
                .fold(0.0, f64::max)
        };
        assert_relative_eq!(
            Dopri5::exact_step(&Oscillator, 0.0, &y0, &dy0, 0.2).dense(1.0)[0],
            0.2f64.sin(),
            epsilon = 1e-8
        );
        assert!(error(0.2) < 1e-6, "error {}", error(0.2));
        // Local error O(h⁵): halving the step divides it by about 32.
        let ratio = error(0.2) / error(0.1);
        assert!((20.0..50.0).contains(&ratio), "error ratio {ratio}");
    }

    #[test]
    fn singular_system_underflows_instead_of_hanging() {
        struct Blowup;
        impl OdeSystem<1> for Blowup {
            fn derivative(&self, _s: f64, y: &[f64; 1]) -> [f64; 1] {
                [y[0] * y[0]]
            }
        }
        let mut stepper = Dopri5::new(Tolerances { relative: 1e-8, absolute: 1e-8 }, 0.1);
        let (mut s, mut y) = (0.0, [1.0]);
        let mut dy = Blowup.derivative(s, &y);
        let result = loop {
            match stepper.advance(&Blowup, s, &y, &dy, 2.0 - s) {
                Ok(step) => {
                    s = step.s0 + step.h;
                    y = step.y1;
                    dy = step.dy1;
                }
                Err(e) => break e,
            }
        };
        // y = 1/(1 − s) blows up at s = 1.
        let OdeError::StepUnderflow { s, .. } = result;
        assert_relative_eq!(s, 1.0, epsilon = 1e-3);
    }
}
