//! The branch belief in the daemon (issue 26; the model is `assist_belief`'s): every sensed
//! posture is evidence of the branch of the scenario's first branching the person is taking;
//! the coupled solve is switched to the scenario weighted by the belief (when it moved by
//! [`assist_belief::REWEIGHT_STEP`], at most every [`REWEIGHT_PERIOD`]) or pruned to the branches above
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
    /// Each branch's weight in the solved problem (0: pruned).
    weights: Vec<f64>,
    last_change: Option<Instant>,
    /// The last switch that failed (tried again after [`REWEIGHT_PERIOD`]).
    failed_at: Option<Instant>,
}

/// A switch the belief asks for: the scenario to solve and what it keeps, not yet taken.
pub(super) struct Plan {
    /// The weighted or pruned scenario.
    pub scenario: Scenario,
    /// Each branch's weight (0 for the pruned).
    pub weights: Vec<f64>,
}

impl BeliefTrack {
    /// The belief of `full` (`None` for a chain, a tree of more than [`MAX_BRANCHES`] branches or
    /// one whose first branching is after the sensed keyframe, the last two logged), its targets from `states` (the initial solve), the prior from the state
    /// folder.
    pub fn new(full: &Scenario, states: &[KeyframeState], problems: &mut Problems) -> Result<Option<Self>> {
        let Some(branching) = full.branching() else {
            return Ok(None);
        };
        if branching.at != 0 {
            problems.log(format_args!(
                "the first branching is at keyframe {} (not the sensed one): no branch belief, fixed probabilities",
                full.graph.keyframes()[branching.at].name
            ));
            return Ok(None);
        }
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
        // The weights the first solve uses: the file's probabilities (the first change applies
        // the prior's).
        let weights = full.branch_probabilities(&branching);
        Ok(Some(Self {
            md: Data::new(&full.world.subject.model),
            values: vec![0.0; features.len()],
            grasps: full.first_grasps(&branching),
            weights,
            full: full.clone(),
            branching,
            model,
            features,
            data,
            prior,
            prior_path,
            last_change: None,
            failed_at: None,
        }))
    }

    /// New targets from `states`, a converged solve of the full tree (all branches kept), while
    /// the person rests: the prediction follows the measured scene, and so does where each
    /// branch's next keyframe puts the hands. Once the motion began, the targets stay (the
    /// evidence so far was weighed against them).
    pub fn retarget(&mut self, states: &[KeyframeState]) -> Result<()> {
        if self.data.onset_s().is_some() || (0..self.weights.len()).any(|b| !self.kept(b)) {
            return Ok(());
        }
        let model = &self.full.world.subject.model;
        for (b, &r) in self.branching.roots.iter().enumerate() {
            let q = &states
                .get(r)
                .ok_or_else(|| anyhow::anyhow!("no state of keyframe {r}"))?
                .human_q;
            self.features
                .values(model, &mut self.md, q, &mut self.values)
                .map_err(anyhow::Error::msg)?;
            self.model
                .set_target(b, &self.values)
                .map_err(anyhow::Error::msg)?;
        }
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

    /// What the belief asks of the solved problem now: other branches (at once), other weights
    /// (the renormalised belief of the kept branches moved by [`assist_belief::REWEIGHT_STEP`], at most every
    /// [`REWEIGHT_PERIOD`]); nothing within [`REWEIGHT_PERIOD`] of a failed switch.
    pub fn change(&self, now: Instant) -> Change {
        if self.failed_at.is_some_and(|t| now < t + REWEIGHT_PERIOD) {
            return Change::None;
        }
        let params = &self.full.spec.belief;
        let belief = self.data.belief();
        if (0..belief.len()).any(|b| params.keeps(belief, b) != self.kept(b)) {
            return Change::Prune;
        }
        let moved = assist_belief::moved_from(belief, &self.weights);
        let due = self.last_change.is_none_or(|t| now >= t + REWEIGHT_PERIOD);
        if moved && due && (0..belief.len()).filter(|&b| self.kept(b)).count() > 1 {
            Change::Reweight
        } else {
            Change::None
        }
    }

    /// The prior's branch weights when the first change will re-weight to them (every branch
    /// kept, moved by [`assist_belief::REWEIGHT_STEP`] from the file's probabilities): at load,
    /// before any evidence, the solve can start where those weights want it.
    pub fn prior_reweight(&self) -> Option<Vec<f64>> {
        let belief = self.data.belief();
        let params = &self.full.spec.belief;
        let all_kept = (0..belief.len()).all(|b| params.keeps(belief, b));
        (all_kept && assist_belief::moved_from(belief, &self.weights)).then(|| belief.to_vec())
    }

    /// The switch the belief asks for: the branches it keeps ([`assist_belief::BeliefParams::keeps`]),
    /// weighted by their renormalised belief; taken only by [`Self::commit`].
    pub fn plan(&self) -> Result<Plan> {
        let params = &self.full.spec.belief;
        let belief = self.data.belief();
        let kept: Vec<bool> = (0..belief.len()).map(|b| params.keeps(belief, b)).collect();
        let total: f64 = (0..belief.len()).filter(|&b| kept[b]).map(|b| belief[b]).sum();
        let weights: Vec<f64> = (0..belief.len())
            .map(|b| if kept[b] { belief[b] / total } else { 0.0 })
            .collect();
        let scenario = if kept.iter().all(|k| *k) {
            self.full.weighted(&weights)?
        } else {
            let pruned = self.full.pruned(&kept)?;
            let kept_weights: Vec<f64> = weights.iter().copied().filter(|w| *w > 0.0).collect();
            if kept_weights.len() > 1 {
                pruned.weighted(&kept_weights)?
            } else {
                pruned
            }
        };
        Ok(Plan { scenario, weights })
    }

    /// The solve switched to `plan`'s branches and weights.
    pub fn commit(&mut self, weights: Vec<f64>, now: Instant) {
        self.weights = weights;
        (self.last_change, self.failed_at) = (Some(now), None);
    }

    /// The switch failed: tried again after [`REWEIGHT_PERIOD`].
    pub fn failed(&mut self, now: Instant) {
        self.failed_at = Some(now);
    }

    /// Whether branch `b` is in the solved problem.
    fn kept(&self, b: usize) -> bool {
        self.weights[b] > 0.0
    }

    /// The one branch left in the problem, if the others are pruned.
    pub fn decided(&self) -> Option<usize> {
        let mut kept = (0..self.weights.len()).filter(|&b| self.kept(b));
        match (kept.next(), kept.next()) {
            (Some(b), None) => Some(b),
            _ => None,
        }
    }

    /// Whether a goal on object `o` before keyframe `k_full` (of the file's scenario) may be
    /// started: not while the person may be reaching for `o` (during a motion, a branch that
    /// the motion's own evidence has not excluded grasps it first, pruned from the solve or not:
    /// neither the prior nor an earlier motion excludes anything), and (with
    /// `wait_for_decision`) not inside a branch before this run's evidence has decided that
    /// branch.
    pub fn allows(&self, o: usize, k_full: usize) -> bool {
        let prune = self.full.spec.belief.prune_below;
        let onset = self.data.onset_s().is_some();
        let reaching =
            (0..self.grasps.len()).any(|b| self.grasps[b][o] && !self.data.reach_excluded(b, prune));
        if onset && reaching {
            return false;
        }
        let branch = self.full.branch_of(&self.branching, k_full);
        let inside = branch.is_some() && !self.branching.roots.contains(&k_full);
        // Decided by this run's evidence, not by the prior alone.
        let evidence = self.data.evidence_decides(prune);
        let decided = self.decided() == branch && evidence == branch;
        !(self.full.spec.belief.wait_for_decision && inside && !decided)
    }

    /// At the end of the run: the branch this run's evidence decides at the end counted in the
    /// prior and saved (nothing when it decides none: a decision of the prior alone is no
    /// evidence, and a motion given up for another branch not yet decided counts neither; the
    /// evidence stays after a motion, so a person back at rest still counts).
    pub fn finish(&mut self, problems: &mut Problems) {
        let prune = self.full.spec.belief.prune_below;
        let (Some(b), Some(path)) = (self.data.evidence_decides(prune), &self.prior_path) else {
            return;
        };
        self.prior.record(b);
        match self.prior.save(path) {
            Ok(()) => problems.log(format_args!(
                "branch {} counted in {}",
                self.prior.branches[b],
                path.display()
            )),
            Err(e) => problems.error("belief prior", e.to_string()),
        }
    }

    /// The belief's part of the status.
    pub fn status(&self, st: &mut BeliefStatus) {
        st.n_branches = self.prior.branches.len() as u32;
        st.onset = u32::from(self.data.onset_s().is_some());
        st.decided = self.decided().map_or(u32::MAX, |b| b as u32);
        st.pruned = u32::from((0..self.weights.len()).any(|b| !self.kept(b)));
        for (b, name) in self.prior.branches.iter().enumerate() {
            st.names[b] = Name::new(name);
            st.belief[b] = self.data.belief()[b];
            st.weights[b] = self.weights[b];
            st.taken_before[b] = self.prior.taken[b];
        }
    }
}
