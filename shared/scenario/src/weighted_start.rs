//! Where a tree's coupled solve starts (the solver daemon at load, and the evaluation of how it
//! takes a prior): the hedge as the study solves it, and when a belief weights the branches (the
//! prior across runs, before any motion) the best of the hedge and each branch's own optimum,
//! since the hedge's basin is not always the weighted problem's.

use assist_tcc::solver::{SolverError, TccSolver};
use assist_tcc::state::KeyframeState;

use crate::build::BuildOptions;
use crate::error::ScenarioError;
use crate::methods::{settle, Method, MethodConfig};
use crate::Scenario;

/// What [`Scenario::weighted_start`] found.
#[derive(Debug, Clone)]
pub struct WeightedStart {
    /// The winning candidate: 0 the hedged solution, `b + 1` branch `b`'s own optimum; `None`
    /// when no candidate's weighted solve converged within every tolerance (then `states` are
    /// the hedged solution's).
    pub candidate: Option<usize>,
    /// The weighted solve's solution from the winning candidate: states of this tree's
    /// keyframes.
    pub states: Vec<KeyframeState>,
    /// The candidates that failed (a build or a solve error), each with its error; they are
    /// left out.
    pub failed: Vec<(usize, String)>,
}

impl Scenario {
    /// The coupled solve with the file's probabilities from the sensed state `sensed`: the
    /// study's Coupled multistart (the intervened objects' headings as starts, the least c₂
    /// kept), settled (restarted from its own solution while that lowers c₂). One start from the
    /// built states can end in a worse basin (`docs/BELIEF.md`, tree_mug).
    pub fn hedge(&self, sensed: &KeyframeState, config: &MethodConfig) -> Result<TccSolver, ScenarioError> {
        let first = self.solve_method(sensed, Method::Coupled, config)?.solver;
        settle(first, config.max_iterations).map_err(|e| self.start_error(e))
    }

    /// Where to solve this tree from with every branch kept and weighted by `belief` (one
    /// probability per branch of the first branching, as [`Scenario::weighted`] takes it).
    /// Candidates: `hedged` (a solution of this scenario with the file's probabilities) and,
    /// for each branch, the tree pruned to it solved once from `hedged`'s states with the
    /// measurement `sensed` (the other branches' keyframes from `hedged`). Each is solved with
    /// the weights for at most `max_iterations`; the one that converges within every tolerance
    /// with the least weighted c₂ wins. The solves use `hedged`'s configuration. An error only
    /// for a `belief` the scenario refuses.
    pub fn weighted_start(
        &self,
        sensed: &KeyframeState,
        hedged: &TccSolver,
        belief: &[f64],
        max_iterations: usize,
    ) -> Result<WeightedStart, ScenarioError> {
        let n = self.branching_or_err()?.roots.len();
        let weights = self.weighted(belief)?.keyframe_weights();
        let mut found = WeightedStart {
            candidate: None,
            states: hedged.states().to_vec(),
            failed: Vec::new(),
        };
        // One weighted model for every candidate (setting the weights copies the shared model).
        let mut weighted = TccSolver::from_model(hedged.model.clone(), hedged.states().to_vec())
            .map_err(|e| self.start_error(e))?;
        weighted
            .set_keyframe_weights(&weights)
            .map_err(|e| self.start_error(e))?;
        let mut least = f64::INFINITY;
        for candidate in 0..=n {
            let solved = match candidate {
                0 => Ok(hedged.states().to_vec()),
                c => self.own_optimum(sensed, hedged, n, c - 1, max_iterations),
            }
            .and_then(|states| {
                let mut s =
                    TccSolver::from_model(weighted.model.clone(), states).map_err(|e| self.start_error(e))?;
                let r = s.solve(max_iterations).map_err(|e| self.start_error(e))?;
                Ok((r, s))
            });
            match solved {
                Ok((r, s)) if r.converged && r.max_error_ratio <= 1.0 && r.cost.ergonomic < least => {
                    least = r.cost.ergonomic;
                    found.candidate = Some(candidate);
                    found.states = s.states().to_vec();
                }
                Ok(_) => {}
                Err(e) => found.failed.push((candidate, e.to_string())),
            }
        }
        Ok(found)
    }

    fn start_error(&self, e: SolverError) -> ScenarioError {
        ScenarioError::Solve {
            source_name: self.source_name.clone(),
            problem: format!("the weighted start: {e}"),
        }
    }

    /// Branch `b` (of `n`) alone solved once from `hedged`'s states with the measurement
    /// `sensed`, as states of this tree's keyframes (the other branches' from `hedged`).
    fn own_optimum(
        &self,
        sensed: &KeyframeState,
        hedged: &TccSolver,
        n: usize,
        b: usize,
        max_iterations: usize,
    ) -> Result<Vec<KeyframeState>, ScenarioError> {
        let pruned = self.pruned(&(0..n).map(|i| i == b).collect::<Vec<_>>())?;
        let mut built = pruned.build(sensed, BuildOptions::default())?;
        for (kf, st) in pruned.graph.keyframes().iter().zip(&mut built.states) {
            if let Ok(k) = self.graph.id(&kf.name) {
                st.clone_from(&hedged.states()[k]);
            }
        }
        let fail = |e: SolverError| pruned.start_error(e);
        let mut s =
            TccSolver::new(built.problem, built.cost, built.states, hedged.model.config).map_err(fail)?;
        s.set_measurement(sensed).map_err(fail)?;
        s.solve(max_iterations).map_err(fail)?;
        let mut states = hedged.states().to_vec();
        for (c, kf) in pruned.graph.keyframes().iter().enumerate() {
            if let Ok(k) = self.graph.id(&kf.name) {
                states[k].clone_from(&s.states()[c]);
            }
        }
        Ok(states)
    }
}
