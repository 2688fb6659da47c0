//! The ROS 2 driver on the wire against Eclipse Cyclone DDS (`scripts/ros2/iiwa_peer.py`, the
//! Python binding `cyclonedds`: an independent DDS implementation) playing the arms' joint
//! trajectory controllers and joint_state_broadcasters.
//!
//! They need a loopback-only network namespace (DDS discovery must not leave the machine, and
//! tests must not see each other's participants): `scripts/ros2/check.sh` runs them inside
//! `unshare -n` with `--ignored`, each on its own DDS domain. Every test fails if the first
//! trajectory after discovery were lost (each motion is sent once and must complete or be seen).

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use assist_robot::arm::{Arm, AXES};
use assist_robot::driver::{Driver, DriverMode};
use assist_robot::{ArmCommand, Planner, PlannerConfig, Robot};
use assist_ros2::{Ros2Config, Ros2Driver};
use assist_test_support::{terminate, Guarded};
use serde_json::Value;

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn robot() -> Robot {
    let cal = repo().join("calibration");
    let world = assist_world::World::load(&cal.join("scenarios/linear_pour.toml"), &cal).unwrap();
    let config = PlannerConfig::from_file(cal.join("robot/adapter.toml")).unwrap();
    Planner::from_world(&world, config).unwrap().robot
}

/// The calibration's ROS 2 configuration on DDS domain `domain`, loopback only.
fn config(domain: u16) -> Ros2Config {
    let text = std::fs::read_to_string(repo().join("calibration/robot/ros2.toml")).unwrap();
    let text = text
        .replace("domain_id = 0", &format!("domain_id = {domain}"))
        .replace("networks = []", "networks = [\"127.0.0.1\"]");
    Ros2Config::parse(&text).unwrap()
}

/// The Cyclone DDS peer, its report file.
struct Peer {
    child: Guarded,
    report: PathBuf,
}

impl Peer {
    fn start(domain: u16, args: &[&str]) -> Self {
        let dir = std::env::temp_dir().join(format!("assist_ros2_{}_{domain}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let report = dir.join("report.json");
        let venv =
            std::env::var("ASSIST_VENV").unwrap_or_else(|_| repo().join(".venv").display().to_string());
        let child = Command::new(Path::new(&venv).join("bin/python"))
            .arg(repo().join("scripts/ros2/iiwa_peer.py"))
            .args(["--domain", &domain.to_string(), "--report"])
            .arg(&report)
            .args(args)
            .env(
                "CYCLONEDDS_URI",
                include_str!("../../../scripts/ros2/cyclonedds_lo.xml"),
            )
            .stdout(Stdio::null())
            .spawn()
            .expect("start the Cyclone DDS peer (scripts/setup.sh makes the venv)");
        Self {
            child: Guarded(child),
            report,
        }
    }

    /// Stops the peer and returns its report.
    fn finish(mut self) -> Value {
        let status = terminate(&mut self.child.0, Duration::from_secs(10));
        assert!(status.success(), "the peer failed: {status}");
        let text = std::fs::read_to_string(&self.report).unwrap();
        let _ = std::fs::remove_dir_all(self.report.parent().unwrap());
        serde_json::from_str(&text).unwrap()
    }
}

/// A clock in seconds from the test's start.
struct Clock(Instant);

impl Clock {
    fn now(&self) -> f64 {
        self.0.elapsed().as_secs_f64()
    }
}

/// Waits until the driver has fresh feedback of `arm` and matched controllers.
fn wait_ready(driver: &mut Ros2Driver, arm: Arm, clock: &Clock) {
    let mut last = String::new();
    while clock.now() < 15.0 {
        match driver.ready(arm, clock.now()) {
            Ok(()) => return,
            Err(e) => last = e,
        }
        // Kept: discovery raises no event the test can wait on.
        std::thread::sleep(Duration::from_millis(20));
    }
    panic!("no ROS 2 link to the {} arm within 15 s: {last}", arm.name());
}

/// A smooth (quintic) move of joint A1 of `arm` by `delta_rad` over `duration_s` from where the
/// driver measures it, points every 20 ms.
fn move_a1(robot: &Robot, driver: &Ros2Driver, arm: Arm, delta_rad: f64, duration_s: f64) -> ArmCommand {
    let start = robot.axes(arm, driver.joint_positions());
    let n = (duration_s / 0.02).round() as usize;
    let points = (0..=n)
        .map(|i| {
            let t = duration_s * i as f64 / n as f64;
            let s = t / duration_s;
            let mut p: [f64; AXES] = start;
            let mut v = [0.0; AXES];
            p[0] += delta_rad * (10.0 * s.powi(3) - 15.0 * s.powi(4) + 6.0 * s.powi(5));
            v[0] = delta_rad / duration_s * (30.0 * s * s - 60.0 * s.powi(3) + 30.0 * s.powi(4));
            (t, p, v)
        })
        .collect();
    ArmCommand {
        goal_id: 7,
        arm,
        points,
        contact: None,
    }
}

/// Updates every 10 ms until the motion finishes or faults, or `limit_s` passes.
fn run(driver: &mut Ros2Driver, clock: &Clock, limit_s: f64) -> (DriverMode, Option<u64>) {
    let until = clock.now() + limit_s;
    while clock.now() < until {
        let st = driver.update(clock.now());
        if st.finished.is_some() || st.mode == DriverMode::Fault {
            return (st.mode, st.finished);
        }
        // Kept: the test plays the adapter's 10 ms control tick.
        std::thread::sleep(Duration::from_millis(10));
    }
    (driver.update(clock.now()).mode, None)
}

fn trajectories<'a>(report: &'a Value, arm: &str, key: &str) -> &'a Vec<Value> {
    report[arm][key].as_array().unwrap()
}

#[test]
#[ignore = "needs a loopback-only network namespace and the venv's cyclonedds: scripts/ros2/check.sh"]
fn a_motion_goes_out_once_is_followed_and_ends_done() {
    // The rolling branch's names (lbr_A1…), learned; every 9th JointState malformed.
    let peer = Peer::start(61, &["--prefix", "lbr_", "--bad-every", "9"]);
    let robot = robot();
    let clock = Clock(Instant::now());
    let mut driver = Ros2Driver::new(robot.clone(), &config(61)).unwrap();
    wait_ready(&mut driver, Arm::Left, &clock);
    let cmd = move_a1(&robot, &driver, Arm::Left, 0.3, 1.5);
    let target = cmd.points.last().unwrap().1;
    driver.start(cmd.clone(), clock.now()).unwrap();
    let (mode, finished) = run(&mut driver, &clock, 3.5);
    assert_eq!(
        (mode, finished),
        (DriverMode::Idle, Some(7)),
        "fault: {:?}",
        driver.fault()
    );
    let a1 = robot.axes(Arm::Left, driver.joint_positions())[0];
    assert!(
        (a1 - target[0]).abs() < 5e-3,
        "A1 measured {a1}, target {}",
        target[0]
    );
    let problems = driver.take_problems().join("\n");
    for what in ["no joint A1 among", "is not finite", "velocities"] {
        assert!(problems.contains(what), "{what:?} not reported in:\n{problems}");
    }
    let report = peer.finish();
    let sent = trajectories(&report, "left", "trajectories");
    assert_eq!(sent.len(), 1, "one trajectory, received once: {sent:?}");
    let t = &sent[0];
    assert!(
        t["rejected"].is_null(),
        "the controller rejected it: {}",
        t["rejected"]
    );
    let names: Vec<String> = (1..=7).map(|k| format!("lbr_A{k}")).collect();
    assert_eq!(t["joint_names"], serde_json::json!(names));
    assert!((t["duration_s"].as_f64().unwrap() - 1.5).abs() < 1e-6);
    assert_eq!(
        t["points"].as_u64(),
        Some(cmd.points.len() as u64 - 1),
        "the start point is not sent"
    );
    assert!((t["last"][0].as_f64().unwrap() - target[0]).abs() < 1e-9);
    assert_eq!(trajectories(&report, "left", "gripper_trajectories").len(), 1);
    assert!(trajectories(&report, "right", "trajectories").is_empty());
    assert!(report["left"]["bad_joint_states_sent"].as_u64().unwrap() > 3);
}

#[test]
#[ignore = "needs a loopback-only network namespace and the venv's cyclonedds: scripts/ros2/check.sh"]
fn a_controller_that_does_not_follow_faults_and_stops() {
    let peer = Peer::start(62, &["--freeze"]);
    let robot = robot();
    let clock = Clock(Instant::now());
    let mut driver = Ros2Driver::new(robot.clone(), &config(62)).unwrap();
    wait_ready(&mut driver, Arm::Left, &clock);
    let cmd = move_a1(&robot, &driver, Arm::Left, 0.3, 1.5);
    let started = clock.now();
    driver.start(cmd, started).unwrap();
    let (mode, _) = run(&mut driver, &clock, 3.0);
    let after_s = clock.now() - started;
    assert_eq!(mode, DriverMode::Fault);
    let why = driver.fault().unwrap().to_owned();
    assert!(why.contains("does not follow"), "{why}");
    // 0.05 rad off the path at 0.05 s latency: about 0.7 s into this motion.
    assert!(after_s < 1.2, "the fault took {after_s:.2} s");
    let refused = driver.start(move_a1(&robot, &driver, Arm::Left, 0.1, 1.0), clock.now());
    assert!(refused.unwrap_err().contains("in fault"));
    // Kept: the stop is on its way; the peer's 100 Hz loop takes it.
    std::thread::sleep(Duration::from_millis(300));
    let report = peer.finish();
    let sent = trajectories(&report, "left", "trajectories");
    assert_eq!(sent.len(), 2, "the motion and the stop: {sent:?}");
    assert_eq!(sent[1]["points"].as_u64(), Some(1), "the stop is one point");
    assert!(sent.iter().all(|t| t["rejected"].is_null()));
}

#[test]
#[ignore = "needs a loopback-only network namespace and the venv's cyclonedds: scripts/ros2/check.sh"]
fn feedback_that_stops_faults_within_the_timeout() {
    let peer = Peer::start(63, &["--silent-after-trajectory-s", "0.3"]);
    let robot = robot();
    let clock = Clock(Instant::now());
    let mut driver = Ros2Driver::new(robot.clone(), &config(63)).unwrap();
    wait_ready(&mut driver, Arm::Left, &clock);
    let started = clock.now();
    driver
        .start(move_a1(&robot, &driver, Arm::Left, 0.3, 1.5), started)
        .unwrap();
    let (mode, _) = run(&mut driver, &clock, 3.0);
    let after_s = clock.now() - started;
    assert_eq!(mode, DriverMode::Fault);
    let why = driver.fault().unwrap().to_owned();
    assert!(why.contains("no JointState on /left/joint_states"), "{why}");
    // Silent from 0.3 s on, 0.1 s timeout, 10 ms cycles.
    assert!(
        (0.35..0.7).contains(&after_s),
        "the fault came {after_s:.2} s after the start"
    );
    peer.finish();
}

#[test]
#[ignore = "needs a loopback-only network namespace and the venv's cyclonedds: scripts/ros2/check.sh"]
fn the_estop_stops_the_arm_short_of_its_target_and_holds() {
    let peer = Peer::start(64, &[]);
    let robot = robot();
    let clock = Clock(Instant::now());
    let mut driver = Ros2Driver::new(robot.clone(), &config(64)).unwrap();
    wait_ready(&mut driver, Arm::Left, &clock);
    let a1_start = robot.axes(Arm::Left, driver.joint_positions())[0];
    let started = clock.now();
    driver
        .start(move_a1(&robot, &driver, Arm::Left, 0.3, 1.5), started)
        .unwrap();
    while clock.now() - started < 0.5 {
        driver.update(clock.now());
        // Kept: the 10 ms control tick, as above.
        std::thread::sleep(Duration::from_millis(10));
    }
    driver.halt();
    let refused = driver.start(move_a1(&robot, &driver, Arm::Left, 0.1, 1.0), clock.now());
    assert!(refused.unwrap_err().contains("halted"));
    // Kept: the arm's stop (0.1 s) and the feedback of where it ended.
    std::thread::sleep(Duration::from_millis(600));
    driver.update(clock.now());
    let a1 = robot.axes(Arm::Left, driver.joint_positions())[0] - a1_start;
    // At 0.5 s the quintic is at 0.063 rad, moving 0.30 rad/s: the stop ends near 0.078 rad.
    assert!((0.05..0.12).contains(&a1), "A1 moved {a1:.4} rad (target 0.3)");
    driver.release();
    wait_ready(&mut driver, Arm::Left, &clock);
    let report = peer.finish();
    let sent = trajectories(&report, "left", "trajectories");
    assert_eq!(sent.len(), 2, "{sent:?}");
    assert!(sent.iter().all(|t| t["rejected"].is_null()));
    assert!(
        (sent[1]["duration_s"].as_f64().unwrap() - 0.1).abs() < 1e-6,
        "stop_time_s"
    );
    // The other arm was stopped too (at its measurement).
    assert_eq!(trajectories(&report, "right", "trajectories").len(), 1);
}
