//! The prior across runs: repetitions of a person with a preferred branch, the Dirichlet mean
//! weighting (or pruning) the branches before each.

use std::collections::BTreeMap;

use assist_belief::BranchPrior;
use assist_scenario::Scenario;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::{
    branch_cost, branch_keyframes, executed_cost, only, solve_warm, Baselines, BeliefEvalConfig, BranchCost,
};
use crate::StudyError;

/// One repetition of the prior's evaluation.
#[derive(Debug, Clone)]
pub struct Repetition {
    /// The prior's mean before it.
    pub prior: Vec<f64>,
    /// The branch taken.
    pub truth: usize,
    /// Branches pruned by the prior.
    pub pruned: Vec<bool>,
    /// The taken branch's cost in the solution with the prior.
    pub with_prior: BranchCost,
    /// The taken branch's cost had every branch but the prior's likeliest been pruned (its
    /// divergent optimum if it is the one taken).
    pub if_pruned: BranchCost,
}

/// Repetitions of a person who takes branch 0 with `branch0_share`: the prior weights (or
/// prunes) the branches before each, then counts the branch taken.
pub fn run_prior(
    scn: &Scenario,
    base: &Baselines,
    config: &BeliefEvalConfig,
) -> Result<Vec<Repetition>, StudyError> {
    let n = base.branching.roots.len();
    let params = &scn.spec.belief;
    let mut prior = BranchPrior::new(&base.names);
    let mut rng = ChaCha8Rng::seed_from_u64(config.seed);
    let mut cache: BTreeMap<Vec<u64>, Vec<BranchCost>> = BTreeMap::new();
    let mut reps = Vec::new();
    for _ in 0..config.repetitions {
        let truth = if rng.random::<f64>() < config.branch0_share {
            0
        } else {
            1 + rng.random_range(0..n - 1)
        };
        let mean = prior.mean(params.prior_count);
        let keep: Vec<bool> = mean.iter().map(|&p| p >= params.prune_below).collect();
        let key: Vec<u64> = mean.iter().map(|p| p.to_bits()).collect();
        if !cache.contains_key(&key) {
            cache.insert(key.clone(), solve_with_prior(scn, base, &mean, &keep, config)?);
        }
        // Pruned to the likeliest branch (none while two are equally likely: the hedge).
        let top = mean.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let likeliest: Vec<usize> = (0..n).filter(|&i| mean[i] == top).collect();
        let key_pruned = match likeliest[..] {
            [b] => {
                let key_pruned: Vec<u64> = (0..n).map(|i| u64::from(i == b)).chain([u64::MAX]).collect();
                if !cache.contains_key(&key_pruned) {
                    let costs = solve_with_prior(scn, base, &mean, &only(n, b), config)?;
                    cache.insert(key_pruned.clone(), costs);
                }
                key_pruned
            }
            _ => key.clone(),
        };
        reps.push(Repetition {
            prior: mean,
            truth,
            pruned: keep.iter().map(|k| !k).collect(),
            with_prior: cache[&key][truth],
            if_pruned: cache[&key_pruned][truth],
        });
        prior.record(truth);
    }
    Ok(reps)
}

/// Every branch's cost in the solution weighted by `mean`, the branches not `keep` pruned (a
/// pruned branch is served as the wrong one: [`executed_cost`]).
fn solve_with_prior(
    scn: &Scenario,
    base: &Baselines,
    mean: &[f64],
    keep: &[bool],
    config: &BeliefEvalConfig,
) -> Result<Vec<BranchCost>, StudyError> {
    let n = base.branching.roots.len();
    if keep.iter().all(|&k| k) {
        let weighted = scn.weighted(mean)?;
        let s = solve_warm(scn, base, &weighted, config)?;
        return (0..n)
            .map(|b| branch_cost(&weighted, &s, &branch_keyframes(scn, &base.branching, b)))
            .collect();
    }
    let kept = keep.iter().position(|&k| k).expect("one branch kept");
    if keep.iter().filter(|&&k| k).count() > 1 {
        return Err(StudyError::Solve(format!(
            "{}: the prior keeps {keep:?}; partial pruning is evaluated for two branches only",
            scn.spec.name
        )));
    }
    let pruned = scn.pruned(&only(n, kept))?;
    let s = solve_warm(scn, base, &pruned, config)?;
    (0..n)
        .map(|b| executed_cost(scn, base, b, kept, &pruned, &s, config))
        .collect()
}
