//! IK of the 7-DoF arms: poses reached by random configurations within the limits are found again
//! from the working posture turned toward the target, within tolerance and limits.

mod common;

use assist_model::{forward_kinematics_with_base, frame_placement, Data};
use assist_robot::ik::{solve_ik, IkData, IkOptions};
use assist_robot::{Arm, Planner};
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

/// The planner's IK precheck rests on two facts of the arm's geometry, checked here over random
/// configurations across the full joint ranges: joint 6's origin (the wrist centre) is
/// `WRIST_TO_TCP_M` behind the TCP along its approach axis, and it never gets farther from joint
/// 2's origin (the shoulder, fixed in the table frame) than `Planner::wrist_reach_m`; the bound is
/// tight (an outstretched arm comes within 1 mm of it).
#[test]
fn the_wrist_centre_stays_within_its_reach_of_the_shoulder() {
    let (_, planner, _) = common::linear_pour();
    let robot = &planner.robot;
    let mut data = Data::new(&robot.model);
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    for arm in Arm::BOTH {
        let a = robot.arm(arm);
        let reach = planner.wrist_reach_m(arm);
        assert!(
            (reach - 0.82).abs() < 1e-9,
            "{} arm: wrist reach {reach} m",
            arm.name()
        );
        let mut farthest = 0.0f64;
        for i in 0..2000 {
            let mut q = robot.home_q.clone();
            for (k, &j) in a.joints.iter().enumerate() {
                q[j] = rng.random_range(a.limits.lower[k]..a.limits.upper[k]);
            }
            if i == 0 {
                // Outstretched: every joint at 0 but joint 1.
                for &j in &a.joints[1..] {
                    q[j] = 0.0;
                }
            }
            forward_kinematics_with_base(&robot.model, &mut data, &robot.t_table_robot, &q).unwrap();
            let tcp = frame_placement(&robot.model, &data, a.tcp);
            let wrist = data.t_world_joint[a.joints[5]].translation.vector;
            let shoulder = data.t_world_joint[a.joints[1]].translation.vector;
            let from_tcp = Planner::wrist_centre(&tcp).coords;
            assert!(
                (from_tcp - wrist).norm() < 1e-9,
                "{} arm: wrist centre from the TCP {from_tcp:?}, joint 6 at {wrist:?}",
                arm.name()
            );
            assert!(
                (shoulder - planner.shoulder(arm).coords).norm() < 1e-9,
                "the shoulder moved"
            );
            let d = (wrist - shoulder).norm();
            assert!(
                d <= reach + 1e-9,
                "{} arm: wrist {d} m from the shoulder, reach {reach} m",
                arm.name()
            );
            farthest = farthest.max(d);
        }
        assert!(
            farthest > reach - 1e-3,
            "{} arm: farthest wrist {farthest} m",
            arm.name()
        );
    }
}
