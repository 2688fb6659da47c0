//! The belief within a run: synthetic recordings along each branch (and one hesitating)
//! through the belief, the decisions, the goal switch, the executed branch's cost.

use std::time::Instant;

use assist_model::{Data, Pose};
use assist_scenario::Scenario;
use assist_skeleton::recording::Recording;
use assist_skeleton::retarget::Retargeter;
use assist_skeleton::synthetic::synthesize;
use assist_tcc::solver::{SolverConfig, TccSolver};

use super::{
    branch_cost, branch_keyframes, executed_cost, hedged_copy, only, reweight_in_place, solve_warm,
    warm_states, Baselines, BeliefEvalConfig, BranchCost,
};
use crate::study::MAX_ITERATIONS;
use crate::StudyError;

/// (time s, values) in increasing time: a script's configurations, a run's beliefs.
pub type Timeline = Vec<(f64, Vec<f64>)>;

/// A hesitation: the other branch and how far towards its first keyframe the person starts.
type Hesitation = Option<(usize, f64)>;

/// One synthetic run through the belief.
#[derive(Debug, Clone)]
pub struct Trace {
    /// `branch <name>` or `hesitating, then <name>`.
    pub label: String,
    /// The branch the person takes.
    pub truth: usize,
    /// Frame times, s since the recording's start, and the belief after each.
    pub samples: Timeline,
    /// The first motion onset the belief detected, s.
    pub onset_s: Option<f64>,
    /// When the true branch's belief first exceeded 0.9, s.
    pub true_above_09_s: Option<f64>,
    /// The first decision: when every other branch fell below `prune_below`, and the branch.
    pub decided: Option<(f64, usize)>,
    /// Every change of the decision (`None`: undecided again), s.
    pub changes: Vec<(f64, Option<usize>)>,
    /// When the robot must start ([`BeliefEvalConfig::robot_lead_s`] before the deadline), s.
    pub commit_s: f64,
    /// The decision then (`None`: undecided, the hedged solution is executed).
    pub committed: Option<usize>,
    /// When the scripted motion leaves the rest posture, s.
    pub motion_start_s: f64,
    /// When the person reaches the branch's first keyframe an intervention must precede (the
    /// robot must be done by then), s.
    pub deadline_s: f64,
    /// The goal switch after the decision.
    pub switch: Option<Switch>,
    /// The re-weighting at the belief's first move (before any decision).
    pub reweight: Option<Reweight>,
    /// The true branch's cost in the first switch's solution (what is ready 1 solve after the
    /// first decision), if that decision was right.
    pub switch_cost: Option<BranchCost>,
    /// The executed branch's cost with the belief: the committed branch's pruned solution
    /// (the multistart and the extra starts: its divergent optimum) if it is the true one, the true
    /// branch with the intervened objects where the committed one wanted them if not, the hedged
    /// solution if undecided.
    pub executed: BranchCost,
}

/// The goal switch: the pruned problem solved warm-started from the hedged solution.
#[derive(Debug, Clone, Copy)]
pub struct Switch {
    /// Building the pruned problem, ms.
    pub build_ms: f64,
    /// Solving it, ms.
    pub solve_ms: f64,
    /// Iterations.
    pub iterations: usize,
    /// Converged within tolerance.
    pub converged: bool,
    /// The pruned problem's multistart with the extra starts (the divergent optimum), ms.
    pub multistart_ms: f64,
}

/// The re-weighting the daemon makes when the belief first moves by [`assist_belief::REWEIGHT_STEP`] from the
/// hedge's weights: a solve from the hedged solution (a fresh damping; the daemon keeps its own)
/// takes the weighted keyframe weights and iterates until it converges.
#[derive(Debug, Clone, Copy)]
pub struct Reweight {
    /// When, s since the recording's start.
    pub at_s: f64,
    /// The true branch's belief then.
    pub belief: f64,
    /// Weights set and the solve converged, ms.
    pub solve_ms: f64,
    /// Iterations.
    pub iterations: usize,
    /// Converged within tolerance.
    pub converged: bool,
}

/// The re-weighting at the first sample whose belief is [`assist_belief::REWEIGHT_STEP`] from the hedge's.
fn reweight_at(
    scn: &Scenario,
    base: &Baselines,
    samples: &[(f64, Vec<f64>)],
    truth: usize,
) -> Result<Option<Reweight>, StudyError> {
    let hedge = scn.branch_probabilities(&base.branching);
    let Some((at_s, belief)) = samples.iter().find(|(_, b)| assist_belief::moved_from(b, &hedge)) else {
        return Ok(None);
    };
    // The model copied before the clock starts.
    let mut solver = hedged_copy(base)?;
    let t0 = Instant::now();
    let r = reweight_in_place(&mut solver, &scn.weighted(belief)?)?;
    Ok(Some(Reweight {
        at_s: *at_s,
        belief: belief[truth],
        solve_ms: t0.elapsed().as_secs_f64() * 1e3,
        iterations: r.iteration,
        converged: r.converged && r.max_error_ratio <= 1.0,
    }))
}

/// The goal switch to branch `b` alone, and the pruned solver.
fn switch_to(
    scn: &Scenario,
    base: &Baselines,
    b: usize,
    config: &BeliefEvalConfig,
) -> Result<(Switch, Scenario, TccSolver), StudyError> {
    let t0 = Instant::now();
    let pruned = scn.pruned(&only(base.branching.roots.len(), b))?;
    let built = pruned.build(&base.sensed, assist_scenario::BuildOptions::default())?;
    let states = warm_states(scn, base.hedged.states(), &pruned);
    let mut solver = TccSolver::new(built.problem, built.cost, states, SolverConfig::default())
        .map_err(|e| StudyError::Solve(e.to_string()))?;
    let build_ms = t0.elapsed().as_secs_f64() * 1e3;
    let t1 = Instant::now();
    let r = solver
        .solve(MAX_ITERATIONS)
        .map_err(|e| StudyError::Solve(e.to_string()))?;
    let solve_ms = t1.elapsed().as_secs_f64() * 1e3;
    let t2 = Instant::now();
    solve_warm(scn, base, &pruned, config)?;
    let switch = Switch {
        build_ms,
        solve_ms,
        iterations: r.iteration,
        converged: r.converged && r.max_error_ratio <= 1.0,
        multistart_ms: t2.elapsed().as_secs_f64() * 1e3,
    };
    Ok((switch, pruned, solver))
}

/// The script of a run: rest, then along branch `truth`'s keyframes of the hedged solution; with
/// `hesitate`, first a fraction of the way to branch `hesitate`'s first keyframe and back. Also
/// when the person reaches each keyframe of the branch, s.
fn script(
    scn: &Scenario,
    base: &Baselines,
    truth: usize,
    hesitate: Hesitation,
    config: &BeliefEvalConfig,
) -> Result<(Timeline, Vec<(usize, f64)>), StudyError> {
    let q = |k: usize| base.hedged.states()[k].human_q.clone();
    let rest = q(base.branching.at);
    let mut s = vec![(0.0, rest.clone()), (config.hold_s, rest.clone())];
    let mut t = config.hold_s;
    if let Some((other, share)) = hesitate {
        let towards = q(base.branching.roots[other]);
        let part: Vec<f64> = rest
            .iter()
            .zip(&towards)
            .map(|(a, b)| a + share * (b - a))
            .collect();
        t += share * config.seconds;
        s.push((t, part));
        t += share * config.seconds;
        s.push((t, rest));
    }
    let mut reached = Vec::new();
    let path = scn.branch_path(Some(&base.branching), truth)?;
    for &k in path.iter().skip_while(|&&k| k != base.branching.roots[truth]) {
        t += config.seconds;
        s.push((t, q(k)));
        reached.push((k, t));
    }
    Ok((s, reached))
}

/// When the person reaches the first keyframe of `reached` that an intervention must precede
/// (the last keyframe if none), s.
fn deadline(scn: &Scenario, reached: &[(usize, f64)]) -> f64 {
    reached
        .iter()
        .find(|(k, _)| scn.interventions.iter().any(|iv| iv.1 == *k))
        .or(reached.last())
        .map_or(0.0, |r| r.1)
}

/// The belief over one synthetic recording of `script`, and the first motion onset it saw (s).
fn observe_recording(
    scn: &Scenario,
    base: &Baselines,
    script: &[(f64, Vec<f64>)],
    config: &BeliefEvalConfig,
    calibration: &std::path::Path,
) -> Result<(Timeline, Option<f64>), StudyError> {
    let model = &scn.world.subject.model;
    let t_table_camera = kinect_pose(calibration)?;
    let text = synthesize(
        model,
        &t_table_camera,
        script,
        config.rate_hz,
        config.noise_mm,
        config.seed,
    )
    .map_err(|e| StudyError::Solve(e.to_string()))?;
    let rec = Recording::parse(&text, "synthetic").map_err(|e| StudyError::Solve(e.to_string()))?;
    let retargeter =
        Retargeter::new(model.clone(), t_table_camera).map_err(|e| StudyError::Solve(e.to_string()))?;
    let (belief, features) = scn.branch_belief(base.hedged.states())?;
    let mut data = belief
        .data(&vec![1.0; belief.branches()])
        .map_err(StudyError::Solve)?;
    let mut md = Data::new(model);
    let mut f = vec![0.0; features.len()];
    let mut q: Option<Vec<f64>> = None;
    let mut samples = Vec::new();
    let mut onset = None;
    let t0 = rec.frames.first().map_or(0, |fr| fr.timestamp_us);
    for frame in &rec.frames {
        let Some(body) = frame.bodies.first() else {
            continue;
        };
        let mut qf = q.take().unwrap_or_else(|| retargeter.initial_guess(body));
        retargeter
            .fit_positions(body, &mut qf, &mut md)
            .map_err(|e| StudyError::Solve(e.to_string()))?;
        features
            .values(model, &mut md, &qf, &mut f)
            .map_err(StudyError::Solve)?;
        let t = (frame.timestamp_us - t0) as f64 * 1e-6;
        let b = belief.observe(&mut data, t, &f).to_vec();
        samples.push((t, b));
        onset = onset.or(data.onset_s());
        q = Some(qf);
    }
    Ok((samples, onset))
}

/// The Kinect's pose in the table frame from `calibration/kinect.toml`.
fn kinect_pose(calibration: &std::path::Path) -> Result<Pose, StudyError> {
    let cam = assist_skeleton::camera::KinectCalibration::load(calibration.join("kinect.toml"))
        .map_err(|e| StudyError::Solve(e.to_string()))?;
    Ok(cam.t_table_camera())
}

/// The within-run evaluation: one recording per branch and one hesitating, then taking branch 0.
pub fn run_within(
    scn: &Scenario,
    base: &Baselines,
    config: &BeliefEvalConfig,
    calibration: &std::path::Path,
) -> Result<Vec<Trace>, StudyError> {
    let n = base.branching.roots.len();
    let mut runs: Vec<(String, usize, Hesitation)> = (0..n)
        .map(|b| (format!("branch {}", base.names[b]), b, None))
        .collect();
    runs.push((
        format!("hesitating towards {}, then {}", base.names[1], base.names[0]),
        0,
        Some((1, config.hesitation)),
    ));
    runs.into_iter()
        .map(|(label, truth, hesitate)| trace_of(scn, base, config, calibration, label, truth, hesitate))
        .collect()
}

/// One run: the recording of `truth` (with `hesitate`) through the belief, the decisions, the
/// goal switch and the executed branch's cost.
fn trace_of(
    scn: &Scenario,
    base: &Baselines,
    config: &BeliefEvalConfig,
    calibration: &std::path::Path,
    label: String,
    truth: usize,
    hesitate: Hesitation,
) -> Result<Trace, StudyError> {
    let n = base.branching.roots.len();
    let prune = scn.spec.belief.prune_below;
    let (s, reached) = script(scn, base, truth, hesitate, config)?;
    let (samples, onset_s) = observe_recording(scn, base, &s, config, calibration)?;
    let true_above_09_s = samples.iter().find(|(_, b)| b[truth] > 0.9).map(|s| s.0);
    let changes = decisions(&samples, prune);
    let decided = changes.first().and_then(|&(t, d)| d.map(|b| (t, b)));
    let deadline_s = deadline(scn, &reached);
    let commit_s = deadline_s - config.robot_lead_s;
    let committed = changes
        .iter()
        .take_while(|c| c.0 <= commit_s)
        .last()
        .and_then(|c| c.1);
    let executed = match committed {
        None => base.hedged_cost[truth],
        Some(b) if b == truth => base.divergent_cost[truth],
        Some(b) => {
            let pruned = scn.pruned(&only(n, b))?;
            let s = solve_warm(scn, base, &pruned, config)?;
            executed_cost(scn, base, truth, b, &pruned, &s, config)?
        }
    };
    let reweight = reweight_at(scn, base, &samples, truth)?;
    let mut trace = Trace {
        label,
        truth,
        samples,
        onset_s,
        true_above_09_s,
        decided,
        changes,
        commit_s,
        committed,
        motion_start_s: config.hold_s,
        deadline_s,
        switch: None,
        reweight,
        switch_cost: None,
        executed,
    };
    if let Some((_, b)) = decided {
        let (switch, pruned, solver) = switch_to(scn, base, b, config)?;
        trace.switch = Some(switch);
        if b == truth {
            let kfs = branch_keyframes(scn, &base.branching, truth);
            trace.switch_cost = Some(branch_cost(&pruned, &solver, &kfs)?);
        }
    }
    Ok(trace)
}

/// The decision after each sample (the branch whose rivals are all below `prune`, or none) where
/// it changes, from undecided.
fn decisions(samples: &[(f64, Vec<f64>)], prune: f64) -> Vec<(f64, Option<usize>)> {
    let mut changes = Vec::new();
    let mut current = None;
    for (t, b) in samples {
        let best = (0..b.len()).max_by(|&i, &j| b[i].total_cmp(&b[j]));
        let d = best.filter(|&x| (0..b.len()).all(|i| i == x || b[i] < prune));
        if d != current {
            changes.push((*t, d));
            current = d;
        }
    }
    changes
}
