//! The anytime TCC solver: one call to [`TccSolver::iterate`] performs one hierarchical
//! Levenberg–Marquardt iteration (../shared/design/SOLVER.md, "One iteration") and leaves the current
//! solution, its residuals and its costs readable.
//!
//! Step: `Δx = Δx₁ − α P g` with `g = ∇(w₁ c₁) + S ∇(w₂ c₂)`. c₁ (motion between parent and child,
//! joint-limit barrier) regularises every unknown, as part of the primary level; the ergonomic c₂
//! reaches only the selected dimensions S (human joints and intervention dimensions). Both are
//! projected into the null space of the active rows, so they never fight the predictions.
//!
//! Acceptance: with merit `φ = Σ w_r e²`, a trial is taken if it lowers φ while the primary rows are
//! violated, or, once they are satisfied, if it lowers the cost and keeps every row within half its
//! tolerance. A failed
//! trial halves α; when the primary step alone fails too, λ grows ×10. While rows are violated the
//! primary step alone is tried right after the first failed trial: the secondary step changes the
//! active rows only by O(λ) (`J P g → 0` as λ → 0), so when the primary step alone fails, a shorter
//! secondary step rarely rescues it, and the iteration is rejected after 2 trials. Success divides
//! λ by 3 (down to a floor). Robot joints are clamped to their hard limits; human joint limits are soft (barrier
//! and posture penalty), so a joint-limit violation remains measurable.
//!
//! Nothing in [`TccSolver::iterate`] allocates: every buffer is sized when the solver is built.

use thiserror::Error;

pub use crate::config::{Release, SolverConfig};
use crate::cost::{CostData, CostModel, CostValue};
use crate::dense::DenseNormalSolver;
use crate::kinematics::KinematicsCache;
use crate::linalg::{LinalgError, NormalEquations, NormalSolver, SparseRows};
use crate::measure::{inf_norm, limit_inf_norm, merit};
pub use crate::measure::{max_error_ratio, worst_block};
use crate::problem::{EvalWorkspace, Problem, RowValues};
use crate::release::ReleasedRows;
use crate::scene::Body;
use crate::state::{apply_step, KeyframeState};
use crate::step::{hierarchical_step, StepWorkspace};

/// Why a solve cannot go on.
#[derive(Debug, Error)]
pub enum SolverError {
    /// A state, residual or cost became NaN or infinite.
    #[error("the solve diverged: {0}")]
    Diverged(String),
    /// The measurement does not fit the problem.
    #[error("invalid measurement: {0}")]
    InvalidMeasurement(String),
    /// The sparse factorisation failed.
    #[error(transparent)]
    Linalg(#[from] LinalgError),
}

/// What one iteration did, and where the solution stands.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct IterationReport {
    /// Iterations since the last (re)start.
    pub iteration: usize,
    /// Merit φ = Σ w_r e² after the iteration.
    pub merit: f64,
    /// Largest row error relative to its block's tolerance (≤ 1 means every row within tolerance).
    pub max_error_ratio: f64,
    /// Cost after the iteration.
    pub cost: CostValue,
    /// Whether the trial step was taken.
    pub accepted: bool,
    /// Damping after the iteration.
    pub lambda: f64,
    /// Step length α of the secondary direction that was taken (0 if none).
    pub alpha: f64,
    /// Primary rows within tolerance and the cost stationary for the configured iterations.
    pub converged: bool,
    /// λ reached its maximum: the primary rows cannot be reduced further from here.
    pub stalled: bool,
    /// Trial points evaluated in this iteration: 1 + backtracks, + 1 when the rows were violated
    /// and the primary step alone was checked after the first failed trial (a rejection there
    /// takes 2 trials).
    pub trials: usize,
    /// Evaluations of kinematics, rows and cost in this iteration (linearisation, trials, their
    /// second-order corrections).
    pub evaluations: usize,
    /// Numeric factorisations in this iteration: 1, or under [`Release::Afresh`] and
    /// [`Release::AtOnce`] 2 when the set of released rows changed after the first step.
    pub factorizations: usize,
}

/// The solver: problem, cost, current solution and every workspace.
pub struct TccSolver {
    /// The problem.
    pub problem: Problem,
    /// The secondary cost.
    pub cost: CostModel,
    /// Tunables.
    pub config: SolverConfig,
    states: Vec<KeyframeState>,
    trial: Vec<KeyframeState>,
    kin: KinematicsCache,
    values: RowValues,
    jacobian: SparseRows,
    eval: EvalWorkspace,
    normal: Backend,
    step: StepWorkspace,
    cost_data: CostData,
    gradient: Vec<f64>,
    metric: Vec<f64>,
    weights0: Vec<f64>,
    correction: Vec<f64>,
    rate: Vec<f64>,
    released: ReleasedRows,
    dx: Vec<f64>,
    lambda: f64,
    alpha: f64,
    feasible0: bool,
    evaluations: usize,
    report: IterationReport,
    stationary: usize,
    rejections: usize,
}

impl TccSolver {
    /// Builds the solver from an initial guess `states` (keyframe 0 is the measurement).
    pub fn new(
        problem: Problem,
        cost: CostModel,
        states: Vec<KeyframeState>,
        config: SolverConfig,
    ) -> Result<Self, SolverError> {
        let n = problem.layout.n();
        let m = problem.n_rows();
        let jacobian = problem.jacobian();
        let normal = if config.dense {
            Backend::Dense(DenseNormalSolver::new(n))
        } else {
            Backend::Sparse(Box::new(NormalSolver::new(&jacobian)?))
        };
        let mut solver = Self {
            kin: KinematicsCache::new(&problem.scene, problem.graph.len()),
            values: problem.row_values(),
            eval: problem.workspace(),
            cost_data: cost.data(&problem),
            trial: states.clone(),
            states,
            jacobian,
            normal,
            step: StepWorkspace::new(n, m),
            gradient: vec![0.0; n],
            metric: vec![0.0; n],
            weights0: vec![0.0; m],
            correction: vec![0.0; n],
            rate: vec![0.0; m],
            released: ReleasedRows::new(m),
            dx: vec![0.0; n],
            lambda: config.lambda_initial,
            alpha: 1.0,
            feasible0: false,
            evaluations: 0,
            report: IterationReport::default(),
            stationary: 0,
            rejections: 0,
            problem,
            cost,
            config,
        };
        solver.clamp_robot_in(false);
        let (merit, ratio, cost) = solver.measure_current()?;
        solver.report = IterationReport {
            merit,
            max_error_ratio: ratio,
            cost,
            lambda: solver.lambda,
            ..Default::default()
        };
        Ok(solver)
    }

    /// The current solution, one state per keyframe.
    pub fn states(&self) -> &[KeyframeState] {
        &self.states
    }

    /// The name of the row block farthest outside its interval, with its |error| / tolerance.
    pub fn worst_row(&self) -> Option<(&str, f64)> {
        worst_block(&self.problem, &self.values).map(|(b, r)| (self.problem.blocks[b].name.as_str(), r))
    }

    /// Row values (y, error, weight) of the current solution.
    pub fn row_values(&self) -> &RowValues {
        &self.values
    }

    /// Per-keyframe kinematics of the current solution.
    pub fn kinematics(&self) -> &KinematicsCache {
        &self.kin
    }

    /// Ergonomic terms of each keyframe of the current solution.
    pub fn ergonomic_terms(&self) -> &[assist_ergonomics::objectives::ErgonomicTerms] {
        &self.cost_data.terms
    }

    /// The last report.
    pub fn report(&self) -> IterationReport {
        self.report
    }

    /// Replaces the measurement (keyframe 0) and warm-starts from the current solution (restarting
    /// the convergence test only if the solution no longer meets its constraints). The constant
    /// dimensions of the other keyframes follow the measurement (so this is for problems built
    /// around the measurement, not for ones with dimensions fixed elsewhere).
    pub fn set_measurement(&mut self, measured: &KeyframeState) -> Result<(), SolverError> {
        let cur = &self.states[0];
        if measured.human_q.len() != cur.human_q.len()
            || measured.robot_q.len() != cur.robot_q.len()
            || measured.objects.len() != cur.objects.len()
        {
            return Err(SolverError::InvalidMeasurement(format!(
                "expected {} human joints, {} robot joints and {} objects, got {}, {} and {}",
                cur.human_q.len(),
                cur.robot_q.len(),
                cur.objects.len(),
                measured.human_q.len(),
                measured.robot_q.len(),
                measured.objects.len()
            )));
        }
        let finite = measured
            .human_q
            .iter()
            .chain(&measured.robot_q)
            .all(|v| v.is_finite())
            && measured.objects.iter().all(|p| {
                p.translation
                    .vector
                    .iter()
                    .chain(p.rotation.matrix().iter())
                    .all(|v| v.is_finite())
            });
        if !finite {
            return Err(SolverError::InvalidMeasurement(
                "the measurement holds NaN or infinite values".into(),
            ));
        }
        self.states[0].copy_from(measured);
        // Constant dimensions of later keyframes (objects nobody moves, the robot where it does not
        // intervene, locked joints) are the measurement too.
        let layout = &self.problem.layout;
        let (head, rest) = self.states.split_at_mut(1);
        let m = &head[0];
        for (i, st) in rest.iter_mut().enumerate() {
            let k = i + 1;
            for (j, q) in st.human_q.iter_mut().enumerate() {
                if layout.col(k, Body::Human, j).is_none() {
                    *q = m.human_q[j];
                }
            }
            for (j, q) in st.robot_q.iter_mut().enumerate() {
                if layout.col(k, Body::Robot, j).is_none() {
                    *q = m.robot_q[j];
                }
            }
            for (o, p) in st.objects.iter_mut().enumerate() {
                if layout.col(k, Body::Object(o), 0).is_none() {
                    *p = m.objects[o];
                }
            }
        }
        let (merit, ratio, cost) = self.measure_current()?;
        // A measurement that leaves the current solution within tolerance (sensor noise, a person
        // standing still) keeps the convergence state; one that breaks a constraint restarts it.
        if ratio > 1.0 {
            // A fresh start: a damping grown past the stall limit would keep it stalled.
            self.lambda = self.config.lambda_initial;
            self.report.stalled = false;
            self.alpha = 1.0;
            self.stationary = 0;
            self.rejections = 0;
            self.released.clear();
            self.report.iteration = 0;
            self.report.converged = false;
        }
        self.report.merit = merit;
        self.report.max_error_ratio = ratio;
        self.report.cost = cost;
        Ok(())
    }

    /// Runs iterations until convergence, a stall, or `max_iterations`; returns the last report.
    pub fn solve(&mut self, max_iterations: usize) -> Result<IterationReport, SolverError> {
        for _ in 0..max_iterations {
            let r = self.iterate()?;
            if r.converged || r.stalled {
                break;
            }
        }
        Ok(self.report)
    }

    /// One iteration. Does not allocate.
    pub fn iterate(&mut self) -> Result<IterationReport, SolverError> {
        // Linearise at the current solution.
        self.kin
            .update(&self.problem.scene, &self.states)
            .map_err(|e| SolverError::Diverged(e.to_string()))?;
        self.problem.evaluate(
            &self.kin,
            &self.states,
            &mut self.values,
            Some(&mut self.jacobian),
            &mut self.eval,
        );
        let c0 = self.cost.evaluate(
            &self.problem,
            &self.kin,
            &self.states,
            &mut self.cost_data,
            Some(&mut self.gradient),
        );
        let phi0 = merit(&self.values);
        if !phi0.is_finite() || !c0.total.is_finite() || self.gradient.iter().any(|g| !g.is_finite()) {
            return Err(SolverError::Diverged(format!(
                "non-finite merit {phi0}, cost {} or cost gradient at iteration {}",
                c0.total, self.report.iteration
            )));
        }
        // W = the layout's metric (a floor) + the cost's curvature: LM damping and the secondary
        // step's metric both see how expensive each dimension is.
        for ((w, base), curv) in self
            .metric
            .iter_mut()
            .zip(&self.problem.layout.metric)
            .zip(&self.cost_data.curvature)
        {
            *w = self.config.metric_floor * base + curv;
        }
        if self.config.release == Release::Afresh {
            self.released.clear();
        }
        self.released.carry(&self.problem, &mut self.values);
        self.compute_step()?;
        self.evaluations = 1;
        let mut factorizations = 1;
        // Under `Release::NextIteration` a change of the set waits for the next iteration's step.
        let apply_now = self.config.release != Release::NextIteration;
        if self.update_released(apply_now) && apply_now {
            self.compute_step()?;
            factorizations += 1;
        }
        limit_inf_norm(&mut self.step.dx_primary, self.config.max_primary_step);
        self.weights0.copy_from_slice(&self.values.weight);
        let pg_max = inf_norm(&self.step.projected_gradient);
        let alpha_cap = if pg_max > 0.0 {
            (self.config.max_secondary_step / pg_max).min(1.0)
        } else {
            0.0
        };
        let ratio0 = max_error_ratio(&self.problem, &self.values);
        let feasible0 = ratio0 <= 1.0;
        self.feasible0 = feasible0;
        let allowance = FEASIBLE_DRIFT;

        let mut alpha = (2.0 * self.alpha).min(alpha_cap);
        let mut accepted = None;
        let mut trials = 0;
        let lowers_merit = |phi: f64, c: &CostValue| phi < phi0 || (phi <= phi0 && c.total < c0.total);
        for attempt in 0..=self.config.max_backtracks + 1 {
            let last = attempt == self.config.max_backtracks + 1;
            // While rows are violated, the secondary step changes the active rows only by O(λ),
            // so when the first trial fails the primary step alone is checked before shorter
            // secondary steps: if it fails too, λ grows at once instead of after the halvings.
            if !feasible0 && attempt == 1 && !last {
                if alpha == 0.0 {
                    // No secondary step (α's cap is 0): the first trial was the primary step alone.
                    break;
                }
                trials += 1;
                let (phi, _, c) = self.try_step(0.0)?;
                if !lowers_merit(phi, &c) {
                    break;
                }
            }
            trials += 1;
            let a = if last { 0.0 } else { alpha };
            let (phi, ratio, c) = self.try_step(a)?;
            let ok = if feasible0 {
                let descends = (ratio <= allowance || phi <= phi0) && c.total < c0.total;
                // The primary step alone may restore the rows that drifted inside the tolerance.
                let restores = last && phi < 0.5 * phi0;
                descends || restores
            } else {
                lowers_merit(phi, &c)
            };
            if ok {
                accepted = Some((a, phi, ratio, c));
                break;
            }
            alpha *= 0.5;
        }

        let report = &mut self.report;
        report.iteration += 1;
        let was_accepted = accepted.is_some();
        match accepted {
            Some((a, phi, ratio, c)) => {
                std::mem::swap(&mut self.states, &mut self.trial);
                self.lambda = (self.lambda / 3.0).max(self.config.lambda_min);
                if a > 0.0 {
                    self.alpha = a;
                }
                let rel = (c0.total - c.total).abs() / c0.total.abs().max(1e-12);
                self.stationary = if ratio <= 1.0 && rel < self.config.cost_tolerance {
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
                if !feasible0 {
                    self.lambda *= 10.0;
                }
                self.alpha = (alpha_cap * 1e-3).max(self.alpha * 0.25);
                // A feasible point where no step lowers the cost, several times over, is stationary.
                self.rejections = if feasible0 { self.rejections + 1 } else { 0 };
                report.accepted = false;
                report.alpha = 0.0;
            }
        }
        report.lambda = self.lambda;
        report.trials = trials;
        report.evaluations = self.evaluations;
        report.factorizations = factorizations;
        report.stalled = self.lambda > self.config.lambda_max;
        report.converged = report.max_error_ratio <= 1.0
            && (self.stationary >= self.config.stationary_iterations
                || self.rejections >= 2 * self.config.stationary_iterations);
        if report.stalled {
            self.lambda = self.config.lambda_max;
        }
        // Leave values and kinematics describing the current solution.
        if !was_accepted {
            self.measure_current()?;
        }
        Ok(self.report)
    }

    /// Evaluates `states + Δx₁ − a P g` into the trial buffer; returns (φ, error ratio, cost). Leaves
    /// `kin` and `values` at the trial.
    fn try_step(&mut self, a: f64) -> Result<(f64, f64, CostValue), SolverError> {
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
        apply_step(&mut self.trial, &self.problem.layout, &self.dx);
        self.clamp_robot_in(true);
        self.evaluations += 1;
        self.kin
            .update(&self.problem.scene, &self.trial)
            .map_err(|e| SolverError::Diverged(e.to_string()))?;
        self.problem
            .evaluate(&self.kin, &self.trial, &mut self.values, None, &mut self.eval);
        if self.config.second_order_correction && a > 0.0 && self.feasible0 {
            // Second-order correction through the same factor: pull the rows that were active at the
            // linearisation point back onto their bounds, `Δx_c = H⁻¹ Jᵀ W_r e(trial)`.
            self.jacobian
                .tmul_weighted(&self.weights0, &self.values.error, &mut self.correction);
            self.normal.solve_in_place(&mut self.correction);
            limit_inf_norm(&mut self.correction, self.config.max_primary_step);
            apply_step(&mut self.trial, &self.problem.layout, &self.correction);
            self.evaluations += 1;
            self.clamp_robot_in(true);
            self.kin
                .update(&self.problem.scene, &self.trial)
                .map_err(|e| SolverError::Diverged(e.to_string()))?;
            self.problem
                .evaluate(&self.kin, &self.trial, &mut self.values, None, &mut self.eval);
        }
        let c = self
            .cost
            .evaluate(&self.problem, &self.kin, &self.trial, &mut self.cost_data, None);
        let phi = merit(&self.values);
        if !phi.is_finite() || !c.total.is_finite() {
            return Err(SolverError::Diverged(format!(
                "non-finite merit {phi} or cost {} after a step at λ = {}",
                c.total, self.lambda
            )));
        }
        Ok((phi, max_error_ratio(&self.problem, &self.values), c))
    }

    fn measure_current(&mut self) -> Result<(f64, f64, CostValue), SolverError> {
        self.kin
            .update(&self.problem.scene, &self.states)
            .map_err(|e| SolverError::Diverged(e.to_string()))?;
        self.problem
            .evaluate(&self.kin, &self.states, &mut self.values, None, &mut self.eval);
        let c = self
            .cost
            .evaluate(&self.problem, &self.kin, &self.states, &mut self.cost_data, None);
        Ok((
            merit(&self.values),
            max_error_ratio(&self.problem, &self.values),
            c,
        ))
    }

    /// The hierarchical step at the current linearisation, weights and metric.
    fn compute_step(&mut self) -> Result<(), SolverError> {
        hierarchical_step(
            &mut self.normal,
            &self.jacobian,
            &self.values.error,
            &self.values.weight,
            &self.metric,
            self.lambda,
            &self.gradient,
            &mut self.step,
        )?;
        Ok(())
    }

    /// Updates the released rows from the step just computed ([`crate::release`]), their weights
    /// too if `apply_now`; true if the set changed.
    fn update_released(&mut self, apply_now: bool) -> bool {
        self.jacobian.mul(&self.step.projected_gradient, &mut self.rate);
        self.released.update(
            &self.problem,
            &mut self.values,
            &self.rate,
            self.lambda,
            apply_now,
        )
    }

    fn clamp_robot_in(&mut self, trial: bool) {
        let robot = &self.problem.scene.robot;
        let states = if trial { &mut self.trial } else { &mut self.states };
        for st in states.iter_mut() {
            for (q, j) in st.robot_q.iter_mut().zip(&robot.joints) {
                *q = q.clamp(j.limits.lower, j.limits.upper);
            }
        }
    }
}

/// The normal-equation backend in use.
enum Backend {
    Sparse(Box<NormalSolver>),
    Dense(DenseNormalSolver),
}

impl NormalEquations for Backend {
    fn factorize(
        &mut self,
        j: &SparseRows,
        w: &[f64],
        lambda: f64,
        metric: &[f64],
    ) -> Result<(), LinalgError> {
        match self {
            Backend::Sparse(s) => s.factorize(j, w, lambda, metric),
            Backend::Dense(d) => d.factorize(j, w, lambda, metric),
        }
    }

    fn solve_in_place(&mut self, x: &mut [f64]) {
        match self {
            Backend::Sparse(s) => s.solve_in_place(x),
            Backend::Dense(d) => d.solve_in_place(x),
        }
    }
}

/// Once every row is within tolerance, a step that lowers the cost may let rows drift up to this
/// fraction of their tolerance (the next primary step pulls them back).
const FEASIBLE_DRIFT: f64 = 0.5;
