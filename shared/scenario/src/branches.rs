//! The branches of a tree scenario for the branch belief (issue 26, `assist_belief`): which
//! keyframes each branch of the first branching holds, the scenario with its branches weighted
//! by a belief (their keyframes' weights in c₂), the scenario without the branches a belief ruled
//! out (their keyframes, interventions and links leave the problem), and the belief's model from
//! a solve (where each branch's next keyframe puts the evidence frames).
//!
//! Only the first branching (in topological order) is believed; a deeper one keeps its file's
//! probabilities, scaled by the belief of the branch it lies in.

use assist_belief::{BranchBelief, Features};
use assist_model::Data;
use assist_tcc::graph::KeyframeId;
use assist_tcc::state::KeyframeState;

use crate::build::Scenario;
use crate::compile::topological_order;
use crate::error::ScenarioError;

/// The first branching of a tree: the keyframe the branches leave and each branch's first
/// keyframe.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Branching {
    /// The keyframe with several children.
    pub at: KeyframeId,
    /// Each branch's first keyframe, in keyframe order.
    pub roots: Vec<KeyframeId>,
}

impl Scenario {
    /// The first keyframe (topological order) with more than one child; `None` for a chain.
    pub fn branching(&self) -> Option<Branching> {
        topological_order(&self.graph).into_iter().find_map(|k| {
            let roots: Vec<KeyframeId> = self.graph.children(k).collect();
            (roots.len() > 1).then_some(Branching { at: k, roots })
        })
    }

    /// The branch (index into `branching.roots`) whose subtree holds keyframe `k`; `None` before
    /// the branching.
    pub fn branch_of(&self, branching: &Branching, k: KeyframeId) -> Option<usize> {
        let mut at = Some(k);
        while let Some(j) = at {
            if let Some(b) = branching.roots.iter().position(|&r| r == j) {
                return Some(b);
            }
            at = self.graph.parent(j);
        }
        None
    }

    /// The keyframes a person taking branch `b` goes through: from keyframe 0 to the branching,
    /// then from the branch's first keyframe on, the first child at each further branching, to
    /// a leaf. On a chain (`None`), all of it.
    pub fn branch_path(
        &self,
        branching: Option<&Branching>,
        b: usize,
    ) -> Result<Vec<KeyframeId>, ScenarioError> {
        let mut path = Vec::new();
        let mut next = match branching {
            Some(br) => {
                let root = *br.roots.get(b).ok_or_else(|| ScenarioError::Invalid {
                    context: format!("scenario {}", self.source_name),
                    problem: format!("no branch {b}: the first branching has {}", br.roots.len()),
                })?;
                let mut k = Some(br.at);
                while let Some(j) = k {
                    path.push(j);
                    k = self.graph.parent(j);
                }
                path.reverse();
                Some(root)
            }
            None => Some(0),
        };
        while let Some(k) = next {
            path.push(k);
            next = self.graph.children(k).next();
        }
        Ok(path)
    }

    /// The file's probabilities of the branches' first keyframes, divided by their sum (the
    /// weights the hedged solve gives the branches).
    pub fn branch_probabilities(&self, branching: &Branching) -> Vec<f64> {
        let p: Vec<f64> = branching
            .roots
            .iter()
            .map(|&r| self.spec.keyframes[r].probability)
            .collect();
        let total: f64 = p.iter().sum();
        p.iter().map(|x| x / total).collect()
    }

    /// The names of the branches' first keyframes (what a prior file counts).
    pub fn branch_names(&self, branching: &Branching) -> Vec<String> {
        branching
            .roots
            .iter()
            .map(|&r| self.graph.keyframes()[r].name.clone())
            .collect()
    }

    /// Per branch, per object: whether the branch's first keyframe grasps it (what the person
    /// reaches for when the motion towards that branch begins).
    pub fn first_grasps(&self, branching: &Branching) -> Vec<Vec<bool>> {
        let held = self.held();
        branching
            .roots
            .iter()
            .map(|&r| held[r].iter().map(|hands| !hands.is_empty()).collect())
            .collect()
    }

    pub(crate) fn branching_or_err(&self) -> Result<Branching, ScenarioError> {
        self.branching().ok_or_else(|| ScenarioError::Invalid {
            context: format!("scenario {}", self.source_name),
            problem: "the branch belief needs a tree; this scenario is a chain".into(),
        })
    }

    /// This scenario with branch `b`'s keyframes weighted by `belief[b]` in c₂: each gets its
    /// file's probability × `belief[b]` / the file's probability of the branch's first keyframe
    /// (at most 1). Every belief must be in (0, 1].
    pub fn weighted(&self, belief: &[f64]) -> Result<Scenario, ScenarioError> {
        let br = self.branching_or_err()?;
        let invalid = |problem: String| ScenarioError::Invalid {
            context: format!("belief over {}", self.source_name),
            problem,
        };
        if belief.len() != br.roots.len() || belief.iter().any(|p| !(*p > 0.0 && *p <= 1.0)) {
            return Err(invalid(format!("{belief:?} for {} branches", br.roots.len())));
        }
        let mut spec = self.spec.clone();
        for k in 0..self.graph.len() {
            if let Some(b) = self.branch_of(&br, k) {
                let root = self.spec.keyframes[br.roots[b]].probability;
                let p = self.spec.keyframes[k].probability * belief[b] / root;
                spec.keyframes[k].probability = p.min(1.0);
            }
        }
        let name = format!("{} (weighted {belief:.3?})", self.source_name);
        Scenario::from_world(spec, &name, self.world.clone())
    }

    /// This scenario without the branches whose `keep` is false: their keyframes, the
    /// interventions before them, their names in links and `evaluate` (a link left with one
    /// keyframe is dropped: the object is free); the kept branches' probabilities divided by
    /// their sum (one branch left: certain). At least one branch must be kept.
    pub fn pruned(&self, keep: &[bool]) -> Result<Scenario, ScenarioError> {
        let br = self.branching_or_err()?;
        if keep.len() != br.roots.len() || !keep.iter().any(|&k| k) {
            return Err(ScenarioError::Invalid {
                context: format!("pruning {}", self.source_name),
                problem: format!("keep {keep:?} of {} branches: keep at least one", br.roots.len()),
            });
        }
        let gone: Vec<String> = (0..self.graph.len())
            .filter(|&k| self.branch_of(&br, k).is_some_and(|b| !keep[b]))
            .map(|k| self.graph.keyframes()[k].name.clone())
            .collect();
        let kept = |n: &String| !gone.contains(n);
        let mut spec = self.spec.clone();
        // The kept branches share the whole probability: each keyframe's over their sum.
        let total: f64 = (0..br.roots.len())
            .filter(|&b| keep[b])
            .map(|b| self.spec.keyframes[br.roots[b]].probability)
            .sum();
        for (k, kf) in spec.keyframes.iter_mut().enumerate() {
            if self.branch_of(&br, k).is_some() {
                kf.probability = (kf.probability / total).min(1.0);
            }
        }
        spec.keyframes.retain(|kf| kept(&kf.name));
        spec.interventions.retain(|iv| kept(&iv.before));
        spec.evaluate.retain(kept);
        for link in &mut spec.links {
            link.keyframes.retain(kept);
            if link.keyframes.len() < 2 {
                link.keyframes.clear();
            }
        }
        let name = format!("{} (pruned to {keep:?})", self.source_name);
        Scenario::from_world(spec, &name, self.world.clone())
    }

    /// The belief's model: where each branch's first keyframe of `states` (a solve of this
    /// scenario) puts the frames of the scenario's `[belief]`, with those parameters; and the
    /// features to compute the same from a sensed posture.
    pub fn branch_belief(&self, states: &[KeyframeState]) -> Result<(BranchBelief, Features), ScenarioError> {
        let br = self.branching_or_err()?;
        let invalid = |problem: String| ScenarioError::Invalid {
            context: format!("belief of {}", self.source_name),
            problem,
        };
        if br.at != 0 {
            return Err(invalid(format!(
                "the first branching is at keyframe {}, after the sensed one; the belief weighs the \
                 motion from the sensed posture against each branch's first keyframe, and the \
                 person's progress to the branching is not tracked",
                self.graph.keyframes()[br.at].name
            )));
        }
        if states.len() != self.graph.len() {
            return Err(invalid(format!(
                "{} states for {} keyframes",
                states.len(),
                self.graph.len()
            )));
        }
        let model = &self.world.subject.model;
        let features = Features::new(model, &self.spec.belief.frames).map_err(invalid)?;
        let mut data = Data::new(model);
        let mut targets = Vec::new();
        for &r in &br.roots {
            let mut t = vec![0.0; features.len()];
            features
                .values(model, &mut data, &states[r].human_q, &mut t)
                .map_err(invalid)?;
            targets.push(t);
        }
        let belief = BranchBelief::new(self.spec.belief.clone(), targets).map_err(invalid)?;
        Ok((belief, features))
    }
}
