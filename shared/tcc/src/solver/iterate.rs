//! One hierarchical Levenberg–Marquardt iteration of a [`SolverData`] on its [`SolverModel`]: the
//! linearisation, the step, the trials along it, and the update of damping and convergence. Does
//! not allocate.

use super::IterationReport;
use super::{Release, SolverData, SolverError, SolverModel, FEASIBLE_DRIFT};
use crate::config::Hierarchy;
use crate::cost::CostValue;
use crate::linalg::NormalEquations;
use crate::measure::{inf_norm, limit_inf_norm, max_error_ratio, merit};
use crate::state::apply_step;
use crate::step::{hierarchical_step, paper_step, select, RowRoom};

/// An accepted trial: α of the secondary direction, merit φ, largest error ratio, cost.
type Trial = (f64, f64, f64, CostValue);

/// What an iteration's search needs of its linearisation.
struct Linearisation {
    /// Merit at the current solution.
    phi0: f64,
    /// Cost at the current solution.
    c0: CostValue,
    /// Largest α the secondary step may take (0: none).
    alpha_cap: f64,
    /// Every row within tolerance at the current solution.
    feasible0: bool,
    /// Numeric factorisations made for the step.
    factorizations: usize,
}

impl SolverData {
    /// One iteration: linearise and step ([`Self::linearise`]), search along the step
    /// ([`Self::search`]), take or reject the trial ([`Self::conclude`]). Does not allocate.
    pub fn iterate(&mut self, model: &SolverModel) -> Result<IterationReport, SolverError> {
        let (n, m) = (model.problem.layout.n(), model.problem.n_rows());
        if self.dx.len() != n || self.values.y.len() != m {
            return Err(SolverError::WrongModel(format!(
                "sized for {} unknowns and {} rows, the model has {n} and {m}",
                self.dx.len(),
                self.values.y.len()
            )));
        }
        let lin = self.linearise(model)?;
        let (accepted, trials) = self.search(model, &lin)?;
        self.conclude(model, &lin, accepted, trials)
    }

    /// Linearises at the current solution and computes the hierarchical step (with the released
    /// rows updated: [`crate::release`]), capped; its merit, cost and feasibility.
    fn linearise(&mut self, model: &SolverModel) -> Result<Linearisation, SolverError> {
        let c0 = self.evaluate_with_derivatives(model)?;
        let phi0 = merit(&self.values);
        if !phi0.is_finite() || !c0.total.is_finite() || self.gradient.iter().any(|g| !g.is_finite()) {
            return Err(SolverError::Diverged(format!(
                "non-finite merit {phi0}, cost {} or cost gradient at iteration {}",
                c0.total, self.report.iteration
            )));
        }
        if model.config.release == Release::Afresh {
            self.released.clear();
        }
        self.released.carry(&model.problem, &mut self.values);
        self.feasible0 = max_error_ratio(&model.problem, &self.values) <= 1.0;
        self.compute_step(model.config.hierarchy)?;
        self.evaluations = 1;
        let mut factorizations = 1;
        // Under `Release::NextIteration` a change of the set waits for the next iteration's step.
        let apply_now = model.config.release != Release::NextIteration;
        if self.update_released(model, apply_now) && apply_now {
            self.compute_step(model.config.hierarchy)?;
            factorizations += 1;
        }
        if model.config.hierarchy == Hierarchy::Paper {
            // A after P: the multipliers above came from the unselected direction.
            select(&mut self.step.projected_gradient, &model.problem.layout.selected);
        }
        limit_inf_norm(&mut self.step.dx_primary, model.config.max_primary_step);
        self.weights0.copy_from_slice(&self.values.weight);
        let pg_max = inf_norm(&self.step.projected_gradient);
        let alpha_cap = if pg_max > 0.0 {
            (model.config.max_secondary_step / pg_max).min(1.0)
        } else {
            0.0
        };
        let feasible0 = self.feasible0;
        Ok(Linearisation {
            phi0,
            c0,
            alpha_cap,
            feasible0,
            factorizations,
        })
    }

    /// Trials along the step (see the module documentation of [`crate::solver`]): the accepted
    /// one (α, φ, error ratio, cost), if any, and the number of trials.
    fn search(
        &mut self,
        model: &SolverModel,
        lin: &Linearisation,
    ) -> Result<(Option<Trial>, usize), SolverError> {
        let (phi0, c0, feasible0) = (lin.phi0, lin.c0, lin.feasible0);
        let allowance = FEASIBLE_DRIFT;
        let mut alpha = (2.0 * self.alpha).min(lin.alpha_cap);
        let mut trials = 0;
        let lowers_merit = |phi: f64, c: &CostValue| phi < phi0 || (phi <= phi0 && c.total < c0.total);
        for attempt in 0..=model.config.max_backtracks + 1 {
            let last = attempt == model.config.max_backtracks + 1;
            // While rows are violated, the secondary step changes the active rows only by O(λ),
            // so when the first trial fails the primary step alone is checked before shorter
            // secondary steps: if it fails too, λ grows at once instead of after the halvings.
            if !feasible0 && attempt == 1 && !last {
                if alpha == 0.0 {
                    // No secondary step (α's cap is 0): the first trial was the primary step alone.
                    break;
                }
                trials += 1;
                let (phi, _, c) = self.try_step(model, 0.0)?;
                if !lowers_merit(phi, &c) {
                    break;
                }
            }
            trials += 1;
            let a = if last { 0.0 } else { alpha };
            let (phi, ratio, c) = self.try_step(model, a)?;
            let ok = if feasible0 {
                let descends = (ratio <= allowance || phi <= phi0) && c.total < c0.total;
                // The primary step alone may restore the rows that drifted inside the tolerance.
                let restores = last && phi < 0.5 * phi0;
                descends || restores
            } else {
                lowers_merit(phi, &c)
            };
            if ok {
                return Ok((Some((a, phi, ratio, c)), trials));
            }
            alpha *= 0.5;
        }
        Ok((None, trials))
    }

    /// Takes the accepted trial (λ down) or keeps the solution (λ up while rows are violated),
    /// and updates the report, convergence and stall.
    fn conclude(
        &mut self,
        model: &SolverModel,
        lin: &Linearisation,
        accepted: Option<Trial>,
        trials: usize,
    ) -> Result<IterationReport, SolverError> {
        let report = &mut self.report;
        report.iteration += 1;
        let was_accepted = accepted.is_some();
        match accepted {
            Some((a, phi, ratio, c)) => {
                std::mem::swap(&mut self.states, &mut self.trial);
                self.lambda = (self.lambda / 3.0).max(model.config.lambda_min);
                if a > 0.0 {
                    self.alpha = a;
                }
                let rel = (lin.c0.total - c.total).abs() / lin.c0.total.abs().max(1e-12);
                self.stationary = if ratio <= 1.0 && rel < model.config.cost_tolerance {
                    self.stationary + 1
                } else {
                    0
                };
                self.rejections = 0;
                *report = IterationReport {
                    merit: phi,
                    max_error_ratio: ratio,
                    cost: c,
                    accepted: true,
                    alpha: a,
                    ..*report
                };
            }
            None => {
                // λ damps the primary step: raise it only when the primary rows are what fails.
                if !lin.feasible0 {
                    self.lambda *= 10.0;
                }
                self.alpha = (lin.alpha_cap * 1e-3).max(self.alpha * 0.25);
                // A feasible point where no step lowers the cost, several times over, is stationary.
                self.rejections = if lin.feasible0 { self.rejections + 1 } else { 0 };
                report.accepted = false;
                report.alpha = 0.0;
            }
        }
        report.lambda = self.lambda;
        report.trials = trials;
        report.evaluations = self.evaluations;
        report.factorizations = lin.factorizations;
        report.stalled = self.lambda > model.config.lambda_max;
        report.converged = report.max_error_ratio <= 1.0
            && (self.stationary >= model.config.stationary_iterations
                || self.rejections >= 2 * model.config.stationary_iterations);
        if report.stalled {
            self.lambda = model.config.lambda_max;
        }
        // Leave values and kinematics describing the current solution.
        if !was_accepted {
            self.measure_current(model)?;
        }
        Ok(self.report)
    }

    /// Evaluates `states + Δx₁ − a P g` into the trial buffer; returns (φ, error ratio, cost). Leaves
    /// `kin` and `values` at the trial.
    fn try_step(&mut self, model: &SolverModel, a: f64) -> Result<(f64, f64, CostValue), SolverError> {
        for ((d, p), g) in self
            .dx
            .iter_mut()
            .zip(&self.step.dx_primary)
            .zip(&self.step.projected_gradient)
        {
            *d = p - a * g;
        }
        for (t, s) in self.trial.iter_mut().zip(&self.states) {
            t.copy_from(s);
        }
        apply_step(&mut self.trial, &model.problem.layout, &self.dx);
        self.clamp_robot_in(model, true);
        self.evaluations += 1;
        self.evaluate_rows(model, true)?;
        if model.config.second_order_correction && a > 0.0 && self.feasible0 {
            // Second-order correction through the same factor: pull the rows that were active at the
            // linearisation point back onto their bounds, `Δx_c = H⁻¹ Jᵀ W_r e(trial)`.
            self.jacobian
                .tmul_weighted(&self.weights0, &self.values.error, &mut self.correction);
            self.normal.solve_in_place(&mut self.correction);
            limit_inf_norm(&mut self.correction, model.config.max_primary_step);
            apply_step(&mut self.trial, &model.problem.layout, &self.correction);
            self.evaluations += 1;
            self.clamp_robot_in(model, true);
            self.evaluate_rows(model, true)?;
        }
        let c = model
            .cost
            .evaluate(&model.problem, &self.kin, &self.trial, &mut self.cost_data, None);
        let phi = merit(&self.values);
        if !phi.is_finite() || !c.total.is_finite() {
            return Err(SolverError::Diverged(format!(
                "non-finite merit {phi} or cost {} after a step at λ = {}",
                c.total, self.lambda
            )));
        }
        Ok((phi, max_error_ratio(&model.problem, &self.values), c))
    }

    /// Kinematics, row values, the Jacobian, the cost with its gradient and the metric W at the
    /// current solution; returns the cost.
    pub(super) fn evaluate_with_derivatives(
        &mut self,
        model: &SolverModel,
    ) -> Result<CostValue, SolverError> {
        self.kin
            .update(&model.problem.world, &self.states)
            .map_err(|e| SolverError::Diverged(e.to_string()))?;
        model.problem.evaluate(
            &self.kin,
            &self.states,
            &mut self.values,
            Some(&mut self.jacobian),
            &mut self.eval,
        );
        let c = model.cost.evaluate(
            &model.problem,
            &self.kin,
            &self.states,
            &mut self.cost_data,
            Some(&mut self.gradient),
        );
        // W = the layout's metric (a floor) + the cost's curvature: LM damping and the secondary
        // step's metric both see how expensive each dimension is.
        for ((w, base), curv) in self
            .metric
            .iter_mut()
            .zip(&model.problem.layout.metric)
            .zip(&self.cost_data.curvature)
        {
            *w = model.config.metric_floor * base + curv;
        }
        Ok(c)
    }

    /// Kinematics and row values (no Jacobian) at the trial or at the current solution.
    fn evaluate_rows(&mut self, model: &SolverModel, trial: bool) -> Result<(), SolverError> {
        let states = if trial { &self.trial } else { &self.states };
        self.kin
            .update(&model.problem.world, states)
            .map_err(|e| SolverError::Diverged(e.to_string()))?;
        model
            .problem
            .evaluate(&self.kin, states, &mut self.values, None, &mut self.eval);
        Ok(())
    }

    /// Merit, largest error ratio and cost of the current solution; leaves kinematics and row
    /// values describing it.
    pub(super) fn measure_current(
        &mut self,
        model: &SolverModel,
    ) -> Result<(f64, f64, CostValue), SolverError> {
        self.evaluate_rows(model, false)?;
        let c = model
            .cost
            .evaluate(&model.problem, &self.kin, &self.states, &mut self.cost_data, None);
        Ok((
            merit(&self.values),
            max_error_ratio(&model.problem, &self.values),
            c,
        ))
    }

    /// The step of `hierarchy` at the current linearisation, weights and metric.
    fn compute_step(&mut self, hierarchy: Hierarchy) -> Result<(), SolverError> {
        match hierarchy {
            Hierarchy::Projected => hierarchical_step(
                &mut self.normal,
                &self.jacobian,
                &self.values.error,
                &self.values.weight,
                &self.metric,
                self.lambda,
                &self.gradient,
                &mut self.step,
            )?,
            Hierarchy::Paper => paper_step(
                &mut self.normal,
                &self.jacobian,
                &self.values.error,
                // c₁'s reprojection only from a feasible point: while rows are violated it would
                // bend the restoring step away from lowering their error.
                self.feasible0.then_some(&RowRoom {
                    y: &self.values.y,
                    lo: &self.row_lo,
                    hi: &self.row_hi,
                }),
                &self.values.weight,
                &self.metric,
                self.lambda,
                &self.cost_data.primary_gradient,
                &self.cost_data.secondary_gradient,
                &mut self.step,
            )?,
        }
        Ok(())
    }

    /// Updates the released rows from the step just computed ([`crate::release`]), their weights
    /// too if `apply_now`; true if the set changed.
    fn update_released(&mut self, model: &SolverModel, apply_now: bool) -> bool {
        self.jacobian.mul(&self.step.projected_gradient, &mut self.rate);
        self.released.update(
            &model.problem,
            &mut self.values,
            &self.rate,
            self.lambda,
            apply_now,
        )
    }

    pub(super) fn clamp_robot_in(&mut self, model: &SolverModel, trial: bool) {
        let robot = &model.problem.world.robot;
        let states = if trial { &mut self.trial } else { &mut self.states };
        for st in states.iter_mut() {
            for (q, j) in st.robot_q.iter_mut().zip(&robot.joints) {
                *q = q.clamp(j.limits.lower, j.limits.upper);
            }
        }
    }
}
