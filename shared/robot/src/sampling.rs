//! Random goals inside an arm's workspace on the table, for tests and benchmarks.

use assist_model::Pose;
use nalgebra::{Rotation3, Translation3, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::arm::Arm;
use crate::plan::Planner;

/// Horizontal distance from an arm's shoulder within which a table point counts as in its
/// workspace, m (the iiwa folds too far below 0.40 m for a side grasp at table height, and 0.80 m
/// leaves room for the approach pitch).
pub const WORKSPACE_M: (f64, f64) = (0.40, 0.80);
/// Distance a sampled pose keeps from every other object's centre, m.
pub const OBJECT_CLEARANCE_M: f64 = 0.15;

/// A sampled goal: where the object stands, where it must go, and the arm whose workspace holds both.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SampledGoal {
    /// Current pose of the object.
    pub current: Pose,
    /// Target pose.
    pub target: Pose,
    /// The arm whose workspace holds both.
    pub arm: Arm,
}

/// `n` goals for `object` among `others` (the other objects' poses), alternating arms; every fifth
/// is a short move without turning (4–15 cm, a push), the rest are free moves with any heading.
pub fn sample_goals(
    planner: &Planner,
    object: usize,
    others: &[Pose],
    n: usize,
    seed: u64,
) -> Vec<SampledGoal> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let r = planner.shapes[object].radius_m;
    let (hx, hy) = (
        planner.table.half_x_m - r - planner.config.table_edge_margin_m,
        planner.table.half_y_m - r - planner.config.table_edge_margin_m,
    );
    let inside = |p: &Pose, arm: Arm| {
        let v = p.translation.vector;
        let s = planner.shoulder(arm);
        v.x.abs() <= hx
            && v.y.abs() <= hy
            && others
                .iter()
                .all(|o| (v - o.translation.vector).xy().norm() > OBJECT_CLEARANCE_M)
            && (WORKSPACE_M.0..=WORKSPACE_M.1).contains(&(v.x - s.x).hypot(v.y - s.y))
    };
    let draw = |rng: &mut ChaCha8Rng, arm: Arm| loop {
        let p = Pose::from_parts(
            Translation3::new(rng.random_range(-hx..hx), rng.random_range(-hy..hy), 0.0),
            Rotation3::from_axis_angle(&Vector3::z_axis(), rng.random_range(-3.1..3.1)),
        );
        if inside(&p, arm) {
            return p;
        }
    };
    (0..n)
        .map(|i| {
            let arm = if i % 2 == 0 { Arm::Right } else { Arm::Left };
            let current = draw(&mut rng, arm);
            let target = if i % 5 == 0 {
                loop {
                    let d: f64 = rng.random_range(0.04..0.15);
                    let a: f64 = rng.random_range(-3.1..3.1);
                    let mut t = current;
                    t.translation.vector += Vector3::new(d * a.cos(), d * a.sin(), 0.0);
                    if inside(&t, arm) {
                        break t;
                    }
                }
            } else {
                draw(&mut rng, arm)
            };
            SampledGoal { current, target, arm }
        })
        .collect()
}
