//! Interval rows resting at a bound are inequalities, not equalities: one that the cost pulls into
//! its interval is released (weight 0) for the step. An active row sits at its bound (error 0,
//! within the margin) and the projected step keeps it fixed, so without this a row that once
//! touched a bound would stay there.
//!
//! The multipliers come from the step: `P g = W⁻¹ (g − Jᵀ ν)` with `λ ν = W_r J P g`; KKT wants
//! `ν_r ≥ 0` at a lower bound and `ν_r ≤ 0` at an upper bound. The released set is carried from
//! one iteration to the next (an active set): rows released before that still rest at their bound
//! are released before the first step, and after it a carried row whose free motion
//! (`−α J_r P g`, the secondary step is `−α P g`) would leave its interval is held again. When a
//! change takes effect is [`crate::config::Release`]: by default from the next iteration on, so
//! that every iteration factorises once. Recomputing the step within the iteration instead
//! (`Release::AtOnce`, or `Release::Afresh`, which also forgets the set each iteration) needs a
//! second factorisation whenever the set changes, and near a solution rows keep entering and
//! leaving it: 1.3–1.6 (`AtOnce`) and 1.6–1.7 (`Afresh`) factorisations per iteration on the
//! paper's scenarios, 1.87 with `AtOnce` on a 100-keyframe chain in the run before the change
//! (2f960c8), where some row changes in almost every iteration
//! (`docs/bench/solver.md`, its policy table; the test in
//! `shared/scenario/tests/solver_behaviour.rs`).

use crate::problem::{Problem, RowValues};

/// Whether each row is released: since the last iteration's step, or from the next iteration's
/// on when a change is deferred (one entry per row of the problem).
#[derive(Debug)]
pub(crate) struct ReleasedRows {
    released: Vec<bool>,
}

impl ReleasedRows {
    /// Nothing released, `rows` rows.
    pub fn new(rows: usize) -> Self {
        Self {
            released: vec![false; rows],
        }
    }

    /// Forgets every release (a fresh start).
    pub fn clear(&mut self) {
        self.released.fill(false);
    }

    /// Before the first step of an iteration: rows marked released that still rest at a bound get
    /// weight 0 (again, or for the first time after a deferred release); the others are forgotten.
    pub fn carry(&mut self, problem: &Problem, values: &mut RowValues) {
        for (b, block) in problem.blocks.iter().enumerate() {
            let first = problem.block_first_row[b];
            for r in 0..block.kind.dims() {
                let row = first + r;
                if !self.released[row] {
                    continue;
                }
                if resting_at_bound(values, row, block.lo[r], block.hi[r]) {
                    values.weight[row] = 0.0;
                } else {
                    self.released[row] = false;
                }
            }
        }
    }

    /// After a step whose secondary direction moves the rows at `rate = J P g` per unit α, with
    /// damping `lambda`: releases active rows resting at a bound whose multiplier pulls them
    /// inwards, and holds again carried rows the step would move out through their bound. With
    /// `apply_now` their weights change at once (the step must then be recomputed); without, only
    /// the set does, and [`Self::carry`] applies it before the next iteration's step. Returns
    /// whether the set changed.
    pub fn update(
        &mut self,
        problem: &Problem,
        values: &mut RowValues,
        rate: &[f64],
        lambda: f64,
        apply_now: bool,
    ) -> bool {
        let mut changed = false;
        for (b, block) in problem.blocks.iter().enumerate() {
            let first = problem.block_first_row[b];
            for r in 0..block.kind.dims() {
                let row = first + r;
                let (lo, hi) = (block.lo[r], block.hi[r]);
                let y = values.y[row];
                let at_lower = y - lo < hi - y;
                let release = if self.released[row] {
                    // Free, the row moves by −α·rate: outwards is down at a lower bound.
                    if (at_lower && rate[row] > 0.0) || (!at_lower && rate[row] < 0.0) {
                        false
                    } else {
                        continue;
                    }
                } else if resting_at_bound(values, row, lo, hi) {
                    let nu = values.weight[row] * rate[row] / lambda;
                    if (at_lower && nu < 0.0) || (!at_lower && nu > 0.0) {
                        true
                    } else {
                        continue;
                    }
                } else {
                    continue;
                };
                self.released[row] = release;
                changed = true;
                if apply_now {
                    values.weight[row] = if release { 0.0 } else { block.weight };
                }
            }
        }
        changed
    }
}

/// Active only by the margin: weight > 0, error 0 (inside `[lo, hi]`), and `lo < hi` (an
/// equality is never released).
fn resting_at_bound(values: &RowValues, row: usize, lo: f64, hi: f64) -> bool {
    values.weight[row] != 0.0 && values.error[row] == 0.0 && lo != hi
}
