//! The sparse hierarchical step against dense linear algebra, and the null-space property.

use assist_tcc::linalg::{NormalSolver, SparseRows};
use assist_tcc::step::{hierarchical_step, StepWorkspace};
use nalgebra::{DMatrix, DVector};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// A random sparse problem shaped like keyframe chains: rows touch a block of columns, some rows
/// couple two neighbouring blocks (constancy), some columns are touched by no row. Some rows come
/// in runs with the same columns (like a 3-row position task); the first run of each block is
/// inactive (weight 0) as a whole, others in part.
fn problem(seed: u64) -> (SparseRows, Vec<f64>, Vec<f64>, Vec<f64>, Vec<f64>) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let (blocks, per) = (5, 12);
    let n = blocks * per + 3;
    let mut pattern = Vec::new();
    let mut silent = Vec::new();
    for b in 0..blocks {
        for _ in 0..6 {
            pattern.push(
                (0..5)
                    .map(|_| b * per + rng.random_range(0..per))
                    .collect::<Vec<_>>(),
            );
        }
        for run in 0..2 {
            let cols: Vec<usize> = (0..6).map(|_| b * per + rng.random_range(0..per)).collect();
            for _ in 0..3 {
                if run == 0 {
                    silent.push(pattern.len());
                }
                pattern.push(cols.clone());
            }
        }
        if b + 1 < blocks {
            pattern.push(vec![b * per + 1, (b + 1) * per + 1]);
        }
    }
    let mut j = SparseRows::from_pattern(n, &pattern);
    for v in &mut j.vals {
        *v = rng.random_range(-1.0..1.0);
    }
    let m = j.nrows();
    let e: Vec<f64> = (0..m).map(|_| rng.random_range(-0.1..0.1)).collect();
    let w: Vec<f64> = (0..m)
        .map(|r| {
            if r % 7 == 3 || silent.contains(&r) {
                0.0
            } else {
                rng.random_range(0.5..2.0)
            }
        })
        .collect();
    let metric: Vec<f64> = (0..n).map(|_| rng.random_range(0.5..2.0)).collect();
    let g: Vec<f64> = (0..n).map(|_| rng.random_range(-1.0..1.0)).collect();
    (j, e, w, metric, g)
}

fn dense(j: &SparseRows) -> DMatrix<f64> {
    let mut d = DMatrix::zeros(j.nrows(), j.ncols());
    for r in 0..j.nrows() {
        for (c, v) in j.row_cols(r).iter().zip(j.row_vals(r)) {
            d[(r, *c)] = *v;
        }
    }
    d
}

#[test]
fn sparse_step_matches_dense_formulas() {
    for seed in 0..5 {
        let (j, e, w, metric, g) = problem(seed);
        let lambda = 1e-2;
        let mut solver = NormalSolver::new(&j).unwrap();
        let mut ws = StepWorkspace::new(j.ncols(), j.nrows());
        hierarchical_step(&mut solver, &j, &e, &w, &metric, lambda, &g, &mut ws).unwrap();
        let jd = dense(&j);
        let wr = DMatrix::from_diagonal(&DVector::from_vec(w.clone()));
        let wm = DMatrix::from_diagonal(&DVector::from_vec(metric.clone()));
        let h = jd.transpose() * &wr * &jd + &wm * lambda;
        let hinv = h.try_inverse().unwrap();
        let dx1 = &hinv * jd.transpose() * &wr * DVector::from_vec(e);
        let winv_g = DVector::from_iterator(g.len(), g.iter().zip(&metric).map(|(g, m)| g / m));
        let pg = &winv_g - &hinv * jd.transpose() * &wr * &jd * &winv_g;
        assert!((dx1 - DVector::from_vec(ws.dx_primary.clone())).amax() < 1e-10);
        assert!((pg - DVector::from_vec(ws.projected_gradient.clone())).amax() < 1e-10);
    }
}

/// H summed by groups of rows with the same columns is, bit for bit, H summed row by row: each
/// entry gets its rows' terms `(w a) b` in row order (so the solver's results do not depend on
/// how the assembly is organised).
#[test]
fn grouped_assembly_rounds_as_row_by_row_assembly() {
    for seed in 20..25 {
        let (j, _, w, metric, _) = problem(seed);
        let lambda = 1e-2;
        let mut reference = DMatrix::<f64>::zeros(j.ncols(), j.ncols());
        for (r, &wr) in w.iter().enumerate() {
            if wr == 0.0 {
                continue;
            }
            let (cols, vals) = (j.row_cols(r), j.row_vals(r));
            for (i, (&ci, &vi)) in cols.iter().zip(vals).enumerate() {
                let wv = wr * vi;
                for (&cj, &vj) in cols[i..].iter().zip(&vals[i..]) {
                    reference[(cj, ci)] += wv * vj;
                }
            }
        }
        for (c, m) in metric.iter().enumerate() {
            reference[(c, c)] += lambda * m;
        }
        let mut solver = NormalSolver::new(&j).unwrap();
        solver.assemble(&j, &w, lambda, &metric);
        let h = solver.normal_matrix();
        let mut covered = DMatrix::<f64>::zeros(j.ncols(), j.ncols());
        for c in 0..j.ncols() {
            for (&r, &v) in h.row_idx_of_col_raw(c).iter().zip(h.val_of_col(c)) {
                assert_eq!(
                    v.to_bits(),
                    reference[(r, c)].to_bits(),
                    "H[{r}, {c}], seed {seed}"
                );
                covered[(r, c)] = 1.0;
            }
        }
        for c in 0..j.ncols() {
            for r in c..j.ncols() {
                assert!(
                    covered[(r, c)] == 1.0 || reference[(r, c)] == 0.0,
                    "H[{r}, {c}] not stored"
                );
            }
        }
    }
}

#[test]
fn secondary_step_lies_in_the_null_space_of_weighted_rows() {
    for seed in 10..15 {
        let (j, e, w, metric, g) = problem(seed);
        let mut solver = NormalSolver::new(&j).unwrap();
        let mut ws = StepWorkspace::new(j.ncols(), j.nrows());
        hierarchical_step(&mut solver, &j, &e, &w, &metric, 1e-10, &g, &mut ws).unwrap();
        let mut jpg = vec![0.0; j.nrows()];
        j.mul(&ws.projected_gradient, &mut jpg);
        let step_norm = ws.projected_gradient.iter().map(|v| v * v).sum::<f64>().sqrt();
        for (r, (&jr, &wr)) in jpg.iter().zip(&w).enumerate() {
            if wr > 0.0 {
                assert!(
                    jr.abs() <= 1e-6 * step_norm,
                    "row {r}: J·Pg = {jr:e}, |Pg| = {step_norm:e}"
                );
            }
        }
        // The step is not trivially zero: the random problem leaves a null space.
        assert!(step_norm > 1e-3);
    }
}
