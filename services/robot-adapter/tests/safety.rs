//! The adapter next to a person: no motion while the person is unknown, the watchdog (a stale
//! posture, a late control cycle), separation monitoring (slower near the person, held still and
//! then aborted when they step into the arm, resumed when they step back), and exactly-once
//! motions across a restart (the journal).

mod common;

use assist_model::Pose;
use assist_msgs::robot_mode;
use assist_robot::driver::SimDriver;
use common::{fixture, pose, Fixture};
use robot_adapter::adapter::Adapter;
use robot_adapter::journal::Journal;

/// The person's posture with the pelvis moved to `(x, y)` of the table frame (same height and
/// heading as the standing person).
fn person_at(f: &Fixture, x: f64, y: f64) -> Vec<f64> {
    let mut base = f.world.t_table_pelvis;
    base.translation.x = x;
    base.translation.y = y;
    let q = f.world.placed_posture(&base, false).unwrap();
    q[..f.world.subject.model.nq()].to_vec()
}

/// Runs until the adapter executes a motion (at most 2 s); panics with the log otherwise.
fn until_executing(f: &mut Fixture, id: u64, target: &Pose) {
    for _ in 0..200 {
        f.run(0.01, Some((id, *target)));
        if f.adapter.status().mode == robot_mode::EXECUTING {
            return;
        }
    }
    panic!("goal {id} never started: {} {:?}", f.adapter.last_error, f.log);
}

#[test]
fn no_motion_starts_while_the_person_is_unknown() {
    let mut f = fixture();
    let sensed = f.posture.take();
    let target = pose(-0.25, 0.05, 0.0);
    f.goals(5, &target, true);
    f.run(0.5, Some((5, target)));
    let s = f.adapter.status_at(f.now_s);
    assert_eq!((s.mode, s.queued, s.person_unknown), (robot_mode::IDLE, 1, 1));
    assert!(
        f.adapter.last_error.contains("no posture"),
        "{}",
        f.adapter.last_error
    );
    // Sensed 0.3 s ago (the deadline is 0.2 s): stale, so still no motion.
    let q = sensed.clone().unwrap();
    f.adapter.on_posture(&q, f.now_s - 0.3);
    f.run(0.2, Some((5, target)));
    assert_eq!(f.adapter.status().mode, robot_mode::IDLE);
    assert!(
        f.adapter.last_error.contains("ms old"),
        "{}",
        f.adapter.last_error
    );
    // Sensed again at every step: the motion starts.
    f.posture = sensed;
    until_executing(&mut f, 5, &target);
    assert_eq!(f.adapter.status_at(f.now_s).person_unknown, 0);
}

#[test]
fn a_stale_posture_or_a_late_control_cycle_aborts_the_motion() {
    let mut f = fixture();
    let target = pose(-0.25, 0.05, 0.0);
    f.goals(5, &target, true);
    until_executing(&mut f, 5, &target);
    // The skeleton stream stops: aborted once the posture is older than the deadline.
    let sensed = f.posture.take();
    f.run(0.3, Some((5, target)));
    let s = f.adapter.status();
    assert_eq!(
        (s.mode, s.aborted, s.watchdog_trips),
        (robot_mode::IDLE, 1, 1),
        "{:?}",
        f.log
    );
    assert!(
        f.adapter.last_error.contains("watchdog"),
        "{}",
        f.adapter.last_error
    );
    let stopped = f.adapter.driver_positions().to_vec();
    f.posture = sensed;
    f.run(1.0, Some((5, target)));
    assert_eq!(
        f.adapter.driver_positions(),
        &stopped[..],
        "an aborted goal moved again"
    );
    // A new goal starts; then one control cycle comes 0.5 s late: aborted before the arm moves on.
    f.goals(6, &target, true);
    until_executing(&mut f, 6, &target);
    f.now_s += 0.5;
    f.sense();
    let before = f.adapter.driver_positions().to_vec();
    let ev = f.adapter.step(f.now_s);
    let s = f.adapter.status();
    assert_eq!(
        (s.mode, s.aborted, s.watchdog_trips),
        (robot_mode::IDLE, 2, 2),
        "{:?}",
        ev.log
    );
    assert!(
        ev.log.iter().any(|l| l.contains("control cycle came 5")),
        "{:?}",
        ev.log
    );
    assert_eq!(
        f.adapter.driver_positions(),
        &before[..],
        "the arm moved on after a late cycle"
    );
}

#[test]
fn the_arm_slows_near_the_person_holds_still_when_they_step_in_and_resumes() {
    let mut f = fixture();
    let target = pose(-0.25, 0.05, 0.0);
    f.goals(5, &target, true);
    until_executing(&mut f, 5, &target);
    let mut slowest: f64 = 1.0;
    for _ in 0..100 {
        f.run(0.01, None);
        slowest = slowest.min(f.adapter.status().speed_scale);
    }
    let s = f.adapter.status();
    println!(
        "separation min {:.3} m, slowest scale {slowest:.2}, arm at full scale {:.2} m/s",
        s.separation_min_m, s.arm_full_speed_mps
    );
    // The measured speed stays within the bound the configuration assumes before measuring.
    let bound = f.adapter.planner().config.separation.robot_speed_mps;
    assert!(
        s.arm_full_speed_mps > 0.0 && s.arm_full_speed_mps <= bound,
        "{s:?}"
    );
    assert!(s.separation_min_m > 0.0 && s.separation_min_m < 0.5, "{s:?}");
    assert!(
        slowest < 1.0,
        "never slowed within {:.3} m of the person",
        s.separation_min_m
    );
    // The person steps where the glass is pushed: the arm holds still.
    let standing = f.posture.replace(person_at(&f, -0.22, 0.12));
    f.run(0.05, None);
    let held = f.adapter.driver_positions().to_vec();
    f.run(1.0, None);
    let s = f.adapter.status();
    assert_eq!(
        (s.mode, s.speed_scale, s.separation_stops),
        (robot_mode::EXECUTING, 0.0, 1),
        "{s:?}"
    );
    assert!(s.separation_m <= 0.05, "{s:?}");
    assert_eq!(
        f.adapter.driver_positions(),
        &held[..],
        "moved while the person was in the way"
    );
    // They step back: the motion resumes and completes.
    f.posture = standing.clone();
    f.run(20.0, None);
    let s = f.adapter.status();
    assert_eq!(
        (s.mode, s.completed, s.aborted),
        (robot_mode::IDLE, 1, 0),
        "{:?}",
        f.log
    );
    // Again, and they stay in the way: aborted after 5 s held still.
    f.goals(6, &pose(-0.30, 0.15, 0.0), true);
    until_executing(&mut f, 6, &pose(-0.30, 0.15, 0.0));
    f.posture = Some(person_at(&f, -0.25, 0.1));
    f.run(6.0, None);
    let s = f.adapter.status();
    assert_eq!((s.mode, s.aborted), (robot_mode::IDLE, 1), "{:?}", f.log);
    assert!(
        f.adapter.last_error.contains("separation: held still"),
        "{}",
        f.adapter.last_error
    );
}

#[test]
fn a_motion_interrupted_by_a_restart_is_aborted_and_never_run_again() {
    let dir = std::env::temp_dir().join(format!("assist-safety-journal-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let path = dir.join("robot.journal");
    let mut f = fixture();
    let mut log = Vec::new();
    f.adapter.use_journal(Journal::open(&path).unwrap(), &mut log);
    let target = pose(-0.25, 0.05, 0.0);
    f.goals(5, &target, true);
    until_executing(&mut f, 5, &target);
    f.run(1.0, Some((5, target)));
    // kill -9: the adapter is gone without a word; a new one starts from the journal.
    let text = std::fs::read_to_string(&path).unwrap();
    assert!(
        text.starts_with("start 5 glass "),
        "the start is on disk before the motion: {text}"
    );
    let mut g = fixture();
    g.adapter = Adapter::new(
        f.adapter.planner().clone(),
        SimDriver::new(f.adapter.planner().robot.clone(), f.adapter.names().len()),
        f.adapter.names().to_vec(),
        f.world.subject.model.clone(),
    );
    let opened = Journal::open(&path).unwrap();
    assert_eq!(opened.interrupted.len(), 1);
    g.adapter.use_journal(opened, &mut log);
    assert_eq!(g.adapter.status().aborted, 1);
    assert!(g.adapter.executed().contains(&5));
    g.run(2.0, Some((5, target)));
    assert_eq!(g.adapter.status().mode, robot_mode::IDLE, "goal 5 ran again");
    // A new goal for the glass waits until the glass is seen again.
    g.goals(6, &target, true);
    g.run(0.5, Some((6, target)));
    assert!(
        g.adapter.last_error.contains("waiting for a pose of glass"),
        "{}",
        g.adapter.last_error
    );
    let here = g.world.object_poses()[g.glass];
    g.adapter.observe_object(g.glass, &here);
    until_executing(&mut g, 6, &target);
    g.run(20.0, Some((6, target)));
    assert_eq!(g.adapter.status().completed, 1, "{:?}", g.log);
    let text = std::fs::read_to_string(&path).unwrap();
    assert!(
        text.contains("end 5 aborted the adapter stopped mid-motion"),
        "{text}"
    );
    assert!(text.contains("end 6 completed"), "{text}");
    std::fs::remove_dir_all(&dir).unwrap();
}
