//! The anytime TCC solver: one call to [`TccSolver::iterate`] performs one hierarchical
//! Levenberg–Marquardt iteration (../shared/design/SOLVER.md, "One iteration") and leaves the current
//! solution, its residuals and its costs readable.
//!
//! Step: `Δx = Δx₁ − α P g` with `g = ∇(w₁ c₁) + S ∇(w₂ c₂)`. c₁ (motion between parent and child,
//! joint-limit barrier) regularises every unknown, as part of the primary level; the ergonomic c₂
//! reaches only the selected dimensions S (human joints and intervention dimensions). Both are
//! projected into the null space of the active rows, so they never fight the predictions. That is
//! [`Hierarchy::Projected`], the default; [`Hierarchy::Paper`] is the paper's eq. 8 instead
//! (`crate::step::paper_step`: c₁ re-projected into the prediction term's row targets, A after P).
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

mod bounds;
mod data;
mod iterate;

use std::sync::Arc;

use thiserror::Error;

pub use crate::config::{Hierarchy, Release, SolverConfig};
use crate::cost::{CostModel, CostValue};
use crate::dense::DenseNormalSolver;
use crate::kinematics::KinematicsCache;
use crate::linalg::{LinalgError, NormalEquations, NormalSolver, SparseRows};
pub use crate::measure::{max_error_ratio, worst_block};
use crate::problem::{Problem, RowValues};
use crate::state::KeyframeState;
pub use bounds::ActiveBound;
pub use data::SolverData;

/// Why a solve cannot go on.
#[derive(Debug, Error)]
pub enum SolverError {
    /// A state, residual or cost became NaN or infinite.
    #[error("the solve diverged: {0}")]
    Diverged(String),
    /// The measurement does not fit the problem.
    #[error("invalid measurement: {0}")]
    InvalidMeasurement(String),
    /// The data was sized for another model than the one it is iterated with.
    #[error("the solver data does not fit the model: {0}")]
    WrongModel(String),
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

/// The immutable part of a solve (Pinocchio's `Model`): the problem, the secondary cost and the
/// tunables. Several solves of one problem share one through an [`Arc`] (the solver daemon's
/// restarts from another initial guess).
#[derive(Clone)]
pub struct SolverModel {
    /// The problem.
    pub problem: Problem,
    /// The secondary cost.
    pub cost: CostModel,
    /// Tunables.
    pub config: SolverConfig,
}

/// A solve: its immutable [`SolverModel`] and its [`SolverData`], with the data's methods taking
/// the model for the caller.
pub struct TccSolver {
    /// The problem, cost and tunables.
    pub model: Arc<SolverModel>,
    data: SolverData,
}

impl TccSolver {
    /// Builds the solver from an initial guess `states` (keyframe 0 is the measurement).
    pub fn new(
        problem: Problem,
        cost: CostModel,
        states: Vec<KeyframeState>,
        config: SolverConfig,
    ) -> Result<Self, SolverError> {
        Self::from_model(
            Arc::new(SolverModel {
                problem,
                cost,
                config,
            }),
            states,
        )
    }

    /// A solve of the shared `model` from the initial guess `states`.
    pub fn from_model(model: Arc<SolverModel>, states: Vec<KeyframeState>) -> Result<Self, SolverError> {
        let data = SolverData::new(&model, states)?;
        Ok(Self { model, data })
    }

    /// The problem.
    pub fn problem(&self) -> &Problem {
        &self.model.problem
    }

    /// The secondary cost.
    pub fn cost(&self) -> &CostModel {
        &self.model.cost
    }

    /// The current solution, one state per keyframe.
    pub fn states(&self) -> &[KeyframeState] {
        self.data.states()
    }

    /// The name of the row block farthest outside its interval, with its |error| / tolerance.
    pub fn worst_row(&self) -> Option<(&str, f64)> {
        self.data.worst_row(&self.model)
    }

    /// Row values (y, error, weight) of the current solution.
    pub fn row_values(&self) -> &RowValues {
        self.data.row_values()
    }

    /// Per-keyframe kinematics of the current solution.
    pub fn kinematics(&self) -> &KinematicsCache {
        self.data.kinematics()
    }

    /// Ergonomic terms of each keyframe of the current solution.
    pub fn ergonomic_terms(&self) -> &[assist_ergonomics::objectives::ErgonomicTerms] {
        self.data.ergonomic_terms()
    }

    /// The interval rows at a bound at the current solution, with their multipliers
    /// ([`SolverData::active_bounds`]).
    pub fn active_bounds(&mut self) -> Result<Vec<ActiveBound>, SolverError> {
        self.data.active_bounds(&self.model)
    }

    /// The last report.
    pub fn report(&self) -> IterationReport {
        self.data.report()
    }

    /// Replaces the measurement (keyframe 0): [`SolverData::set_measurement`].
    pub fn set_measurement(&mut self, measured: &KeyframeState) -> Result<(), SolverError> {
        self.data.set_measurement(&self.model, measured)
    }

    /// Replaces the keyframes' probabilities in c₂ (one per keyframe, keyframe 0's ignored: it is
    /// the measurement) and restarts the convergence test, keeping the solution, the damping and
    /// the released rows: the rows do not change, so a solution within tolerance stays so. The
    /// model is copied first if another solve shares it. A count other than the keyframes', or a
    /// weight that is negative or not finite, is refused and changes nothing.
    pub fn set_keyframe_weights(&mut self, weights: &[f64]) -> Result<(), SolverError> {
        let n = self.model.cost.keyframe_weight.len();
        if weights.len() != n || weights.iter().any(|w| !(w.is_finite() && *w >= 0.0)) {
            return Err(SolverError::WrongModel(format!(
                "keyframe weights {weights:?} for {n} keyframes"
            )));
        }
        let model = Arc::make_mut(&mut self.model);
        model.cost.keyframe_weight.copy_from_slice(weights);
        model.cost.keyframe_weight[0] = 0.0;
        self.data.restart_convergence(&self.model)
    }

    /// Runs iterations until convergence, a stall, or `max_iterations`; returns the last report.
    pub fn solve(&mut self, max_iterations: usize) -> Result<IterationReport, SolverError> {
        self.data.solve(&self.model, max_iterations)
    }

    /// One iteration ([`SolverData::iterate`]). Does not allocate.
    pub fn iterate(&mut self) -> Result<IterationReport, SolverError> {
        self.data.iterate(&self.model)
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
