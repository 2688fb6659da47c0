//! The prior across runs: repetitions of a person with a preferred branch, the Dirichlet mean
//! weighting (or pruning) the branches before each.

use std::collections::BTreeMap;

use assist_belief::BranchPrior;
use assist_scenario::{MethodConfig, Scenario};
use assist_tcc::solver::TccSolver;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::{
    branch_cost, branch_keyframes, executed_cost, only, reweight_in_place, solve_warm, Baselines,
    BeliefEvalConfig, BranchCost,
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
    /// Every branch's cost in the solution with the prior (the prior's weights, or the branches
    /// it keeps), by branch.
    pub with_prior: Vec<BranchCost>,
    /// The taken branch's cost had every branch but the prior's likeliest been pruned (its
    /// divergent optimum if it is the one taken).
    pub if_pruned: BranchCost,
    /// The taken branch's cost as the solver daemon takes the prior at load: its own hedge
    /// ([`Scenario::hedge`]), its solve started from [`Scenario::weighted_start`] of it,
    /// given the prior's keyframe weights in place on every branch and iterated from there. Where the prior prunes, the daemon switches to the pruned
    /// problem instead (as `with_prior` does); this stays the re-weighting.
    pub in_place: BranchCost,
    /// Whether that solve converged with every row within its tolerance.
    pub in_place_converged: bool,
    /// The taken branch's cost in the solver daemon's own hedge ([`Scenario::hedge`], as it
    /// solves it at load with the file's probabilities), against which `in_place` is the daemon's gain.
    pub daemon_hedged: BranchCost,
}

impl Repetition {
    /// The taken branch's cost in the solution with the prior.
    pub fn taken_with_prior(&self) -> BranchCost {
        self.with_prior[self.truth]
    }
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
    let mut in_place: BTreeMap<Vec<u64>, (Vec<BranchCost>, bool)> = BTreeMap::new();
    // The solver daemon's hedge, as it solves it at load.
    let daemon = scn.hedge(&base.sensed, &MethodConfig::default())?;
    let daemon_hedged = (0..n)
        .map(|b| branch_cost(scn, &daemon, &branch_keyframes(scn, &base.branching, b)))
        .collect::<Result<Vec<_>, _>>()?;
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
            in_place.insert(key.clone(), in_place_costs(scn, base, &daemon, &mean)?);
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
            with_prior: cache[&key].clone(),
            if_pruned: cache[&key_pruned][truth],
            in_place: in_place[&key].0[truth],
            in_place_converged: in_place[&key].1,
            daemon_hedged: daemon_hedged[truth],
        });
        prior.record(truth);
    }
    Ok(reps)
}

/// The share of the gap (hedged − divergent, in c₂) closed by the prior for one simulated
/// person, summarised over their repetitions.
#[derive(Debug, Clone, Copy)]
pub struct PriorSummary {
    /// Share of the repetitions in which the person takes branch 0 (the rest split evenly).
    pub branch0_share: f64,
    /// Σ over the repetitions of the taken branch's (hedged − with the prior) over Σ of its
    /// (hedged − divergent).
    pub realised: f64,
    /// The same in expectation over the person's shares: each repetition's solution (the
    /// sequence of priors as realised, which depends on the earlier draws) with the branch
    /// taken averaged over the shares.
    pub expected: f64,
    /// In expectation over the shares, the solution weighted by the person's true shares: every
    /// branch kept and feasible, no pruning, solved as every weighted copy (the solver's
    /// w₁c₁ + w₂c₂ from each start, the least c₂ kept). A reference for what weighting alone
    /// can give once the prior has learnt the shares, not a bound: pruning can do better for a
    /// consistent person, and a solution with more motion can have a lower expected c₂.
    pub true_shares: f64,
    /// Σ as `realised`, had every branch but the prior's likeliest been pruned.
    pub if_pruned: f64,
}

/// The person's probabilities of the `n` branches: `branch0_share` for branch 0, the rest split
/// evenly.
fn person_shares(n: usize, branch0_share: f64) -> Vec<f64> {
    (0..n)
        .map(|b| {
            if b == 0 {
                branch0_share
            } else {
                (1.0 - branch0_share) / (n - 1) as f64
            }
        })
        .collect()
}

/// The least weight the solver takes for a branch of share 0 (weights must be positive): the
/// branch's rows stay, its c₂ counts one part in a thousand (a share of 1 is solved as
/// [0.999, 0.001]).
const LEAST_WEIGHT: f64 = 1e-3;

/// [`run_prior`] for a person of each share in `shares`, summarised.
pub fn prior_sweep(
    scn: &Scenario,
    base: &Baselines,
    config: &BeliefEvalConfig,
    shares: &[f64],
) -> Result<Vec<PriorSummary>, StudyError> {
    let n = base.branching.roots.len();
    shares
        .iter()
        .map(|&share| {
            let person = BeliefEvalConfig {
                branch0_share: share,
                ..config.clone()
            };
            let reps = run_prior(scn, base, &person)?;
            let weights: Vec<f64> = person_shares(n, share)
                .iter()
                .map(|p| p.max(LEAST_WEIGHT))
                .collect();
            let sum: f64 = weights.iter().sum();
            let weights: Vec<f64> = weights.iter().map(|w| w / sum).collect();
            let known = solve_with_prior(scn, base, &weights, &vec![true; n], &person)?;
            Ok(summarise(base, &reps, &known, share))
        })
        .collect()
}

/// The closures of [`PriorSummary`] from the repetitions `reps` of a person of `branch0_share`,
/// `known` every branch's cost in the solution weighted by the person's shares.
fn summarise(
    base: &Baselines,
    reps: &[Repetition],
    known: &[BranchCost],
    branch0_share: f64,
) -> PriorSummary {
    let n = base.branching.roots.len();
    let shares = person_shares(n, branch0_share);
    let (h, d) = (&base.hedged_cost, &base.divergent_cost);
    let taken = |f: &dyn Fn(&Repetition) -> f64| reps.iter().map(f).sum::<f64>();
    let gap_taken = taken(&|r| h[r.truth].c2 - d[r.truth].c2);
    let expect = |costs: &[BranchCost]| -> f64 { (0..n).map(|b| shares[b] * (h[b].c2 - costs[b].c2)).sum() };
    let gap_expected: f64 = (0..n).map(|b| shares[b] * (h[b].c2 - d[b].c2)).sum();
    PriorSummary {
        branch0_share,
        realised: taken(&|r| h[r.truth].c2 - r.taken_with_prior().c2) / gap_taken,
        expected: taken(&|r| expect(&r.with_prior)) / (gap_expected * reps.len() as f64),
        true_shares: expect(known) / gap_expected,
        if_pruned: taken(&|r| h[r.truth].c2 - r.if_pruned.c2) / gap_taken,
    }
}

/// Every branch's cost as the solver daemon takes the prior `mean` at load: its hedge
/// (`hedge`, [`Scenario::hedge`]), its solve started from [`Scenario::weighted_start`] of it (the
/// hedge itself if no candidate converges), given the keyframe weights in place and iterated to
/// convergence; whether it ended converged within every tolerance.
fn in_place_costs(
    scn: &Scenario,
    base: &Baselines,
    hedge: &TccSolver,
    mean: &[f64],
) -> Result<(Vec<BranchCost>, bool), StudyError> {
    let max_iterations = MethodConfig::default().max_iterations;
    let start = scn
        .weighted_start(&base.sensed, hedge, mean, max_iterations)?
        .states;
    let mut solver =
        TccSolver::from_model(hedge.model.clone(), start).map_err(|e| StudyError::Solve(e.to_string()))?;
    let weighted = scn.weighted(mean)?;
    let r = reweight_in_place(&mut solver, &weighted)?;
    let costs = (0..base.branching.roots.len())
        .map(|b| branch_cost(&weighted, &solver, &branch_keyframes(scn, &base.branching, b)))
        .collect::<Result<_, _>>()?;
    Ok((costs, r.converged && r.max_error_ratio <= 1.0))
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
