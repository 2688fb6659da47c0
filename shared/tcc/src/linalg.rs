//! Sparse linear algebra of one TCC iteration: the constraint Jacobian in compressed rows, and the
//! damped normal matrix `H = Jᵀ W_r J + λ W` factorised with faer's sparse Cholesky.
//!
//! The sparsity pattern of J is fixed by the scenario (inactive rows get weight 0 instead of leaving
//! the pattern), so the pattern of H, its symbolic factorisation (AMD ordering) and the map from
//! J's entry pairs to H's entries are computed once; every iteration only assembles values,
//! factorises numerically and solves, without allocating.

use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
use faer::linalg::cholesky::llt::factor::LltRegularization;
use faer::sparse::linalg::cholesky::{
    factorize_symbolic_cholesky, CholeskySymbolicParams, LltRef, SymbolicCholesky, SymmetricOrdering,
};
use faer::sparse::{SparseColMat, SymbolicSparseColMat};
use faer::{Conj, MatMut, Par, Side};
use thiserror::Error;

/// Failures of the sparse factorisation.
#[derive(Debug, Error)]
pub enum LinalgError {
    /// faer could not analyse the pattern.
    #[error("symbolic Cholesky analysis failed: {0:?}")]
    Symbolic(faer::sparse::FaerError),
    /// The normal matrix is not numerically positive definite (λ or the metric too small).
    #[error("the damped normal matrix is not positive definite (λ = {lambda:e})")]
    NotPositiveDefinite {
        /// Damping in use.
        lambda: f64,
    },
}

/// A sparse m×n matrix in compressed rows with a fixed pattern (each row's columns sorted, unique).
#[derive(Debug, Clone)]
pub struct SparseRows {
    n_cols: usize,
    row_ptr: Vec<usize>,
    cols: Vec<usize>,
    /// Values, row by row in the order of `cols`.
    pub vals: Vec<f64>,
}

impl SparseRows {
    /// A matrix with the given column pattern per row (columns are sorted and deduplicated), values 0.
    pub fn from_pattern(n_cols: usize, rows: &[Vec<usize>]) -> Self {
        let mut row_ptr = vec![0];
        let mut cols = Vec::new();
        for r in rows {
            let mut c = r.clone();
            c.sort_unstable();
            c.dedup();
            assert!(c.last().is_none_or(|&l| l < n_cols), "column index out of range");
            cols.extend(c);
            row_ptr.push(cols.len());
        }
        let nnz = cols.len();
        Self {
            n_cols,
            row_ptr,
            cols,
            vals: vec![0.0; nnz],
        }
    }

    /// Number of rows.
    pub fn nrows(&self) -> usize {
        self.row_ptr.len() - 1
    }

    /// Number of columns.
    pub fn ncols(&self) -> usize {
        self.n_cols
    }

    /// Column indices of row `r`.
    pub fn row_cols(&self, r: usize) -> &[usize] {
        &self.cols[self.row_ptr[r]..self.row_ptr[r + 1]]
    }

    /// Values of row `r` (same order as [`Self::row_cols`]).
    pub fn row_vals(&self, r: usize) -> &[f64] {
        &self.vals[self.row_ptr[r]..self.row_ptr[r + 1]]
    }

    /// Column indices and mutable values of row `r`.
    pub fn row_mut(&mut self, r: usize) -> (&[usize], &mut [f64]) {
        let span = self.row_ptr[r]..self.row_ptr[r + 1];
        (&self.cols[span.clone()], &mut self.vals[span])
    }

    /// `y = J x`.
    pub fn mul(&self, x: &[f64], y: &mut [f64]) {
        for (r, yr) in y.iter_mut().enumerate() {
            let span = self.row_ptr[r]..self.row_ptr[r + 1];
            *yr = self.cols[span.clone()]
                .iter()
                .zip(&self.vals[span])
                .map(|(&c, v)| v * x[c])
                .sum();
        }
    }

    /// `x = Jᵀ (w ⊙ y)`, row weights `w`.
    pub fn tmul_weighted(&self, w: &[f64], y: &[f64], x: &mut [f64]) {
        x.fill(0.0);
        for r in 0..self.nrows() {
            let wy = w[r] * y[r];
            if wy == 0.0 {
                continue;
            }
            for k in self.row_ptr[r]..self.row_ptr[r + 1] {
                x[self.cols[k]] += self.vals[k] * wy;
            }
        }
    }
}

/// A factorisation of the damped normal matrix `H = Jᵀ diag(row_weights) J + λ diag(metric)` and
/// solves with it: the sparse [`NormalSolver`] or the dense baseline
/// [`crate::dense::DenseNormalSolver`].
pub trait NormalEquations {
    /// Assembles H and factorises it.
    fn factorize(
        &mut self,
        jacobian: &SparseRows,
        row_weights: &[f64],
        lambda: f64,
        metric: &[f64],
    ) -> Result<(), LinalgError>;
    /// Solves `H x = b` in place (`x` holds b on entry), after a successful factorisation.
    fn solve_in_place(&mut self, x: &mut [f64]);
}

/// `H = Jᵀ W_r J + λ W` for a fixed pattern of J, its sparse Cholesky factor and solves with it.
pub struct NormalSolver {
    n: usize,
    h: SparseColMat<usize, f64>,
    /// Rows of J in groups of consecutive rows with the same columns (a 3-row position task, a
    /// constancy's rows): group g is rows `group_ptr[g]..group_ptr[g + 1]`.
    group_ptr: Vec<usize>,
    /// For each group, for each pair (a ≤ b) of its columns: index of H\[max, min\] in `h`'s
    /// values (32 bits, one set per group rather than per row: this array is streamed once per
    /// assembly, ~0.17 MB per 10 keyframes of the linear pour instead of ~0.7 MB with one set per
    /// row).
    pair_index: Vec<u32>,
    /// A group's H entries while its rows are added (gathered from H, scattered back).
    group_acc: Vec<f64>,
    diag_index: Vec<usize>,
    symbolic: SymbolicCholesky<usize>,
    l_values: Vec<f64>,
    mem: MemBuffer,
    factorised: bool,
}

impl NormalSolver {
    /// Analyses the pattern of `jacobian` (symbolic factorisation, done once per pattern).
    pub fn new(jacobian: &SparseRows) -> Result<Self, LinalgError> {
        let n = jacobian.ncols();
        // Lower-triangle pattern of H, column by column, with the diagonal always present.
        let mut col_rows: Vec<Vec<usize>> = (0..n).map(|c| vec![c]).collect();
        for r in 0..jacobian.nrows() {
            let cols = jacobian.row_cols(r);
            for (i, &a) in cols.iter().enumerate() {
                col_rows[a].extend_from_slice(&cols[i..]);
            }
        }
        let mut col_ptr = vec![0usize];
        let mut row_idx = Vec::new();
        for rows in &mut col_rows {
            rows.sort_unstable();
            rows.dedup();
            row_idx.extend_from_slice(rows);
            col_ptr.push(row_idx.len());
        }
        let find =
            |row: usize, col: usize| col_ptr[col] + col_rows[col].binary_search(&row).expect("in pattern");
        let mut group_ptr = vec![0];
        let mut pair_index = Vec::new();
        let mut largest_group = 0;
        for r in 0..jacobian.nrows() {
            let cols = jacobian.row_cols(r);
            if r > 0 && cols == jacobian.row_cols(r - 1) {
                *group_ptr.last_mut().expect("a group is open") = r + 1;
                continue;
            }
            group_ptr.push(r + 1);
            largest_group = largest_group.max(cols.len() * (cols.len() + 1) / 2);
            for (i, &a) in cols.iter().enumerate() {
                for &b in &cols[i..] {
                    pair_index.push(u32::try_from(find(b, a)).expect("H has fewer than 2³² entries"));
                }
            }
        }
        let diag_index = (0..n).map(|c| find(c, c)).collect();
        let nnz = row_idx.len();
        let symbolic_h = SymbolicSparseColMat::new_checked(n, n, col_ptr, None, row_idx);
        let symbolic = factorize_symbolic_cholesky(
            symbolic_h.as_ref(),
            Side::Lower,
            SymmetricOrdering::Amd,
            // Supernodal: each keyframe's unknowns form a dense block (a human keyframe's joints all
            // couple through its rows), where dense kernels beat the simplicial variant faer's
            // automatic choice picks (docs/bench/solver.md before and after the change, two runs:
            // the numeric factorisation per keyframe halved on 5–100 keyframe chains, their
            // iterations 1.2–1.3× faster).
            CholeskySymbolicParams {
                supernodal_flop_ratio_threshold: faer::sparse::linalg::SupernodalThreshold::FORCE_SUPERNODAL,
                ..Default::default()
            },
        )
        .map_err(LinalgError::Symbolic)?;
        let mem = MemBuffer::new(StackReq::any_of(&[
            symbolic.factorize_numeric_llt_scratch::<f64>(Par::Seq, Default::default()),
            symbolic.solve_in_place_scratch::<f64>(1, Par::Seq),
        ]));
        let l_values = vec![0.0; symbolic.len_val()];
        Ok(Self {
            n,
            h: SparseColMat::new(symbolic_h, vec![0.0; nnz]),
            group_ptr,
            pair_index,
            group_acc: vec![0.0; largest_group],
            diag_index,
            symbolic,
            l_values,
            mem,
            factorised: false,
        })
    }

    /// Number of unknowns.
    pub fn n(&self) -> usize {
        self.n
    }

    /// The lower triangle of H as last assembled (by [`Self::assemble`] or a factorisation),
    /// column-compressed; units those of `Jᵀ W_r J`.
    pub fn normal_matrix(&self) -> faer::sparse::SparseColMatRef<'_, usize, f64> {
        self.h.as_ref()
    }

    /// Stored entries of the Cholesky factor (the fill of the ordering).
    pub fn factor_len(&self) -> usize {
        self.l_values.len()
    }
}

impl NormalEquations for NormalSolver {
    fn factorize(
        &mut self,
        jacobian: &SparseRows,
        row_weights: &[f64],
        lambda: f64,
        metric: &[f64],
    ) -> Result<(), LinalgError> {
        self.factorised = false;
        self.assemble(jacobian, row_weights, lambda, metric);
        self.factorize_assembled(lambda)
    }

    fn solve_in_place(&mut self, x: &mut [f64]) {
        assert!(self.factorised, "solve before a successful factorisation");
        let llt = LltRef::new(&self.symbolic, &self.l_values);
        let rhs = MatMut::from_column_major_slice_mut(x, self.n, 1);
        llt.solve_in_place_with_conj(Conj::No, rhs, Par::Seq, MemStack::new(&mut self.mem));
    }
}

impl NormalSolver {
    /// Assembles the values of `H = Jᵀ diag(row_weights) J + λ diag(metric)` into the fixed pattern
    /// (the first half of [`NormalEquations::factorize`], public for the benchmark's breakdown).
    pub fn assemble(&mut self, jacobian: &SparseRows, row_weights: &[f64], lambda: f64, metric: &[f64]) {
        assert_eq!(row_weights.len(), jacobian.nrows(), "one weight per row of J");
        let vals = self.h.val_mut();
        vals.fill(0.0);
        // Each H entry receives its rows' terms one by one in row order, `h ← h + (w a) b`, exactly
        // as row-by-row scattering would add them (the same rounding), but the pair index is read
        // once per group: the group's entries are gathered, its active rows added, and scattered.
        let mut p = 0;
        for g in self.group_ptr.windows(2) {
            let rows = g[0]..g[1];
            let len = jacobian.row_ptr[rows.start + 1] - jacobian.row_ptr[rows.start];
            let index = &self.pair_index[p..p + len * (len + 1) / 2];
            p += index.len();
            if row_weights[rows.clone()].iter().all(|&w| w == 0.0) {
                continue;
            }
            let acc = &mut self.group_acc[..index.len()];
            for (h, &ix) in acc.iter_mut().zip(index) {
                *h = vals[ix as usize];
            }
            for r in rows {
                let w = row_weights[r];
                if w == 0.0 {
                    continue;
                }
                let v = &jacobian.vals[jacobian.row_ptr[r]..jacobian.row_ptr[r + 1]];
                let mut k = 0;
                for (i, &a) in v.iter().enumerate() {
                    let wa = w * a;
                    for &b in &v[i..] {
                        acc[k] += wa * b;
                        k += 1;
                    }
                }
            }
            for (&h, &ix) in acc.iter().zip(index) {
                vals[ix as usize] = h;
            }
        }
        for (c, &d) in self.diag_index.iter().enumerate() {
            vals[d] += lambda * metric[c];
        }
    }

    /// Factorises the assembled H numerically (the second half of [`NormalEquations::factorize`];
    /// `lambda` only names the damping in the error).
    pub fn factorize_assembled(&mut self, lambda: f64) -> Result<(), LinalgError> {
        self.symbolic
            .factorize_numeric_llt::<f64>(
                &mut self.l_values,
                self.h.as_ref(),
                Side::Lower,
                LltRegularization::default(),
                Par::Seq,
                MemStack::new(&mut self.mem),
                Default::default(),
            )
            .map_err(|_| LinalgError::NotPositiveDefinite { lambda })?;
        self.factorised = true;
        Ok(())
    }
}
