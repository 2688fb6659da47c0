//! Measures of a solution's rows: the merit φ = Σ w_r e², each row's error relative to its block's
//! tolerance, and the ∞-norm helpers of the step (units: those of the rows and of the unknowns).

use crate::problem::{Problem, RowValues};

/// Merit φ = Σ_r w_r e_r² over the rows (weight 0 for inactive rows).
pub(crate) fn merit(values: &RowValues) -> f64 {
    values
        .error
        .iter()
        .zip(&values.weight)
        .map(|(e, w)| w * e * e)
        .sum()
}

/// Largest `|e| / tolerance` over every row.
pub fn max_error_ratio(problem: &Problem, values: &RowValues) -> f64 {
    worst_block(problem, values).map_or(0.0, |(_, ratio)| ratio)
}

/// The row block with the largest |error| / tolerance over its rows, and that ratio (`None`
/// without rows): what keeps a solve from being feasible.
pub fn worst_block(problem: &Problem, values: &RowValues) -> Option<(usize, f64)> {
    let mut worst: Option<(usize, f64)> = None;
    for (b, block) in problem.blocks.iter().enumerate() {
        let first = problem.block_first_row[b];
        for r in 0..block.kind.dims() {
            let ratio = values.error[first + r].abs() / block.tolerance;
            if worst.is_none_or(|(_, w)| ratio > w) {
                worst = Some((b, ratio));
            }
        }
    }
    worst
}

/// Largest |v_i|.
pub(crate) fn inf_norm(v: &[f64]) -> f64 {
    v.iter().fold(0.0, |m, x| m.max(x.abs()))
}

/// Scales `v` down so that its largest |v_i| is at most `max`.
pub(crate) fn limit_inf_norm(v: &mut [f64], max: f64) {
    let n = inf_norm(v);
    if n > max {
        let s = max / n;
        v.iter_mut().for_each(|x| *x *= s);
    }
}
