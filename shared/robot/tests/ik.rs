//! IK of the 7-DoF arms: poses reached by random configurations within the limits are found again
//! from the working posture turned toward the target, within tolerance and limits.

mod common;

use assist_model::{forward_kinematics_with_base, frame_placement, Data};
use assist_robot::ik::{solve_ik, IkData, IkOptions};
use assist_robot::Arm;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

#[test]
fn random_reachable_poses_are_solved_within_limits() {
    let (_, planner, _) = common::linear_pour();
    let robot = &planner.robot;
    let mut ws = IkData::new(robot);
    let mut data = Data::new(&robot.model);
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let opts = IkOptions::default();
    let n = 200;
    let mut solved = 0;
    let mut iterations = Vec::new();
    for i in 0..n {
        let arm = if i % 2 == 0 { Arm::Left } else { Arm::Right };
        let a = robot.arm(arm);
        let mut q = robot.home_q.clone();
        for (k, &j) in a.joints.iter().enumerate() {
            // Within 80 % of each range, so that the target is not at a limit.
            let (lo, hi) = (a.limits.lower[k] * 0.8, a.limits.upper[k] * 0.8);
            q[j] = rng.random_range(lo..hi);
        }
        forward_kinematics_with_base(&robot.model, &mut data, &robot.t_table_robot, &q).unwrap();
        let target = frame_placement(&robot.model, &data, a.tcp);
        let base = frame_placement(&robot.model, &data, a.base);
        let toward = base.inverse() * nalgebra::Point3::from(target.translation.vector);
        let posture = robot.work_posture;
        let mut seed = robot.home_q.clone();
        for (k, &j) in a.joints.iter().enumerate() {
            seed[j] = posture[k];
        }
        seed[a.joints[0]] = toward.y.atan2(toward.x);
        let r = solve_ik(robot, arm, &mut ws, &target, &posture, &opts, &mut seed);
        for (k, &j) in a.joints.iter().enumerate() {
            assert!(seed[j] >= a.limits.lower[k] - 1e-12 && seed[j] <= a.limits.upper[k] + 1e-12);
        }
        if r.converged {
            solved += 1;
            iterations.push(r.iterations);
            assert!(r.position_error_m <= opts.tolerance_m && r.angle_error_rad <= opts.tolerance_rad);
        }
    }
    iterations.sort_unstable();
    eprintln!(
        "IK: {solved}/{n} solved, median {} iterations, max {}",
        iterations[iterations.len() / 2],
        iterations.last().unwrap()
    );
    assert!(
        solved * 100 >= n * 90,
        "only {solved}/{n} random reachable poses solved"
    );
}
