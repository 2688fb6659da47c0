//! The solved problem follows the branch belief ([`super::belief`]): when the belief asks for
//! other weights of the same branches, both solves (coupled and the no-intervention reference)
//! take the weighted scenario's keyframe weights in place (their solutions, damping and starts
//! kept: the rows are the same, so the goals stay as valid as they were); when it asks for other
//! branches, both are rebuilt from the pruned scenario around the current measurement, warm from
//! their current solutions (keyframes matched by name; a branch that comes back starts from the
//! scenario's initial guess), and the coupled solve's starts begin anew.

use std::time::Instant;

use anyhow::Result;
use assist_scenario::{BuildOptions, Scenario};
use assist_tcc::solver::{SolverConfig, TccSolver};

use super::belief::Change;
use super::Daemon;

/// Goal id of each intervention of `active` (the solved scenario) and its keyframe in `full`
/// (the file's scenario): the id is the object and that keyframe's index, so that it stays the
/// same whatever is pruned.
pub(super) fn goal_ids(active: &Scenario, full: &Scenario) -> Result<Vec<(u64, usize)>> {
    active
        .interventions
        .iter()
        .map(|&(o, k, _)| {
            let name = &active.graph.keyframes()[k].name;
            let k_full = full
                .graph
                .id(name)
                .map_err(|_| anyhow::anyhow!("keyframe {name} is not in {}", full.source_name))?;
            Ok((((o as u64 + 1) << 16) | k_full as u64, k_full))
        })
        .collect()
}

impl Daemon {
    /// Switches the solved problem when the belief asks for it; the belief takes the switch
    /// only once both solves are rebuilt (a failed one is tried again later).
    pub(super) fn follow_belief(&mut self) {
        let now = Instant::now();
        let Some(b) = self.belief.as_ref() else {
            return;
        };
        let change = b.change(now);
        if change == Change::None {
            return;
        }
        let switched = b.plan().and_then(|plan| {
            match change {
                Change::Reweight => self.reweight(plan.scenario),
                _ => self.switch_to(plan.scenario),
            }
            .map(|()| plan.weights)
        });
        let b = self.belief.as_mut().expect("checked above");
        match switched {
            Ok(weights) => {
                if change == Change::Prune {
                    let kept: Vec<bool> = weights.iter().map(|w| *w > 0.0).collect();
                    self.problems.log(format_args!(
                        "belief {weights:.3?}: solving the branches {kept:?} ({} of {} keyframes)",
                        self.scn.graph.len(),
                        b.full.graph.len()
                    ));
                }
                b.commit(weights, now);
            }
            Err(e) => {
                b.failed(now);
                self.problems
                    .error("belief", format!("belief: switching the problem: {e:#}"));
            }
        }
    }

    /// Both solves take `active`'s keyframe weights (the same keyframes as the solved scenario's,
    /// other weights): the cost changes, the rows do not.
    fn reweight(&mut self, active: Scenario) -> Result<()> {
        let same = active.graph.len() == self.scn.graph.len()
            && (0..active.graph.len())
                .all(|k| active.graph.keyframes()[k].name == self.scn.graph.keyframes()[k].name);
        anyhow::ensure!(
            same,
            "re-weighting {} changes its keyframes",
            self.scn.source_name
        );
        let weights = active.keyframe_weights();
        let old = self.coupled.cost().keyframe_weight.clone();
        self.coupled.set_keyframe_weights(&weights)?;
        if let Err(e) = self.none.set_keyframe_weights(&weights) {
            // Both solves keep one set of weights.
            self.coupled.set_keyframe_weights(&old)?;
            return Err(e.into());
        }
        self.scn = active;
        self.dirty = true;
        self.next_iteration = Instant::now();
        Ok(())
    }

    /// Both solves rebuilt from `active`, warm; the robot's rejections carried over.
    fn switch_to(&mut self, active: Scenario) -> Result<()> {
        let solver = |interventions: bool, warm: &TccSolver| -> Result<TccSolver> {
            let opts = BuildOptions {
                interventions,
                ..BuildOptions::default()
            };
            let mut b = active.build(&self.measured, opts)?;
            for (kf, st) in active.graph.keyframes().iter().zip(&mut b.states) {
                if let Ok(k) = self.scn.graph.id(&kf.name) {
                    st.clone_from(&warm.states()[k]);
                }
            }
            let mut s = TccSolver::new(b.problem, b.cost, b.states, SolverConfig::default())?;
            s.set_measurement(&self.measured)?;
            Ok(s)
        };
        let coupled = solver(true, &self.coupled)?;
        let none = solver(false, &self.none)?;
        let full = self.belief.as_ref().map_or(&self.scn, |b| &b.full);
        let ids = goal_ids(&active, full)?;
        let mut starts = super::starts::Starts::new(&active, &coupled, coupled.states().to_vec());
        starts.carry_rejected(&self.starts);
        (self.goal_ids, self.goal_keyframes) = ids.into_iter().unzip();
        self.starts = starts;
        self.starts_exhausted = false;
        (self.coupled, self.none, self.scn) = (coupled, none, active);
        self.settled = [false; 2];
        self.dirty = true;
        self.next_iteration = Instant::now();
        Ok(())
    }
}
