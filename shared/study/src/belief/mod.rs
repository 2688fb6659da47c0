//! The branch belief evaluated (issue 26): on a tree scenario, the hedged coupled solution (the
//! file's fixed probabilities), each branch's divergent optimum (the tree pruned to it), and
//!
//! - **within a run** ([`run_within`]): synthetic Kinect recordings of the person moving along
//!   each branch of the hedged prediction, and one where they start towards another branch,
//!   return and then take the true one (`assist_skeleton::synthetic`, 8 mm joint noise), each
//!   frame retargeted onto the subject's model as the skeleton adapter does and fed to the
//!   belief; when a branch is decided (every other below `prune_below`), the pruned problem is
//!   solved warm-started from the hedged solution (the goal switch), timed;
//! - **across runs** ([`run_prior`]): repetitions of a person who takes one branch with a given
//!   share; before each, the Dirichlet prior's mean weights the branches (or prunes those below
//!   `prune_below`), and the executed branch's c₂ is compared with the hedged and the divergent
//!   solutions.
//!
//! c₂ of a branch: Σ over its keyframes of the subject's weighted ergonomic terms (unweighted by
//! probability); REBA − 1: their mean.

mod prior;
mod within;

pub use prior::{prior_sweep, run_prior, PriorSummary, Repetition};
pub use within::{run_within, Reweight, Switch, Timeline, Trace};

use assist_model::Pose;
use assist_scenario::{Branching, Method, MethodConfig, Scenario};
use assist_tcc::solver::{IterationReport, TccSolver};
use assist_tcc::state::KeyframeState;

use crate::metrics::keyframe_metrics;
use crate::study::MAX_ITERATIONS;
use crate::StudyError;

/// What the evaluation runs.
#[derive(Debug, Clone)]
pub struct BeliefEvalConfig {
    /// Seconds per keyframe transition of the synthetic motions.
    pub seconds: f64,
    /// Rest before the motion, s.
    pub hold_s: f64,
    /// Kinect frame rate, Hz.
    pub rate_hz: f64,
    /// Joint position noise, mm (standard deviation per coordinate).
    pub noise_mm: f64,
    /// How far towards the other branch the hesitating person starts (fraction of the way).
    pub hesitation: f64,
    /// How long before the person reaches the intervention's keyframe the robot must start, s:
    /// the belief's decision at that moment is what the robot executes (an assumption of the
    /// evaluation, not a measured motion time).
    pub robot_lead_s: f64,
    /// Repetitions of the prior's evaluation.
    pub repetitions: usize,
    /// Share of the repetitions in which the simulated person takes branch 0.
    pub branch0_share: f64,
    /// Seed of the repetitions' branches.
    pub seed: u64,
    /// Solves.
    pub method: MethodConfig,
}

impl Default for BeliefEvalConfig {
    fn default() -> Self {
        Self {
            seconds: 2.0,
            hold_s: 1.0,
            rate_hz: 30.0,
            noise_mm: 8.0,
            hesitation: 0.4,
            robot_lead_s: 1.5,
            repetitions: 10,
            branch0_share: 0.8,
            seed: 7,
            method: MethodConfig::default(),
        }
    }
}

/// c₂ and REBA − 1 of one branch in one solution.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct BranchCost {
    /// Σ of the weighted ergonomic terms over the branch's keyframes.
    pub c2: f64,
    /// Mean REBA − 1 over them.
    pub reba_minus_1: f64,
}

/// The solutions every comparison uses.
pub struct Baselines {
    /// The tree's first branching.
    pub branching: Branching,
    /// The branches' names (their first keyframes).
    pub names: Vec<String>,
    /// The sensed state (nominal base pose).
    pub sensed: KeyframeState,
    /// The hedged coupled solve (the file's probabilities).
    pub hedged: TccSolver,
    /// The extra starts of its multistart, states of the tree's keyframes: the first
    /// multistart's solution, then each branch's divergent optimum (the other branches'
    /// keyframes from the first). Every weighted or pruned copy is solved from them too, so that
    /// the file's probabilities give back the hedged solution and a weight near 1 can reach the branch's
    /// own basin (a local solver's weighted optimum is otherwise not monotone in the weight).
    pub starts: Vec<Vec<KeyframeState>>,
    /// Each branch's cost in the hedged solution.
    pub hedged_cost: Vec<BranchCost>,
    /// Each branch's divergent optimum (the tree pruned to it).
    pub divergent_cost: Vec<BranchCost>,
}

/// The keyframe names of branch `b` of `scn`.
fn branch_keyframes(scn: &Scenario, br: &Branching, b: usize) -> Vec<String> {
    (0..scn.graph.len())
        .filter(|&k| scn.branch_of(br, k) == Some(b))
        .map(|k| scn.graph.keyframes()[k].name.clone())
        .collect()
}

/// The cost of the keyframes named `names` in `solver`'s solution of `scn`.
pub fn branch_cost(scn: &Scenario, solver: &TccSolver, names: &[String]) -> Result<BranchCost, StudyError> {
    let weights = &solver.cost().ergonomic.weights;
    let mut cost = BranchCost::default();
    let mut n = 0.0f64;
    for (k, kf) in scn.graph.keyframes().iter().enumerate() {
        if names.contains(&kf.name) {
            cost.c2 += solver.ergonomic_terms()[k].weighted(weights);
            cost.reba_minus_1 += keyframe_metrics(scn, solver, k)
                .map_err(StudyError::Metric)?
                .reba_minus_1;
            n += 1.0;
        }
    }
    cost.reba_minus_1 /= n.max(1.0);
    Ok(cost)
}

/// Only branch `b` kept.
fn only(branches: usize, b: usize) -> Vec<bool> {
    (0..branches).map(|i| i == b).collect()
}

/// Solves the hedged tree and every branch's divergent optimum at the nominal base pose.
pub fn baselines(scn: &Scenario, config: &BeliefEvalConfig) -> Result<Baselines, StudyError> {
    let branching = scn
        .branching()
        .ok_or_else(|| StudyError::Solve(format!("{}: not a tree", scn.spec.name)))?;
    let names = scn.branch_names(&branching);
    let sensed = scn.sensed_state(&scn.world.t_table_pelvis)?;
    // Solved as every comparison below is ([`solve_warm`]): the multistart with the extra starts
    // (the first multistart's solution, each branch's divergent optimum), settled; equal weights
    // give back exactly this.
    let first = scn.solve_method(&sensed, Method::Coupled, &config.method)?.solver;
    let mut base = Baselines {
        branching,
        names,
        sensed,
        hedged: first,
        starts: Vec::new(),
        hedged_cost: Vec::new(),
        divergent_cost: Vec::new(),
    };
    base.starts.push(base.hedged.states().to_vec());
    let mut divergent_starts = Vec::new();
    for b in 0..base.branching.roots.len() {
        let pruned = scn.pruned(&only(base.branching.roots.len(), b))?;
        let div = solve_warm(scn, &base, &pruned, config)?;
        let kfs = branch_keyframes(scn, &base.branching, b);
        base.divergent_cost.push(branch_cost(&pruned, &div, &kfs)?);
        divergent_starts.push(tree_states(scn, &base.starts[0], &pruned, div.states()));
    }
    base.starts.extend(divergent_starts);
    let starts: Vec<&[KeyframeState]> = base.starts.iter().map(Vec::as_slice).collect();
    base.hedged = settle(
        scn.solve_method_from(&base.sensed, Method::Coupled, &config.method, &starts)?
            .solver,
        config,
    )?;
    // The divergent optima again, from every start (as each pruned copy below is solved), so no
    // pruned solve from those starts is below them.
    for b in 0..base.branching.roots.len() {
        let kfs = branch_keyframes(scn, &base.branching, b);
        base.hedged_cost.push(branch_cost(scn, &base.hedged, &kfs)?);
        let pruned = scn.pruned(&only(base.branching.roots.len(), b))?;
        let div = solve_warm(scn, &base, &pruned, config)?;
        base.divergent_cost[b] = branch_cost(&pruned, &div, &kfs)?;
    }
    Ok(base)
}

/// States of every keyframe of `scn`: those of `changed` (a pruned copy) from its `solution`, the
/// rest from `fallback` (states of `scn`'s keyframes).
fn tree_states(
    scn: &Scenario,
    fallback: &[KeyframeState],
    changed: &Scenario,
    solution: &[KeyframeState],
) -> Vec<KeyframeState> {
    scn.graph
        .keyframes()
        .iter()
        .enumerate()
        .map(|(k, kf)| match changed.graph.id(&kf.name) {
            Ok(c) => solution[c].clone(),
            Err(_) => fallback[k].clone(),
        })
        .collect()
}

/// `changed` (a weighted or pruned copy of `scn`) solved as the hedged one was: the multistart
/// and the extra starts of [`Baselines::starts`] (not feasible for every copy in general: the
/// divergent optima put a linked object where one branch wants it).
fn solve_warm(
    scn: &Scenario,
    base: &Baselines,
    changed: &Scenario,
    config: &BeliefEvalConfig,
) -> Result<TccSolver, StudyError> {
    let warm: Vec<Vec<KeyframeState>> = base.starts.iter().map(|s| warm_states(scn, s, changed)).collect();
    let warm: Vec<&[KeyframeState]> = warm.iter().map(Vec::as_slice).collect();
    settle(
        changed
            .solve_method_from(&base.sensed, Method::Coupled, &config.method, &warm)?
            .solver,
        config,
    )
}

/// A copy of the hedged solve with its own model (the solver daemon's solve owns its model, so
/// its re-weighting, [`reweight_in_place`], copies nothing).
fn hedged_copy(base: &Baselines) -> Result<TccSolver, StudyError> {
    let model = std::sync::Arc::new((*base.hedged.model).clone());
    TccSolver::from_model(model, base.hedged.states().to_vec()).map_err(|e| StudyError::Solve(e.to_string()))
}

/// `solver` given `weighted`'s keyframe weights in place (`set_keyframe_weights`, as the solver
/// daemon re-weights) and iterated to convergence from its solution.
fn reweight_in_place(solver: &mut TccSolver, weighted: &Scenario) -> Result<IterationReport, StudyError> {
    let err = |e: assist_tcc::solver::SolverError| StudyError::Solve(e.to_string());
    solver
        .set_keyframe_weights(&weighted.keyframe_weights())
        .map_err(err)?;
    solver.solve(MAX_ITERATIONS).map_err(err)
}

/// [`assist_scenario::methods::settle`] with the evaluation's iteration limit.
fn settle(solver: TccSolver, config: &BeliefEvalConfig) -> Result<TccSolver, StudyError> {
    assist_scenario::methods::settle(solver, config.method.max_iterations)
        .map_err(|e| StudyError::Solve(e.to_string()))
}

/// `states` of `scn`'s keyframes mapped onto the keyframes of `changed` by name.
fn warm_states(scn: &Scenario, states: &[KeyframeState], changed: &Scenario) -> Vec<KeyframeState> {
    changed
        .graph
        .keyframes()
        .iter()
        .map(|kf| {
            let k = scn.graph.id(&kf.name).expect("a pruned keyframe is in the tree");
            states[k].clone()
        })
        .collect()
}

/// The true branch's cost after the robot served branch `decided` (`pruned`, `solver`).
fn executed_cost(
    scn: &Scenario,
    base: &Baselines,
    truth: usize,
    decided: usize,
    pruned: &Scenario,
    solver: &TccSolver,
    config: &BeliefEvalConfig,
) -> Result<BranchCost, StudyError> {
    let kfs = branch_keyframes(scn, &base.branching, truth);
    if truth == decided {
        return branch_cost(pruned, solver, &kfs);
    }
    // The intervened objects where the wrong branch's intervention put them.
    let poses: Vec<(usize, Pose)> = pruned
        .interventions
        .iter()
        .map(|&(o, k, _)| (o, solver.states()[k].objects[o]))
        .collect();
    let right = scn.pruned(&only(base.branching.roots.len(), truth))?;
    let built = right.build_with_poses(&base.sensed, assist_scenario::BuildOptions::default(), &poses)?;
    let mut s = TccSolver::new(built.problem, built.cost, built.states, config.method.solver)
        .map_err(|e| StudyError::Solve(e.to_string()))?;
    s.solve(MAX_ITERATIONS)
        .map_err(|e| StudyError::Solve(e.to_string()))?;
    branch_cost(&right, &s, &kfs)
}
