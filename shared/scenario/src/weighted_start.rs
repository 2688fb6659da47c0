//! Where a tree's solve starts when a belief weights its branches (the prior across runs, before
//! any motion): the hedge's basin is not always the weighted problem's, so each branch's
//! divergent optimum is tried as a start beside the hedged solution.

use assist_tcc::solver::{SolverError, TccSolver};
use assist_tcc::state::KeyframeState;

use crate::build::BuildOptions;
use crate::error::ScenarioError;
use crate::Scenario;

impl Scenario {
    /// The states of this tree's keyframes to solve from with every branch kept and weighted by
    /// `belief` (one probability per branch of the first branching, as [`Scenario::weighted`]
    /// takes it). Candidates: `hedged` (a solution of this scenario with the file's
    /// probabilities, the `sensed` state in keyframe 0), and for each branch its divergent
    /// optimum (the tree pruned to it, solved from `hedged`'s states) with the other branches'
    /// keyframes from `hedged`. Each is solved weighted for at most `max_iterations`; the
    /// solution that ends within every tolerance with the least c₂ is returned (`hedged`
    /// itself if none does). The solve's configuration is `hedged`'s.
    pub fn weighted_start(
        &self,
        sensed: &KeyframeState,
        hedged: &TccSolver,
        belief: &[f64],
        max_iterations: usize,
    ) -> Result<Vec<KeyframeState>, ScenarioError> {
        let br = self.branching_or_err()?;
        let fail = |e: SolverError| ScenarioError::Solve {
            source_name: self.source_name.clone(),
            problem: format!("the weighted start: {e}"),
        };
        let weights = self.weighted(belief)?.keyframe_weights();
        let mut best: Option<(f64, Vec<KeyframeState>)> = None;
        for start in 0..=br.roots.len() {
            let states = match start {
                0 => hedged.states().to_vec(),
                b => self.divergent_start(sensed, hedged, b - 1, max_iterations)?,
            };
            let mut s = TccSolver::from_model(hedged.model.clone(), states).map_err(fail)?;
            s.set_keyframe_weights(&weights).map_err(fail)?;
            let r = s.solve(max_iterations).map_err(fail)?;
            let c2 = r.cost.ergonomic;
            if r.max_error_ratio <= 1.0 && best.as_ref().is_none_or(|(least, _)| c2 < *least) {
                best = Some((c2, s.states().to_vec()));
            }
        }
        Ok(best.map_or_else(|| hedged.states().to_vec(), |(_, states)| states))
    }

    /// Branch `b`'s divergent optimum solved from `hedged`'s states, as states of this tree's
    /// keyframes (the other branches' from `hedged`).
    fn divergent_start(
        &self,
        sensed: &KeyframeState,
        hedged: &TccSolver,
        b: usize,
        max_iterations: usize,
    ) -> Result<Vec<KeyframeState>, ScenarioError> {
        let n = self.branching_or_err()?.roots.len();
        let pruned = self.pruned(&(0..n).map(|i| i == b).collect::<Vec<_>>())?;
        let mut built = pruned.build(sensed, BuildOptions::default())?;
        for (kf, st) in pruned.graph.keyframes().iter().zip(&mut built.states) {
            if let Ok(k) = self.graph.id(&kf.name) {
                st.clone_from(&hedged.states()[k]);
            }
        }
        let fail = |e: SolverError| ScenarioError::Solve {
            source_name: pruned.source_name.clone(),
            problem: format!("the divergent start: {e}"),
        };
        let mut s =
            TccSolver::new(built.problem, built.cost, built.states, hedged.model.config).map_err(fail)?;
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
