//! The paper's Algorithm 1 (issue 3 item 5).
//!
//! - Equality constraints: replacing a task repeated in parent and child by a constancy keeps the
//!   feasible set and the rank of the rows.
//! - Interval constraints: the related quantity becomes one value along the chain (a held bottle
//!   does not slide in the hand, an untouched glass does not move), free inside its interval.

mod common;

use assist_scenario::compile::constancy;
use assist_scenario::BuildOptions;
use assist_tcc::graph::KeyframeGraph;
use assist_tcc::kinematics::KinematicsCache;
use assist_tcc::layout::UnknownMask;
use assist_tcc::problem::Problem;
use assist_tcc::rows::{RowBlock, RowKind};
use assist_tcc::site::Site;
use assist_tcc::solver::max_error_ratio;
use assist_tcc::state::{apply_step, KeyframeState};
use assist_world::Body;
use nalgebra::{DMatrix, Matrix3, Vector3};
use rand::{Rng, SeedableRng};

/// A chain 0 → 1 → 2 → 3 where the right hand holds a handrail point (equality, 3 rows) and the
/// left sole stays on a floor point, in every keyframe; either as tasks in every keyframe or, by
/// Algorithm 1, as the task in keyframe 3 plus constancies 1–2 and 2–3.
fn problems() -> (Problem, Problem, Vec<KeyframeState>) {
    let scn = common::load("linear_pour");
    let scene = scn.world.clone();
    let human = &scene.subject.model;
    let hand = Site::frame(Body::Human, human.frame_id("r_power_grasp").unwrap());
    let sole = Site::frame(Body::Human, human.frame_id("l_sole").unwrap());
    let task = |kf, site, target: [f64; 3]| RowBlock {
        name: "hold".into(),
        kind: RowKind::Position {
            a: site,
            b: Site::World,
            frame: Site::World,
            axes: [true; 3],
        },
        keyframe: kf,
        other: None,
        lo: target.to_vec(),
        hi: target.to_vec(),
        weight: 1.0,
        tolerance: 1e-3,
    };
    let targets = [(hand, [-0.6, -0.25, 0.05]), (sole, [-0.9, 0.1, -0.74])];
    let mut plain = Vec::new();
    let mut chained = Vec::new();
    for (site, target) in targets {
        for k in 1..4 {
            plain.push(task(k, site, target));
        }
        chained.push(task(3, site, target));
        chained.push(constancy(&task(2, site, target), 2, 1));
        chained.push(constancy(&task(3, site, target), 3, 2));
    }
    let graph = KeyframeGraph::linear(&["sensed", "a", "b", "c"]).unwrap();
    let n_obj = scene.objects.len();
    let mask = UnknownMask {
        human: (0..4).map(|k| vec![k > 0; human.nq()]).collect(),
        robot: vec![false; 4],
        objects: vec![vec![false; n_obj]; 4],
        objects_selected: vec![vec![false; n_obj]; 4],
    };
    let q0 = scn
        .world
        .placed_posture(&scn.sampled_bases(1, 7)[0], false)
        .unwrap();
    let states = vec![scn.measured_state(q0); 4];
    (
        Problem::new(scene.clone(), graph.clone(), plain, &mask),
        Problem::new(scene, graph, chained, &mask),
        states,
    )
}

fn dense_jacobian(problem: &Problem, states: &[KeyframeState]) -> (DMatrix<f64>, f64) {
    let mut kin = KinematicsCache::new(&problem.world, states.len());
    kin.update(&problem.world, states).unwrap();
    let mut values = problem.row_values();
    let mut jac = problem.jacobian();
    let mut ws = problem.workspace();
    problem.evaluate(&kin, states, &mut values, Some(&mut jac), &mut ws);
    let mut dense = DMatrix::zeros(jac.nrows(), jac.ncols());
    for r in 0..jac.nrows() {
        for (c, v) in jac.row_cols(r).iter().zip(jac.row_vals(r)) {
            dense[(r, *c)] = *v;
        }
    }
    (dense, max_error_ratio(problem, &values))
}

fn rank(m: &DMatrix<f64>) -> usize {
    let sv = m.clone().svd(false, false).singular_values;
    let max = sv.max();
    sv.iter().filter(|&&s| s > 1e-9 * max).count()
}

#[test]
fn equality_constraints_keep_rank_and_feasible_set() {
    let (plain, chained, states) = problems();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
    for _ in 0..5 {
        let mut s = states.clone();
        let dx: Vec<f64> = (0..plain.layout.n())
            .map(|_| rng.random_range(-0.2..0.2))
            .collect();
        apply_step(&mut s, &plain.layout, &dx);
        let (jp, _) = dense_jacobian(&plain, &s);
        let (jc, _) = dense_jacobian(&chained, &s);
        assert_eq!(jp.nrows(), jc.nrows());
        assert_eq!(rank(&jp), rank(&jc), "rank differs at a random state");
    }
    // A point feasible for one formulation is feasible for the other: solve the plain one.
    let scn = common::load("linear_pour");
    let mut cost = scn.cost_model(&states[0]).unwrap();
    cost.keyframe_weight = vec![0.0, 1.0, 1.0, 1.0];
    let mut solver =
        assist_tcc::solver::TccSolver::new(plain.clone(), cost, states, Default::default()).unwrap();
    let r = solver.solve(300).unwrap();
    assert!(r.max_error_ratio <= 1.0, "{r:?}");
    let (_, ratio_chained) = dense_jacobian(&chained, solver.states());
    assert!(
        ratio_chained <= 1.0,
        "feasible for the tasks but not for Algorithm 1's rows: {ratio_chained}"
    );
}

/// Pose of an object in a human frame.
fn relative(
    solver: &assist_tcc::solver::TccSolver,
    k: usize,
    object: usize,
    hand: &str,
) -> (Vector3<f64>, Matrix3<f64>) {
    let p = solver.problem().world.subject.model.frame_id(hand).unwrap();
    let kin = solver.kinematics();
    let site = Site::frame(Body::Human, p);
    let (ph, rh) = kin.site_pose(&solver.problem().world, k, &site);
    let o = &solver.states()[k].objects[object];
    (
        rh.transpose() * (o.translation.vector - ph),
        rh.transpose() * o.rotation.matrix(),
    )
}

#[test]
fn intervals_become_one_value_along_the_chain() {
    let scn = common::load("linear_pour");
    let (bottle, glass) = (0, 1);
    for sample in 0..3 {
        let (solver, report) = common::solve(&scn, sample, BuildOptions::default());
        assert!(report.max_error_ratio <= 1.0);
        // Held bottle: the same pose in the hand at pick (1), pour (2) and place (3).
        let (p1, r1) = relative(&solver, 1, bottle, "r_power_grasp");
        for k in [2, 3] {
            let (pk, rk) = relative(&solver, k, bottle, "r_power_grasp");
            assert!(
                (pk - p1).norm() < 2e-3,
                "bottle slid in the hand by {} m at keyframe {k}",
                (pk - p1).norm()
            );
            let angle = nalgebra::Rotation3::from_matrix(&(rk * r1.transpose())).angle();
            assert!(
                angle < 1f64.to_radians(),
                "bottle turned in the hand by {angle} rad at keyframe {k}"
            );
        }
        // The grip height along the bottle (hand above `bottle_grasp`, 0.10 m up the axis) is one
        // value along the chain, inside its ±2 cm interval.
        let grip = |k: usize| {
            let (p, r) = relative(&solver, k, bottle, "r_power_grasp");
            (-(r.transpose() * p)).z - 0.10
        };
        for k in [2, 3] {
            assert!(
                (grip(k) - grip(1)).abs() < 2e-3,
                "grip height changed: {} vs {}",
                grip(k),
                grip(1)
            );
        }
        assert!(
            grip(1).abs() <= 0.02 + 1e-3,
            "grip height {} outside its interval",
            grip(1)
        );
        eprintln!(
            "sample {sample}: grip height along the bottle {:.4} m (interval ±0.02)",
            grip(1)
        );
        // Untouched glass: the same pose at pour (2), place (3) and pick (4), moved by the robot
        // from its measured pose.
        let g = |k: usize| solver.states()[k].objects[glass];
        for k in [3, 4] {
            assert!((g(k).translation.vector - g(2).translation.vector).norm() < 2e-3);
        }
        let moved = (g(2).translation.vector - g(0).translation.vector).norm();
        assert!(
            moved > 0.02,
            "the intervention did not move the glass ({moved} m)"
        );
    }
}
