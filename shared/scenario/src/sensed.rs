//! The sensed posture of keyframe 0 when no skeleton is available (tests, the study, the demo): the
//! subject's neutral posture placed at a base pose on the floor or the seat, then solved for the
//! first keyframe's tasks (cane on the floor, balance, ...) with the feet or the seat kept where
//! they were placed, minimising the deviation from the preferred posture.

use assist_model::Pose;
use assist_tcc::graph::KeyframeGraph;
use assist_tcc::layout::UnknownMask;
use assist_tcc::problem::Problem;
use assist_tcc::solver::{SolverConfig, TccSolver};
use assist_tcc::state::KeyframeState;

use crate::build::Scenario;
use crate::compile::{constancy, same_task};
use crate::error::ScenarioError;
use crate::spec::TaskSpec;
use crate::tasks;

/// Iterations allowed for the sensed-posture solve.
pub const SENSED_MAX_ITERATIONS: usize = 400;

impl Scenario {
    /// Solves the sensed posture for a pelvis at `base`; the returned state holds the measured
    /// objects and the robot at home.
    pub fn sensed_state(&self, base: &Pose) -> Result<KeyframeState, ScenarioError> {
        let placed = self.measured_state(self.world.placed_posture(base, self.seated())?);
        // The feet (or the seat) stay where the subject was placed; every other task is solved,
        // minimising the deviation from the subject's preferred posture.
        let mut cost = self.cost_model(&placed)?;
        cost.keyframe_weight = vec![0.0, 1.0];
        let subject_preferred = self.world.subject.preferred_q.clone();
        cost.ergonomic = cost.ergonomic.with_preferred_posture(&subject_preferred);
        let mut solver = self.first_keyframe_solver(&placed, true, cost)?;
        let report = solver
            .solve(SENSED_MAX_ITERATIONS)
            .map_err(|e| self.sensed_error(e.to_string()))?;
        if report.max_error_ratio > 1.0 {
            return Err(self.sensed_error(format!(
                "after {} iterations a row is still {:.1}× its tolerance",
                report.iteration, report.max_error_ratio
            )));
        }
        Ok(solver.states()[1].clone())
    }

    /// A solver that projects a measured posture (a retargeted skeleton) onto the first
    /// keyframe's tasks: keyframe 0 holds the measurement, keyframe 1 the nearest posture (least
    /// joint motion, inside the joint limits) that stands, holds the cane, balances, ... as the
    /// scenario's sensed keyframe says. The feet move too (a skeleton a few cm above the floor is
    /// put on it). Feed each new measurement with [`TccSolver::set_measurement`], iterate, and take
    /// `states()[1]`: consecutive measurements warm-start from the last projection.
    pub fn measurement_projector(&self, measured: &KeyframeState) -> Result<TccSolver, ScenarioError> {
        let mut cost = self.cost_model(measured)?;
        cost.w_motion = 1.0;
        cost.w_ergonomic = 0.0;
        cost.keyframe_weight = vec![0.0, 0.0];
        self.first_keyframe_solver(measured, false, cost)
    }

    /// The two-keyframe problem of the first keyframe's tasks: keyframe 0 (`start`) fixed, keyframe
    /// 1's human joints unknown; with `keep_support`, the feet or the seat stay at keyframe 0's.
    fn first_keyframe_solver(
        &self,
        start: &KeyframeState,
        keep_support: bool,
        cost: assist_tcc::cost::CostModel,
    ) -> Result<TccSolver, ScenarioError> {
        let graph = KeyframeGraph::linear(&["start", "sensed"]).map_err(|source| ScenarioError::Graph {
            source_name: self.source_name.clone(),
            source,
        })?;
        let sites = self.sites();
        let mut blocks = Vec::new();
        for spec in &self.spec.keyframes[0].tasks {
            let name = &self.spec.keyframes[0].name;
            let at_sensed = tasks::expand(&sites, 1, name, std::slice::from_ref(spec))?;
            if keep_support && matches!(spec, TaskSpec::Stand { .. } | TaskSpec::Seat) {
                let at_start = tasks::expand(&sites, 0, name, std::slice::from_ref(spec))?;
                for (t, ts) in at_sensed.iter().zip(&at_start) {
                    debug_assert!(same_task(&t.block, &ts.block));
                    blocks.push(constancy(&t.block, 1, 0));
                }
            } else {
                blocks.extend(at_sensed.into_iter().map(|t| t.block));
            }
        }
        let model = &self.world.subject.model;
        let mask = UnknownMask {
            human: vec![
                vec![false; model.nq()],
                model
                    .joints
                    .iter()
                    .map(|j| j.limits.lower < j.limits.upper)
                    .collect(),
            ],
            robot: vec![false; 2],
            objects: vec![vec![false; self.world.objects.len()]; 2],
            objects_selected: vec![vec![false; self.world.objects.len()]; 2],
        };
        let problem = Problem::new(self.world.clone(), graph, blocks, &mask);
        let states = vec![start.clone(), start.clone()];
        TccSolver::new(problem, cost, states, SolverConfig::default())
            .map_err(|e| self.sensed_error(e.to_string()))
    }

    fn sensed_error(&self, problem: String) -> ScenarioError {
        ScenarioError::Sensed {
            source_name: self.source_name.clone(),
            problem,
        }
    }
}
