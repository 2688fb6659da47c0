//! The loop closed without hardware: the solver emits its intervention, the robot adapter executes
//! it with the simulated robot, the moved object comes back to the solver on ObjectPoses, and the
//! goal is not executed a second time; `assistctl status` reports the robot (tree mug). Where the
//! robot cannot do what the solver asks (linear pour: the glass goes 11 cm from the bottle, closer
//! than the 15 cm wide gripper can place it from the robot's side), the goal is rejected with the
//! reason in the status and nothing moves (which is why the daemon set runs linear_pour_live).

use std::process::Command;
use std::time::{Duration, Instant};

use assist_ipc::{query_status, Domain, Ipc, TopicPublisher, TopicSubscriber, PREFIX_ENV, ROOT_ENV};
use assist_msgs::services::{self, daemons};
use assist_msgs::{HumanPosture, InterventionGoal, InterventionGoals, ObjectPoses, Prediction, RobotCommand};
use assist_scenario::Scenario;
use assist_test_support::{object_poses_msg, posture_msg, terminate, workspace_binary, Guarded, TestDomain};
use iceoryx2::prelude::Node;
use nalgebra::Vector3;

#[test]
fn the_tree_mug_intervention_is_executed_by_the_simulated_robot_and_fed_back() {
    run_loop("tree_mug", true);
}

#[test]
fn the_linear_pour_intervention_is_rejected_with_its_reason() {
    run_loop("linear_pour", false);
}

/// The solver and the robot adapter on `scenario`, fed by the test: the goal is executed and
/// checked ([`check_execution`]) when `executable`, rejected with its reason otherwise.
fn run_loop(scenario: &str, executable: bool) {
    let repo = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..");
    let calibration = repo.join("calibration");
    // Short tags: iceoryx2 file names (prefix + hashes) must stay within its length limit.
    let dom = TestDomain::new(if executable { "loopx" } else { "loopr" });
    let scn = Scenario::load_named(&calibration, scenario).unwrap();
    let sensed = scn.sensed_state(&scn.world.t_table_pelvis).unwrap();
    let spawn = |bin: &str, args: &[&str]| {
        Guarded(
            Command::new(workspace_binary(bin))
                .arg("--calibration")
                .arg(&calibration)
                .args(args)
                .env(PREFIX_ENV, &dom.prefix)
                .env(ROOT_ENV, dom.root_str())
                .spawn()
                .unwrap(),
        )
    };
    let mut solver = spawn("tcc-solver", &["run", "--scenario", scenario]);
    let mut robot = spawn("robot-adapter", &["--scenario", scenario, "run"]);
    let moved = scn.interventions[0].0;
    {
        let domain = Domain::new(&dom.prefix, Some(&dom.root_str())).unwrap();
        let node = domain.node("loop-test").unwrap();
        let topics = LoopTopics::new(&node);
        let (command, goal_at_start) =
            until_completed_or_rejected(&node, &topics, &scn, &sensed.human_q, moved, executable);
        if executable {
            check_execution(
                &node,
                &dom,
                command,
                goal_at_start,
                &topics.objects,
                &scn,
                moved,
                robot.0.id(),
            );
        }
    }
    for p in [&mut robot, &mut solver] {
        let exit = terminate(&mut p.0, Duration::from_secs(10));
        assert!(exit.success(), "exit {exit}");
    }
    dom.assert_no_leftovers();
}

/// The test's publishers of the solver's inputs and its subscribers to the goals and commands.
struct LoopTopics {
    objects: TopicPublisher<ObjectPoses>,
    human: TopicPublisher<HumanPosture>,
    goals: TopicSubscriber<InterventionGoals>,
    commands: TopicSubscriber<RobotCommand>,
}

impl LoopTopics {
    /// Opens the topics on `node`.
    fn new(node: &Node<Ipc>) -> Self {
        Self {
            objects: TopicPublisher::<ObjectPoses>::new(node, services::OBJECT_POSES).unwrap(),
            human: TopicPublisher::<HumanPosture>::new(node, services::HUMAN_POSTURE).unwrap(),
            goals: TopicSubscriber::<InterventionGoals>::new(node, services::INTERVENTION_GOALS).unwrap(),
            commands: TopicSubscriber::<RobotCommand>::new(node, services::ROBOT_COMMAND).unwrap(),
        }
    }
}

/// Publishes the scenario's objects (all, until a command comes: then all but object `moved`,
/// which the simulated robot reports) and the posture `human_q` (rad) every 50 ms until the robot
/// adapter has completed a goal or, when the goal is not `executable`, rejected it with the
/// reason and sent no command (within 60 s). Returns the first RobotCommand and the latest valid
/// goal when it came.
fn until_completed_or_rejected(
    node: &Node<Ipc>,
    topics: &LoopTopics,
    scn: &Scenario,
    human_q: &[f64],
    moved: usize,
    executable: bool,
) -> (Option<RobotCommand>, Option<InterventionGoal>) {
    let LoopTopics {
        objects,
        human,
        goals,
        commands,
    } = topics;
    let start = Instant::now();
    let mut command: Option<RobotCommand> = None;
    let mut goal_at_start = None;
    let mut latest_goal = None;
    loop {
        // The "camera": every object until the robot touches the moved one; from then on the
        // simulated robot reports it (it is in its gripper or where it put it).
        let skip = command.is_some().then_some(moved);
        let msg = object_poses_msg(&scn.world, objects.next_seq(), skip);
        objects.send(&msg).unwrap();
        let msg = posture_msg(human_q, human.next_seq());
        human.send(&msg).unwrap();
        goals
            .drain(|g| {
                if g.count > 0 && g.goals[0].valid == 1 {
                    latest_goal = Some(g.goals[0]);
                }
            })
            .unwrap();
        commands
            .drain(|c| {
                if command.is_none() {
                    command = Some(*c);
                    goal_at_start = latest_goal;
                }
            })
            .unwrap();
        let st = query_status(node, daemons::ROBOT_ADAPTER, Duration::from_millis(200)).unwrap();
        if let Some(st) = st {
            // A goal that should be rejected must not be executed (or even started).
            assert!(
                executable || (st.robot.completed == 0 && command.is_none()),
                "the goal the robot cannot do was executed: {}",
                assist_msgs::text_of(&st.last_error)
            );
            if executable && st.robot.completed >= 1 {
                break;
            }
            if !executable && st.robot.rejected >= 1 {
                let why = assist_msgs::text_of(&st.last_error);
                assert!(why.contains("rejected"), "{why}");
                assert_eq!(
                    (st.robot.completed, st.robot.mode),
                    (0, assist_msgs::robot_mode::IDLE)
                );
                assert!(command.is_none(), "no command for a rejected goal");
                break;
            }
            assert!(
                start.elapsed() < Duration::from_secs(60),
                "the robot did not complete the goal: {}",
                assist_msgs::text_of(&st.last_error)
            );
        }
        std::thread::sleep(Duration::from_millis(50));
    }
    (command, goal_at_start)
}

/// After the robot completed the goal: the command was the solver's goal, the solver's keyframe 0
/// holds the object where the simulated robot put it, the goal is not executed again, assistctl
/// reports the robot.
#[allow(clippy::too_many_arguments)]
fn check_execution(
    node: &Node<Ipc>,
    dom: &TestDomain,
    command: Option<RobotCommand>,
    goal_at_start: Option<InterventionGoal>,
    objects: &TopicPublisher<ObjectPoses>,
    scn: &Scenario,
    moved: usize,
    robot_pid: u32,
) {
    let c = command.expect("a command");
    let g = goal_at_start.expect("the solver's goal");
    assert_eq!(c.goal_id, g.id);
    let predictions = TopicSubscriber::<Prediction>::new(node, services::PREDICTION).unwrap();
    let poses = TopicSubscriber::<ObjectPoses>::new(node, services::OBJECT_POSES).unwrap();
    // Keep the other objects fresh for a while; the same goal must not be executed again.
    for _ in 0..20 {
        let msg = object_poses_msg(&scn.world, objects.next_seq(), Some(moved));
        objects.send(&msg).unwrap();
        std::thread::sleep(Duration::from_millis(50));
    }
    let mut placed = None;
    poses
        .drain(|m| {
            if m.source_pid == robot_pid {
                placed = m.objects[..m.count as usize]
                    .iter()
                    .find(|o| o.name.as_str() == Some(scn.world.objects[moved].name.as_str()))
                    .map(|o| Vector3::from(o.pose.position_m));
            }
        })
        .unwrap();
    let mut seen_by_solver = None;
    predictions
        .drain(|p| seen_by_solver = Some(Vector3::from(p.keyframes[0].objects[moved].position_m)))
        .unwrap();
    let (placed, seen) = (
        placed.expect("the robot's pose of the object"),
        seen_by_solver.expect("a prediction"),
    );
    assert!(
        (placed - seen).norm() < 1e-3,
        "the solver's keyframe 0 has the object at {seen:?}, the robot put it at {placed:?}"
    );
    assert!(
        (placed - Vector3::from(g.target.position_m)).norm() < 0.005,
        "placed {placed:?}, target {:?}",
        g.target.position_m
    );
    let st = query_status(node, daemons::ROBOT_ADAPTER, Duration::from_millis(200))
        .unwrap()
        .unwrap();
    assert_eq!(st.robot.completed, 1, "executed once");
    assert_eq!(st.robot.mode, assist_msgs::robot_mode::IDLE);
    eprintln!(
        "goal {} ({}): placed at ({:.3}, {:.3}), motion kind {}, {} points, plan {:.1} ms",
        g.id,
        g.object.as_str().unwrap_or("?"),
        placed.x,
        placed.y,
        c.kind,
        c.n_points,
        st.robot.plan_ms_max
    );
    assistctl_reports_the_robot(dom);
}

/// `assistctl status --json` in `dom` reports the robot adapter alive, with one goal completed.
fn assistctl_reports_the_robot(dom: &TestDomain) {
    let out = Command::new(workspace_binary("assistctl"))
        .args(["status", "--json"])
        .env(PREFIX_ENV, &dom.prefix)
        .env(ROOT_ENV, dom.root_str())
        .output()
        .unwrap();
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let r = v
        .as_array()
        .unwrap()
        .iter()
        .find(|d| d["daemon"] == "robot-adapter")
        .unwrap()
        .clone();
    assert_eq!(r["alive"], true);
    assert_eq!(r["robot"]["completed"], 1, "{r}");
}
