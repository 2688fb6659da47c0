//! Which branch of a keyframe tree the person is taking (issue 26): a belief over the branches of
//! a tree's branching, from two sources of evidence, both explicit and with their parameters in
//! the scenario file (`[belief]`, [`BeliefParams`]):
//!
//! - **Within a run** ([`BranchBelief`]): the sensed positions of a few body frames (the hands by
//!   default; table frame, m) against each branch's predicted next keyframe. The rest position
//!   is where the frames last stayed still (within half `onset_m` for `rest_s`), so that a reach
//!   however slow leaves it. From the moment a frame has moved `onset_m`
//!   from it (motion onset), each branch is a straight path in the space of the frames'
//!   positions, from the rest position to where its next keyframe puts them; the likelihood of a
//!   sensed position under a branch is a Gaussian (`sigma_m`) of its distance from that path
//!   (the nearest point of the segment). Successive frames are not independent (the same motion
//!   seen 30 times a second): each frame adds `dt / evidence_time_s` of its log-likelihood. No
//!   branch falls below `floor` times the most likely one, so a person who changes their mind is
//!   followed within a bounded time; whether this run's evidence alone decides a branch is kept
//!   apart from the prior, so that no prior, however strong, keeps the evidence from deciding.
//! - **Across runs** ([`BranchPrior`]): a Dirichlet count per branch of the branches this person
//!   took before in this scenario (stored per subject and scenario in the state folder), with
//!   `prior_count` pseudo-counts each; its mean is the within-run belief's prior.
//!
//! Frames: every position is in the table frame (the human model's root at the table origin, as
//! the TCC problem has it). Times are seconds on the caller's clock (the sensor stamps).

mod features;
mod params;
mod prior;
mod within;

pub use features::Features;
pub use params::BeliefParams;
pub use prior::{BranchPrior, PriorError};
pub use within::{BeliefData, BranchBelief};

/// A belief this far (in any branch, probability) from the weights a solve uses re-weights it:
/// the solver daemon's rule, and the evaluation's ([`moved_from`]).
pub const REWEIGHT_STEP: f64 = 0.05;

/// Whether `belief` (one probability per branch) moved by more than [`REWEIGHT_STEP`] from the
/// `weights` a solve uses, in any branch the solve keeps (weight > 0), the belief renormalised
/// over those branches. The solver daemon re-weights then, and so does the evaluation.
pub fn moved_from(belief: &[f64], weights: &[f64]) -> bool {
    let kept = |b: usize| weights[b] > 0.0;
    let total: f64 = (0..belief.len()).filter(|&b| kept(b)).map(|b| belief[b]).sum();
    (0..belief.len()).any(|b| kept(b) && (belief[b] / total - weights[b]).abs() > REWEIGHT_STEP)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn moved_from_compares_the_kept_branches_renormalised() {
        // Within the step, and beyond it.
        assert!(!moved_from(&[0.54, 0.46], &[0.5, 0.5]));
        assert!(moved_from(&[0.56, 0.44], &[0.5, 0.5]));
        // Branch 2 pruned: its belief leaves the comparison, the rest renormalised (0.5 / 0.9).
        assert!(!moved_from(&[0.5, 0.4, 0.1], &[0.54, 0.46, 0.0]));
        assert!(moved_from(&[0.5, 0.4, 0.1], &[0.62, 0.38, 0.0]));
    }
}
