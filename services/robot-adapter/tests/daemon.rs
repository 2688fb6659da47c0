//! The robot adapter as a separate process: goals published from the test are planned and
//! executed by the simulated robot (RobotCommand, RobotState, the moved glass on ObjectPoses), the
//! e-stop halts it, malformed goals are counted, SIGTERM stops it cleanly and no shared memory is
//! left. Runs in its own iceoryx2 domain.

use std::path::PathBuf;
use std::process::Command;
use std::time::{Duration, Instant};

use assist_ipc::{
    notify_event, query_status, Domain, Ipc, TopicPublisher, TopicSubscriber, PREFIX_ENV, ROOT_ENV,
};
use assist_msgs::services::{self, daemons};
use assist_msgs::{
    motion, robot_mode, InterventionGoals, Name, ObjectPoses, Prediction, RobotCommand, RobotState,
};
use assist_test_support::{terminate, Guarded, TestDomain};
use assist_world::World;
use iceoryx2::prelude::Node;
use nalgebra::{Rotation3, Translation3, Vector3};

#[test]
fn the_adapter_executes_goals_halts_on_the_estop_and_stops_cleanly() {
    let calibration = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../calibration");
    let dom = TestDomain::new("robot");
    let (prefix, root_s) = (dom.prefix.clone(), dom.root_str());
    let world = World::load_named(&calibration, "linear_pour").unwrap();
    let mut daemon = Guarded(
        Command::new(env!("CARGO_BIN_EXE_robot-adapter"))
            .arg("--calibration")
            .arg(&calibration)
            .args(["run"])
            .env(PREFIX_ENV, &prefix)
            .env(ROOT_ENV, &root_s)
            .spawn()
            .expect("start robot-adapter run"),
    );
    let target = assist_model::Pose::from_parts(
        Translation3::new(-0.25, 0.05, 0.0),
        Rotation3::from_axis_angle(&Vector3::z_axis(), 0.4),
    );
    {
        let domain = Domain::new(&prefix, Some(&root_s)).unwrap();
        let node = domain.node("robot-test").unwrap();
        let topics = Topics::new(&node);
        let standing = world.placed_posture(&world.t_table_pelvis, false).unwrap();
        let pred = *assist_test_support::posture_prediction(
            &assist_test_support::linear_pour_keyframes(),
            &standing,
        );

        // Wait for the daemon, then send a malformed goal message.
        let start = Instant::now();
        while query_status(&node, daemons::ROBOT_ADAPTER, Duration::from_millis(200))
            .unwrap()
            .is_none()
        {
            assert!(
                start.elapsed() < Duration::from_secs(20),
                "the adapter never answered"
            );
        }
        let mut bad = assist_test_support::glass_goal_msg(1, &target, true, topics.goals_out.next_seq());
        bad.goals[0].object = Name::new("teapot");
        topics.goals_out.send(&bad).unwrap();

        let Heard {
            command,
            state_seen,
            glass_seen,
            halted_once,
        } = execute_until_completed(&node, &topics, &pred, &target);
        assert!(halted_once, "the e-stop was exercised");
        let c = command.expect("a RobotCommand was published");
        assert_eq!((c.goal_id, c.object.as_str()), (42, Some("glass")));
        assert!(c.kind == motion::PICK_AND_PLACE || c.kind == motion::PUSH);
        assert!(c.n_points > 10 && c.contact_end_s > c.contact_start_s);
        let s = state_seen.expect("RobotState was published");
        assert_eq!(s.nq as usize, world.robot.nq());
        let g = glass_seen.expect("the moved glass was published on ObjectPoses");
        let d = Vector3::from(g.position_m) - target.translation.vector;
        assert!(d.norm() < 0.005, "glass {:.1} mm from the target", d.norm() * 1e3);
        not_executed_again(&node, &topics, &target);
    }
    let status = terminate(&mut daemon.0, Duration::from_secs(10));
    assert!(status.success(), "robot-adapter exited with {status}");
    assert!(
        dom.leftovers().is_empty(),
        "shared memory left: {:?}",
        dom.leftovers()
    );
}

/// The test's publishers of goals and predictions and its subscribers to the adapter's outputs.
struct Topics {
    goals_out: TopicPublisher<InterventionGoals>,
    prediction_out: TopicPublisher<Prediction>,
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
            commands: TopicSubscriber::<RobotCommand>::new(node, services::ROBOT_COMMAND).unwrap(),
            states: TopicSubscriber::<RobotState>::new(node, services::ROBOT_STATE).unwrap(),
            objects: TopicSubscriber::<ObjectPoses>::new(node, services::OBJECT_POSES).unwrap(),
        }
    }
}

/// What the test heard while the goal was executed: the last RobotCommand, RobotState and pose of
/// the glass on ObjectPoses, and whether the e-stop was exercised.
struct Heard {
    command: Option<RobotCommand>,
    state_seen: Option<RobotState>,
    glass_seen: Option<assist_msgs::PoseMsg>,
    halted_once: bool,
}

/// Sends `pred` and the goal 42 (the glass to `target`, table frame) at 10 Hz, as the solver
/// does, until the adapter has completed a goal (within 60 s); once, a second into an executing
/// motion, the e-stop halts it ([`estop_halts_the_motion`]) and is released. On completion the
/// malformed goal message has been counted and a plan timed.
fn execute_until_completed(
    node: &Node<Ipc>,
    topics: &Topics,
    pred: &Prediction,
    target: &assist_model::Pose,
) -> Heard {
    let Topics {
        goals_out,
        prediction_out,
        commands,
        states,
        objects,
    } = topics;
    // Goals and predictions at 10 Hz, as the solver sends them, until the command arrives.
    let mut command = None;
    let mut state_seen = None;
    let mut glass_seen = None;
    let mut halted_once = false;
    let start = Instant::now();
    loop {
        prediction_out.send(pred).unwrap();
        let g = assist_test_support::glass_goal_msg(42, target, true, goals_out.next_seq());
        goals_out.send(&g).unwrap();
        commands.drain(|c| command = Some(*c)).unwrap();
        states.drain(|s| state_seen = Some(*s)).unwrap();
        objects
            .drain(|o| {
                for x in &o.objects[..o.count as usize] {
                    if x.name.as_str() == Some("glass") {
                        glass_seen = Some(x.pose);
                    }
                }
            })
            .unwrap();
        let st = query_status(node, daemons::ROBOT_ADAPTER, Duration::from_millis(200))
            .unwrap()
            .expect("status");
        if !halted_once && st.robot.mode == robot_mode::EXECUTING && start.elapsed() > Duration::from_secs(1)
        {
            estop_halts_the_motion(node, states);
            halted_once = true;
        }
        if st.robot.completed >= 1 {
            assert_eq!(st.inputs[0].rejected, 1, "the malformed goal message is counted");
            assert!(st.robot.plan_ms_max > 0.0);
            break;
        }
        assert!(
            start.elapsed() < Duration::from_secs(60),
            "no completed goal: {}",
            assist_msgs::text_of(&st.last_error)
        );
        std::thread::sleep(Duration::from_millis(100));
    }
    Heard {
        command,
        state_seen,
        glass_seen,
        halted_once,
    }
}

/// E-stop in the middle of the motion: the adapter reports itself halted, aborted and degraded,
/// the robot's joints (on `states`) do not move over 300 ms; then the e-stop is released.
fn estop_halts_the_motion(node: &Node<Ipc>, states: &TopicSubscriber<RobotState>) {
    // E-stop in the middle of the motion: everything stops, the status says so.
    notify_event(node, services::ESTOP, services::ESTOP_HALT).unwrap();
    std::thread::sleep(Duration::from_millis(100));
    let h = query_status(node, daemons::ROBOT_ADAPTER, Duration::from_millis(200))
        .unwrap()
        .unwrap();
    assert_eq!(
        (h.robot.mode, h.robot.aborted, h.degraded),
        (robot_mode::HALTED, 1, 1)
    );
    let q0 = {
        let mut q = None;
        states.drain(|s| q = Some(s.q)).unwrap();
        std::thread::sleep(Duration::from_millis(300));
        states.drain(|s| q = Some(s.q)).unwrap();
        q.unwrap()
    };
    std::thread::sleep(Duration::from_millis(300));
    let mut q1 = None;
    states.drain(|s| q1 = Some(s.q)).unwrap();
    assert_eq!(q1.unwrap(), q0, "the robot moved while halted");
    notify_event(node, services::ESTOP, services::ESTOP_RELEASE).unwrap();
}

/// The solver keeps sending the goal 42 (to `target`): it is not executed again, the adapter
/// stays idle with one goal completed and none queued.
fn not_executed_again(node: &Node<Ipc>, topics: &Topics, target: &assist_model::Pose) {
    // The solver keeps sending the goal: it is not executed again.
    for _ in 0..10 {
        let g = assist_test_support::glass_goal_msg(42, target, true, topics.goals_out.next_seq());
        topics.goals_out.send(&g).unwrap();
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
