//! Adaptive Dormand–Prince 8(5,3) steps with a seventh-order dense output, for event location.
//!
//! DOP853 of Hairer, Nørsett & Wanner (*Solving ODEs I*, 2nd ed., §II.10): twelve stages per
//! step (the derivative at the end is the next step's first stage), an eighth-order solution, an
//! error estimate that blends a fifth- and a third-order embedded pair, and a continuous
//! extension of order seven that costs three more stages. Those three are computed only when
//! the caller asks for the dense output of a step ([`Dop853::dense`]), i.e. on the steps where
//! it looks for an event. The caller drives the integration one accepted step at a time, so
//! that it can locate events inside each step on the dense output and end the step there. The
//! stepper keeps its stages in place (no copy of a step per attempt, no allocation) and knows
//! nothing of tethers. The coefficients are the published ones; the unit tests check them
//! against the order conditions and measure the orders of the solution and the dense output.
//! On x86-64 CPUs with AVX2 and FMA (detected at run time) a step is compiled for them: its
//! stage sums, most of its arithmetic, run four and two components at a time, in the same
//! products and sums in the same order as the scalar code (bit for bit the same, tested); the
//! newest stage enters each sum in one fused multiply-add, and the system's right-hand side is
//! [`OdeSystem::derivative_fused`]. Such a step rounds differently from the scalar one in the
//! last bits (it agrees to 1e-14, tested), so a solve on a CPU without them may differ from
//! one on a CPU with them: by about the rounding, or within the tolerance where the rounding
//! tips a step's acceptance.

use thiserror::Error;

/// A system y' = f(s, y) of `N` first-order equations.
pub trait OdeSystem<const N: usize> {
    /// The derivative f(s, y).
    fn derivative(&self, s: f64, y: &[f64; N]) -> [f64; N];

    /// The same derivative, called instead of [`derivative`](Self::derivative) by the steps of
    /// a CPU with fused multiply-add (compiled for it): it may use `f64::mul_add`, so it may
    /// differ from `derivative` in the last bits.
    #[inline(always)]
    fn derivative_fused(&self, s: f64, y: &[f64; N]) -> [f64; N] {
        self.derivative(s, y)
    }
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

/// Stages of one step: 0–11 of the method, 12 the derivative at the end, 13–15 the dense
/// output's (computed on demand).
const STAGES: usize = 16;
/// The stage holding the derivative at the end of the step.
const END: usize = 12;

/// Row `$i` of a tableau `$rows` as a fixed-length array, so that the loops over it unroll
/// completely into straight-line arithmetic with constant indices (over a slice they do not).
macro_rules! fixed_row {
    ($rows:ident[$i:expr]) => {{
        const ROW: &[(usize, f64)] = $rows[$i];
        let row: &[(usize, f64); ROW.len()] = match ROW.first_chunk() {
            Some(row) => row,
            None => unreachable!(),
        };
        row
    }};
}

/// Row `$i` of a tableau `$rows` split into its fixed-length head and its last entry (the stage
/// just computed, which every row of DOP853 ends with), as [`fixed_row`] does.
macro_rules! split_row {
    ($rows:ident[$i:expr]) => {{
        const SPLIT: (&(usize, f64), &[(usize, f64)]) = match $rows[$i].split_last() {
            Some(split) => split,
            None => unreachable!(),
        };
        const HEAD: &[(usize, f64)] = SPLIT.1;
        let head: &[(usize, f64); HEAD.len()] = match HEAD.first_chunk() {
            Some(head) => head,
            None => unreachable!(),
        };
        (head, SPLIT.0 .1)
    }};
}

/// One accepted step, with the stages its dense output is built from.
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
    k: [[f64; N]; STAGES],
}

impl<const N: usize> Step<N> {
    /// Derivative at the end (the next step's first stage).
    pub fn dy1(&self) -> &[f64; N] {
        &self.k[END]
    }
}

/// The continuous extension of the last accepted step ([`Dop853::dense`]): a polynomial of
/// degree 7 in the fraction θ of the step, y(θ) = y₀ + θ·(r₀ + (1−θ)·(r₁ + θ·(r₂ + …))), each rₘ a
/// combination of the sixteen stages. A state is taken as y₀ + h·Σ wⱼ(θ)·kⱼ with the stage weights
/// at θ, and an event component gets its own coefficients: nothing is built for components or
/// fractions never asked for.
#[derive(Debug, Clone, Copy)]
pub struct Dense<'a, const N: usize> {
    step: &'a Step<N>,
}

/// θ·(1−θ)-products the coefficients r₀ … r₆ of the dense output are multiplied by.
#[inline]
fn dense_basis(theta: f64) -> [f64; 7] {
    let t1 = 1.0 - theta;
    let mut basis = [theta; 7];
    for m in 1..7 {
        basis[m] = basis[m - 1] * if m % 2 == 1 { t1 } else { theta };
    }
    basis
}

impl<const N: usize> Dense<'_, N> {
    /// Start of the step.
    pub fn s0(&self) -> f64 {
        self.step.s0
    }

    /// Length of the step.
    pub fn h(&self) -> f64 {
        self.step.h
    }

    /// Weights wⱼ(θ) of the stages in y(θ) = y₀ + h·Σ wⱼ·kⱼ.
    #[inline(always)]
    fn weights(theta: f64) -> [f64; STAGES] {
        use tableau::{A, D};
        let phi = dense_basis(theta);
        let mut w = [0.0; STAGES];
        // r₀ = h·Σ bⱼkⱼ, r₁ = h·k₀ − r₀, r₂ = r₀ − h·k₁₂ − r₁ = 2·r₀ − h·(k₀ + k₁₂).
        let on_b = phi[0] - phi[1] + 2.0 * phi[2];
        for &(j, b) in fixed_row!(A[END]) {
            w[j] += on_b * b;
        }
        w[0] += phi[1] - phi[2];
        w[END] -= phi[2];
        // Row by row with constant indices, so that the sparse rows unroll.
        macro_rules! rows {
            ($($m:literal)*) => {$(
                for &(j, d) in fixed_row!(D[$m]) {
                    w[j] += phi[3 + $m] * d;
                }
            )*};
        }
        rows!(0 1 2 3);
        w
    }

    /// The dense-output state at fraction `theta` ∈ [0, 1] of the step.
    // Index loops: the zipped iterators cost ≈ 160 instructions more per call (callgrind).
    #[allow(clippy::needless_range_loop)]
    pub fn state(&self, theta: f64) -> [f64; N] {
        let w = Self::weights(theta);
        let step = self.step;
        // Stages 1–4 carry no weight in the solution or the dense output (w = 0 there).
        let mut sum = step.k[0].map(|k| w[0] * k);
        for j in 5..STAGES {
            for i in 0..N {
                sum[i] += w[j] * step.k[j][i];
            }
        }
        std::array::from_fn(|i| step.y0[i] + step.h * sum[i])
    }

    /// Component `i` of the dense output at fraction `theta` ∈ [0, 1] of the step (the tests
    /// check the dense output by it).
    #[cfg(test)]
    pub(crate) fn component(&self, i: usize, theta: f64) -> f64 {
        let r = self.coefficients(i);
        self.step.y0[i] + dense_basis(theta).iter().zip(&r).map(|(p, r)| p * r).sum::<f64>()
    }

    /// The coefficients r₀ … r₆ of component `i`.
    fn coefficients(&self, i: usize) -> [f64; 7] {
        use tableau::D;
        let (step, h) = (self.step, self.step.h);
        let difference = step.y1[i] - step.y0[i];
        let start = h * step.k[0][i] - difference;
        let mut r = [difference, start, difference - h * step.k[END][i] - start, 0.0, 0.0, 0.0, 0.0];
        macro_rules! rows {
            ($($m:literal)*) => {$(
                let row = fixed_row!(D[$m]);
                let mut sum = row[0].1 * step.k[row[0].0][i];
                for &(j, d) in &row[1..] {
                    sum += d * step.k[j][i];
                }
                r[3 + $m] = h * sum;
            )*};
        }
        rows!(0 1 2 3);
        r
    }

    /// The fraction of the step where component `i` falls through `target` (it starts above and
    /// ends at or below it): safeguarded Newton on the polynomial from the linear guess, to
    /// 1e-14 in θ. `None` if the component does not cross or is not finite.
    pub fn crossing(&self, i: usize, target: f64) -> Option<f64> {
        let r = self.coefficients(i);
        let start = self.step.y0[i] - target;
        // Value and derivative in θ of the nested form, from the inside out.
        let value = |theta: f64| -> (f64, f64) {
            let t1 = 1.0 - theta;
            let (mut v, mut dv) = (r[6], 0.0);
            (v, dv) = (r[5] + theta * v, v + theta * dv);
            (v, dv) = (r[4] + t1 * v, t1 * dv - v);
            (v, dv) = (r[3] + theta * v, v + theta * dv);
            (v, dv) = (r[2] + t1 * v, t1 * dv - v);
            (v, dv) = (r[1] + theta * v, v + theta * dv);
            (v, dv) = (r[0] + t1 * v, t1 * dv - v);
            (start + theta * v, v + theta * dv)
        };
        let end = value(1.0).0;
        if !(start > 0.0 && end <= 0.0 && end.is_finite()) {
            return if start == 0.0 { Some(0.0) } else { None };
        }
        let (mut low, mut high) = (0.0, 1.0);
        let mut theta = (start / (start - end)).clamp(0.0, 1.0);
        for _ in 0..60 {
            let (g, dg) = value(theta);
            if !g.is_finite() {
                return None;
            }
            if g == 0.0 {
                return Some(theta);
            }
            if g > 0.0 {
                low = theta;
            } else {
                high = theta;
            }
            let newton = theta - g / dg;
            let next = if newton > low && newton < high { newton } else { 0.5 * (low + high) };
            if (next - theta).abs() <= 1e-14 || high - low <= 1e-14 {
                return Some(next);
            }
            theta = next;
        }
        Some(0.5 * (low + high))
    }
}

/// y + h·Σ a_j·k_j over a row whose last entry is the stage `last` just computed, as
/// (y + h·Σ_head a_j·k_j) + (h·a_last)·last: the head's sum is ready while `last` is being
/// computed, so only one multiply and add wait for it (the solve is bound by that chain); with
/// `WIDE`, one fused multiply-add.
#[inline(always)]
fn combine<const WIDE: bool, const N: usize, const K: usize, const M: usize>(
    y: &[f64; N],
    h: f64,
    k: &[[f64; N]; K],
    (head, a_last): (&[(usize, f64); M], f64),
    last: &[f64; N],
) -> [f64; N] {
    let sum = weighted::<WIDE, N, K, M>(k, head);
    let h_last = h * a_last;
    std::array::from_fn(|i| crate::numerics::mul_add::<WIDE>(h_last, last[i], y[i] + h * sum[i]))
}

/// Whether the steps take the AVX2 stage sums of [`weighted_avx2`] and fused multiply-adds: the
/// CPU has AVX2 and FMA (detected once, cached by the standard library) and the scalar path is
/// not forced ([`scalar_forced`]).
#[cfg(target_arch = "x86_64")]
#[inline(always)]
fn wide() -> bool {
    std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma") && !scalar_forced()
}

/// Whether the environment variable `STRATOTETHER_SCALAR` is set to `1` (read once): every step
/// then takes the scalar path whatever the CPU, so results on any machine can be compared with
/// those of a CPU without AVX2 and FMA, which agree only to rounding with the wide path. CI runs
/// the docs/model.md §10 reference tests both ways.
pub fn scalar_forced() -> bool {
    static FORCED: std::sync::OnceLock<bool> = std::sync::OnceLock::new();
    *FORCED.get_or_init(|| std::env::var("STRATOTETHER_SCALAR").is_ok_and(|v| v.trim() == "1"))
}

/// f(s, y) by [`OdeSystem::derivative_fused`] in a `WIDE` step, else by
/// [`OdeSystem::derivative`].
#[inline(always)]
fn evaluate<const WIDE: bool, const N: usize, S: OdeSystem<N>>(system: &S, s: f64, y: &[f64; N]) -> [f64; N] {
    if WIDE {
        system.derivative_fused(s, y)
    } else {
        system.derivative(s, y)
    }
}

/// Σ a_j·k_j over the sparse `row`; `WIDE`: in AVX2 lanes (only where the CPU has AVX2).
#[inline(always)]
fn weighted<const WIDE: bool, const N: usize, const K: usize, const M: usize>(
    k: &[[f64; N]; K],
    row: &[(usize, f64); M],
) -> [f64; N] {
    #[cfg(target_arch = "x86_64")]
    if WIDE {
        // SAFETY: `WIDE` is set only in functions compiled for AVX2 and called where it was detected.
        return unsafe { weighted_avx2(k, row) };
    }
    let mut sum = [0.0; N];
    for &(j, a) in row {
        for i in 0..N {
            sum[i] += a * k[j][i];
        }
    }
    sum
}

/// Stores a derivative into its stage row; `WIDE`: as 4- and 2-lane vector stores built from
/// registers, so that the vector loads of the stage sums forward from them (a vector load of
/// four separate scalar stores waits for them to reach the cache).
#[inline(always)]
fn store<const WIDE: bool, const N: usize>(row: &mut [f64; N], d: [f64; N]) {
    #[cfg(target_arch = "x86_64")]
    if WIDE {
        // SAFETY: as in `weighted`.
        unsafe { store_avx2(row, d) };
        return;
    }
    *row = d;
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[inline]
fn store_avx2<const N: usize>(row: &mut [f64; N], d: [f64; N]) {
    use std::arch::x86_64::*;
    let mut i = 0;
    while i + 4 <= N {
        let v = _mm256_set_pd(d[i + 3], d[i + 2], d[i + 1], d[i]);
        // SAFETY: i + 4 ≤ N.
        unsafe { _mm256_storeu_pd(row.as_mut_ptr().add(i), v) };
        i += 4;
    }
    while i + 2 <= N {
        let v = _mm_set_pd(d[i + 1], d[i]);
        // SAFETY: i + 2 ≤ N.
        unsafe { _mm_storeu_pd(row.as_mut_ptr().add(i), v) };
        i += 2;
    }
    while i < N {
        row[i] = d[i];
        i += 1;
    }
}

/// [`weighted`] four and two components at a time: the same products and sums in the same
/// order as the scalar loop (no fused multiply-add), so the results are bit for bit the same.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[inline]
fn weighted_avx2<const N: usize, const K: usize, const M: usize>(
    k: &[[f64; N]; K],
    row: &[(usize, f64); M],
) -> [f64; N] {
    use std::arch::x86_64::*;
    let mut sum = [0.0; N];
    let mut i = 0;
    while i + 4 <= N {
        let mut acc = _mm256_setzero_pd();
        for &(j, a) in row {
            // SAFETY: i + 4 ≤ N, so four values of the row k[j] are read.
            let kj = unsafe { _mm256_loadu_pd(k[j].as_ptr().add(i)) };
            acc = _mm256_add_pd(acc, _mm256_mul_pd(_mm256_set1_pd(a), kj));
        }
        // SAFETY: as above, four values of `sum` written.
        unsafe { _mm256_storeu_pd(sum.as_mut_ptr().add(i), acc) };
        i += 4;
    }
    while i + 2 <= N {
        let mut acc = _mm_setzero_pd();
        for &(j, a) in row {
            // SAFETY: i + 2 ≤ N.
            let kj = unsafe { _mm_loadu_pd(k[j].as_ptr().add(i)) };
            acc = _mm_add_pd(acc, _mm_mul_pd(_mm_set1_pd(a), kj));
        }
        // SAFETY: i + 2 ≤ N.
        unsafe { _mm_storeu_pd(sum.as_mut_ptr().add(i), acc) };
        i += 2;
    }
    while i < N {
        for &(j, a) in row {
            sum[i] += a * k[j][i];
        }
        i += 1;
    }
    sum
}

/// Safety factor of the step-size controller.
const SAFETY: f64 = 0.9;
/// Largest growth of the step in one go (Hairer's default for DOP853).
const MAX_GROWTH: f64 = 6.0;
/// Largest shrink of the step in one go (Hairer's default for DOP853).
const MAX_SHRINK: f64 = 1.0 / 3.0;
/// Largest shrink after a rejected attempt: the eighth-order estimate is trusted further down
/// than Hairer's 1/3, so that a step far too long (entering a rough piece) is not retried
/// several times.
const MAX_SHRINK_REJECTED: f64 = 0.1;

/// err^(−1/8), the controller's factor for an eighth-order error: three square roots instead of
/// a `powf`.
#[inline]
fn inverse_eighth_root(err: f64) -> f64 {
    1.0 / err.sqrt().sqrt().sqrt()
}

/// The adaptive DOP853 stepper: tolerances, the step size to try next and the last accepted
/// step (kept in place for its dense output).
#[derive(Debug, Clone)]
pub struct Dop853<const N: usize> {
    tolerances: Tolerances,
    next_step: f64,
    step: Step<N>,
    evaluations: usize,
}

impl<const N: usize> Dop853<N> {
    /// A stepper with `tolerances`, trying `initial_step` first.
    pub fn new(tolerances: Tolerances, initial_step: f64) -> Self {
        let step = Step { s0: 0.0, h: 0.0, y0: [0.0; N], y1: [0.0; N], k: [[0.0; N]; STAGES] };
        Self { tolerances, next_step: initial_step, step, evaluations: 0 }
    }

    /// Derivative evaluations made so far (all attempts and dense outputs).
    pub fn evaluations(&self) -> usize {
        self.evaluations
    }

    /// The last accepted step.
    pub fn step(&self) -> &Step<N> {
        &self.step
    }

    /// Takes one accepted step from (s, y), where `dy` = f(s, y), of at most `max_step`; it is
    /// then [`step`](Self::step).
    pub fn advance<S: OdeSystem<N>>(
        &mut self,
        system: &S,
        s: f64,
        y: &[f64; N],
        dy: &[f64; N],
        max_step: f64,
    ) -> Result<&Step<N>, OdeError> {
        let mut h = self.next_step.min(max_step);
        let mut rejected = false;
        loop {
            let min_step = 1e-12 * s.abs().max(1.0);
            if h.is_nan() || h <= min_step {
                return Err(OdeError::StepUnderflow { s, step: h });
            }
            let err = self.attempt(system, s, y, dy, h);
            let finite = err.is_finite() && self.step.y1.iter().all(|v| v.is_finite());
            if finite && err <= 1.0 {
                let growth = if err == 0.0 {
                    MAX_GROWTH
                } else {
                    (SAFETY * inverse_eighth_root(err)).clamp(MAX_SHRINK, MAX_GROWTH)
                };
                let growth = if rejected { growth.min(1.0) } else { growth };
                // A step cut short by `max_step` says nothing about the step the controller wants.
                self.next_step = if h < self.next_step { self.next_step.max(h * growth) } else { h * growth };
                return Ok(&self.step);
            }
            rejected = true;
            let shrink =
                if finite { (SAFETY * inverse_eighth_root(err)).clamp(MAX_SHRINK_REJECTED, 1.0) } else { MAX_SHRINK };
            h *= shrink;
            self.next_step = h;
        }
    }

    /// One step of exactly `h` from (s, y) with derivative `dy`, without error control (for tests
    /// of the method's order).
    #[cfg(test)]
    pub(crate) fn exact_step<S: OdeSystem<N>>(
        &mut self,
        system: &S,
        s: f64,
        y: &[f64; N],
        dy: &[f64; N],
        h: f64,
    ) -> &Step<N> {
        self.attempt(system, s, y, dy, h);
        &self.step
    }

    /// One Runge–Kutta step of `h` into [`Self::step`]; returns its error norm (≤ 1: accepted).
    /// On a CPU with AVX2 the stage sums run four and two components at a time ([`wide`]).
    fn attempt<S: OdeSystem<N>>(&mut self, system: &S, s: f64, y: &[f64; N], dy: &[f64; N], h: f64) -> f64 {
        #[cfg(target_arch = "x86_64")]
        if wide() {
            // SAFETY: the CPU has AVX2.
            return unsafe { self.attempt_avx2(system, s, y, dy, h) };
        }
        self.attempt_body::<false, S>(system, s, y, dy, h)
    }

    /// [`attempt`](Self::attempt) compiled for AVX2 (the right-hand side inlined into it too).
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    fn attempt_avx2<S: OdeSystem<N>>(&mut self, system: &S, s: f64, y: &[f64; N], dy: &[f64; N], h: f64) -> f64 {
        self.attempt_body::<true, S>(system, s, y, dy, h)
    }

    #[inline(always)]
    fn attempt_body<const WIDE: bool, S: OdeSystem<N>>(
        &mut self,
        system: &S,
        s: f64,
        y: &[f64; N],
        dy: &[f64; N],
        h: f64,
    ) -> f64 {
        use tableau::{A, B3, C, E5};
        let step = &mut self.step;
        store::<WIDE, N>(&mut step.k[0], *dy);
        let mut last = *dy;
        // Written out stage by stage so that every sparse row is a constant the compiler unrolls.
        macro_rules! stages {
            ($($i:literal)*) => {$(
                let state = combine::<WIDE, N, STAGES, _>(y, h, &step.k, split_row!(A[$i]), &last);
                last = evaluate::<WIDE, N, S>(system, s + C[$i] * h, &state);
                store::<WIDE, N>(&mut step.k[$i], last);
            )*};
        }
        stages!(1 2 3 4 5 6 7 8 9 10 11);
        step.y1 = combine::<WIDE, N, STAGES, _>(y, h, &step.k, split_row!(A[END]), &last);
        store::<WIDE, N>(&mut step.k[END], evaluate::<WIDE, N, S>(system, s + h, &step.y1));
        step.s0 = s;
        step.h = h;
        step.y0 = *y;
        self.evaluations += 12;

        // Hairer's estimate: the fifth-order difference, scaled down where the third-order one
        // says the fifth overestimates (err₅²/√(err₅² + 0.01·err₃²)).
        let increment = weighted::<WIDE, N, STAGES, _>(&step.k, fixed_row!(A[END]));
        let fifth = weighted::<WIDE, N, STAGES, _>(&step.k, &E5);
        let third = weighted::<WIDE, N, STAGES, _>(&step.k, &B3);
        let (mut sum5, mut sum3) = (0.0, 0.0);
        for i in 0..N {
            let scale = self.tolerances.absolute + self.tolerances.relative * y[i].abs().max(step.y1[i].abs());
            sum5 += (fifth[i] / scale).powi(2);
            sum3 += ((increment[i] - third[i]) / scale).powi(2);
        }
        let denominator = sum5 + 0.01 * sum3;
        let denominator = if denominator > 0.0 { denominator } else { 1.0 };
        h.abs() * sum5 / (N as f64 * denominator).sqrt()
    }

    /// Computes the three stages of the last accepted step's dense output (three derivative
    /// evaluations), after which [`dense`](Self::dense) may be called.
    pub fn extend<S: OdeSystem<N>>(&mut self, system: &S) {
        #[cfg(target_arch = "x86_64")]
        if wide() {
            // SAFETY: the CPU has AVX2.
            return unsafe { self.extend_avx2(system) };
        }
        self.extend_body::<false, S>(system)
    }

    /// [`extend`](Self::extend) compiled for AVX2.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    fn extend_avx2<S: OdeSystem<N>>(&mut self, system: &S) {
        self.extend_body::<true, S>(system)
    }

    #[inline(always)]
    fn extend_body<const WIDE: bool, S: OdeSystem<N>>(&mut self, system: &S) {
        use tableau::{A, C};
        let step = &mut self.step;
        let (s, h, y0) = (step.s0, step.h, step.y0);
        let mut last = step.k[END];
        macro_rules! stages {
            ($($i:literal)*) => {$(
                let state = combine::<WIDE, N, STAGES, _>(&y0, h, &step.k, split_row!(A[$i]), &last);
                last = evaluate::<WIDE, N, S>(system, s + C[$i] * h, &state);
                store::<WIDE, N>(&mut step.k[$i], last);
            )*};
        }
        stages!(13 14 15);
        self.evaluations += 3;
    }

    /// The dense output of the last accepted step; call [`extend`](Self::extend) first.
    pub fn dense(&self) -> Dense<'_, N> {
        Dense { step: &self.step }
    }
}

/// The DOP853 tableau (Hairer, Nørsett & Wanner; the constants of their `dop853` code), digit for
/// digit as published. Stages are numbered from 0: stage 12 is f at the step's end, stages
/// 13–15 serve the dense output only.
#[allow(clippy::excessive_precision)]
mod tableau {
    /// Nodes c of the sixteen stages.
    pub const C: [f64; 16] = [
        0.0,
        0.526001519587677318785587544488e-01,
        0.789002279381515978178381316732e-01,
        0.118350341907227396726757197510,
        0.281649658092772603273242802490,
        0.333333333333333333333333333333,
        0.25,
        0.307692307692307692307692307692,
        0.651282051282051282051282051282,
        0.6,
        0.857142857142857142857142857142,
        1.0,
        1.0,
        0.1,
        0.2,
        0.777777777777777777777777777778,
    ];

    /// Row i of the stage matrix: the (j, a_ij) with a_ij ≠ 0. Row 12 holds the weights b of the
    /// eighth-order solution (its stage is f at the end of the step).
    pub const A: [&[(usize, f64)]; 16] = [
        &[],
        &[(0, 5.26001519587677318785587544488e-2)],
        &[(0, 1.97250569845378994544595329183e-2), (1, 5.91751709536136983633785987549e-2)],
        &[(0, 2.95875854768068491816892993775e-2), (2, 8.87627564304205475450678981324e-2)],
        &[
            (0, 2.41365134159266685502369798665e-1),
            (2, -8.84549479328286085344864962717e-1),
            (3, 9.24834003261792003115737966543e-1),
        ],
        &[
            (0, 3.7037037037037037037037037037e-2),
            (3, 1.70828608729473871279604482173e-1),
            (4, 1.25467687566822425016691814123e-1),
        ],
        &[
            (0, 3.7109375e-2),
            (3, 1.70252211019544039314978060272e-1),
            (4, 6.02165389804559606850219397283e-2),
            (5, -1.7578125e-2),
        ],
        &[
            (0, 3.70920001185047927108779319836e-2),
            (3, 1.70383925712239993810214054705e-1),
            (4, 1.07262030446373284651809199168e-1),
            (5, -1.53194377486244017527936158236e-2),
            (6, 8.27378916381402288758473766002e-3),
        ],
        &[
            (0, 6.24110958716075717114429577812e-1),
            (3, -3.36089262944694129406857109825),
            (4, -8.68219346841726006818189891453e-1),
            (5, 2.75920996994467083049415600797e1),
            (6, 2.01540675504778934086186788979e1),
            (7, -4.34898841810699588477366255144e1),
        ],
        &[
            (0, 4.77662536438264365890433908527e-1),
            (3, -2.48811461997166764192642586468),
            (4, -5.90290826836842996371446475743e-1),
            (5, 2.12300514481811942347288949897e1),
            (6, 1.52792336328824235832596922938e1),
            (7, -3.32882109689848629194453265587e1),
            (8, -2.03312017085086261358222928593e-2),
        ],
        &[
            (0, -9.3714243008598732571704021658e-1),
            (3, 5.18637242884406370830023853209),
            (4, 1.09143734899672957818500254654),
            (5, -8.14978701074692612513997267357),
            (6, -1.85200656599969598641566180701e1),
            (7, 2.27394870993505042818970056734e1),
            (8, 2.49360555267965238987089396762),
            (9, -3.0467644718982195003823669022),
        ],
        &[
            (0, 2.27331014751653820792359768449),
            (3, -1.05344954667372501984066689879e1),
            (4, -2.00087205822486249909675718444),
            (5, -1.79589318631187989172765950534e1),
            (6, 2.79488845294199600508499808837e1),
            (7, -2.85899827713502369474065508674),
            (8, -8.87285693353062954433549289258),
            (9, 1.23605671757943030647266201528e1),
            (10, 6.43392746015763530355970484046e-1),
        ],
        &[
            (0, 5.42937341165687622380535766363e-2),
            (5, 4.45031289275240888144113950566),
            (6, 1.89151789931450038304281599044),
            (7, -5.8012039600105847814672114227),
            (8, 3.1116436695781989440891606237e-1),
            (9, -1.52160949662516078556178806805e-1),
            (10, 2.01365400804030348374776537501e-1),
            (11, 4.47106157277725905176885569043e-2),
        ],
        &[
            (0, 5.61675022830479523392909219681e-2),
            (6, 2.53500210216624811088794765333e-1),
            (7, -2.46239037470802489917441475441e-1),
            (8, -1.24191423263816360469010140626e-1),
            (9, 1.5329179827876569731206322685e-1),
            (10, 8.20105229563468988491666602057e-3),
            (11, 7.56789766054569976138603589584e-3),
            (12, -8.298e-3),
        ],
        &[
            (0, 3.18346481635021405060768473261e-2),
            (5, 2.83009096723667755288322961402e-2),
            (6, 5.35419883074385676223797384372e-2),
            (7, -5.49237485713909884646569340306e-2),
            (10, -1.08347328697249322858509316994e-4),
            (11, 3.82571090835658412954920192323e-4),
            (12, -3.40465008687404560802977114492e-4),
            (13, 1.41312443674632500278074618366e-1),
        ],
        &[
            (0, -4.28896301583791923408573538692e-1),
            (5, -4.69762141536116384314449447206),
            (6, 7.68342119606259904184240953878),
            (7, 4.06898981839711007970213554331),
            (8, 3.56727187455281109270669543021e-1),
            (12, -1.39902416515901462129418009734e-3),
            (13, 2.9475147891527723389556272149),
            (14, -9.15095847217987001081870187138),
        ],
    ];

    /// Weights of the difference between the eighth- and the fifth-order solution.
    pub const E5: [(usize, f64); 8] = [
        (0, 0.1312004499419488073250102996e-1),
        (5, -0.1225156446376204440720569753e1),
        (6, -0.4957589496572501915214079952),
        (7, 0.1664377182454986536961530415e1),
        (8, -0.3503288487499736816886487290),
        (9, 0.3341791187130174790297318841),
        (10, 0.8192320648511571246570742613e-1),
        (11, -0.2235530786388629525884427845e-1),
    ];

    /// Weights of the third-order solution (its difference to the eighth-order one is the second
    /// error estimate).
    pub const B3: [(usize, f64); 3] = [
        (0, 0.244094488188976377952755905512),
        (8, 0.733846688281611857341361741547),
        (11, 0.220588235294117647058823529412e-1),
    ];

    /// The four highest coefficient rows of the dense output, over stages 0–15.
    pub const D: [&[(usize, f64)]; 4] = [
        &[
            (0, -0.84289382761090128651353491142e1),
            (5, 0.56671495351937776962531783590),
            (6, -0.30689499459498916912797304727e1),
            (7, 0.23846676565120698287728149680e1),
            (8, 0.21170345824450282767155149946e1),
            (9, -0.87139158377797299206789907490),
            (10, 0.22404374302607882758541771650e1),
            (11, 0.63157877876946881815570249290),
            (12, -0.88990336451333310820698117400e-1),
            (13, 0.18148505520854727256656404962e2),
            (14, -0.91946323924783554000451984436e1),
            (15, -0.44360363875948939664310572000e1),
        ],
        &[
            (0, 0.10427508642579134603413151009e2),
            (5, 0.24228349177525818288430175319e3),
            (6, 0.16520045171727028198505394887e3),
            (7, -0.37454675472269020279518312152e3),
            (8, -0.22113666853125306036270938578e2),
            (9, 0.77334326684722638389603898808e1),
            (10, -0.30674084731089398182061213626e2),
            (11, -0.93321305264302278729567221706e1),
            (12, 0.15697238121770843886131091075e2),
            (13, -0.31139403219565177677282850411e2),
            (14, -0.93529243588444783865713862664e1),
            (15, 0.35816841486394083752465898540e2),
        ],
        &[
            (0, 0.19985053242002433820987653617e2),
            (5, -0.38703730874935176555105901742e3),
            (6, -0.18917813819516756882830838328e3),
            (7, 0.52780815920542364900561016686e3),
            (8, -0.11573902539959630126141871134e2),
            (9, 0.68812326946963000169666922661e1),
            (10, -0.10006050966910838403183860980e1),
            (11, 0.77771377980534432092869265740),
            (12, -0.27782057523535084065932004339e1),
            (13, -0.60196695231264120758267380846e2),
            (14, 0.84320405506677161018159903784e2),
            (15, 0.11992291136182789328035130030e2),
        ],
        &[
            (0, -0.25693933462703749003312586129e2),
            (5, -0.15418974869023643374053993627e3),
            (6, -0.23152937917604549567536039109e3),
            (7, 0.35763911791061412378285349910e3),
            (8, 0.93405324183624310003907691704e2),
            (9, -0.37458323136451633156875139351e2),
            (10, 0.10409964950896230045147246184e3),
            (11, 0.29840293426660503123344363579e2),
            (12, -0.43533456590011143754432175058e2),
            (13, 0.96324553959188282948394950600e2),
            (14, -0.39177261675615439165231486172e2),
            (15, -0.14972683625798562581422125276e3),
        ],
    ];
}

#[cfg(test)]
mod tests {
    use super::tableau::{A, B3, C, D, E5};
    use super::*;
    use approx::assert_relative_eq;

    /// The AVX2 stage sums equal the scalar ones bit for bit, for every row of the tableau and
    /// state sizes with a four-lane, a two-lane and a one-lane tail.
    #[cfg(target_arch = "x86_64")]
    #[test]
    fn wide_stage_sums_are_bit_identical_to_the_scalar_ones() {
        fn check<const N: usize>() {
            // Values of many magnitudes and both signs (a fixed linear congruential sequence).
            let mut seed = 0x2545_f491_4f6c_dd1d_u64;
            let k: [[f64; N]; STAGES] = std::array::from_fn(|_| {
                std::array::from_fn(|_| {
                    seed = seed.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1_442_695_040_888_963_407);
                    let unit = (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
                    unit * 10f64.powi((seed % 13) as i32 - 6)
                })
            });
            macro_rules! compare {
                ($row:expr, $name:expr) => {
                    let row = $row;
                    let scalar = weighted::<false, N, STAGES, _>(&k, row);
                    // SAFETY: only where the CPU has AVX2 (checked below).
                    let wide = unsafe { weighted_avx2(&k, row) };
                    assert_eq!(wide.map(f64::to_bits), scalar.map(f64::to_bits), "row {}, N = {}", $name, N);
                };
            }
            macro_rules! rows {
                ($($i:literal)*) => {$( compare!(fixed_row!(A[$i]), $i); compare!(split_row!(A[$i]).0, $i); )*};
            }
            rows!(1 2 3 4 5 6 7 8 9 10 11 12 13 14 15);
            compare!(&E5, "E5");
            compare!(&B3, "B3");
        }
        if !wide() {
            return;
        }
        check::<6>();
        check::<7>();
        check::<3>();
    }

    /// A step on a CPU with AVX2 and FMA (fused newest stage, `derivative_fused`) and the
    /// scalar step agree to rounding: on the nonlinear pair over a long step, to 1e-14 of the
    /// state, error estimate included; and the fused derivative is the one called.
    #[cfg(target_arch = "x86_64")]
    #[test]
    fn a_wide_step_agrees_with_the_scalar_step_to_rounding() {
        /// Nonlinear, with a fused derivative that says it was called.
        struct Fused(std::cell::Cell<usize>);
        impl OdeSystem<2> for Fused {
            fn derivative(&self, s: f64, y: &[f64; 2]) -> [f64; 2] {
                Nonlinear.derivative(s, y)
            }
            fn derivative_fused(&self, s: f64, y: &[f64; 2]) -> [f64; 2] {
                self.0.set(self.0.get() + 1);
                [y[0].mul_add(y[0], 1.0), y[1] * s.cos()]
            }
        }
        if !wide() {
            return;
        }
        let system = Fused(std::cell::Cell::new(0));
        let (s0, y0) = (0.1, nonlinear_exact(0.1));
        let dy0 = system.derivative(s0, &y0);
        let tolerances = Tolerances { relative: 1e-10, absolute: 1e-12 };
        let mut scalar = Dop853::<2>::new(tolerances, 0.3);
        let mut wide_stepper = scalar.clone();
        let scalar_err = scalar.attempt_body::<false, _>(&system, s0, &y0, &dy0, 0.3);
        assert_eq!(system.0.get(), 0);
        // SAFETY: the CPU has AVX2 and FMA (checked above).
        let wide_err = unsafe { wide_stepper.attempt_avx2(&system, s0, &y0, &dy0, 0.3) };
        assert_eq!(system.0.get(), 12);
        for i in 0..2 {
            let (a, b) = (scalar.step.y1[i], wide_stepper.step.y1[i]);
            assert!((a - b).abs() <= 1e-14 * a.abs(), "y1[{i}]: {a} vs {b}");
        }
        assert!((scalar_err - wide_err).abs() <= 1e-6 * scalar_err, "{scalar_err} vs {wide_err}");
    }

    /// y'' = −y as a first-order system: y = (sin s, cos s).
    struct Oscillator;
    impl OdeSystem<2> for Oscillator {
        fn derivative(&self, _s: f64, y: &[f64; 2]) -> [f64; 2] {
            [y[1], -y[0]]
        }
    }

    /// A nonlinear, non-autonomous pair: y₀ = tan s (y₀' = 1 + y₀²), y₁ = exp(sin s) (y₁' = y₁·cos s).
    struct Nonlinear;
    impl OdeSystem<2> for Nonlinear {
        fn derivative(&self, s: f64, y: &[f64; 2]) -> [f64; 2] {
            [1.0 + y[0] * y[0], y[1] * s.cos()]
        }
    }
    fn nonlinear_exact(s: f64) -> [f64; 2] {
        [s.tan(), s.sin().exp()]
    }

    /// y' = p'(s) for the polynomial p(s) = Σ sᵈ, d ≤ `degree`.
    struct Polynomial {
        degree: i32,
    }
    impl Polynomial {
        fn value(&self, s: f64) -> f64 {
            (0..=self.degree).map(|d| s.powi(d)).sum()
        }
    }
    impl OdeSystem<1> for Polynomial {
        fn derivative(&self, s: f64, _y: &[f64; 1]) -> [f64; 1] {
            [(1..=self.degree).map(|d| d as f64 * s.powi(d - 1)).sum()]
        }
    }

    fn row_sum(row: &[(usize, f64)], power: i32) -> f64 {
        row.iter().map(|&(j, a)| a * C[j].powi(power)).sum()
    }

    #[test]
    fn tableau_satisfies_its_order_conditions() {
        // Each stage's node is the sum of its row (c_i = Σ a_ij).
        for (i, row) in A.iter().enumerate().skip(1) {
            assert_relative_eq!(row_sum(row, 0), C[i], epsilon = 1e-14);
        }
        // The weights integrate sᵠ⁻¹ exactly up to q = 8 (quadrature conditions of order 8) …
        for q in 1..=8 {
            assert_relative_eq!(row_sum(A[12], q - 1), 1.0 / q as f64, epsilon = 1e-14);
        }
        // … and the first tree conditions beyond the bushy ones: Σ bᵢ aᵢⱼ cⱼ = 1/6, Σ bᵢ aᵢⱼ cⱼ² = 1/12,
        // Σ bᵢ cᵢ aᵢⱼ cⱼ = 1/8, Σ bᵢ aᵢⱼ aⱼₖ cₖ = 1/24.
        let inner = |power: i32| -> Vec<f64> { A.iter().map(|row| row_sum(row, power)).collect() };
        let (ac, ac2) = (inner(1), inner(2));
        let aac: Vec<f64> = A.iter().map(|row| row.iter().map(|&(j, a)| a * ac[j]).sum()).collect();
        let b = A[12];
        let sum = |f: &dyn Fn(usize) -> f64| -> f64 { b.iter().map(|&(i, w)| w * f(i)).sum() };
        assert_relative_eq!(sum(&|i| ac[i]), 1.0 / 6.0, epsilon = 1e-14);
        assert_relative_eq!(sum(&|i| ac2[i]), 1.0 / 12.0, epsilon = 1e-14);
        assert_relative_eq!(sum(&|i| C[i] * ac[i]), 1.0 / 8.0, epsilon = 1e-14);
        assert_relative_eq!(sum(&|i| aac[i]), 1.0 / 24.0, epsilon = 1e-14);
        // The fifth-order estimate is the difference of two solutions of order ≥ 5, the third-order
        // solution integrates up to s².
        for q in 1..=5 {
            assert!(row_sum(&E5, q - 1).abs() < 1e-14, "E5, q = {q}: {}", row_sum(&E5, q - 1));
        }
        for q in 1..=3 {
            assert_relative_eq!(row_sum(&B3, q - 1), 1.0 / q as f64, epsilon = 1e-14);
        }
        assert!((row_sum(&E5, 5) - 0.0).abs() > 1e-6, "the fifth-order estimate must not vanish at q = 6");
        assert_eq!(D.len(), 4);
    }

    #[test]
    fn steps_and_dense_output_are_exact_on_polynomials() {
        // Order 8: y' of degree 7 integrates exactly over a step; the dense output of order 7
        // is exact for y' of degree 6 everywhere inside the step.
        for (degree, dense_exact) in [(8, false), (7, true)] {
            let system = Polynomial { degree };
            let (s0, h) = (0.3, 0.7);
            let y0 = [system.value(s0)];
            let mut stepper = Dop853::new(Tolerances { relative: 1e-12, absolute: 1e-12 }, h);
            let dy0 = system.derivative(s0, &y0);
            let end = stepper.exact_step(&system, s0, &y0, &dy0, h).y1[0];
            assert_relative_eq!(end, system.value(s0 + h), max_relative = 1e-14);
            stepper.extend(&system);
            let dense = stepper.dense();
            if dense_exact {
                for theta in [0.0, 0.13, 0.5, 0.77, 1.0] {
                    assert_relative_eq!(dense.component(0, theta), system.value(s0 + theta * h), max_relative = 1e-14);
                }
            }
        }
    }

    /// Largest error against the closed form after `n` fixed steps over [0, 1].
    fn fixed_step_error(n: usize) -> f64 {
        let h = 1.0 / n as f64;
        let mut stepper = Dop853::new(Tolerances { relative: 1.0, absolute: 1.0 }, h);
        let (mut s, mut y) = (0.0, nonlinear_exact(0.0));
        for _ in 0..n {
            let dy = Nonlinear.derivative(s, &y);
            y = stepper.exact_step(&Nonlinear, s, &y, &dy, h).y1;
            s += h;
        }
        let exact = nonlinear_exact(1.0);
        (y[0] - exact[0]).abs().max((y[1] - exact[1]).abs())
    }

    #[test]
    fn global_error_is_eighth_order() {
        // Halving the step divides the global error by about 2⁸ = 256.
        let (coarse, fine) = (fixed_step_error(8), fixed_step_error(16));
        assert!(fine < 1e-9, "error {fine}");
        let ratio = coarse / fine;
        assert!((180.0..360.0).contains(&ratio), "error ratio {ratio} ({coarse} → {fine})");
    }

    #[test]
    fn dense_output_is_seventh_order_inside_a_step() {
        let error = |h: f64| {
            let (s0, y0) = (0.2, nonlinear_exact(0.2));
            let mut stepper = Dop853::new(Tolerances { relative: 1.0, absolute: 1.0 }, h);
            let dy0 = Nonlinear.derivative(s0, &y0);
            stepper.exact_step(&Nonlinear, s0, &y0, &dy0, h);
            stepper.extend(&Nonlinear);
            let dense = stepper.dense();
            [0.2, 0.5, 0.9]
                .iter()
                .map(|&theta| {
                    let exact = nonlinear_exact(s0 + theta * h);
                    (dense.component(0, theta) - exact[0]).abs().max((dense.state(theta)[1] - exact[1]).abs())
                })
                .fold(0.0, f64::max)
        };
        assert!(error(0.2) < 1e-9, "error {}", error(0.2));
        // Local error O(h⁸) (order 7): halving the step divides it by 2⁸ = 256 or more (here the
        // h⁹ term still weighs in: about 570).
        let ratio = error(0.2) / error(0.1);
        assert!((200.0..1200.0).contains(&ratio), "error ratio {ratio}");
    }

    #[test]
    fn crossings_are_located_on_the_dense_output() {
        // cos s falls through 0.5 at s = π/3 inside a step from 0.9 to 1.2.
        let (s0, h) = (0.9f64, 0.3);
        let y0 = [s0.sin(), s0.cos()];
        let mut stepper = Dop853::new(Tolerances { relative: 1.0, absolute: 1.0 }, h);
        stepper.exact_step(&Oscillator, s0, &y0, &Oscillator.derivative(s0, &y0), h);
        stepper.extend(&Oscillator);
        let dense = stepper.dense();
        let theta = dense.crossing(1, 0.5).unwrap();
        assert_relative_eq!(dense.s0() + theta * dense.h(), std::f64::consts::FRAC_PI_3, epsilon = 1e-9);
        assert!((dense.component(1, theta) - 0.5).abs() < 1e-14);
        assert_relative_eq!(dense.state(theta)[1], 0.5, epsilon = 1e-14);
        // Rising, or not reaching the target: no crossing.
        assert_eq!(dense.crossing(0, 0.5), None);
        assert_eq!(dense.crossing(1, -0.5), None);
    }

    fn integrate(relative: f64, end: f64) -> ([f64; 2], usize) {
        let mut stepper = Dop853::new(Tolerances { relative, absolute: relative }, 0.1);
        let (mut s, mut y) = (0.0, [0.0, 1.0]);
        let mut dy = Oscillator.derivative(s, &y);
        let mut steps = 0;
        while s < end {
            let step = stepper.advance(&Oscillator, s, &y, &dy, end - s).unwrap();
            s = step.s0 + step.h;
            y = step.y1;
            dy = *step.dy1();
            steps += 1;
        }
        (y, steps)
    }

    #[test]
    fn matches_closed_form_and_converges() {
        let end = 10.0;
        let (coarse, coarse_steps) = integrate(1e-6, end);
        let (fine, fine_steps) = integrate(1e-11, end);
        assert!(fine_steps > coarse_steps);
        let error = |y: [f64; 2]| (y[0] - end.sin()).abs().max((y[1] - end.cos()).abs());
        assert!(error(coarse) < 1e-5, "coarse error {}", error(coarse));
        assert!(error(fine) < 1e-10, "fine error {}", error(fine));
    }

    #[test]
    fn singular_system_underflows_instead_of_hanging() {
        struct Blowup;
        impl OdeSystem<1> for Blowup {
            fn derivative(&self, _s: f64, y: &[f64; 1]) -> [f64; 1] {
                [y[0] * y[0]]
            }
        }
        let mut stepper = Dop853::new(Tolerances { relative: 1e-8, absolute: 1e-8 }, 0.1);
        let (mut s, mut y) = (0.0, [1.0]);
        let mut dy = Blowup.derivative(s, &y);
        let result = loop {
            match stepper.advance(&Blowup, s, &y, &dy, 2.0 - s) {
                Ok(step) => {
                    s = step.s0 + step.h;
                    y = step.y1;
                    dy = *step.dy1();
                }
                Err(e) => break e,
            }
        };
        // y = 1/(1 − s) blows up at s = 1.
        let OdeError::StepUnderflow { s, .. } = result;
        assert_relative_eq!(s, 1.0, epsilon = 1e-3);
    }
}
