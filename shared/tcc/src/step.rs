//! One hierarchical Levenberg–Marquardt step (../shared/design/SOLVER.md, "One iteration"):
//!
//! - primary (prediction): `Δx₁ = H⁻¹ Jᵀ W_r e` with `H = Jᵀ W_r J + λ W`;
//! - secondary (assistance), in the null space of the active rows through the same factor:
//!   `P g = W⁻¹ g − H⁻¹ Jᵀ W_r J W⁻¹ g` and `Δx₂ = −α P g`, where `g = S ∇c` is the selected
//!   gradient of the secondary cost.
//!
//! With λ → 0, `J Δx₂ → 0` on every row of nonzero weight: the assistance does not disturb the
//! predictions. P is applied through solves, never formed.
//!
//! [`paper_step`] is the paper's eq. 8 instead (`crate::config::Hierarchy::Paper`): c₁'s gradient
//! re-projected into the rows' targets of the primary step, and the selection A applied after P
//! (by the solver, once the released rows are updated from the unselected `P g`).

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
    project(solver, jacobian, row_weights, metric, gradient, ws);
    Ok(())
}

/// Per-row bounds and values the paper's step clips its targets into (row units).
pub struct RowRoom<'a> {
    /// Current value y per row.
    pub y: &'a [f64],
    /// Lower bound per row.
    pub lo: &'a [f64],
    /// Upper bound per row.
    pub hi: &'a [f64],
}

/// The paper's eq. 8 with the damped pseudo-inverse `J# = H⁻¹ Jᵀ W_r`:
///
/// - prediction term `Δx₁ = J# (e + r)`, where `r = −J H⁻¹ ∇(w₁ c₁)` is the motion of each
///   active row that c₁'s damped Newton step would cause (the paper's `∇c₁ᵀ J#` with binary
///   activation, Rcs's task-interval reprojection), and `e + r` is clipped so that each row's
///   target stays in its interval (so an equality row gets `e` alone); with `room` `None` (rows
///   violated) the target is `e`;
/// - the unselected secondary direction `P ∇(w₂ c₂)` into `ws.projected_gradient`; the solver
///   applies A to it ([`select`]).
///
/// One factorisation, three solves (two without `room`).
#[allow(clippy::too_many_arguments)]
pub fn paper_step(
    solver: &mut impl NormalEquations,
    jacobian: &SparseRows,
    errors: &[f64],
    room: Option<&RowRoom>,
    row_weights: &[f64],
    metric: &[f64],
    lambda: f64,
    primary_gradient: &[f64],
    secondary_gradient: &[f64],
    ws: &mut StepWorkspace,
) -> Result<(), LinalgError> {
    solver.factorize(jacobian, row_weights, lambda, metric)?;
    match room {
        Some(room) => {
            // r = −J H⁻¹ ∇(w₁ c₁) on the active rows; target e + r clipped into [lo − y, hi − y].
            ws.tmp_n.copy_from_slice(primary_gradient);
            solver.solve_in_place(&mut ws.tmp_n);
            jacobian.mul(&ws.tmp_n, &mut ws.tmp_m);
            for (row, t) in ws.tmp_m.iter_mut().enumerate() {
                let target = if row_weights[row] > 0.0 {
                    errors[row] - *t
                } else {
                    errors[row]
                };
                let y = room.y[row];
                *t = target.clamp(room.lo[row] - y, room.hi[row] - y);
            }
        }
        None => ws.tmp_m.copy_from_slice(errors),
    }
    jacobian.tmul_weighted(row_weights, &ws.tmp_m, &mut ws.dx_primary);
    solver.solve_in_place(&mut ws.dx_primary);
    project(solver, jacobian, row_weights, metric, secondary_gradient, ws);
    Ok(())
}

/// The paper's selection A after the projector: zeroes the unselected entries of `P g`.
pub fn select(projected: &mut [f64], selected: &[bool]) {
    for (p, &s) in projected.iter_mut().zip(selected) {
        if !s {
            *p = 0.0;
        }
    }
}

/// `P g = W⁻¹ g − H⁻¹ Jᵀ W_r J W⁻¹ g` into `ws.projected_gradient`, through the current factor.
fn project(
    solver: &mut impl NormalEquations,
    jacobian: &SparseRows,
    row_weights: &[f64],
    metric: &[f64],
    gradient: &[f64],
    ws: &mut StepWorkspace,
) {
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
}
