//! The dense baseline of the same linear algebra: `H = Jᵀ W_r J + λ W` formed as an n × n matrix
//! and factorised with a dense Cholesky (nalgebra). Only for measuring what sparsity buys; the
//! solver uses [`crate::linalg::NormalSolver`] unless configured otherwise.

use nalgebra::{DMatrix, DVectorViewMut};

use crate::linalg::{LinalgError, NormalEquations, SparseRows};

/// Dense normal matrix and its Cholesky factor (lower triangle in place).
#[derive(Debug, Clone)]
pub struct DenseNormalSolver {
    h: DMatrix<f64>,
    factorised: bool,
}

impl DenseNormalSolver {
    /// Workspace for `n` unknowns.
    pub fn new(n: usize) -> Self {
        Self {
            h: DMatrix::zeros(n, n),
            factorised: false,
        }
    }
}

impl NormalEquations for DenseNormalSolver {
    fn factorize(
        &mut self,
        jacobian: &SparseRows,
        row_weights: &[f64],
        lambda: f64,
        metric: &[f64],
    ) -> Result<(), LinalgError> {
        self.factorised = false;
        let h = &mut self.h;
        h.fill(0.0);
        for (r, &w) in row_weights.iter().enumerate().take(jacobian.nrows()) {
            if w == 0.0 {
                continue;
            }
            let (cols, vals) = (jacobian.row_cols(r), jacobian.row_vals(r));
            for (i, (&ci, &vi)) in cols.iter().zip(vals).enumerate() {
                for (&cj, &vj) in cols[i..].iter().zip(&vals[i..]) {
                    let (a, b) = if ci >= cj { (ci, cj) } else { (cj, ci) };
                    h[(a, b)] += w * vi * vj;
                }
            }
        }
        for (c, m) in metric.iter().enumerate() {
            h[(c, c)] += lambda * m;
        }
        // In-place Cholesky–Banachiewicz on the lower triangle.
        let n = h.nrows();
        for j in 0..n {
            let mut d = h[(j, j)];
            for k in 0..j {
                d -= h[(j, k)] * h[(j, k)];
            }
            if d <= 0.0 || !d.is_finite() {
                return Err(LinalgError::NotPositiveDefinite { lambda });
            }
            let d = d.sqrt();
            h[(j, j)] = d;
            for i in j + 1..n {
                let mut s = h[(i, j)];
                for k in 0..j {
                    s -= h[(i, k)] * h[(j, k)];
                }
                h[(i, j)] = s / d;
            }
        }
        self.factorised = true;
        Ok(())
    }

    fn solve_in_place(&mut self, x: &mut [f64]) {
        assert!(self.factorised, "solve before a successful factorisation");
        let n = self.h.nrows();
        let mut x = DVectorViewMut::from_slice(x, n);
        let l = &self.h;
        for i in 0..n {
            let mut s = x[i];
            for k in 0..i {
                s -= l[(i, k)] * x[k];
            }
            x[i] = s / l[(i, i)];
        }
        for i in (0..n).rev() {
            let mut s = x[i];
            for k in i + 1..n {
                s -= l[(k, i)] * x[k];
            }
            x[i] = s / l[(i, i)];
        }
    }
}
