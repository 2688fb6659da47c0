//! Every row kind's analytic Jacobian (tasks and constancies, all bodies) against central finite
//! differences taken through the manifold update.

mod common;

use assist_model::Pose;
use assist_tcc::graph::KeyframeGraph;
use assist_tcc::kinematics::KinematicsCache;
use assist_tcc::layout::UnknownMask;
use assist_tcc::problem::Problem;
use assist_tcc::rows::{RowBlock, RowKind};
use assist_tcc::site::Site;
use assist_tcc::state::{apply_step, KeyframeState};
use assist_world::{Body, World};
use nalgebra::{Rotation3, Translation3, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn block(name: &str, kind: RowKind, keyframe: usize, other: Option<usize>) -> RowBlock {
    let d = kind.dims();
    RowBlock {
        name: name.into(),
        kind,
        keyframe,
        other,
        lo: vec![0.0; d],
        hi: vec![0.0; d],
        weight: 1.0,
        tolerance: 1e-3,
    }
}

/// One block of every row kind over the three keyframes (tasks on keyframes 1 and 2, constancies
/// between them), on every body of the common scene.
fn every_kind(scene: &World) -> Vec<RowBlock> {
    let mut blocks = human_kinds(scene);
    blocks.extend(balance_and_constancy_kinds(scene));
    blocks
}

/// Positions, cosines, azimuths, distances and joints of the person against the objects and the
/// world.
fn human_kinds(scene: &World) -> Vec<RowBlock> {
    let h = |f: &str| common::site(scene, Body::Human, f);
    let (bottle, glass) = (Body::Object(0), Body::Object(1));
    vec![
        block(
            "grasp position",
            RowKind::Position {
                a: h("r_power_grasp"),
                b: common::site(scene, glass, "glass_grasp"),
                frame: common::site(scene, glass, "glass_grasp"),
                axes: [true, true, true],
            },
            1,
            None,
        ),
        block(
            "grasp axis",
            RowKind::AxisCosine {
                a: h("r_power_grasp"),
                axis_a: Vector3::z(),
                b: Site::World,
                axis_b: Vector3::z(),
            },
            1,
            None,
        ),
        block(
            "azimuth of the hand's axis in the bottle frame",
            RowKind::AxisAzimuth {
                a: h("r_power_grasp"),
                axis_a: Vector3::x(),
                b: common::site(scene, bottle, "bottle"),
            },
            2,
            None,
        ),
        block(
            "azimuth constancy in the world",
            RowKind::AxisAzimuth {
                a: h("pelvis"),
                axis_a: Vector3::x(),
                b: Site::World,
            },
            2,
            Some(1),
        ),
        block(
            "distance",
            RowKind::Distance {
                a: h("head_com"),
                b: common::site(scene, bottle, "bottle"),
            },
            2,
            None,
        ),
        block(
            "joint",
            RowKind::Joint {
                body: Body::Human,
                joint: 20,
            },
            2,
            None,
        ),
        block(
            "joint constancy",
            RowKind::Joint {
                body: Body::Human,
                joint: 20,
            },
            2,
            Some(1),
        ),
    ]
}

/// The balance with a cane, relative rotations and position constancies, and the robot's reach.
fn balance_and_constancy_kinds(scene: &World) -> Vec<RowBlock> {
    let h = |f: &str| common::site(scene, Body::Human, f);
    let (bottle, glass) = (Body::Object(0), Body::Object(1));
    let mut cane_tip = h("l_power_grasp");
    if let Site::Frame { offset_m, .. } = &mut cane_tip {
        *offset_m = Vector3::new(0.0, 0.0, -0.75);
    }
    vec![
        block(
            "balance",
            RowKind::Balance {
                cane_tip,
                feet: [h("l_sole"), h("r_sole")],
                cane_force_n: 200.0,
            },
            1,
            None,
        ),
        block(
            "held grasp",
            RowKind::RelativeRotation {
                a: h("r_power_grasp"),
                b: common::site(scene, bottle, "bottle"),
            },
            2,
            Some(1),
        ),
        block(
            "object rotation",
            RowKind::RelativeRotation {
                a: common::site(scene, glass, "glass"),
                b: Site::World,
            },
            2,
            Some(1),
        ),
        block(
            "object position constancy",
            RowKind::Position {
                a: common::site(scene, bottle, "bottle_spout"),
                b: Site::World,
                frame: h("r_power_grasp"),
                axes: [true, false, true],
            },
            2,
            Some(1),
        ),
        block(
            "robot reach",
            RowKind::Position {
                a: common::site(scene, Body::Robot, "right_tcp"),
                b: common::site(scene, glass, "glass_grasp"),
                frame: Site::World,
                axes: [true, true, true],
            },
            2,
            None,
        ),
        block(
            "robot axis",
            RowKind::AxisCosine {
                a: common::site(scene, Body::Robot, "right_tcp"),
                axis_a: Vector3::z(),
                b: common::site(scene, glass, "glass"),
                axis_b: Vector3::x(),
            },
            2,
            None,
        ),
    ]
}

/// Random states of the three keyframes (the pelvis placed near the table).
fn random_states(scene: &World) -> Vec<KeyframeState> {
    let human = &scene.subject.model;
    let mut rng = ChaCha8Rng::seed_from_u64(8);
    let random_pose = |rng: &mut ChaCha8Rng| {
        Pose::from_parts(
            Translation3::new(
                rng.random_range(-0.5..0.5),
                rng.random_range(-0.4..0.4),
                rng.random_range(0.0..0.3),
            ),
            Rotation3::new(Vector3::new(
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
            )),
        )
    };
    let mut states: Vec<KeyframeState> = (0..3)
        .map(|_| KeyframeState {
            human_q: human.random_configuration(|| rng.random::<f64>()),
            robot_q: scene.robot.random_configuration(|| rng.random::<f64>()),
            objects: vec![random_pose(&mut rng), random_pose(&mut rng)],
        })
        .collect();
    for s in &mut states {
        s.human_q[..3].copy_from_slice(&[-0.5, 0.1, 0.9]);
    }
    states
}

#[test]
fn row_jacobians_match_finite_differences() {
    let scene = common::scene();
    let graph = KeyframeGraph::linear(&["sensed", "a", "b"]).unwrap();
    let human = &scene.subject.model;
    let mask = UnknownMask {
        human: (0..3)
            .map(|_| {
                (0..human.nq())
                    .map(|j| human.joints[j].limits.range() > 0.0)
                    .collect()
            })
            .collect(),
        robot: vec![false, false, true],
        objects: vec![vec![false, false], vec![true, true], vec![true, true]],
        objects_selected: vec![vec![false, false]; 3],
    };
    let problem = Problem::new(scene.clone(), graph, every_kind(&scene), &mask);
    let states = random_states(&scene);
    let (worst, r, c) = worst_difference(&problem, &states);
    let block_of = |r: usize| problem.block_first_row.iter().rposition(|&f| f <= r).unwrap();
    assert!(
        worst < 1e-6,
        "row {r} ({}) column {:?}: analytic and finite-difference Jacobians differ by {worst:e}",
        problem.blocks[block_of(r)].name,
        problem.layout.columns[c],
    );
}

/// The largest difference between the analytic Jacobian at `states` and central finite differences
/// (step 1e-6 through the manifold update), with its row and column.
fn worst_difference(problem: &Problem, states: &[KeyframeState]) -> (f64, usize, usize) {
    let scene = &problem.world;
    let mut kin = KinematicsCache::new(scene, 3);
    let mut ws = problem.workspace();
    let mut values = problem.row_values();
    let mut jac = problem.jacobian();
    kin.update(scene, states).unwrap();
    problem.evaluate(&kin, states, &mut values, Some(&mut jac), &mut ws);
    let n = problem.layout.n();
    let (m, step) = (problem.n_rows(), 1e-6);
    let mut worst = (0.0f64, 0usize, 0usize);
    for c in 0..n {
        let mut y = [vec![0.0; m], vec![0.0; m]];
        for (side, sign) in [(0, 1.0), (1, -1.0)] {
            let mut s = states.to_vec();
            let mut dx = vec![0.0; n];
            dx[c] = sign * step;
            apply_step(&mut s, &problem.layout, &dx);
            kin.update(scene, &s).unwrap();
            let mut v = problem.row_values();
            problem.evaluate(&kin, &s, &mut v, None, &mut ws);
            y[side] = v.y;
        }
        for (r, (yp, ym)) in y[0].iter().zip(&y[1]).enumerate() {
            let fd = (yp - ym) / (2.0 * step);
            let analytic = jac
                .row_cols(r)
                .iter()
                .position(|&cc| cc == c)
                .map_or(0.0, |i| jac.row_vals(r)[i]);
            let err = (fd - analytic).abs();
            if err > worst.0 {
                worst = (err, r, c);
            }
        }
    }
    worst
}
