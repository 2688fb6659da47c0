//! The interval rows active at the current solution, with their multipliers: which bounds shape
//! the solution, and how hard the cost presses against each.

use super::{SolverData, SolverError, SolverModel};
use crate::step::hierarchical_step;

/// An interval row (`lo < hi`) resting at or beyond one of its bounds at the current solution.
#[derive(Debug, Clone, PartialEq)]
pub struct ActiveBound {
    /// The row block's name (scenario task and keyframe).
    pub block: String,
    /// The row within the block.
    pub row: usize,
    /// At the upper bound (else the lower).
    pub upper: bool,
    /// The row's value (row units: m, or a cosine).
    pub value: f64,
    /// The bound it rests at (row units).
    pub bound: f64,
    /// The multiplier ν of the linearised problem, signed so that > 0 means the bound holds the
    /// cost back (the cost's rate per row unit that the bound resists); ≤ 0: the cost would pull
    /// the row inwards, the bound does not bind (a row the solver releases).
    pub multiplier: f64,
}

impl SolverData {
    /// The interval rows at a bound at the current solution, with their multipliers. Linearises at
    /// the current solution with every such row held and reads `ν = W_r J H⁻¹ g` (from
    /// `P g = W⁻¹ (g − Jᵀ ν)` and `P g = λ H⁻¹ g`) at λ = the configured floor, with the gradient of
    /// the projected hierarchy. Allocates the result (not for the hot loop); leaves the rows and
    /// kinematics describing the current solution (the next iteration linearises afresh).
    pub fn active_bounds(&mut self, model: &SolverModel) -> Result<Vec<ActiveBound>, SolverError> {
        self.evaluate_with_derivatives(model)?;
        let problem = &model.problem;
        let lambda = model.config.lambda_min;
        hierarchical_step(
            &mut self.normal,
            &self.jacobian,
            &self.values.error,
            &self.values.weight,
            &self.metric,
            lambda,
            &self.gradient,
            &mut self.step,
        )?;
        self.jacobian.mul(&self.step.projected_gradient, &mut self.rate);
        let mut out = Vec::new();
        for (b, block) in problem.blocks.iter().enumerate() {
            let first = problem.block_first_row[b];
            for r in 0..block.kind.dims() {
                let (row, lo, hi) = (first + r, block.lo[r], block.hi[r]);
                if self.values.weight[row] == 0.0 || lo >= hi {
                    continue;
                }
                let y = self.values.y[row];
                let upper = y - lo > hi - y;
                let nu = self.values.weight[row] * self.rate[row] / lambda;
                out.push(ActiveBound {
                    block: block.name.clone(),
                    row: r,
                    upper,
                    value: y,
                    bound: if upper { hi } else { lo },
                    multiplier: if upper { -nu } else { nu },
                });
            }
        }
        Ok(out)
    }
}
