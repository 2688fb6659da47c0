//! One hierarchical Levenberg–Marquardt step (../shared/design/SOLVER.md, "One iteration"):
//!
//! - primary (prediction): `Δx₁ = H⁻¹ Jᵀ W_r e` with `H = Jᵀ W_r J + λ W`;
//! - secondary (assistance), in the null space of the active rows through the same factor:
//!   `P g = W⁻¹ g − H⁻¹ Jᵀ W_r J W⁻¹ g` and `Δx₂ = −α P g`, where `g = S ∇c` is the selected
//!   gradient of the secondary cost.
//!
//! With λ → 0, `J Δx₂ → 0` on every row of nonzero weight: the assistance does not disturb the
//! predictions. P is applied through solves, never formed.

use crate::linalg::{LinalgError, NormalEquations, SparseRows};

/// Preallocated vectors of a step (no allocation per iteration).
#[derive(Debug, Clone)]
pub struct StepWorkspace {
    /// Primary step Δx₁ (n).
    pub dx_primary: Vec<f64>,
    /// Projected secondary direction `P g` (n); the secondary step is `−α` times it.
    pub projected_gradient: Vec<f64>,
    tmp_n: Vec<f64>,
    tmp_m: Vec<f64>,
}

impl StepWorkspace {
    /// Workspace for n unknowns and m rows.
    pub fn new(n: usize, m: usize) -> Self {
        Self {
            dx_primary: vec![0.0; n],
            projected_gradient: vec![0.0; n],
            tmp_n: vec![0.0; n],
            tmp_m: vec![0.0; m],
        }
    }
}

/// Computes the primary step and the projected secondary direction.
///
/// `errors`: e per row (`clamp(y, lo, hi) − y`); `row_weights`: W_r (0 for inactive rows);
/// `metric`: the diagonal of W; `gradient`: `S ∇c` (zeros where S masks).
#[allow(clippy::too_many_arguments)]
pub fn hierarchical_step(
    solver: &mut impl NormalEquations,
    jacobian: &SparseRows,
    errors: &[f64],
    row_weights: &[f64],
    metric: &[f64],
    lambda: f64,
    gradient: &[f64],
    ws: &mut StepWorkspace,
) -> Result<(), LinalgError> {
    solver.factorize(jacobian, row_weights, lambda, metric)?;
    // Δx₁ = H⁻¹ Jᵀ W_r e
    jacobian.tmul_weighted(row_weights, errors, &mut ws.dx_primary);
    solver.solve_in_place(&mut ws.dx_primary);
    // P g = W⁻¹ g − H⁻¹ Jᵀ W_r J W⁻¹ g
    for ((t, g), w) in ws.tmp_n.iter_mut().zip(gradient).zip(metric) {
        *t = g / w;
    }
    jacobian.mul(&ws.tmp_n, &mut ws.tmp_m);
    ws.projected_gradient.copy_from_slice(&ws.tmp_n);
    jacobian.tmul_weighted(row_weights, &ws.tmp_m, &mut ws.tmp_n);
    solver.solve_in_place(&mut ws.tmp_n);
    for (p, t) in ws.projected_gradient.iter_mut().zip(&ws.tmp_n) {
        *p -= t;
    }
    Ok(())
}
