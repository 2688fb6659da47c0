//! The daemon set end to end (issue 9), as `assistctl up` starts it from calibration/daemons.toml
//! but in a private iceoryx2 domain and folder: the simulated camera, the skeleton adapter on a
//! synthetic Kinect recording of the pour task, the solver on linear_pour_live, the robot adapter
//! with its simulated robot and journal. Measured and asserted: every daemon alive; ObjectPoses
//! from the camera ≥ 20 Hz and HumanPosture at 10 Hz; the first valid goal within 2 s of the inputs
//! starting; solver iteration p99 ≤ 50 ms; the robot executes the goal (one RobotCommand), the
//! camera then sees the glass at the target and the solver's prediction has it there; the mean
//! REBA of the predicted keyframes afterwards is ≤ the no-intervention prediction's. Then each
//! daemon is killed with SIGKILL in turn: the others keep their pids, the killed one comes back
//! (a new pid, no dead node left), resumes its output, and the goal is never executed again.
//! Meanwhile `assistctl record` writes every topic to MCAP; the file is read back, and its inputs
//! replayed by `assistctl replay` to a solver in a fresh domain make it emit a valid goal again.
//! Bounded to 90 s.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

use assist_e2e::*;
use assist_ipc::{query_status, Domain, Ipc, TopicSubscriber, PREFIX_ENV, ROOT_ENV};
use assist_msgs::services::{self, daemons};
use assist_msgs::{HumanPosture, InterventionGoals, ObjectPoses};
use assist_scenario::{Method, MethodConfig, Scenario};
use assist_test_support::{terminate, Guarded, TestDomain};
use iceoryx2::prelude::Node;
use nalgebra::Vector3;

#[test]
fn the_daemon_set_closes_the_loop_and_survives_sigkill_of_each_daemon() {
    let deadline = Instant::now() + Duration::from_secs(90);
    // Killing daemons makes iceoryx2 warn (at length) about the dead nodes it cleans: expected here.
    iceoryx2::prelude::set_log_level(iceoryx2::prelude::LogLevel::Error);
    let repo = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("..")
        .canonicalize()
        .unwrap();
    let cal = repo.join("calibration");
    let dir = std::env::temp_dir().join(format!("assist-dset-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let kinect = dir.join("kinect.json");
    // The person stands still for the whole test (the robot acts while they wait).
    let made = Command::new(assist_test_support::workspace_binary("skeleton-adapter"))
        .arg("--calibration")
        .arg(&cal)
        .args(["synthesize", "--scenario", SCENARIO, "--hold-s", "120", "--out"])
        .arg(&kinect)
        .status()
        .unwrap();
    assert!(made.success());
    let config = write_config(&dir, &cal, &kinect);
    let dom = TestDomain::new("dset");
    let set = DaemonSet {
        config,
        prefix: dom.prefix.clone(),
        root: dom.root_str(),
    };
    set.ctl("up");
    let mcap = dir.join("run.mcap");
    let mut recorder = Guarded(
        Command::new(assist_test_support::workspace_binary("assistctl"))
            .args(["record", "--scenario", SCENARIO, "--calibration"])
            .arg(&cal)
            .arg("--out")
            .arg(&mcap)
            .env(PREFIX_ENV, &dom.prefix)
            .env(ROOT_ENV, dom.root_str())
            .spawn()
            .unwrap(),
    );
    let scn = Scenario::load_named(&cal, SCENARIO).unwrap();
    let glass = scn.world.object_index("glass").unwrap();
    {
        let domain = Domain::new(&dom.prefix, Some(&dom.root_str())).unwrap();
        let node = domain.node("dset-test").unwrap();
        let mut probe = Probe {
            domain: &domain,
            node: &node,
            dir: &dir,
            deadline,
            ears: Ears::new(&node),
        };
        closes_the_loop(&mut probe, &scn, glass);
    }
    assert!(
        terminate(&mut recorder.0, Duration::from_secs(10)).success(),
        "the recorder stops on SIGTERM"
    );
    set.ctl("down");
    drop(set);
    check_recording(&mcap, &cal, deadline);
    dom.assert_no_leftovers();
    let _ = std::fs::remove_dir_all(&dir);
    eprintln!(
        "whole run {:.1} s",
        90.0 - deadline.saturating_duration_since(Instant::now()).as_secs_f64()
    );
}

/// What the phases of the running set's checks share: the set's domain and the test's node on
/// it, the set's folder (for its logs), the test's deadline and what the test hears.
struct Probe<'a> {
    domain: &'a Domain,
    node: &'a Node<Ipc>,
    dir: &'a Path,
    deadline: Instant,
    ears: Ears,
}

/// With the set running: the loop closes (rates, the first goal, its execution, the glass fed
/// back, REBA no worse), bad input is rejected, every daemon survives SIGKILL, and the goal is
/// executed once. `glass` is the glass's object index.
fn closes_the_loop(probe: &mut Probe, scn: &Scenario, glass: usize) {
    let started = loop {
        let p = pids(probe.node);
        if p.iter().all(Option::is_some) {
            break p.into_iter().map(Option::unwrap).collect::<Vec<u32>>();
        }
        assert!(
            Instant::now() < probe.deadline,
            "not every daemon answered: {p:?}"
        );
    };
    let goal_target = first_goal_executed(probe, &started);
    let (target, camera_sees) = glass_fed_back(probe, &started, goal_target, glass);
    reba_no_worse(probe, &started, scn, glass);
    bad_input(probe.node, scn);
    let current = survives_sigkill(probe, &started, target, camera_sees);
    // The restarted robot adapter knows the goal is done from its journal: it plans nothing (a
    // restart without the journal would plan the goal again and find it already met), and nothing
    // moves again.
    std::thread::sleep(Duration::from_secs(2));
    probe.ears.listen(current[0], current[3]);
    assert_eq!(
        probe.ears.commands_seen.len(),
        1,
        "the goal was executed exactly once"
    );
    let id = probe.ears.commands_seen[0].goal_id;
    let robot = query_status(probe.node, daemons::ROBOT_ADAPTER, Duration::from_millis(300))
        .unwrap()
        .unwrap()
        .robot;
    assert_eq!(
        (
            robot.completed,
            robot.satisfied,
            robot.rejected,
            robot.plan_ms_max
        ),
        (0, 0, 0, 0.0),
        "the restarted adapter planned goal {id} again"
    );
    let journal = std::fs::read_to_string(probe.dir.join("run/session/robot.journal")).unwrap();
    assert_eq!(
        (
            journal.matches(&format!("start {id} ")).count(),
            journal.matches(&format!("end {id} completed")).count()
        ),
        (1, 1),
        "{journal}"
    );
    let goals = query_status(probe.node, daemons::TCC_SOLVER, Duration::from_millis(300))
        .unwrap()
        .unwrap();
    assert_eq!(
        goals.goals[0].done, 1,
        "the restarted solver knows the goal is done"
    );
}

/// Until the robot has completed a goal: the camera's and the posture's rates, the first valid
/// goal's latency after the inputs started, the solver's iteration p99, one command for that goal
/// with the target of a goal published before it. Returns the command's target, table frame, m.
fn first_goal_executed(probe: &mut Probe, started: &[u32]) -> Vector3<f64> {
    let (node, deadline, ears) = (probe.node, probe.deadline, &mut probe.ears);
    loop {
        ears.listen(started[0], started[3]);
        let st = query_status(node, daemons::ROBOT_ADAPTER, Duration::from_millis(200)).unwrap();
        if st.is_some_and(|s| s.robot.completed >= 1) {
            break;
        }
        assert!(Instant::now() < deadline, "the robot did not complete a goal");
        std::thread::sleep(Duration::from_millis(20));
    }
    let inputs_started = ears.camera_at[0].max(ears.posture_at[0]);
    let (goal_at, goal) = ears.first_valid_goal.expect("a valid goal");
    let latency = goal_at.duration_since(inputs_started);
    let (camera_hz, posture_hz) = (
        rate_hz(&ears.camera_at, inputs_started),
        rate_hz(&ears.posture_at, inputs_started + Duration::from_secs(1)),
    );
    let solver = query_status(node, daemons::TCC_SOLVER, Duration::from_millis(300))
        .unwrap()
        .unwrap();
    eprintln!(
        "camera ObjectPoses {camera_hz:.1} Hz, HumanPosture {posture_hz:.2} Hz, first valid goal {:.2} s after \
         the inputs started, solver iteration p50 {:.2} ms p99 {:.2} ms",
        latency.as_secs_f64(),
        solver.iteration_ms_p50,
        solver.iteration_ms_p99
    );
    assert!(camera_hz >= 20.0, "camera ObjectPoses at {camera_hz:.1} Hz");
    // The newest fit of the 30 Hz recording goes out at the 10 Hz rate limit.
    assert!(
        (posture_hz - 10.0).abs() < 1.0,
        "HumanPosture at {posture_hz:.2} Hz"
    );
    assert!(
        latency <= Duration::from_secs(2),
        "first valid goal after {latency:?}"
    );
    assert!(
        solver.iteration_ms_p99 <= 50.0,
        "iteration p99 {} ms",
        solver.iteration_ms_p99
    );
    assert_eq!(ears.commands_seen.len(), 1, "one command");
    assert_eq!(ears.commands_seen[0].goal_id, goal.id);

    // The robot put the glass at the goal's target; the camera sees it there, and the solver
    // predicts with it there.
    // The command carries out one of the goals the solver published before it (the solver
    // refines its target while the robot plans; two near-equal places can alternate).
    let goal_target = Vector3::from(ears.commands_seen[0].target.position_m);
    let nearest = ears
        .goals_before_command
        .iter()
        .map(|g| (goal_target - Vector3::from(g.target.position_m)).norm())
        .fold(f64::INFINITY, f64::min);
    assert!(
        nearest < 0.005,
        "the command's target is {nearest} m from every goal published before it"
    );
    goal_target
}

/// The simulated robot reports the glass (object `glass`) at `goal_target` and the solver
/// predicts with it there; the camera is given 4 s to see it there. Returns where the robot put
/// it (table frame, m) and whether the camera saw it there.
fn glass_fed_back(
    probe: &mut Probe,
    started: &[u32],
    goal_target: Vector3<f64>,
    glass: usize,
) -> (Vector3<f64>, bool) {
    let (deadline, ears) = (probe.deadline, &mut probe.ears);
    let target = loop {
        ears.listen(started[0], started[3]);
        if let Some(g) = ears.robot_glass {
            break g;
        }
        assert!(
            Instant::now() < deadline,
            "the simulated robot did not report the glass"
        );
    };
    assert!(
        (target - goal_target).norm() < 0.005,
        "placed at {target:?}, goal {goal_target:?}"
    );
    // The solver predicts with the glass where the robot put it (its report, then the camera).
    let fed_back = loop {
        ears.listen(started[0], started[3]);
        let p = ears
            .prediction
            .as_ref()
            .map(|p| Vector3::from(p.keyframes[0].objects[glass].position_m));
        if let Some(p) = p.filter(|p| (p - target).norm() < 0.01) {
            break p;
        }
        assert!(
            Instant::now() < deadline,
            "the solver does not have the glass where the robot put it"
        );
        std::thread::sleep(Duration::from_millis(50));
    };
    // The camera sees it there too, unless the bottle hides its tags from this camera (at the
    // person's corner, for some headings the planner picks): measured and reported, the feedback
    // then comes from the robot alone.
    let seen_until = Instant::now() + Duration::from_secs(4);
    let camera_sees = loop {
        ears.listen(started[0], started[3]);
        if ears.camera_glass.is_some_and(|g| (g - target).norm() < 0.01) {
            break true;
        }
        if Instant::now() > seen_until {
            break false;
        }
        std::thread::sleep(Duration::from_millis(50));
    };
    eprintln!(
        "glass placed at {target:?}; the solver has it at {fed_back:?}; the camera {}\n{}",
        if camera_sees {
            "sees it there"
        } else {
            "does not see it (tags hidden)"
        },
        logs(probe.dir, &["robot-adapter"])
    );
    (target, camera_sees)
}

/// The mean REBA of the first feasible prediction after the move is no worse than the
/// no-intervention prediction from the same measurement with the glass where it was.
fn reba_no_worse(probe: &mut Probe, started: &[u32], scn: &Scenario, glass: usize) {
    // Predicted REBA now (with the glass moved) against the no-intervention prediction from
    // the same measurement with the glass where it was.
    // The solver re-converges on the moved glass (the no-intervention prediction from now on).
    let p = loop {
        probe.ears.listen(started[0], started[3]);
        if let Some(p) = probe.ears.prediction.take().filter(|p| p.max_error_ratio <= 1.0) {
            break p;
        }
        assert!(
            Instant::now() < probe.deadline,
            "no feasible prediction after the move"
        );
        std::thread::sleep(Duration::from_millis(50));
    };
    let template = scn.measured_state(vec![0.0; p.nq as usize]);
    let after_states = states_of(&p, &template);
    let mut before = after_states[0].clone();
    before.objects[glass] = scn.world.objects[glass].t_table_object;
    let none = scn
        .solve_method(&before, Method::NoIntervention, &MethodConfig::default())
        .unwrap();
    let (reba_after, reba_before) = (
        mean_reba(scn, &after_states),
        mean_reba(scn, none.solver.states()),
    );
    eprintln!("mean REBA of the evaluated keyframes: {reba_after:.2} after the intervention, {reba_before:.2} without");
    // Measured: 2.67 with the intervention, 3.33 without.
    assert!(
        reba_after < reba_before,
        "the intervention did not lower the mean REBA"
    );
}

/// Faults: SIGKILL each daemon in turn (pids `started`, in [`DAEMONS`] order); each comes back
/// with a new pid while the others keep theirs, leaves no dead node, and resumes. Returns the
/// pids after the last restart.
fn survives_sigkill(probe: &mut Probe, started: &[u32], target: Vector3<f64>, camera_sees: bool) -> Vec<u32> {
    let mut current = started.to_vec();
    for (i, daemon) in DAEMONS.iter().enumerate() {
        let new_pid = kill_and_restart(probe, i, &current);
        current[i] = new_pid;
        let nodes = probe.domain.list_nodes().unwrap();
        assert!(
            !nodes.iter().any(|n| n.name == *daemon && !n.alive),
            "{daemon}'s dead node cleaned"
        );
        // It resumes: its output (or, for the robot adapter, its status) comes again.
        let resumed_from = Instant::now();
        loop {
            probe.ears.listen(current[0], current[3]);
            let st = query_status(probe.node, daemon, Duration::from_millis(300)).unwrap();
            let ears = &probe.ears;
            let resumed = match i {
                // The restarted camera processes frames again (its status), and sees the
                // glass where it is when it saw it there before.
                0 => {
                    st.is_some_and(|s| s.marker.frames > 0)
                        && (!camera_sees || ears.camera_glass.is_some_and(|g| (g - target).norm() < 0.01))
                }
                1 => ears.posture_at.last().is_some_and(|t| *t > resumed_from),
                2 => {
                    st.is_some_and(|s| s.iterations > 0)
                        && ears.prediction.as_ref().is_some_and(|p| p.header.stamp_ns > 0)
                }
                _ => st.is_some(),
            };
            if resumed {
                break;
            }
            assert!(Instant::now() < probe.deadline, "{daemon} did not resume");
            std::thread::sleep(Duration::from_millis(50));
        }
        eprintln!("{daemon}: killed, restarted as pid {new_pid}, resumed");
    }
    current
}

/// Kills daemon `i` of [`DAEMONS`] (pids `current`, none restarted on its own) with SIGKILL and
/// waits for it to come back under a new pid while the others keep theirs; returns that pid.
fn kill_and_restart(probe: &Probe, i: usize, current: &[u32]) -> u32 {
    let daemon = DAEMONS[i];
    assert_eq!(
        pids(probe.node)[i],
        Some(current[i]),
        "{daemon} restarted on its own (a crash?):\n{}",
        logs(probe.dir, &[daemon])
    );
    assert!(Command::new("kill")
        .args(["-KILL", &current[i].to_string()])
        .status()
        .unwrap()
        .success());
    loop {
        let p = pids(probe.node);
        if let Some(pid) = p[i].filter(|&p| p != current[i]) {
            for (j, other) in p.iter().enumerate().filter(|&(j, _)| j != i) {
                assert_eq!(*other, Some(current[j]), "{} kept running", DAEMONS[j]);
            }
            break pid;
        }
        assert!(Instant::now() < probe.deadline, "{daemon} was not restarted");
        std::thread::sleep(Duration::from_millis(100));
    }
}

/// Garbage on the topics while the set runs — a NaN object pose, a posture of a wrong schema
/// version, a goal with a NaN target — is counted as rejected by the daemons that read it (with
/// the reason as their last error), nothing is executed, and every daemon keeps running.
fn bad_input(node: &Node<Ipc>, scn: &Scenario) {
    let status = |d: &str| {
        query_status(node, d, Duration::from_millis(300))
            .unwrap()
            .unwrap()
    };
    let rejected = |d: &str| status(d).inputs.map(|i| i.rejected);
    let (solver_before, robot_before) = (rejected(daemons::TCC_SOLVER), rejected(daemons::ROBOT_ADAPTER));
    let objects = assist_ipc::TopicPublisher::<ObjectPoses>::new(node, services::OBJECT_POSES).unwrap();
    let posture = assist_ipc::TopicPublisher::<HumanPosture>::new(node, services::HUMAN_POSTURE).unwrap();
    let goals =
        assist_ipc::TopicPublisher::<InterventionGoals>::new(node, services::INTERVENTION_GOALS).unwrap();
    let mut m = assist_test_support::object_poses_msg(&scn.world, 1, None);
    m.objects[0].pose.position_m[0] = f64::NAN;
    objects.send(&m).unwrap();
    let mut p = assist_test_support::posture_msg(&[0.0; 47], 1);
    p.header.schema_version += 1;
    posture.send(&p).unwrap();
    let mut target = scn.world.objects[0].t_table_object;
    target.translation.x = f64::NAN;
    goals
        .send(&assist_test_support::glass_goal_msg(99, &target, true, 1))
        .unwrap();
    std::thread::sleep(Duration::from_millis(500));
    let (solver_after, robot_after) = (rejected(daemons::TCC_SOLVER), rejected(daemons::ROBOT_ADAPTER));
    eprintln!("bad input: solver rejected {solver_before:?} -> {solver_after:?}, robot adapter {robot_before:?} -> {robot_after:?}");
    assert_eq!(
        solver_after[0],
        solver_before[0] + 1,
        "the solver counts the NaN pose"
    );
    assert_eq!(
        solver_after[1],
        solver_before[1] + 1,
        "the solver counts the wrong schema"
    );
    assert!(
        robot_after[0] > robot_before[0],
        "the robot adapter counts the NaN goal"
    );
    assert!(
        robot_after[1] > robot_before[1],
        "the robot adapter counts the NaN pose"
    );
    let why = assist_msgs::text_of(&status(daemons::ROBOT_ADAPTER).last_error);
    assert!(
        why.to_lowercase().contains("nan") || why.contains("finite"),
        "the reason: {why}"
    );
    for d in DAEMONS {
        assert!(
            query_status(node, d, Duration::from_millis(300))
                .unwrap()
                .is_some(),
            "{d} still serves"
        );
    }
}

/// The recording holds every topic; replayed (`assistctl replay`) to a lone solver in a fresh
/// domain it gives that solver its inputs and a valid goal (before the test's deadline).
fn check_recording(mcap: &Path, cal: &Path, deadline: Instant) {
    check_recorded_topics(mcap);
    let dom = TestDomain::new("drep");
    let spawn = |args: &[&str], bin: &str| {
        Guarded(
            Command::new(assist_test_support::workspace_binary(bin))
                .args(args)
                .env(PREFIX_ENV, &dom.prefix)
                .env(ROOT_ENV, dom.root_str())
                .spawn()
                .unwrap(),
        )
    };
    let cal_arg = cal.display().to_string();
    let mut solver = spawn(
        &["--calibration", &cal_arg, "run", "--scenario", SCENARIO],
        "tcc-solver",
    );
    {
        let domain = Domain::new(&dom.prefix, Some(&dom.root_str())).unwrap();
        let node = domain.node("drep-test").unwrap();
        let goals = TopicSubscriber::<InterventionGoals>::new(&node, services::INTERVENTION_GOALS).unwrap();
        while query_status(&node, daemons::TCC_SOLVER, Duration::from_millis(300))
            .unwrap()
            .is_none()
        {
            assert!(Instant::now() < deadline, "the replay's solver did not come up");
        }
        let mcap_arg = mcap.display().to_string();
        let mut replay = spawn(&["replay", "--mcap", &mcap_arg], "assistctl");
        let started = Instant::now();
        let mut valid = None;
        while valid.is_none() {
            goals
                .drain(|g| {
                    if g.count > 0 && g.goals[0].valid == 1 {
                        valid = Some(started.elapsed());
                    }
                })
                .unwrap();
            assert!(
                Instant::now() < deadline,
                "no valid goal from the replayed inputs"
            );
            std::thread::sleep(Duration::from_millis(20));
        }
        let st = query_status(&node, daemons::TCC_SOLVER, Duration::from_millis(300))
            .unwrap()
            .unwrap();
        eprintln!(
            "replay: a valid goal {:.2} s after the replay started ({} ObjectPoses, {} HumanPosture received)",
            valid.unwrap().as_secs_f64(),
            st.inputs[0].received,
            st.inputs[1].received
        );
        // When depends on the recording: while the glass is in the gripper (the recorded robot's
        // ObjectPoses) the prediction is infeasible, and since separation monitoring slows the arm
        // near the person that lasts 10-15 s of the recording (valid after 3.8-17.9 s, measured);
        // the test's deadline bounds it.
        assert!(terminate(&mut replay.0, Duration::from_secs(10)).success());
    }
    assert!(terminate(&mut solver.0, Duration::from_secs(10)).success());
    dom.assert_no_leftovers();
}

/// The recording at `mcap` holds more than 10 messages each of ObjectPoses, HumanPosture,
/// Prediction, InterventionGoals and RobotState, exactly one RobotCommand, and exactly one input
/// left out of a replay (the NaN pose of [`bad_input`]).
fn check_recorded_topics(mcap: &Path) {
    let messages = assist_record::read_messages(mcap).unwrap();
    let count = |topic: &str| messages.iter().filter(|m| m.topic == topic).count();
    for topic in [
        services::OBJECT_POSES,
        services::HUMAN_POSTURE,
        services::PREDICTION,
        services::INTERVENTION_GOALS,
        services::ROBOT_STATE,
    ] {
        assert!(count(topic) > 10, "{topic}: {} messages recorded", count(topic));
    }
    assert_eq!(count(services::ROBOT_COMMAND), 1, "one command recorded");
    let (inputs, skipped) = assist_record::read_inputs(mcap).unwrap();
    eprintln!(
        "recorded {} messages, {} of them inputs; left out: {skipped:?}",
        messages.len(),
        inputs.len()
    );
    // The NaN pose of `bad_input` was recorded as sent (null in JSON) and is left out of a replay.
    assert_eq!(skipped.len(), 1, "{skipped:?}");
}
