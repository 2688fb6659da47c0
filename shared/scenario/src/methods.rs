//! The four methods of the paper's comparative study (../shared/design/SOLVER.md, "Interventions,
//! and what the four methods of the study change"):
//!
//! - **No intervention**: the objects stay where they were measured; only the person adapts.
//! - **First** / **Average** (heuristics, as the paper defines them: "optimize the configuration
//!   of each keyframe separately without considering transitions"): the keyframes where the
//!   intervened object has its post-intervention pose (linked) are each solved alone from the
//!   sensed state ([`crate::alone`]); First applies the first linked keyframe's pose of the object
//!   to all of them, Average the mean over the linked keyframes whose tasks determine that pose
//!   ([`Scenario::heuristic_keyframes`]); then the whole problem is solved with the object fixed
//!   there. (Until 2026-12-23 the first phase solved the whole sequence with only the intervened
//!   object decoupled; its numbers are in the docs/results committed before then.)
//! - **Coupled** (the paper's TCC): the whole tree at once, the object's pose one unknown shared by
//!   the linked keyframes.

use assist_model::Pose;
use assist_tcc::graph::KeyframeId;
use assist_tcc::solver::{SolverConfig, SolverError, TccSolver};
use assist_tcc::state::KeyframeState;
use std::f64::consts::TAU;

use assist_world::Body;
use nalgebra::{Matrix3, Rotation3, Translation3, Vector3};

use crate::build::{BuildOptions, Built, Scenario};
use crate::compile::topological_order;
use crate::error::ScenarioError;

/// A method of the comparative study.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Method {
    /// (i) No intervention.
    NoIntervention,
    /// (ii) Heuristic First.
    First,
    /// (iii) Heuristic Average.
    Average,
    /// (iv) Coupled (ours).
    Coupled,
}

impl Method {
    /// All four, in the paper's order.
    pub const ALL: [Method; 4] = [
        Method::NoIntervention,
        Method::First,
        Method::Average,
        Method::Coupled,
    ];

    /// Name used in files and tables.
    pub fn name(self) -> &'static str {
        match self {
            Method::NoIntervention => "none",
            Method::First => "first",
            Method::Average => "average",
            Method::Coupled => "coupled",
        }
    }
}

/// The result of one method on one sensed state.
pub struct MethodOutcome {
    /// The method.
    pub method: Method,
    /// The final solver (its states are the prediction).
    pub solver: TccSolver,
    /// Iterations over all phases.
    pub iterations: usize,
    /// The final solve converged (false where the kept solution is an extra start kept as it is,
    /// [`Self::as_is`]: it was not iterated on this problem).
    pub converged: bool,
    /// Every row of the final solve within tolerance.
    pub feasible: bool,
    /// The intervened objects' poses the method chose (table frame), per intervened object.
    pub intervention_poses: Vec<(usize, Pose)>,
    /// The initial guess the kept solution came from: `0..headings` the intervened objects turned
    /// (see [`MethodConfig::starts`]), then the extra starts in their order
    /// ([`Scenario::solve_method_from`]).
    pub start: usize,
    /// The kept solution is extra start `start` itself, unsolved: it was feasible for this
    /// method's problem and no solve (from it or any other start) ended lower in c₂.
    pub as_is: bool,
    /// Initial headings tried (1 where no intervened pose is an unknown).
    pub headings: usize,
}

impl Scenario {
    /// Objects the robot intervenes on (each once).
    pub fn intervened_objects(&self) -> Vec<usize> {
        let mut v: Vec<usize> = self.interventions.iter().map(|i| i.0).collect();
        v.sort_unstable();
        v.dedup();
        v
    }

    /// (keyframe, object) of every intervened object's pose that is an unknown of `problem`: what
    /// the starts of a multistart solve differ in ([`turn_start`]).
    pub fn intervened_unknowns(&self, problem: &assist_tcc::problem::Problem) -> Vec<(usize, usize)> {
        let layout = &problem.layout;
        (1..problem.graph.len())
            .flat_map(|k| self.intervened_objects().into_iter().map(move |o| (k, o)))
            .filter(|&(k, o)| layout.col(k, Body::Object(o), 0).is_some())
            .collect()
    }

    /// Keyframes in which the intervened `object` has its post-intervention pose (from an
    /// intervention keyframe on, until someone carries it), in topological order.
    pub fn linked_keyframes(&self, object: usize) -> Vec<KeyframeId> {
        let held = self.held();
        let n = self.graph.len();
        let mut linked = vec![false; n];
        let order = topological_order(&self.graph);
        for &k in order.iter().skip(1) {
            let p = self.graph.parent(k).expect("only keyframe 0 is a root");
            let iv = self
                .interventions
                .iter()
                .any(|&(o, ik, _)| o == object && ik == k);
            let carried = !held[p][object].is_empty() && !held[k][object].is_empty();
            linked[k] = iv || (linked[p] && !carried);
        }
        order.into_iter().filter(|&k| linked[k]).collect()
    }

    /// Runs `method` from the sensed state.
    pub fn solve_method(
        &self,
        sensed: &KeyframeState,
        method: Method,
        config: &MethodConfig,
    ) -> Result<MethodOutcome, ScenarioError> {
        self.solve_method_from(sensed, method, config, &[])
    }

    /// Runs `method` from the sensed state; Coupled also from each of `extra` (full states of every
    /// keyframe, e.g. the heuristics' solutions, which are feasible points of its problem), keeping
    /// the feasible solution of least c₂ over all starts. An extra start that is feasible for
    /// Coupled's problem is itself a candidate beside the solve from it (each solve minimises
    /// w₁c₁ + w₂c₂ and may trade a little c₂ for less motion), so Coupled never ends higher in c₂
    /// than a feasible point it was given.
    pub fn solve_method_from(
        &self,
        sensed: &KeyframeState,
        method: Method,
        config: &MethodConfig,
        extra: &[&[KeyframeState]],
    ) -> Result<MethodOutcome, ScenarioError> {
        let opts = BuildOptions::default();
        let (kept, iterations) = match method {
            Method::Coupled => {
                let built = self.build(sensed, opts)?;
                self.solve_multistart(built, method, config, extra, Keep::LeastC2)?
            }
            Method::NoIntervention => {
                let no = BuildOptions {
                    interventions: false,
                    ..opts
                };
                self.solve_multistart(self.build(sensed, no)?, method, config, &[], Keep::LeastC2)?
            }
            Method::First | Method::Average => {
                let (poses, it1) = self.heuristic_poses(sensed, method, config)?;
                let built = self.build_with_poses(sensed, opts, &poses)?;
                let (second, it2) = self.solve_multistart(built, method, config, &[], Keep::LeastC2)?;
                (second, it1 + it2)
            }
        };
        let Kept {
            solver,
            start,
            as_is,
            headings,
        } = kept;
        let r = solver.report();
        let intervention_poses = self
            .intervened_objects()
            .into_iter()
            .filter_map(|o| {
                self.linked_keyframes(o)
                    .first()
                    .map(|&k| (o, solver.states()[k].objects[o]))
            })
            .collect();
        Ok(MethodOutcome {
            method,
            iterations,
            converged: r.converged,
            feasible: r.max_error_ratio <= 1.0,
            intervention_poses,
            solver,
            start,
            as_is,
            headings,
        })
    }

    /// The heuristics' first phase: each keyframe that holds an intervened object's
    /// post-intervention pose solved alone from the sensed state ([`Scenario::keyframe_alone`]);
    /// First takes the first such keyframe's pose of the object, Average the mean over those whose
    /// tasks determine it ([`Scenario::determines`]; all of them if none does). Returns the poses
    /// per intervened object and the iterations.
    fn heuristic_poses(
        &self,
        sensed: &KeyframeState,
        method: Method,
        config: &MethodConfig,
    ) -> Result<(Vec<(usize, Pose)>, usize), ScenarioError> {
        let mut iterations = 0;
        let mut poses = Vec::new();
        for o in self.intervened_objects() {
            let linked = self.linked_keyframes(o);
            let keyframes = match method {
                Method::First => linked[..1].to_vec(),
                _ => self.heuristic_keyframes(o),
            };
            let mut alone_poses = Vec::new();
            for k in keyframes {
                let alone = self.keyframe_alone(k, &[o])?;
                let built = alone.build(
                    sensed,
                    BuildOptions {
                        alone: true,
                        ..BuildOptions::default()
                    },
                )?;
                let (kept, it) = alone.solve_multistart(built, method, config, &[], Keep::LeastCost)?;
                iterations += it;
                alone_poses.push(kept.solver.states()[1].objects[o]);
            }
            poses.push((o, mean_pose(alone_poses.into_iter())));
        }
        Ok((poses, iterations))
    }

    /// The keyframes whose alone solves Average takes the mean of for intervened object `o`: its
    /// linked keyframes whose tasks determine its pose (all linked ones if none does).
    pub fn heuristic_keyframes(&self, o: usize) -> Vec<KeyframeId> {
        let linked = self.linked_keyframes(o);
        let determined: Vec<KeyframeId> = linked
            .iter()
            .copied()
            .filter(|&k| self.determines(k, o))
            .collect();
        if determined.is_empty() {
            linked
        } else {
            determined
        }
    }

    /// Solves `built` from `config.starts` initial guesses that differ in the heading of the
    /// intervened objects' unknown poses (turned about their own vertical axis by 360°/starts
    /// steps; one start if there are no such unknowns), then from each of `extra` (full states);
    /// keeps the feasible solution that `keep` prefers. Returns it and the iterations of all
    /// starts.
    fn solve_multistart(
        &self,
        built: Built,
        method: Method,
        config: &MethodConfig,
        extra: &[&[KeyframeState]],
        keep: Keep,
    ) -> Result<(Kept, usize), ScenarioError> {
        let free = self.intervened_unknowns(&built.problem);
        let headings = if free.is_empty() { 1 } else { config.starts.max(1) };
        let fail = |e: assist_tcc::solver::SolverError| ScenarioError::Solve {
            source_name: self.source_name.clone(),
            problem: format!("method {}: {e}", method.name()),
        };
        let mut best: Option<Kept> = None;
        let mut iterations = 0;
        for s in 0..headings + extra.len() {
            let mut states = built.states.clone();
            if s < headings {
                turn_start(&mut states, &free, s, headings);
            } else {
                states
                    .iter_mut()
                    .zip(extra[s - headings])
                    .for_each(|(st, f)| st.copy_from(f));
            }
            let new = |states| {
                TccSolver::new(built.problem.clone(), built.cost.clone(), states, config.solver).map_err(fail)
            };
            // An extra start feasible for this problem is a candidate as it is (see
            // `solve_method_from`).
            let as_is = if s >= headings {
                Some(new(states.clone())?).filter(|a| a.report().max_error_ratio <= 1.0)
            } else {
                None
            };
            let mut solver = new(states)?;
            iterations += solver.solve(config.max_iterations).map_err(fail)?.iteration;
            for (candidate, unsolved) in std::iter::once((solver, false)).chain(as_is.map(|a| (a, true))) {
                if best.as_ref().is_none_or(|b| keep.prefers(&candidate, &b.solver)) {
                    best = Some(Kept {
                        solver: candidate,
                        start: s,
                        as_is: unsolved,
                        headings,
                    });
                }
            }
        }
        Ok((best.expect("at least one start"), iterations))
    }
}

/// Which of a multistart solve's feasible solutions is kept.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Keep {
    /// The least c₂: a method's final answer (the ergonomic cost the study compares; each solve
    /// minimises w₁c₁ + w₂c₂, and of its local solutions the one best for the person is kept, so
    /// that Coupled's extra starts from the heuristics' solutions do what they are for).
    LeastC2,
    /// The least w₁c₁ + w₂c₂, what the solve minimises: the heuristics' keyframes solved alone (a
    /// step of the heuristic, the keyframe's own optimum).
    LeastCost,
}

impl Keep {
    /// `candidate` is preferred to `kept`: feasible where `kept` is not, or equally feasible and
    /// lower in what `self` compares.
    fn prefers(self, candidate: &TccSolver, kept: &TccSolver) -> bool {
        let (c, k) = (candidate.report(), kept.report());
        let (cf, kf) = (c.max_error_ratio <= 1.0, k.max_error_ratio <= 1.0);
        let lower = match self {
            Keep::LeastC2 => c.cost.ergonomic < k.cost.ergonomic,
            Keep::LeastCost => c.cost.total < k.cost.total,
        };
        (cf && !kf) || (cf == kf && lower)
    }
}

/// The solution a multistart solve kept, and where it started.
struct Kept {
    solver: TccSolver,
    /// Its start: `0..headings` turned headings, then the extra starts.
    start: usize,
    /// It is extra start `start` itself, unsolved.
    as_is: bool,
    /// Headings tried.
    headings: usize,
}

/// The initial guess of start `s` of `starts`: the poses `unknowns` ((keyframe, object), from
/// [`Scenario::intervened_unknowns`]) turned about their own vertical axis by `2π s / starts`
/// (LM is local, and a mug's handle makes the cost multi-modal in its heading).
pub fn turn_start(states: &mut [KeyframeState], unknowns: &[(usize, usize)], s: usize, starts: usize) {
    let turn = Rotation3::from_axis_angle(&Vector3::z_axis(), TAU * s as f64 / starts as f64);
    for &(k, o) in unknowns {
        let p = &mut states[k].objects[o];
        *p = Pose::from_parts(p.translation, p.rotation * turn);
    }
}

/// How the study's methods solve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MethodConfig {
    /// Solver tunables.
    pub solver: SolverConfig,
    /// Iteration limit per solve.
    pub max_iterations: usize,
    /// Initial headings of the intervened objects tried (see `solve_multistart`); LM is local, and
    /// a mug's handle makes the cost multi-modal in its heading.
    pub starts: usize,
}

impl MethodConfig {
    /// Initial headings tried by default (90° apart).
    pub const DEFAULT_STARTS: usize = 4;
}

/// Rounds of [`settle`] at most.
pub const SETTLE_ROUNDS: usize = 5;

/// A converged solve restarted from its own solution (fresh damping) while that lowers c₂ and
/// ends within every tolerance, at most [`SETTLE_ROUNDS`] times, each for at most
/// `max_iterations`: the solver stops when the cost is stationary for a few iterations, which is
/// not always a local optimum.
pub fn settle(mut solver: TccSolver, max_iterations: usize) -> Result<TccSolver, SolverError> {
    for _ in 0..SETTLE_ROUNDS {
        let mut again = TccSolver::from_model(solver.model.clone(), solver.states().to_vec())?;
        let r = again.solve(max_iterations)?;
        if !(r.max_error_ratio <= 1.0 && r.cost.ergonomic < solver.report().cost.ergonomic - 1e-9) {
            break;
        }
        solver = again;
    }
    Ok(solver)
}

impl Default for MethodConfig {
    fn default() -> Self {
        Self {
            solver: SolverConfig::default(),
            max_iterations: 800,
            starts: Self::DEFAULT_STARTS,
        }
    }
}

/// Mean of poses: the mean position, and the rotation nearest (Frobenius) to the mean matrix.
pub fn mean_pose(poses: impl Iterator<Item = Pose>) -> Pose {
    let (mut p, mut r, mut n) = (Vector3::zeros(), Matrix3::zeros(), 0.0);
    for pose in poses {
        p += pose.translation.vector;
        r += pose.rotation.matrix();
        n += 1.0;
    }
    Pose::from_parts(Translation3::from(p / n), Rotation3::from_matrix(&(r / n)))
}
