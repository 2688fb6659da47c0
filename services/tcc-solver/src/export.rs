//! `tcc-solver export`: one scenario's compiled problem as JSON, for a general NLP solver
//! (`scripts/casadi/linear_pour.py` builds the same problem in CasADi and solves it with IPOPT),
//! together with our own solve of it.
//!
//! The file holds the models as our kinematics sees them (joint tree, placements, axes, limits,
//! lumped bodies, frames; impairments applied), the sensed keyframe 0 and the initial state of every
//! keyframe, the unknowns (mask and columns with their metric), every row block (kind, sites,
//! keyframes, interval, tolerance, weight) with its value at the initial state and at our solution,
//! the cost (weights, preferred posture, loads), and our solve: time to converge over repeated solves
//! in this process, iterations, c₁, c₂, the largest error ratio, and the final states.
//!
//! Non-finite numbers (unbounded intervals, unlimited joints) are written as `null`: a `null` lower
//! bound is −∞, a `null` upper bound +∞.

use std::path::Path;
use std::time::Instant;

use anyhow::{Context, Result};
use assist_model::{FrameKind, JointKind, Model, Pose};
use assist_scenario::{BuildOptions, Scenario};
use assist_tcc::cost::{CostModel, BARRIER_FREE_RATIO};
use assist_tcc::layout::VariableLayout;
use assist_tcc::problem::Problem;
use assist_tcc::rows::RowKind;
use assist_tcc::site::Site;
use assist_tcc::solver::{Hierarchy, IterationReport, SolverConfig, TccSolver};
use assist_tcc::state::KeyframeState;
use assist_world::{Body, World};
use serde_json::{json, Value};

/// Iteration limit of each of our solves (as the benchmark's).
const MAX_ITERATIONS: usize = 800;

/// Seed of the base-pose sampling (as `tcc-solver solve`).
const SEED: u64 = 7;

/// What `export` writes and how often our solve is repeated.
#[derive(Debug, Clone)]
pub struct ExportOptions {
    /// Scenario name or path.
    pub scenario: String,
    /// Base-pose sample index (seed 7, as `solve`).
    pub sample: usize,
    /// Repeated solves of ours in this process (the median time is reported).
    pub repeats: usize,
}

fn num(v: f64) -> Value {
    if v.is_finite() {
        json!(v)
    } else {
        Value::Null
    }
}

fn nums(v: &[f64]) -> Value {
    Value::Array(v.iter().map(|&x| num(x)).collect())
}

fn pose(p: &Pose) -> Value {
    let r = p.rotation.matrix();
    let rows: Vec<f64> = (0..3).flat_map(|i| (0..3).map(move |j| r[(i, j)])).collect();
    json!({ "p": p.translation.vector.as_slice(), "R": rows })
}

fn model(m: &Model) -> Value {
    let joints: Vec<Value> = m
        .joints
        .iter()
        .map(|j| {
            json!({
                "name": j.name,
                "kind": match j.kind { JointKind::Revolute => "revolute", JointKind::Prismatic => "prismatic" },
                "parent": j.parent,
                "t_parent_joint": pose(&j.t_parent_joint),
                "axis": j.axis.as_slice(),
                "lower": num(j.limits.lower),
                "upper": num(j.limits.upper),
                "mass_kg": j.body.mass_kg,
                "com_m": j.body.com_m.as_slice(),
                "floating_base": j.is_floating_base,
            })
        })
        .collect();
    let frames: Vec<Value> = m
        .frames
        .iter()
        .map(|f| {
            json!({
                "name": f.name,
                "kind": match f.kind { FrameKind::Link => "Link", FrameKind::Joint => "Joint", FrameKind::FixedJoint => "FixedJoint" },
                "parent": f.parent,
                "t_joint_frame": pose(&f.t_joint_frame),
            })
        })
        .collect();
    json!({
        "name": m.name,
        "root_link": m.root_link,
        "root_body": { "mass_kg": m.root_body.mass_kg, "com_m": m.root_body.com_m.as_slice() },
        "total_mass_kg": m.total_mass_kg(),
        "joints": joints,
        "frames": frames,
    })
}

fn body(world: &World, b: Body) -> Value {
    match b {
        Body::Human => json!("human"),
        Body::Robot => json!("robot"),
        Body::Object(o) => json!(format!("object:{}", world.objects[o].name)),
    }
}

fn site(world: &World, s: &Site) -> Value {
    match s {
        Site::World => json!({ "type": "world" }),
        Site::HumanCom => json!({ "type": "human_com" }),
        Site::Frame {
            body: b,
            frame,
            offset_m,
        } => json!({
            "type": "frame",
            "body": body(world, *b),
            "frame": frame,
            "frame_name": world.model(*b).frames[*frame].name,
            "offset_m": offset_m.as_slice(),
        }),
    }
}

fn kind(world: &World, k: &RowKind) -> Value {
    let s = |x: &Site| site(world, x);
    match k {
        RowKind::Position { a, b, frame, axes } => {
            json!({ "kind": "position", "a": s(a), "b": s(b), "frame": s(frame), "axes": axes })
        }
        RowKind::AxisCosine { a, axis_a, b, axis_b } => json!({
            "kind": "axis_cosine", "a": s(a), "axis_a": axis_a.as_slice(), "b": s(b), "axis_b": axis_b.as_slice(),
        }),
        RowKind::AxisAzimuth { a, axis_a, b } => {
            json!({ "kind": "axis_azimuth", "a": s(a), "axis_a": axis_a.as_slice(), "b": s(b) })
        }
        RowKind::Distance { a, b } => json!({ "kind": "distance", "a": s(a), "b": s(b) }),
        RowKind::Joint { body: b, joint } => {
            json!({ "kind": "joint", "body": body(world, *b), "joint": joint })
        }
        RowKind::Balance {
            cane_tip,
            feet,
            cane_force_n,
        } => json!({
            "kind": "balance", "cane_tip": s(cane_tip), "feet": [s(&feet[0]), s(&feet[1])],
            "cane_force_n": cane_force_n, "gravity_mps2": 9.81,
        }),
        RowKind::RelativeRotation { a, b } => json!({ "kind": "relative_rotation", "a": s(a), "b": s(b) }),
    }
}

fn state(st: &KeyframeState) -> Value {
    json!({
        "human_q": st.human_q,
        "robot_q": st.robot_q,
        "objects": st.objects.iter().map(pose).collect::<Vec<_>>(),
    })
}

fn columns(world: &World, layout: &VariableLayout) -> Value {
    let cols: Vec<Value> = layout
        .columns
        .iter()
        .zip(&layout.metric)
        .zip(&layout.selected)
        .map(|((c, m), s)| {
            json!({ "keyframe": c.keyframe, "body": body(world, c.body), "dim": c.dim, "metric": m, "selected": s })
        })
        .collect();
    Value::Array(cols)
}

fn mask(p: &Problem) -> Value {
    let (world, layout) = (&p.world, &p.layout);
    let n = p.graph.len();
    let human: Vec<Vec<bool>> = (0..n)
        .map(|k| {
            (0..world.subject.model.nq())
                .map(|j| layout.col(k, Body::Human, j).is_some())
                .collect()
        })
        .collect();
    let robot: Vec<bool> = (0..n)
        .map(|k| world.robot.nq() > 0 && layout.col(k, Body::Robot, 0).is_some())
        .collect();
    let objects: Vec<Vec<bool>> = (0..n)
        .map(|k| {
            (0..world.objects.len())
                .map(|o| layout.col(k, Body::Object(o), 0).is_some())
                .collect()
        })
        .collect();
    json!({ "human": human, "robot": robot, "objects": objects })
}

fn rows(p: &Problem, y0: &[f64], y1: &[f64]) -> Value {
    let blocks: Vec<Value> = p
        .blocks
        .iter()
        .enumerate()
        .map(|(i, b)| {
            let (first, d) = (p.block_first_row[i], b.kind.dims());
            json!({
                "name": b.name,
                "row": kind(&p.world, &b.kind),
                "keyframe": b.keyframe,
                "other": b.other,
                "lo": nums(&b.lo),
                "hi": nums(&b.hi),
                "weight": b.weight,
                "tolerance": b.tolerance,
                "y_initial": nums(&y0[first..first + d]),
                "y_ours": nums(&y1[first..first + d]),
            })
        })
        .collect();
    Value::Array(blocks)
}

/// The median of `v` ([`assist_stats::quantile_of`]).
fn median(v: &[f64]) -> f64 {
    assist_stats::quantile_of(v, 0.5)
}

/// Our repeated solves of one problem: the time of each, and how the first started and the last
/// ended.
struct Solves {
    /// Each solve with building its solver, ms.
    total_ms: Vec<f64>,
    /// Each solve's iterations alone, ms.
    iterate_ms: Vec<f64>,
    /// The first solve's report at the initial state, and its row values there.
    initial: (IterationReport, Vec<f64>),
    /// The last solve's final report.
    report: IterationReport,
    /// The last solve's solver, at its solution.
    solver: TccSolver,
}

/// Solves the problem (`problem`, `cost`, initial `states`) afresh `repeats` times (at least once)
/// under `config`, each for at most [`MAX_ITERATIONS`], timing each.
fn solve_repeatedly(
    problem: &Problem,
    cost: &CostModel,
    states: &[KeyframeState],
    config: SolverConfig,
    repeats: usize,
) -> Result<Solves> {
    let mut total_ms = Vec::new();
    let mut iterate_ms = Vec::new();
    let mut last = None;
    let mut initial = None;
    for _ in 0..repeats.max(1) {
        let (p, c, s) = (problem.clone(), cost.clone(), states.to_vec());
        let t0 = Instant::now();
        let mut solver = TccSolver::new(p, c, s, config).context("building the solver")?;
        let t1 = Instant::now();
        if initial.is_none() {
            initial = Some((solver.report(), solver.row_values().y.clone()));
        }
        let mut report = solver.report();
        for _ in 0..MAX_ITERATIONS {
            report = solver.iterate()?;
            if report.converged || report.stalled {
                break;
            }
        }
        let t2 = Instant::now();
        total_ms.push((t2 - t0).as_secs_f64() * 1e3);
        iterate_ms.push((t2 - t1).as_secs_f64() * 1e3);
        last = Some((report, solver));
    }
    let (report, solver) = last.expect("at least one solve");
    Ok(Solves {
        total_ms,
        iterate_ms,
        initial: initial.expect("at least one solve"),
        report,
        solver,
    })
}

/// Builds the scenario for the sample, solves it `repeats` times and writes the JSON to `out`.
pub fn run(calibration: &Path, opts: &ExportOptions, out: &Path) -> Result<()> {
    let scn = Scenario::load_named(calibration, &opts.scenario)?;
    let base = scn.sampled_bases(opts.sample + 1, SEED)[opts.sample];
    let sensed = scn.sensed_state(&base)?;
    let built = scn.build(&sensed, BuildOptions::default())?;
    let (problem, cost, states) = (&built.problem, &built.cost, &built.states);
    let solves = solve_repeatedly(problem, cost, states, SolverConfig::default(), opts.repeats)?;
    // The same problem under the paper's hierarchy (eq. 8), for the comparison with IPOPT.
    let paper = SolverConfig {
        hierarchy: Hierarchy::Paper,
        ..SolverConfig::default()
    };
    let solves_paper = solve_repeatedly(problem, cost, states, paper, opts.repeats)?;
    let world = &problem.world;
    let doc = json!({
        "scenario": scn.spec.name,
        "sample": opts.sample,
        "seed": SEED,
        "base": pose(&base),
        "models": models(calibration, &scn, world),
        "keyframes": problem.graph.keyframes().iter().map(|k| json!({
            "name": k.name, "parent": k.parent, "probability": k.probability,
        })).collect::<Vec<_>>(),
        "sensed": state(&sensed),
        "initial_states": states.iter().map(state).collect::<Vec<_>>(),
        "mask": mask(problem),
        "columns": columns(world, &problem.layout),
        "rows": rows(problem, &solves.initial.1, &solves.solver.row_values().y),
        "cost": cost_json(&scn, cost),
        "ours": ours(&solves, SolverConfig::default()),
        "ours_paper": ours(&solves_paper, paper),
    });
    if let Some(dir) = out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    }
    std::fs::write(out, serde_json::to_string(&doc)?)
        .with_context(|| format!("writing {}", out.display()))?;
    let (report, total_ms) = (&solves.report, &solves.total_ms);
    println!(
        "{} sample {}: {} unknowns, {} rows; ours {} iterations, {:.1} ms median of {} (iterations only {:.1} ms), c1 {:.4}, c2 {:.4}, error/tol {:.2}; wrote {}",
        scn.spec.name,
        opts.sample,
        problem.layout.n(),
        problem.n_rows(),
        report.iteration,
        median(total_ms),
        total_ms.len(),
        median(&solves.iterate_ms),
        report.cost.motion,
        report.cost.ergonomic,
        report.max_error_ratio,
        out.display()
    );
    Ok(())
}

/// The models of `world` (the compiled problem's): the human (with the URDF our generator makes for
/// the subject), the robot (its URDF path under `calibration`) and its placement on the table, the
/// objects.
fn models(calibration: &Path, scn: &Scenario, world: &World) -> Value {
    let subject = &world.subject;
    let human_urdf = assist_model::human::generator::human_urdf(&subject.profile.parameters());
    json!({
        "human": model(&subject.model),
        "human_urdf": human_urdf,
        "robot": model(&world.robot),
        "robot_urdf": calibration.join(&scn.spec.world.robot),
        "t_table_robot": pose(&world.t_table_robot),
        "objects": world.objects.iter().map(|o| json!({
            "name": o.name, "model": model(&o.model), "urdf": o.urdf,
        })).collect::<Vec<_>>(),
    })
}

/// The secondary cost: its weights, the preferred posture, and the loads (kg, at the named frames,
/// under 9.81 m/s² gravity).
fn cost_json(scn: &Scenario, cost: &CostModel) -> Value {
    json!({
        "w_motion": cost.w_motion,
        "w_ergonomic": cost.w_ergonomic,
        "w_barrier": cost.w_barrier,
        "barrier_free_ratio": BARRIER_FREE_RATIO,
        "limit_violation_weight": assist_ergonomics::objectives::LIMIT_VIOLATION_WEIGHT,
        "weights": {
            "posture": cost.ergonomic.weights.posture,
            "static_effort": cost.ergonomic.weights.static_effort,
            "spine_loading": cost.ergonomic.weights.spine_loading,
        },
        "keyframe_weight": cost.keyframe_weight,
        "preferred_q": cost.ergonomic.preferred_posture(),
        "hand_frame": "r_power_grasp",
        "hand_load_kg": scn.spec.hand_load_kg,
        "head_frame": "head_com",
        "head_load_kg": scn.spec.head_load_kg,
        "load_gravity_mps2": 9.81,
        "spine_joints": assist_ergonomics::objectives::SPINE_JOINTS,
    })
}

/// Our solve: the times (ms) of every repeat and their medians, the iterations, the costs and
/// largest error ratio at the start and the end, the final ergonomic terms per keyframe and the
/// final states; `config` is the configuration it was solved with.
fn ours(solves: &Solves, config: SolverConfig) -> Value {
    let (report, (r0, _)) = (&solves.report, &solves.initial);
    let terms: Vec<Value> = solves
        .solver
        .ergonomic_terms()
        .iter()
        .map(|t| json!({ "posture": t.posture, "static_effort": t.static_effort, "spine_loading": t.spine_loading }))
        .collect();
    json!({
        "config": if config == SolverConfig::default() {
            "SolverConfig::default()".to_owned()
        } else {
            format!("{config:?}")
        },
        "hierarchy": config.hierarchy.name(),
        "max_iterations": MAX_ITERATIONS,
        "repeats": solves.total_ms.len(),
        "solve_ms": solves.total_ms,
        "solve_ms_median": median(&solves.total_ms),
        "iterate_ms": solves.iterate_ms,
        "iterate_ms_median": median(&solves.iterate_ms),
        "iterations": report.iteration,
        "converged": report.converged,
        "stalled": report.stalled,
        "initial": { "c": r0.cost.total, "c1": r0.cost.motion, "c2": r0.cost.ergonomic, "max_error_ratio": r0.max_error_ratio },
        "final": {
            "c": report.cost.total, "c1": report.cost.motion, "c2": report.cost.ergonomic,
            "max_error_ratio": report.max_error_ratio, "merit": report.merit,
            "ergonomic_terms": terms,
        },
        "final_states": solves.solver.states().iter().map(state).collect::<Vec<_>>(),
    })
}
