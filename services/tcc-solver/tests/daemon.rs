//! The solver daemon as a separate process (issue 5 item 5): inputs published from the test, goals
//! received, bad input counted, clean shutdown, no shared memory left behind. Runs in its own
//! iceoryx2 domain (unique prefix and root), so it collides with nothing.

use std::path::PathBuf;
use std::process::Command;
use std::time::{Duration, Instant};

use assist_ipc::{query_status, Domain, Ipc, TopicPublisher, TopicSubscriber, PREFIX_ENV, ROOT_ENV};
use assist_msgs::services::{self, daemons};
use assist_msgs::{Header, HumanPosture, InterventionGoals, ObjectPoses, Payload, RobotState};
use assist_scenario::Scenario;
use assist_test_support::{object_poses_msg, posture_msg, terminate, Guarded, TestDomain};
use iceoryx2::prelude::Node;

#[test]
fn the_daemon_turns_inputs_into_goals_and_shuts_down_cleanly() {
    let repo = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..");
    let calibration = repo.join("calibration");
    // Removes the domain's shared memory when dropped, also when an assertion fails.
    let dom = TestDomain::new("solver");
    let (prefix, root_s) = (dom.prefix.clone(), dom.root_str());
    let scn = Scenario::load(calibration.join("scenarios/linear_pour.toml"), &calibration).unwrap();
    let sensed = scn.sensed_state(&scn.world.t_table_pelvis).unwrap();

    let mut daemon = Guarded(
        Command::new(env!("CARGO_BIN_EXE_tcc-solver"))
            .arg("--calibration")
            .arg(&calibration)
            .args(["run", "--scenario", "linear_pour", "--max-input-age-s", "1.0"])
            .env(PREFIX_ENV, &prefix)
            .env(ROOT_ENV, &root_s)
            .spawn()
            .expect("start tcc-solver run"),
    );
    {
        let domain = Domain::new(&prefix, Some(&root_s)).unwrap();
        let node = domain.node("daemon-test").unwrap();
        let objects = TopicPublisher::<ObjectPoses>::new(&node, services::OBJECT_POSES).unwrap();
        let human = TopicPublisher::<HumanPosture>::new(&node, services::HUMAN_POSTURE).unwrap();
        let goals = TopicSubscriber::<InterventionGoals>::new(&node, services::INTERVENTION_GOALS).unwrap();
        a_valid_goal_on_the_table(&scn, &sensed.human_q, &objects, &human, &goals);
        a_still_scene_keeps_the_goals_fresh(&scn, &objects, &goals);

        // Silence: after the allowed input age the status is degraded and no goal is valid.
        // Kept: the test lets the inputs age past 1 s; time passing raises no event to wait on.
        std::thread::sleep(Duration::from_millis(1300));
        let stale = query_status(&node, daemons::TCC_SOLVER, Duration::from_secs(2))
            .unwrap()
            .expect("the daemon answers its status");
        assert_eq!(stale.degraded, 1, "stale inputs do not mark the status degraded");
        assert_eq!(stale.goals_valid, 0);
        assert!(
            stale.n_goals > 0 && stale.goals[0].valid == 0,
            "a goal stays valid on stale inputs"
        );
        garbage_is_counted(&node, &scn, &sensed.human_q, &objects, &human, stale.errors);
    }

    // SIGTERM: the daemon leaves its loop and exits 0.
    let exit = terminate(&mut daemon.0, Duration::from_secs(10));
    assert!(exit.success(), "the daemon exited with {exit}");

    // Nothing left but iceoryx2's per-prefix management file (the domain removes that on drop).
    let stale = dom.leftovers();
    assert!(stale.is_empty(), "shared memory left behind: {stale:?}");
}

/// Publishes the scenario's objects and the posture `human_q` (rad, the subject's model order) at
/// ~20 Hz until a valid goal arrives on `goals` (at most 30 s): the glass, before the pour, to a
/// place on the table top, lowering c2.
fn a_valid_goal_on_the_table(
    scn: &Scenario,
    human_q: &[f64],
    objects: &TopicPublisher<ObjectPoses>,
    human: &TopicPublisher<HumanPosture>,
    goals: &TopicSubscriber<InterventionGoals>,
) {
    // Inputs at ~20 Hz until a valid goal arrives (at most 30 s).
    let start = Instant::now();
    let mut valid = None;
    while valid.is_none() && start.elapsed() < Duration::from_secs(30) {
        let s = objects.next_seq();
        objects.send(&object_poses_msg(&scn.world, s, None)).unwrap();
        let s = human.next_seq();
        human.send(&posture_msg(human_q, s)).unwrap();
        goals
            .drain(|g| {
                if g.count > 0 && g.goals[0].valid == 1 {
                    valid = Some(*g);
                }
            })
            .unwrap();
        // Kept: the test is the sensors, sending at 20 Hz (a goal wakes nobody here).
        std::thread::sleep(Duration::from_millis(50));
    }
    let g = valid.expect("no valid intervention goal within 30 s");
    let goal = g.goals[0];
    eprintln!(
        "goal {}: {} to ({:.3}, {:.3}, {:.3}) before {}, expected gain {:.3}, after {:.1} s",
        goal.id,
        goal.object.as_str().unwrap(),
        goal.target.position_m[0],
        goal.target.position_m[1],
        goal.target.position_m[2],
        goal.before_keyframe.as_str().unwrap(),
        goal.expected_gain,
        start.elapsed().as_secs_f64()
    );
    assert_eq!(goal.object.as_str(), Some("glass"));
    assert_eq!(goal.before_keyframe.as_str(), Some("pour"));
    let t = scn.world.table;
    let [x, y, z] = goal.target.position_m;
    assert!(
        x.abs() <= t.half_x_m && y.abs() <= t.half_y_m,
        "target ({x}, {y}) is off the table"
    );
    assert!(z.abs() < 2e-3, "target height {z} is not on the table top");
    assert!(
        goal.expected_gain > 0.0,
        "the intervention does not lower c2: gain {}",
        goal.expected_gain
    );
}

/// Once the solve has gone quiet (no goal for 150 ms), the same object poses measured again with a
/// newer stamp (a still scene) are published at once: a goal carrying that stamp arrives while
/// the posture sent before is still fresh, so it is valid. Were the unchanged poses no occasion to
/// publish, only the posture's silence (1 s) would publish again, and then nothing is valid.
fn a_still_scene_keeps_the_goals_fresh(
    scn: &Scenario,
    objects: &TopicPublisher<ObjectPoses>,
    goals: &TopicSubscriber<InterventionGoals>,
) {
    let quiet = Instant::now();
    while goals.wait_drain(Duration::from_millis(150), |_| {}).unwrap() > 0 {
        assert!(
            quiet.elapsed() < Duration::from_secs(5),
            "the solve never goes quiet"
        );
    }
    let still = object_poses_msg(&scn.world, objects.next_seq(), None);
    objects.send(&still).unwrap();
    let mut confirmed = None;
    let start = Instant::now();
    while confirmed.is_none() && start.elapsed() < Duration::from_millis(800) {
        goals
            .wait_drain(Duration::from_millis(100), |g| {
                if g.inputs.objects_stamp_ns == still.header.stamp_ns {
                    confirmed = Some(*g);
                }
            })
            .unwrap();
    }
    let g = confirmed.expect("the still scene's newer stamp was not published");
    assert_eq!(
        g.goals[0].valid, 1,
        "the goals confirmed by a still scene are not valid"
    );
}

/// A NaN object pose, a posture (`human_q`, rad) of a wrong schema version and a bad RobotState
/// are each counted (the errors up by one from `errors_before`), and the daemon keeps serving.
fn garbage_is_counted(
    node: &Node<Ipc>,
    scn: &Scenario,
    human_q: &[f64],
    objects: &TopicPublisher<ObjectPoses>,
    human: &TopicPublisher<HumanPosture>,
    errors_before: u64,
) {
    // Garbage is counted and the daemon keeps serving.
    let mut bad = object_poses_msg(&scn.world, objects.next_seq(), None);
    bad.objects[0].pose.position_m[0] = f64::NAN;
    objects.send(&bad).unwrap();
    let mut wrong = posture_msg(human_q, human.next_seq());
    wrong.header.schema_version = 99;
    human.send(&wrong).unwrap();
    let robot = TopicPublisher::<RobotState>::new(node, services::ROBOT_STATE).unwrap();
    let mut garbage = RobotState::zeroed();
    garbage.header = Header::new(1, assist_ipc::now_ns());
    garbage.n_rejected_goals = 1000;
    robot.send(&garbage).unwrap();
    // Kept: the garbage has no acknowledgement: the test gives the daemon 200 ms to count it.
    std::thread::sleep(Duration::from_millis(200));
    let status = query_status(node, daemons::TCC_SOLVER, Duration::from_secs(2))
        .unwrap()
        .expect("the daemon answers its status");
    assert!(status.iterations > 0);
    assert_eq!(
        status.errors,
        errors_before + 1,
        "the bad RobotState was not counted"
    );
    assert_eq!(status.inputs[0].rejected, 1, "the NaN pose was not counted");
    assert_eq!(
        status.inputs[1].rejected, 1,
        "the wrong schema version was not counted"
    );
    assert!(status.inputs[0].received > 0 && status.inputs[1].received > 0);
    eprintln!(
        "status: {} iterations, p50 {:.2} ms, p99 {:.2} ms, last error: {}",
        status.iterations,
        status.iteration_ms_p50,
        status.iteration_ms_p99,
        assist_msgs::text_of(&status.last_error)
    );
}
