//! The robot adapter as a separate process: goals published from the test are planned and
//! executed by the simulated robot (RobotCommand, RobotState, the moved glass on ObjectPoses); the
//! e-stop halts a motion for good and stays latched across a `kill -9` and restart until it is
//! released on purpose; malformed goals are counted; SIGTERM stops it cleanly and no shared memory
//! is left. Runs in its own iceoryx2 domain and state folder.

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use assist_ipc::{
    notify_event, now_ns, query_status, Domain, EstopLatch, Ipc, TopicPublisher, TopicSubscriber,
};
use assist_msgs::services::{self, daemons};
use assist_msgs::{
    motion, robot_mode, DaemonStatus, Header, HumanPosture, InterventionGoals, Name, ObjectPoses, Prediction,
    RobotCommand, RobotState,
};
use assist_test_support::{terminate, Guarded, TestDomain};
use assist_world::World;
use iceoryx2::prelude::Node;
use nalgebra::{Rotation3, Translation3, Vector3};

#[test]
fn the_adapter_executes_goals_latches_the_estop_and_stops_cleanly() {
    let calibration = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../calibration");
    let dom = TestDomain::new("robot");
    let (prefix, root_s) = (dom.prefix.clone(), dom.root_str());
    let world = World::load_named(&calibration, "linear_pour").unwrap();
    let journal = dom.root.join("robot.journal");
    let spawn = || spawn_adapter(&calibration, &journal, &dom);
    let mut daemon = spawn();
    let target = assist_model::Pose::from_parts(
        Translation3::new(-0.25, 0.05, 0.0),
        Rotation3::from_axis_angle(&Vector3::z_axis(), 0.4),
    );
    {
        let domain = Domain::new(&prefix, Some(&root_s)).unwrap();
        let node = domain.node("robot-test").unwrap();
        let topics = Topics::new(&node);
        let standing = world.placed_posture(&world.t_table_pelvis, false).unwrap();
        let person = Person {
            prediction: *assist_test_support::posture_prediction(
                &assist_test_support::linear_pour_keyframes(),
                &standing,
            ),
            q: standing[..world.subject.model.nq()].to_vec(),
        };
        wait_for_status(&node);

        // Goal 42 starts; the e-stop halts it for good, and the latch outlives a kill -9.
        send_until(&node, &topics, &person, (42, &target), |st| {
            st.robot.mode == robot_mode::EXECUTING
        });
        let moving = Instant::now();
        send_until(&node, &topics, &person, (42, &target), |_| {
            moving.elapsed() > Duration::from_secs(1)
        });
        estop_halts_the_motion(&node, &dom, &topics.states);
        daemon = restarted_halted(&node, daemon, &spawn);
        release(&node, &dom);
        let mut bad = assist_test_support::glass_goal_msg(1, &target, true, topics.goals_out.next_seq());
        bad.goals[0].object = Name::new("teapot");
        topics.goals_out.send(&bad).unwrap();
        // Goal 42 was aborted: re-sent, it stays so; goal 43 moves the glass.
        let st = send_until(&node, &topics, &person, (42, &target), |_| true);
        assert_eq!(st.robot.mode, robot_mode::IDLE);
        let Heard {
            command,
            state_seen,
            glass_seen,
        } = execute_until_completed(&node, &topics, &person, &target);
        let c = command.expect("a RobotCommand was published");
        assert_eq!((c.goal_id, c.object.as_str()), (43, Some("glass")));
        assert!(c.kind == motion::PICK_AND_PLACE || c.kind == motion::PUSH);
        assert!(c.n_points > 10 && c.contact_end_s > c.contact_start_s);
        let s = state_seen.expect("RobotState was published");
        assert_eq!(s.nq as usize, world.robot.nq());
        let g = glass_seen.expect("the moved glass was published on ObjectPoses");
        let d = Vector3::from(g.position_m) - target.translation.vector;
        assert!(d.norm() < 0.005, "glass {:.1} mm from the target", d.norm() * 1e3);
        not_executed_again(&node, &topics, &target);
        daemon = killed_mid_motion(&node, &topics, &person, daemon, &spawn);
    }
    let status = terminate(&mut daemon.0, Duration::from_secs(10));
    assert!(status.success(), "robot-adapter exited with {status}");
    let text = std::fs::read_to_string(&journal).unwrap();
    assert!(
        text.contains("end 42 aborted e-stop") && text.contains("end 43 completed"),
        "{text}"
    );
    assert!(
        text.contains("end 44 aborted the adapter stopped mid-motion"),
        "{text}"
    );
    dom.assert_no_leftovers();
}

/// The adapter in the test's domain and state folder, with the journal `journal`.
fn spawn_adapter(calibration: &Path, journal: &Path, dom: &TestDomain) -> Guarded {
    Guarded(
        dom.command(env!("CARGO_BIN_EXE_robot-adapter"))
            .arg("--calibration")
            .arg(calibration)
            .arg("run")
            .arg("--journal")
            .arg(journal)
            // The test's loop also queries the status (up to 200 ms); the watchdog's own deadline
            // is tested in tests/safety.rs.
            .args(["--deadline-ms", "500"])
            .spawn()
            .expect("start robot-adapter run"),
    )
}

/// The person as the test shows them to the adapter: a prediction and the sensed posture.
struct Person {
    prediction: Prediction,
    q: Vec<f64>,
}

/// Waits (at most 20 s) until the adapter answers its status.
fn wait_for_status(node: &Node<Ipc>) {
    let start = Instant::now();
    while query_status(node, daemons::ROBOT_ADAPTER, Duration::from_millis(200))
        .unwrap()
        .is_none()
    {
        assert!(
            start.elapsed() < Duration::from_secs(20),
            "the adapter never answered"
        );
    }
}

/// Sends the person and goal `id` (the glass to `target`) at 20 Hz, as the solver and the skeleton
/// adapter do, until the status satisfies `done` (at most 30 s); returns that status.
fn send_until(
    node: &Node<Ipc>,
    topics: &Topics,
    person: &Person,
    (id, target): (u64, &assist_model::Pose),
    mut done: impl FnMut(&DaemonStatus) -> bool,
) -> DaemonStatus {
    let start = Instant::now();
    loop {
        // Stamped now, as the solver stamps each prediction it publishes.
        let seq = topics.prediction_out.next_seq();
        topics
            .prediction_out
            .publish(|p| {
                *p = person.prediction;
                p.header = Header::new(seq, now_ns());
            })
            .unwrap();
        let seq = topics.posture_out.next_seq();
        topics
            .posture_out
            .send(&assist_test_support::posture_msg(&person.q, seq))
            .unwrap();
        let g = assist_test_support::glass_goal_msg(id, target, true, topics.goals_out.next_seq());
        topics.goals_out.send(&g).unwrap();
        let st = query_status(node, daemons::ROBOT_ADAPTER, Duration::from_millis(200))
            .unwrap()
            .expect("status");
        if done(&st) {
            return st;
        }
        assert!(
            start.elapsed() < Duration::from_secs(30),
            "goal {id}: {}",
            assist_msgs::text_of(&st.last_error)
        );
        // Kept: the test polls the adapter's status (a status raises no event).
        std::thread::sleep(Duration::from_millis(50));
    }
}

/// `kill -9` of the halted adapter and a new one started: it comes up halted (the latch), and a
/// release event alone does not release it.
fn restarted_halted(node: &Node<Ipc>, mut daemon: Guarded, spawn: &dyn Fn() -> Guarded) -> Guarded {
    daemon.0.kill().unwrap();
    daemon.0.wait().unwrap();
    let daemon = spawn();
    wait_for_status(node);
    notify_event(node, services::ESTOP, services::ESTOP_RELEASE).unwrap();
    // Kept: the release has no acknowledgement to wait for: the test gives the adapter 200 ms to (not) act on it.
    std::thread::sleep(Duration::from_millis(200));
    let st = query_status(node, daemons::ROBOT_ADAPTER, Duration::from_millis(500))
        .unwrap()
        .unwrap();
    assert_eq!(
        (st.robot.mode, st.robot.estop_latched),
        (robot_mode::HALTED, 1),
        "the restarted adapter forgot the e-stop, or took a release event without the latch released"
    );
    assert!(assist_msgs::text_of(&st.last_error).contains("release refused"));
    daemon
}

/// `assistctl` in the test's domain and state folder.
fn assistctl(dom: &TestDomain, args: &[&str]) -> std::process::Output {
    dom.run(assist_test_support::workspace_binary("assistctl"), args)
}

/// Releases the latch on purpose with `assistctl estop --release` (acknowledged: exit 0), and
/// checks the adapter and the latch's history.
fn release(node: &Node<Ipc>, dom: &TestDomain) {
    let out = assistctl(dom, &["estop", "--release", "--reason", "test over"]);
    assert!(out.status.success(), "{out:?}");
    assert!(
        String::from_utf8_lossy(&out.stdout).contains("acknowledged by robot-adapter"),
        "{out:?}"
    );
    let latch = EstopLatch::in_dir(&dom.state_dir(), &dom.prefix);
    assert!(!latch.is_set());
    assert!(
        latch.last_event().unwrap().contains("release by assistctl"),
        "{:?}",
        latch.last_event()
    );
    let st = query_status(node, daemons::ROBOT_ADAPTER, Duration::from_millis(500))
        .unwrap()
        .unwrap();
    assert_eq!((st.robot.mode, st.robot.estop_latched), (robot_mode::IDLE, 0));
}

/// The test's publishers of goals and predictions and its subscribers to the adapter's outputs.
struct Topics {
    goals_out: TopicPublisher<InterventionGoals>,
    prediction_out: TopicPublisher<Prediction>,
    posture_out: TopicPublisher<HumanPosture>,
    commands: TopicSubscriber<RobotCommand>,
    states: TopicSubscriber<RobotState>,
    objects: TopicSubscriber<ObjectPoses>,
}

impl Topics {
    /// Opens the topics on `node`.
    fn new(node: &Node<Ipc>) -> Self {
        Self {
            goals_out: TopicPublisher::<InterventionGoals>::new(node, services::INTERVENTION_GOALS).unwrap(),
            prediction_out: TopicPublisher::<Prediction>::new(node, services::PREDICTION).unwrap(),
            posture_out: TopicPublisher::new(node, services::HUMAN_POSTURE).unwrap(),
            commands: TopicSubscriber::<RobotCommand>::new(node, services::ROBOT_COMMAND).unwrap(),
            states: TopicSubscriber::<RobotState>::new(node, services::ROBOT_STATE).unwrap(),
            objects: TopicSubscriber::<ObjectPoses>::new(node, services::OBJECT_POSES).unwrap(),
        }
    }
}

/// What the test heard while the goal was executed: the last RobotCommand, RobotState and pose of
/// the glass on ObjectPoses.
struct Heard {
    command: Option<RobotCommand>,
    state_seen: Option<RobotState>,
    glass_seen: Option<assist_msgs::PoseMsg>,
}

/// Sends the person and goal 43 (the glass to `target`, table frame) until the adapter has
/// completed it (within 30 s). By then the malformed goal message has been counted and a plan timed.
fn execute_until_completed(
    node: &Node<Ipc>,
    topics: &Topics,
    person: &Person,
    target: &assist_model::Pose,
) -> Heard {
    let mut heard = Heard {
        command: None,
        state_seen: None,
        glass_seen: None,
    };
    let st = send_until(node, topics, person, (43, target), |st| {
        topics.commands.drain(|c| heard.command = Some(*c)).unwrap();
        topics.states.drain(|s| heard.state_seen = Some(*s)).unwrap();
        topics
            .objects
            .drain(|o| {
                for x in &o.objects[..o.count as usize] {
                    if x.name.as_str() == Some("glass") {
                        heard.glass_seen = Some(x.pose);
                    }
                }
            })
            .unwrap();
        st.robot.completed >= 1
    });
    // The malformed message, and the topic's history older than the age limit that the restarted
    // adapter received at its start.
    assert!(
        st.inputs[0].rejected >= 1,
        "the malformed goal message is counted"
    );
    assert!(st.robot.plan_ms_max > 0.0);
    heard
}

/// E-stop in the middle of the motion: the adapter reports itself halted, aborted, latched and
/// degraded; the robot's joints (on `states`) do not move over 300 ms.
fn estop_halts_the_motion(node: &Node<Ipc>, dom: &TestDomain, states: &TopicSubscriber<RobotState>) {
    // E-stop in the middle of the motion: everything stops, `assistctl estop` is acknowledged,
    // the status says so.
    let out = assistctl(dom, &["estop"]);
    assert!(out.status.success(), "{out:?}");
    let h = query_status(node, daemons::ROBOT_ADAPTER, Duration::from_millis(200))
        .unwrap()
        .unwrap();
    assert_eq!(
        (h.robot.mode, h.robot.aborted, h.degraded, h.robot.estop_latched),
        (robot_mode::HALTED, 1, 1, 1)
    );
    let q0 = {
        let mut q = None;
        states.drain(|s| q = Some(s.q)).unwrap();
        // Kept: the test samples the arm's state 300 ms apart to see that it does not move.
        std::thread::sleep(Duration::from_millis(300));
        states.drain(|s| q = Some(s.q)).unwrap();
        q.unwrap()
    };
    // Kept: as above, the arm must stay still for another 300 ms.
    std::thread::sleep(Duration::from_millis(300));
    let mut q1 = None;
    states.drain(|s| q1 = Some(s.q)).unwrap();
    assert_eq!(q1.unwrap(), q0, "the robot moved while halted");
}

/// The solver keeps sending the goal 43 (to `target`): it is not executed again, the adapter
/// stays idle with one goal completed and none queued.
fn not_executed_again(node: &Node<Ipc>, topics: &Topics, target: &assist_model::Pose) {
    // The solver keeps sending the goal: it is not executed again.
    for _ in 0..10 {
        let g = assist_test_support::glass_goal_msg(43, target, true, topics.goals_out.next_seq());
        topics.goals_out.send(&g).unwrap();
        // Kept: the test is the solver, re-sending its goal at 20 Hz.
        std::thread::sleep(Duration::from_millis(50));
    }
    let st = query_status(node, daemons::ROBOT_ADAPTER, Duration::from_millis(200))
        .unwrap()
        .unwrap();
    assert_eq!(
        (st.robot.completed, st.robot.queued, st.robot.mode),
        (1, 0, robot_mode::IDLE)
    );
}

/// Goal 44 (the glass back near where it came from) starts; a second into its motion the adapter
/// is killed with SIGKILL and started again: it reports goal 44 aborted (its journal), does not
/// run it again while it is re-sent, and answers; returns the new process.
fn killed_mid_motion(
    node: &Node<Ipc>,
    topics: &Topics,
    person: &Person,
    mut daemon: Guarded,
    spawn: &dyn Fn() -> Guarded,
) -> Guarded {
    let back = assist_model::Pose::from_parts(Translation3::new(-0.22, 0.18, 0.0), Rotation3::identity());
    send_until(node, topics, person, (44, &back), |st| st.robot.active_goal == 44);
    let moving = Instant::now();
    send_until(node, topics, person, (44, &back), |_| {
        moving.elapsed() > Duration::from_secs(1)
    });
    daemon.0.kill().unwrap();
    daemon.0.wait().unwrap();
    let daemon = spawn();
    wait_for_status(node);
    let again = Instant::now();
    let st = send_until(node, topics, person, (44, &back), |_| {
        again.elapsed() > Duration::from_secs(2)
    });
    assert_eq!(
        (
            st.robot.mode,
            st.robot.aborted,
            st.robot.completed,
            st.robot.active_goal
        ),
        (robot_mode::IDLE, 1, 0, 0),
        "after a kill -9 mid-motion: {}",
        assist_msgs::text_of(&st.last_error)
    );
    daemon
}
