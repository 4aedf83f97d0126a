//! The linearly implicit time step: the two-stage Rosenbrock method ROS2 on the tether's
//! block-tridiagonal Jacobian, so that the step is set by the motion to resolve (transverse waves,
//! the balloons, the payout), not by the axial wave's Courant limit.
//!
//! The state y = (r, v) of the free nodes obeys ẏ = f(y, t) = (v, M⁻¹·F(r, v, t)). ROS2 (Verwer,
//! Spee, Blom & Hundsdorfer, "A second-order Rosenbrock method applied to photochemical dispersion
//! problems", SIAM J. Sci. Comput. 20, 1999) takes, with W = I − γ·h·J and γ = 1 + 1/√2,
//!
//! ```text
//! W·k₁ = f(yₙ, tₙ),   W·k₂ = f(yₙ + h·k₁, tₙ + h) − 2·k₁,   yₙ₊₁ = yₙ + h·(3/2·k₁ + 1/2·k₂).
//! ```
//!
//! It is second order for *any* matrix J (a W-method), and L-stable with the exact Jacobian: an
//! axial mode far faster than 1/h is damped to its slow manifold in one step instead of ringing (a
//! trapezoidal step would keep it at full amplitude, alternating in sign). So J may be an
//! approximation that captures the stiff part only, which is what this module builds (OpenFAST's
//! MoorDyn and similar lumped-mass codes face the same stiffness; a linearly implicit step on the
//! line's banded Jacobian is the usual remedy):
//!
//! - per taut segment, the tension's stiffness K = (EA/l)·t·tᵀ + (T/ℓ)·(I − t·tᵀ) (axial and
//!   geometric) and damping C = (BA/l)·t·tᵀ; a segment within 10⁻⁴ of taut keeps its axial part, so
//!   that a slack segment snapping taut within a step is still treated implicitly;
//! - per segment, the normal drag's derivative in the relative wind,
//!   D = k·(|w_n|·(I − t·tᵀ) + w_n·w_nᵀ/|w_n|), k = ½·C_n·ρ·d·l, a quarter of it to each pair of
//!   its end nodes (each node takes half the load, which depends on the mean of the two velocities);
//! - per balloon, the derivative of its force in its velocity (drag and lift on the relative wind),
//!   by forward differences.
//!
//! Left out (their effect is on accuracy only, which the W-method keeps at second order): the
//! drag's dependence on the tangent and the altitude, the buoyancy's on the altitude, the change of
//! the masses within a step and the damping's dependence on the geometry.
//!
//! The forces depend on time explicitly through the payout: a segment below the middle balloon
//! grows, T = EA·(ℓ/l(t) − 1) + …, and just after the middle balloon joins the segment below it is
//! 2 m long and growing at 5 m/s, a stiff forcing. The non-autonomous form of ROS2 takes it in:
//! W·k₁ = f + γh·f_t and W·k₂ = f(yₙ + h·k₁, tₙ + h) − 2·k₁ − γh·f_t, with f_t the tensions'
//! ∂T/∂t = −EA·ℓ·l̇/l² (the wind's slow change in time is left to the stages).
//!
//! With the mass matrix M (diagonal) the 6n-dimensional stage equation reduces to one of 3n: with
//! the right-hand side g = (g_r, g_v) of a stage, (M − γh·C − γ²h²·K)·k_v = M·g_v + γh·K·g_r and
//! k_r = g_r + γh·k_v (C, K the global derivatives of F in v and r). That matrix is block
//! tridiagonal (3 × 3 blocks, node i couples with i ± 1 through their segment) and symmetric
//! positive definite but for the balloons' lift: it is factored once per step by block Gaussian
//! elimination without pivoting (the block Thomas algorithm, O(n)) and solved for both stages.

use nalgebra::{Matrix3, Vector3};

/// γ = 1 + 1/√2 of ROS2 (L-stable).
pub const GAMMA: f64 = 1.0 + std::f64::consts::FRAC_1_SQRT_2;

/// The derivatives of one segment's forces that the step treats implicitly.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SegmentJacobian {
    /// Stiffness K = ∂(T·t)/∂(r_a − r_b), N/m (symmetric).
    pub stiffness_n_m: Matrix3<f64>,
    /// Internal damping (BA/l)·t·tᵀ, N·s/m (symmetric).
    pub damping_n_s_m: Matrix3<f64>,
    /// The drag's derivative in the relative wind, N·s/m (symmetric).
    pub drag_n_s_m: Matrix3<f64>,
    /// ∂T/∂t at fixed node positions, N/s: −EA·ℓ·l̇/l² for a taut segment whose unstretched
    /// length l grows with the payout (the step's explicit time dependence, which ROS2 takes in
    /// its stages: without it a short segment growing fast lags its tension by O(h)).
    pub tension_rate_n_s: f64,
}

/// A block-tridiagonal matrix over `n` nodes with 3 × 3 blocks, symmetric off the diagonal
/// (block (i + 1, i) is the transpose of block (i, i + 1)), factored in place.
#[derive(Debug, Clone, Default)]
pub struct BlockTridiagonal {
    diagonal: Vec<Matrix3<f64>>,
    upper: Vec<Matrix3<f64>>,
    inverse: Vec<Matrix3<f64>>,
    eliminated_upper: Vec<Matrix3<f64>>,
}

impl BlockTridiagonal {
    /// A matrix of `n` zero blocks on the diagonal.
    pub fn new(n: usize) -> Self {
        Self {
            diagonal: vec![Matrix3::zeros(); n],
            upper: vec![Matrix3::zeros(); n.saturating_sub(1)],
            inverse: vec![Matrix3::zeros(); n],
            eliminated_upper: vec![Matrix3::zeros(); n.saturating_sub(1)],
        }
    }

    /// The diagonal blocks, to fill.
    pub fn diagonal_mut(&mut self) -> &mut [Matrix3<f64>] {
        &mut self.diagonal
    }

    /// The blocks (i, i + 1), to fill.
    pub fn upper_mut(&mut self) -> &mut [Matrix3<f64>] {
        &mut self.upper
    }

    /// Block Gaussian elimination (no pivoting): false if a pivot block is singular.
    pub fn factor(&mut self) -> bool {
        let n = self.diagonal.len();
        for i in 0..n {
            let mut pivot = self.diagonal[i];
            if i > 0 {
                pivot -= self.upper[i - 1].transpose() * self.eliminated_upper[i - 1];
            }
            let Some(inverse) = pivot.try_inverse() else { return false };
            self.inverse[i] = inverse;
            if i + 1 < n {
                self.eliminated_upper[i] = inverse * self.upper[i];
            }
        }
        true
    }

    /// Solves the factored system for the right-hand side `b`, in place.
    pub fn solve(&self, b: &mut [Vector3<f64>]) {
        let n = self.diagonal.len();
        for i in 0..n {
            let mut x = b[i];
            if i > 0 {
                x -= self.upper[i - 1].transpose() * b[i - 1];
            }
            b[i] = self.inverse[i] * x;
        }
        for i in (0..n.saturating_sub(1)).rev() {
            let next = b[i + 1];
            b[i] -= self.eliminated_upper[i] * next;
        }
    }
}

/// K·x for the tether's global stiffness K = ∂F/∂r: (K·x)ᵢ = K_{i−1}·(x_{i−1} − xᵢ) +
/// Kᵢ·(x_{i+1} − xᵢ) over the segments' stiffnesses (segment j joins nodes j and j + 1); `x` holds
/// every node (fixed ones zero), `out` receives every node.
pub fn stiffness_times(jacobians: &[SegmentJacobian], x: &[Vector3<f64>], out: &mut [Vector3<f64>]) {
    for o in out.iter_mut() {
        *o = Vector3::zeros();
    }
    for (j, jac) in jacobians.iter().enumerate() {
        let pull = jac.stiffness_n_m * (x[j + 1] - x[j]);
        out[j] += pull;
        out[j + 1] -= pull;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_block_thomas_solve_inverts_a_block_tridiagonal_matrix() {
        // A symmetric positive definite chain of 5 blocks; compare with a dense solve.
        let n = 5;
        let mut m = BlockTridiagonal::new(n);
        let block = |s: f64| Matrix3::new(4.0 + s, 0.3, 0.1, 0.3, 5.0, 0.2 * s, 0.1, 0.2 * s, 6.0);
        for (i, d) in m.diagonal_mut().iter_mut().enumerate() {
            *d = block(i as f64);
        }
        for (i, u) in m.upper_mut().iter_mut().enumerate() {
            *u = Matrix3::new(-1.0, 0.2, 0.0, 0.1 * i as f64, -1.5, 0.3, 0.0, 0.1, -0.5);
        }
        let dense = {
            let mut a = nalgebra::DMatrix::<f64>::zeros(3 * n, 3 * n);
            for i in 0..n {
                a.view_mut((3 * i, 3 * i), (3, 3)).copy_from(&block(i as f64));
                if i + 1 < n {
                    let u = m.upper[i];
                    a.view_mut((3 * i, 3 * i + 3), (3, 3)).copy_from(&u);
                    a.view_mut((3 * i + 3, 3 * i), (3, 3)).copy_from(&u.transpose());
                }
            }
            a
        };
        let b: Vec<Vector3<f64>> = (0..n).map(|i| Vector3::new(1.0, -2.0 + i as f64, 0.5 * i as f64)).collect();
        assert!(m.factor());
        let mut x = b.clone();
        m.solve(&mut x);
        let flat = nalgebra::DVector::from_iterator(3 * n, x.iter().flat_map(|v| v.iter().copied()));
        let residual =
            &dense * flat - nalgebra::DVector::from_iterator(3 * n, b.iter().flat_map(|v| v.iter().copied()));
        assert!(residual.norm() < 1e-12, "residual {}", residual.norm());
    }

    #[test]
    fn a_singular_pivot_is_reported() {
        let mut m = BlockTridiagonal::new(2);
        m.diagonal_mut()[0] = Matrix3::identity();
        assert!(!m.factor());
    }
}
