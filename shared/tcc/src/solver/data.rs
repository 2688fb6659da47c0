//! The mutable part of a solve ([`SolverData`]): the current solution, every workspace, the
//! damping state and the last report, sized once from its [`SolverModel`]; and what it offers
//! between iterations (the solution, its rows and costs, a new measurement).

use assist_world::Body;

use super::{Backend, IterationReport, SolverError, SolverModel};
use crate::cost::{CostData, CostValue};
use crate::dense::DenseNormalSolver;
use crate::kinematics::KinematicsCache;
use crate::linalg::{NormalSolver, SparseRows};
use crate::measure::worst_block;
use crate::problem::{EvalWorkspace, RowValues};
use crate::release::ReleasedRows;
use crate::state::KeyframeState;
use crate::step::StepWorkspace;

/// The mutable part of a solve (Pinocchio's `Data`): the current solution and trial, every
/// workspace, the damping state and the last report. Nothing is allocated after [`Self::new`].
pub struct SolverData {
    pub(super) states: Vec<KeyframeState>,
    pub(super) trial: Vec<KeyframeState>,
    pub(super) kin: KinematicsCache,
    pub(super) values: RowValues,
    pub(super) jacobian: SparseRows,
    pub(super) eval: EvalWorkspace,
    pub(super) normal: Backend,
    pub(super) step: StepWorkspace,
    pub(super) cost_data: CostData,
    pub(super) gradient: Vec<f64>,
    pub(super) metric: Vec<f64>,
    pub(super) weights0: Vec<f64>,
    pub(super) correction: Vec<f64>,
    pub(super) rate: Vec<f64>,
    pub(super) released: ReleasedRows,
    /// Every row's interval (the paper's hierarchy clips its targets into it).
    pub(super) row_lo: Vec<f64>,
    pub(super) row_hi: Vec<f64>,
    pub(super) dx: Vec<f64>,
    pub(super) lambda: f64,
    pub(super) alpha: f64,
    pub(super) feasible0: bool,
    pub(super) evaluations: usize,
    pub(super) report: IterationReport,
    pub(super) stationary: usize,
    pub(super) rejections: usize,
}

impl SolverData {
    /// The workspace of `model`'s solve from the initial guess `states` (keyframe 0 is the
    /// measurement); sizes every buffer.
    pub fn new(model: &SolverModel, states: Vec<KeyframeState>) -> Result<Self, SolverError> {
        let (problem, cost, config) = (&model.problem, &model.cost, &model.config);
        let n = problem.layout.n();
        let m = problem.n_rows();
        let jacobian = problem.jacobian();
        let (row_lo, row_hi) = problem.row_bounds();
        let normal = if config.dense {
            Backend::Dense(DenseNormalSolver::new(n))
        } else {
            Backend::Sparse(Box::new(NormalSolver::new(&jacobian)?))
        };
        let mut solver = Self {
            kin: KinematicsCache::new(&problem.world, problem.graph.len()),
            values: problem.row_values(),
            eval: problem.workspace(),
            cost_data: cost.data(problem),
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
            row_lo,
            row_hi,
            dx: vec![0.0; n],
            lambda: config.lambda_initial,
            alpha: 1.0,
            feasible0: false,
            evaluations: 0,
            report: IterationReport::default(),
            stationary: 0,
            rejections: 0,
        };
        solver.clamp_robot_in(model, false);
        let (merit, ratio, cost) = solver.measure_current(model)?;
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

    /// The name of the row block of `model` farthest outside its interval, with its |error| /
    /// tolerance.
    pub fn worst_row<'m>(&self, model: &'m SolverModel) -> Option<(&'m str, f64)> {
        worst_block(&model.problem, &self.values).map(|(b, r)| (model.problem.blocks[b].name.as_str(), r))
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
    pub fn set_measurement(
        &mut self,
        model: &SolverModel,
        measured: &KeyframeState,
    ) -> Result<(), SolverError> {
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
        let layout = &model.problem.layout;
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
        let measured = self.measure_current(model)?;
        // A measurement that leaves the current solution within tolerance (sensor noise, a person
        // standing still) keeps the convergence state; one that breaks a constraint restarts it.
        if measured.1 > 1.0 {
            // A fresh start: a damping grown past the stall limit would keep it stalled.
            self.lambda = model.config.lambda_initial;
            self.report.stalled = false;
            self.alpha = 1.0;
            self.released.clear();
            self.restart_test();
        }
        self.report_measured(measured);
        Ok(())
    }

    /// The cost changed ([`super::TccSolver::set_keyframe_weights`]): the current solution's
    /// cost measured again and the convergence test started anew.
    pub(super) fn restart_convergence(&mut self, model: &SolverModel) -> Result<(), SolverError> {
        let measured = self.measure_current(model)?;
        self.restart_test();
        self.report_measured(measured);
        Ok(())
    }

    /// The convergence test from the start: no stationary or rejected iteration counted yet.
    fn restart_test(&mut self) {
        self.stationary = 0;
        self.rejections = 0;
        self.report.iteration = 0;
        self.report.converged = false;
    }

    /// Merit, largest error ratio and cost of the current solution into the report.
    fn report_measured(&mut self, (merit, ratio, cost): (f64, f64, CostValue)) {
        self.report.merit = merit;
        self.report.max_error_ratio = ratio;
        self.report.cost = cost;
    }

    /// Runs iterations until convergence, a stall, or `max_iterations`; returns the last report.
    pub fn solve(
        &mut self,
        model: &SolverModel,
        max_iterations: usize,
    ) -> Result<IterationReport, SolverError> {
        for _ in 0..max_iterations {
            let r = self.iterate(model)?;
            if r.converged || r.stalled {
                break;
            }
        }
        Ok(self.report)
    }
}
