//! The adapter's goal logic with the simulated robot: one execution per goal, preemption before
//! start, rejections with reasons, already-satisfied goals, invalid goals ignored, the e-stop.

mod common;

use assist_model::Pose;
use assist_msgs::robot_mode;
use assist_robot::PlannerData;
use assist_wire::same_target;
use common::{fixture, pose};
use nalgebra::{Rotation3, Translation3};

#[test]
fn a_goal_is_executed_once_and_reaches_its_target() {
    let mut f = fixture();
    let target = pose(-0.25, 0.05, 30.0);
    f.goals(7, &target, true);
    f.run(20.0, Some((7, target)));
    let s = f.adapter.status();
    assert_eq!(
        (s.completed, s.rejected, s.queued, s.mode),
        (1, 0, 0, robot_mode::IDLE),
        "{:?}",
        f.log
    );
    let at = f.glass_pose().expect("the glass moved");
    assert!((at.translation.vector - target.translation.vector).norm() < 0.005);
    // The glass is symmetric about its axis (adapter.toml): only its tilt counts.
    let planner = f.adapter.planner();
    assert!(planner.angle_error(&planner.shapes[f.glass], &at, &target) < 2f64.to_radians());
    assert!(s.plan_ms_max > 0.0);
}

#[test]
fn a_newer_goal_preempts_a_queued_one_and_invalid_goals_are_ignored() {
    let mut f = fixture();
    f.goals(1, &pose(-0.3, 0.0, 0.0), false);
    assert_eq!(
        f.adapter.status().queued,
        0,
        "a goal not marked valid is not queued"
    );
    f.goals(1, &pose(-0.3, 0.0, 0.0), true);
    let second = pose(-0.25, 0.05, 0.0);
    f.goals(2, &second, true);
    let s = f.adapter.status();
    assert_eq!((s.queued, s.preempted), (1, 1));
    f.run(20.0, Some((2, second)));
    let s = f.adapter.status();
    assert_eq!(s.completed, 1);
    assert!((f.glass_pose().unwrap().translation.vector - second.translation.vector).norm() < 0.005);
}

#[test]
fn bad_goals_are_rejected_once_with_a_reason_and_satisfied_goals_not_moved() {
    let mut f = fixture();
    f.goals(3, &pose(0.9, 0.0, 0.0), true);
    f.run(0.1, Some((3, pose(0.9, 0.0, 0.0))));
    let s = f.adapter.status();
    assert_eq!((s.rejected, s.completed), (1, 0));
    assert!(
        f.adapter.last_error.contains("off the table"),
        "{}",
        f.adapter.last_error
    );
    // The rejected target is listed (for the solver to look elsewhere), for every heading (the
    // glass is symmetric), and, re-sent, was not planned again; neither is the same place turned
    // by 90°; another place is planned (and rejected) too.
    let listed = f.adapter.rejected_targets();
    assert_eq!(listed.len(), 1);
    assert_eq!((listed[0].0, listed[0].2), (3, true));
    assert!(same_target(&listed[0].1, &pose(0.9, 0.0, 0.0), false));
    f.goals(3, &pose(0.9, 0.0, 90.0), true);
    f.run(0.1, None);
    assert_eq!(f.adapter.status().rejected, 1);
    f.goals(3, &pose(0.95, 0.0, 0.0), true);
    f.run(0.1, None);
    assert_eq!(f.adapter.status().rejected, 2);
    assert_eq!(f.adapter.rejected_targets().len(), 2);
    // A goal at the glass's current pose.
    let here = Pose::from_parts(Translation3::new(-0.20, 0.22, 0.0), Rotation3::identity());
    f.goals(4, &here, true);
    f.run(0.1, None);
    let s = f.adapter.status();
    assert_eq!((s.satisfied, s.completed, s.rejected), (1, 0, 2));
    assert!(f.glass_pose().is_none(), "the robot did not touch the glass");
}

/// The e-stop mid-motion: the arm stops at once, the goal is aborted for good (a motion stopped
/// before its end is never resumed or repeated; after the release only a new goal moves the arm).
#[test]
fn the_estop_halts_at_once_and_only_a_new_goal_moves_after_the_release() {
    let mut f = fixture();
    let target = pose(-0.25, 0.05, 0.0);
    f.goals(5, &target, true);
    f.run(1.0, Some((5, target)));
    assert_eq!(f.adapter.status().mode, robot_mode::EXECUTING);
    let mut log = Vec::new();
    f.adapter.halt(&mut log);
    let frozen = f.adapter.driver_positions().to_vec();
    f.run(2.0, Some((5, target)));
    let s = f.adapter.status();
    assert_eq!((s.mode, s.aborted, s.completed), (robot_mode::HALTED, 1, 0));
    assert_eq!(
        f.adapter.driver_positions(),
        &frozen[..],
        "no motion while halted"
    );
    assert!(f.adapter.executed().contains(&5), "the aborted goal is done with");
    f.adapter.release(&mut log);
    f.run(3.0, Some((5, target)));
    assert_eq!(
        f.adapter.driver_positions(),
        &frozen[..],
        "the aborted goal moved again after the release: {:?}",
        f.log
    );
    f.run(25.0, Some((6, target)));
    let s = f.adapter.status();
    assert_eq!(
        (s.mode, s.completed, s.aborted),
        (robot_mode::IDLE, 1, 1),
        "{:?}",
        f.log
    );
    assert!((f.glass_pose().unwrap().translation.vector - target.translation.vector).norm() < 0.005);
}

/// Plans handed out as jobs (the daemon's planner thread): an outcome that comes back after the
/// e-stop starts nothing and the goal is planned again after the release; one that comes back
/// after a newer goal for the object is dropped for it; the goal being planned, re-sent unchanged,
/// is neither queued again nor executed twice.
#[test]
fn a_plan_under_way_counts_only_for_the_world_it_was_made_for() {
    let mut f = fixture();
    let planner = f.adapter.planner().clone();
    let mut ws = PlannerData::new(&planner);
    let target = pose(-0.25, 0.05, 0.0);
    f.goals(5, &target, true);
    // The person sensed at 0 s: fresh for the 0.2 s deadline throughout.
    f.sense();
    let (_, job) = f.adapter.step_deferred(0.01);
    let job = job.expect("a job for goal 5");
    assert_eq!(job.goal_id, 5);
    assert_eq!(f.adapter.status().mode, robot_mode::PLANNING);
    assert!(f.adapter.step_deferred(0.02).1.is_none(), "one plan at a time");
    // Re-sent while planned: not queued again.
    f.goals(5, &target, true);
    assert_eq!(f.adapter.status().queued, 0);
    // The e-stop while the plan is under way: the outcome that comes back while halted, or after
    // the release once the goal is planned again, starts nothing.
    let mut log = Vec::new();
    f.adapter.halt(&mut log);
    let before_estop = job.plan(&planner, &mut ws);
    let ev = f.adapter.on_planned(before_estop.clone(), 0.03);
    assert!(
        ev.started.is_none(),
        "a plan that came back after the e-stop started: {:?}",
        ev.log
    );
    assert_eq!(f.adapter.status().mode, robot_mode::HALTED);
    assert!(f.adapter.step_deferred(0.04).1.is_none(), "no plan while halted");
    f.adapter.release(&mut log);
    let (_, job) = f.adapter.step_deferred(0.05);
    let job = job.expect("goal 5 planned again after the release");
    assert_eq!(job.goal_id, 5);
    let ev = f.adapter.on_planned(before_estop, 0.05);
    assert!(
        ev.started.is_none(),
        "the plan made before the e-stop started: {:?}",
        ev.log
    );
    // A newer goal for the glass comes while goal 5 is planned: goal 5's plan is dropped.
    let second = pose(-0.3, 0.1, 0.0);
    f.goals(6, &second, true);
    let ev = f.adapter.on_planned(job.plan(&planner, &mut ws), 0.06);
    assert!(ev.started.is_none(), "{:?}", ev.log);
    assert_eq!(f.adapter.status().preempted, 1);
    let (_, job) = f.adapter.step_deferred(0.07);
    let job = job.expect("a job for goal 6");
    assert_eq!(job.goal_id, 6);
    let ev = f.adapter.on_planned(job.plan(&planner, &mut ws), 0.08);
    assert!(ev.started.is_some(), "{:?} {}", ev.log, f.adapter.last_error);
    f.now_s = 0.08;
    f.run(25.0, Some((6, second)));
    let s = f.adapter.status();
    assert_eq!((s.completed, s.mode), (1, robot_mode::IDLE), "{:?}", f.log);
    assert!((f.glass_pose().unwrap().translation.vector - second.translation.vector).norm() < 0.005);
    // An outcome nobody waits for any more changes nothing.
    let stale = job.plan(&planner, &mut ws);
    assert!(f.adapter.on_planned(stale, f.now_s).started.is_none());
    assert_eq!(f.adapter.status().completed, 1);
}
