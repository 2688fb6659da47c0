//! The branch belief in the daemon (issue 26; the model is `assist_belief`'s): every sensed
//! posture is evidence of the branch of the scenario's first branching the person is taking;
//! the coupled solve is switched to the scenario weighted by the belief (when it moved by
//! [`REWEIGHT_STEP`], at most every [`REWEIGHT_PERIOD`]) or pruned to the branches above
//! `prune_below` (at once), warm from the current solution. Two rules keep the goals safe: no
//! goal is valid for an object the person may be reaching for (after the motion's onset, a
//! branch still in the problem grasps it first), and with `wait_for_decision` an intervention
//! inside a branch (after its first keyframe) waits until that branch is decided. A goal the
//! robot already executes is not changed by any of this (the robot adapter never changes a
//! started motion). The targets (where each branch's next keyframe puts the hands) come from the
//! coupled solve, again each time it converges while the person rests. The prior across runs is this subject's count of branches taken in this
//! scenario (`$ASSIST_STATE_DIR/belief/`); the run's decided branch is counted when the daemon
//! stops.

use std::path::PathBuf;
use std::time::{Duration, Instant};

use anyhow::Result;
use assist_belief::{BeliefData, BranchBelief, BranchPrior, Features};
use assist_ipc::Problems;
use assist_model::Data;
use assist_msgs::{BeliefStatus, Name, MAX_BRANCHES};
use assist_scenario::{Branching, Scenario};
use assist_tcc::state::KeyframeState;

/// A belief this far (in any branch) from the weights in use re-weights the solve.
pub(super) const REWEIGHT_STEP: f64 = 0.05;
/// Re-weightings are at least this far apart (prunings are not held back).
pub(super) const REWEIGHT_PERIOD: Duration = Duration::from_millis(100);

/// What the belief asks of the solved problem.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Change {
    /// Nothing.
    None,
    /// New weights, the same branches.
    Reweight,
    /// Other branches kept.
    Prune,
}

/// The belief over one tree, and what the solve uses of it.
pub(super) struct BeliefTrack {
    /// The scenario as its file has it; the daemon solves a weighted or pruned copy.
    pub full: Scenario,
    branching: Branching,
    names: Vec<String>,
    model: BranchBelief,
    features: Features,
    data: BeliefData,
    md: Data,
    values: Vec<f64>,
    /// Per branch, per object: the branch's first keyframe grasps it.
    grasps: Vec<Vec<bool>>,
    prior: BranchPrior,
    /// Where the prior is kept (`None`: its file was unreadable, and is left alone).
    prior_path: Option<PathBuf>,
    /// Branches in the solved problem.
    pub kept: Vec<bool>,
    /// Their weights in the solved problem.
    pub weights: Vec<f64>,
    last_change: Option<Instant>,
}

impl BeliefTrack {
    /// The belief of `full` (`None` for a chain or a tree of more than [`MAX_BRANCHES`]
    /// branches, logged), its targets from `states` (the initial solve), the prior from the state
    /// folder.
    pub fn new(full: &Scenario, states: &[KeyframeState], problems: &mut Problems) -> Result<Option<Self>> {
        let Some(branching) = full.branching() else {
            return Ok(None);
        };
        let names = full.branch_names(&branching);
        if names.len() > MAX_BRANCHES {
            problems.log(format_args!(
                "{} branches; the belief reports at most {MAX_BRANCHES}: fixed probabilities",
                names.len()
            ));
            return Ok(None);
        }
        let (model, features) = full.branch_belief(states)?;
        let subject = std::path::Path::new(&full.spec.world.subject)
            .file_stem()
            .map_or("subject".into(), |s| s.to_string_lossy().into_owned());
        let path = BranchPrior::path(&assist_ipc::state_dir(), &subject, &full.spec.name);
        let (prior, prior_path) = match BranchPrior::load(&path, &names) {
            Ok(p) => (p, Some(path)),
            Err(e) => {
                problems.error(
                    "belief prior",
                    format!("{e}; starting from no run, the file left alone"),
                );
                (BranchPrior::new(&names), None)
            }
        };
        let mean = prior.mean(full.spec.belief.prior_count);
        problems.log(format_args!(
            "branch belief over {names:?}: prior {mean:.3?} from {:?} runs taken",
            prior.taken
        ));
        let data = model.data(&mean).map_err(anyhow::Error::msg)?;
        let model_ref = &full.world.subject.model;
        Ok(Some(Self {
            md: Data::new(model_ref),
            values: vec![0.0; features.len()],
            grasps: full.first_grasps(&branching),
            kept: vec![true; names.len()],
            weights: mean,
            full: full.clone(),
            branching,
            names,
            model,
            features,
            data,
            prior,
            prior_path,
            last_change: None,
        }))
    }

    /// New targets from `states`, a converged solve of the full tree (all branches kept), while
    /// the person rests: the prediction follows the measured scene, and so does where each
    /// branch's next keyframe puts the hands. Once the motion began, the targets stay (the
    /// evidence so far was weighed against them).
    pub fn retarget(&mut self, states: &[KeyframeState]) -> Result<()> {
        if self.data.onset_s().is_some() || self.kept.iter().any(|k| !k) {
            return Ok(());
        }
        self.model = self.full.branch_belief(states)?.0;
        Ok(())
    }

    /// The sensed posture `q` acquired at `stamp_ns` as evidence.
    pub fn observe(&mut self, stamp_ns: u64, q: &[f64]) {
        let model = &self.full.world.subject.model;
        if self
            .features
            .values(model, &mut self.md, q, &mut self.values)
            .is_ok()
        {
            self.model
                .observe(&mut self.data, stamp_ns as f64 * 1e-9, &self.values);
        }
    }

    /// What the belief asks of the solved problem now.
    pub fn change(&self, now: Instant) -> Change {
        let prune = self.full.spec.belief.prune_below;
        let belief = self.data.belief();
        if belief.iter().zip(&self.kept).any(|(b, k)| (*b >= prune) != *k) {
            return Change::Prune;
        }
        let moved = belief
            .iter()
            .zip(&self.weights)
            .zip(&self.kept)
            .any(|((b, w), k)| *k && (b - w).abs() > REWEIGHT_STEP);
        let due = self.last_change.is_none_or(|t| now >= t + REWEIGHT_PERIOD);
        if moved && due && self.kept.iter().filter(|k| **k).count() > 1 {
            Change::Reweight
        } else {
            Change::None
        }
    }

    /// Takes the belief into the solved problem: the scenario to solve now (pruned to the
    /// branches above `prune_below`, weighted by their renormalised belief).
    pub fn take(&mut self, now: Instant) -> Result<Scenario> {
        let prune = self.full.spec.belief.prune_below;
        let belief = self.data.belief();
        self.kept = belief.iter().map(|b| *b >= prune).collect();
        if !self.kept.iter().any(|k| *k) {
            // Cannot happen with the belief's floor below prune_below · best; keep the best.
            let best = (0..belief.len())
                .max_by(|&i, &j| belief[i].total_cmp(&belief[j]))
                .unwrap_or(0);
            self.kept[best] = true;
        }
        let total: f64 = belief
            .iter()
            .zip(&self.kept)
            .filter(|(_, k)| **k)
            .map(|(b, _)| b)
            .sum();
        self.weights = belief
            .iter()
            .zip(&self.kept)
            .map(|(b, k)| if *k { b / total } else { 0.0 })
            .collect();
        self.last_change = Some(now);
        if self.kept.iter().all(|k| *k) {
            return Ok(self.full.weighted(&self.weights)?);
        }
        let pruned = self.full.pruned(&self.kept)?;
        let kept_weights: Vec<f64> = self.weights.iter().copied().filter(|w| *w > 0.0).collect();
        Ok(if kept_weights.len() > 1 {
            pruned.weighted(&kept_weights)?
        } else {
            pruned
        })
    }

    /// The one branch left in the problem, if the others are pruned.
    pub fn decided(&self) -> Option<usize> {
        let mut kept = (0..self.kept.len()).filter(|&b| self.kept[b]);
        match (kept.next(), kept.next()) {
            (Some(b), None) => Some(b),
            _ => None,
        }
    }

    /// Whether a goal on object `o` before keyframe `k_full` (of the file's scenario) may be
    /// executed: not while the person may be reaching for `o`, and (with `wait_for_decision`) not
    /// inside a branch before that branch is decided.
    pub fn allows(&self, o: usize, k_full: usize) -> bool {
        let onset = self.data.onset_s().is_some();
        let reaching = (0..self.kept.len()).any(|b| self.kept[b] && self.grasps[b][o]);
        if onset && reaching {
            return false;
        }
        let branch = self.full.branch_of(&self.branching, k_full);
        let inside = branch.is_some() && !self.branching.roots.contains(&k_full);
        !(self.full.spec.belief.wait_for_decision && inside && self.decided() != branch)
    }

    /// At the end of the run: the branch the person's motion decided counted in the prior and
    /// saved (nothing when the motion never began: a decision of the prior alone is no evidence).
    pub fn finish(&mut self, problems: &mut Problems) {
        let (Some(b), Some(path), Some(_)) = (self.decided(), &self.prior_path, self.data.onset_s()) else {
            return;
        };
        self.prior.record(b);
        match self.prior.save(path) {
            Ok(()) => problems.log(format_args!(
                "branch {} counted in {}",
                self.names[b],
                path.display()
            )),
            Err(e) => problems.error("belief prior", e.to_string()),
        }
    }

    /// The belief's part of the status.
    pub fn status(&self, st: &mut BeliefStatus) {
        st.n_branches = self.names.len() as u32;
        st.onset = u32::from(self.data.onset_s().is_some());
        st.decided = self.decided().map_or(u32::MAX, |b| b as u32);
        st.pruned = u32::from(self.kept.iter().any(|k| !k));
        for (b, name) in self.names.iter().enumerate() {
            st.names[b] = Name::new(name);
            st.belief[b] = self.data.belief()[b];
            st.weights[b] = self.weights[b];
            st.taken_before[b] = self.prior.taken[b];
        }
    }
}
