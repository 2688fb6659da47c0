//! The belief's parameters, as a scenario file's `[belief]` table gives them.

use serde::Deserialize;

/// Parameters of the branch belief (`[belief]` of a scenario file; every key optional).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct BeliefParams {
    /// The human model's frames whose table-frame positions are the evidence.
    pub frames: Vec<String>,
    /// Spread of a sensed position about a branch's path, m (the sensing noise and how far a
    /// real motion strays from a straight line).
    pub sigma_m: f64,
    /// Correlation time of successive observations, s: a frame `dt` after the last one adds
    /// `dt / evidence_time_s` of its log-likelihood.
    pub evidence_time_s: f64,
    /// Motion onset: a frame this far from its rest position, m.
    pub onset_m: f64,
    /// How long the frames must stay within half `onset_m` of one place for it to count as a
    /// rest: the rest position moves there (before the onset), or the onset ends (back at the
    /// rest position), s.
    pub rest_s: f64,
    /// Time constant of the low-pass on the sensed positions, s.
    pub smoothing_s: f64,
    /// The least belief of a branch relative to the most likely one (keeps a changed mind
    /// recoverable).
    pub floor: f64,
    /// A branch below this belief leaves the problem (its keyframes and links).
    pub prune_below: f64,
    /// Dirichlet pseudo-count of every branch before any run (the prior across runs).
    pub prior_count: f64,
    /// Longest gap between two observations that is taken as evidence, s (a sensor outage does
    /// not become one large step).
    pub max_gap_s: f64,
    /// An intervention inside a branch (after its first keyframe) waits until that branch is
    /// decided (every other pruned); false sends it at once, hedged, as the paper does.
    pub wait_for_decision: bool,
}

impl Default for BeliefParams {
    fn default() -> Self {
        Self {
            frames: vec!["r_hand".into(), "l_hand".into()],
            sigma_m: 0.04,
            evidence_time_s: 0.1,
            onset_m: 0.04,
            rest_s: 1.0,
            smoothing_s: 0.05,
            floor: 0.01,
            prune_below: 0.1,
            prior_count: 1.0,
            max_gap_s: 0.2,
            wait_for_decision: true,
        }
    }
}

impl BeliefParams {
    /// Whether branch `b` stays in the problem under `belief`: at least `prune_below`, or the
    /// likeliest (the first of equals), so that one branch always stays.
    pub fn keeps(&self, belief: &[f64], b: usize) -> bool {
        let best = (0..belief.len()).max_by(|&i, &j| belief[i].total_cmp(&belief[j]).then(j.cmp(&i)));
        belief[b] >= self.prune_below || best == Some(b)
    }

    /// Every value in its range, or what is not.
    pub fn check(&self) -> Result<(), String> {
        let positive = [
            ("sigma_m", self.sigma_m),
            ("evidence_time_s", self.evidence_time_s),
            ("onset_m", self.onset_m),
            ("rest_s", self.rest_s),
            ("smoothing_s", self.smoothing_s),
            ("prior_count", self.prior_count),
            ("max_gap_s", self.max_gap_s),
        ];
        if let Some((name, v)) = positive.iter().find(|(_, v)| !(v.is_finite() && *v > 0.0)) {
            return Err(format!("belief: {name} = {v}, must be positive"));
        }
        for (name, v) in [("floor", self.floor), ("prune_below", self.prune_below)] {
            if !(v > 0.0 && v < 1.0) {
                return Err(format!("belief: {name} = {v}, must be in (0, 1)"));
            }
        }
        if self.floor >= self.prune_below {
            return Err(format!(
                "belief: floor = {} is not below prune_below = {}: no branch could ever be decided",
                self.floor, self.prune_below
            ));
        }
        if self.frames.is_empty() {
            return Err("belief: frames is empty".into());
        }
        Ok(())
    }
}
