//! The cross-crate tests (`tests/*.rs`: several daemons and tools as separate processes, each run
//! in a private iceoryx2 domain) and this support of `daemon_set.rs`: the daemon-set
//! configuration, the guard that stops the set, the topic listener and the small measurements
//! (rates, REBA of predicted keyframes, pids, logs). What the services' own tests share too is in
//! `assist-test-support` (`tests/support`).

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

use assist_ergonomics::reba::RebaConfig;
use assist_ergonomics::reba_angles::{reba_score, PostureContext};
use assist_ipc::{query_status, Ipc, TopicSubscriber, PREFIX_ENV, ROOT_ENV};
use assist_model::{forward_kinematics, update_frame_placements, Data};
use assist_msgs::services::{self, daemons};
use assist_msgs::{HumanPosture, InterventionGoal, InterventionGoals, ObjectPoses, Prediction, RobotCommand};
use assist_scenario::Scenario;
use assist_tcc::state::KeyframeState;
use assist_wire::pose_of;
use iceoryx2::prelude::Node;
use nalgebra::Vector3;

pub const SCENARIO: &str = "linear_pour_live";
pub const DAEMONS: [&str; 4] = [
    daemons::MARKER_DETECTOR,
    daemons::SKELETON_ADAPTER,
    daemons::TCC_SOLVER,
    daemons::ROBOT_ADAPTER,
];

/// The test's daemon-set configuration: calibration/daemons.toml's daemons with paths into `dir`.
pub fn write_config(dir: &Path, cal: &Path, kinect: &Path) -> PathBuf {
    let (d, c, k) = (dir.display(), cal.display(), kinect.display());
    let text = format!(
        "log_dir = \"{d}/logs\"\nrun_dir = \"{d}/run\"\nrestart_delay_s = 0.5\nstop_grace_s = 5.0\n\n\
         [[daemon]]\nname = \"marker-detector\"\nargs = [\"--calibration\", \"{c}\", \"run\", \"--simulate\", \"{SCENARIO}\"]\n\n\
         [[daemon]]\nname = \"skeleton-adapter\"\nargs = [\"--calibration\", \"{c}\", \"run\", \"--input\", \"{k}\", \"--loop\"]\n\n\
         [[daemon]]\nname = \"tcc-solver\"\nargs = [\"--calibration\", \"{c}\", \"run\", \"--scenario\", \"{SCENARIO}\"]\n\n\
         [[daemon]]\nname = \"robot-adapter\"\nargs = [\"--calibration\", \"{c}\", \"--scenario\", \"{SCENARIO}\", \"run\", \"--journal\", \"{d}/run/session/robot.journal\", \"--deadline-ms\", \"500\"]\n"
    );
    let path = dir.join("daemons.toml");
    std::fs::write(&path, text).unwrap();
    path
}

/// What the test hears on the topics.
pub struct Ears {
    pub objects: TopicSubscriber<ObjectPoses>,
    pub posture: TopicSubscriber<HumanPosture>,
    pub goals: TopicSubscriber<InterventionGoals>,
    pub predictions: TopicSubscriber<Prediction>,
    pub commands: TopicSubscriber<RobotCommand>,
    /// Arrival times of the camera's ObjectPoses and of HumanPosture, and the camera's newest
    /// pose of the glass.
    pub camera_at: Vec<Instant>,
    pub posture_at: Vec<Instant>,
    pub camera_glass: Option<Vector3<f64>>,
    /// The simulated robot's newest pose of the glass.
    pub robot_glass: Option<Vector3<f64>>,
    pub first_valid_goal: Option<(Instant, InterventionGoal)>,
    /// Every valid goal before the first RobotCommand.
    pub goals_before_command: Vec<InterventionGoal>,
    pub commands_seen: Vec<RobotCommand>,
    pub prediction: Option<Box<Prediction>>,
}

impl Ears {
    pub fn new(node: &Node<Ipc>) -> Self {
        Self {
            objects: TopicSubscriber::new(node, services::OBJECT_POSES).unwrap(),
            posture: TopicSubscriber::new(node, services::HUMAN_POSTURE).unwrap(),
            goals: TopicSubscriber::new(node, services::INTERVENTION_GOALS).unwrap(),
            predictions: TopicSubscriber::new(node, services::PREDICTION).unwrap(),
            commands: TopicSubscriber::new(node, services::ROBOT_COMMAND).unwrap(),
            camera_at: Vec::new(),
            posture_at: Vec::new(),
            camera_glass: None,
            robot_glass: None,
            first_valid_goal: None,
            goals_before_command: Vec::new(),
            commands_seen: Vec::new(),
            prediction: None,
        }
    }

    /// Drains every topic; the pids tell the camera's ObjectPoses from the simulated robot's.
    pub fn listen(&mut self, camera_pid: u32, robot_pid: u32) {
        let now = Instant::now();
        let glass_of = |m: &ObjectPoses| {
            m.objects[..m.count as usize]
                .iter()
                .find(|o| o.name.as_str() == Some("glass"))
                .map(|g| Vector3::from(g.pose.position_m))
        };
        let (at, camera, robot) = (&mut self.camera_at, &mut self.camera_glass, &mut self.robot_glass);
        self.objects
            .drain(|m| {
                if m.source_pid == camera_pid {
                    at.push(now);
                    *camera = glass_of(m).or(*camera);
                } else if m.source_pid == robot_pid {
                    *robot = glass_of(m).or(*robot);
                }
            })
            .unwrap();
        let at = &mut self.posture_at;
        self.posture.drain(|_| at.push(now)).unwrap();
        let (first, before, no_command) = (
            &mut self.first_valid_goal,
            &mut self.goals_before_command,
            self.commands_seen.is_empty(),
        );
        self.goals
            .drain(|g| {
                if g.count > 0 && g.goals[0].valid == 1 {
                    first.get_or_insert((now, g.goals[0]));
                    if no_command {
                        before.push(g.goals[0]);
                    }
                }
            })
            .unwrap();
        let seen = &mut self.commands_seen;
        self.commands.drain(|c| seen.push(*c)).unwrap();
        let latest = &mut self.prediction;
        self.predictions.drain(|p| *latest = Some(Box::new(*p))).unwrap();
    }
}

/// The daemons' logs, for a failure message.
pub fn logs(dir: &Path, daemons: &[&str]) -> String {
    daemons
        .iter()
        .map(|d| {
            let path = dir.join("logs").join(format!("{d}.log"));
            format!(
                "--- {d}.log\n{}",
                std::fs::read_to_string(&path).unwrap_or_default()
            )
        })
        .collect()
}

/// Messages per second in `times` after `from`.
pub fn rate_hz(times: &[Instant], from: Instant) -> f64 {
    let t: Vec<&Instant> = times.iter().filter(|t| **t >= from).collect();
    match (t.first(), t.last()) {
        (Some(a), Some(b)) if t.len() > 1 => (t.len() - 1) as f64 / b.duration_since(**a).as_secs_f64(),
        _ => 0.0,
    }
}

/// Mean REBA score of the scenario's evaluated keyframes of `states`.
pub fn mean_reba(scn: &Scenario, states: &[KeyframeState]) -> f64 {
    let model = &scn.world.subject.model;
    let mut data = Data::new(model);
    let context = PostureContext {
        left_arm_supported: scn.world.subject.profile.cane.is_some(),
        ..PostureContext::default()
    };
    let total: f64 = scn
        .evaluated
        .iter()
        .map(|&k| {
            forward_kinematics(model, &mut data, &states[k].human_q).unwrap();
            update_frame_placements(model, &mut data);
            f64::from(
                reba_score(model, &data, &context, &RebaConfig::default())
                    .unwrap()
                    .reba,
            )
        })
        .sum();
    total / scn.evaluated.len() as f64
}

/// The keyframe states of a Prediction message.
pub fn states_of(p: &Prediction, template: &KeyframeState) -> Vec<KeyframeState> {
    p.keyframes[..p.n_keyframes as usize]
        .iter()
        .map(|k| KeyframeState {
            human_q: k.human_q[..p.nq as usize].to_vec(),
            robot_q: k.robot_q[..p.robot_nq as usize].to_vec(),
            objects: (0..template.objects.len())
                .map(|o| pose_of(&k.objects[o]).unwrap())
                .collect(),
        })
        .collect()
}

pub fn pids(node: &Node<Ipc>) -> Vec<Option<u32>> {
    DAEMONS
        .iter()
        .map(|d| {
            query_status(node, d, Duration::from_millis(300))
                .ok()
                .flatten()
                .map(|s| s.pid)
        })
        .collect()
}

/// The set started by `assistctl up`; stopped when dropped (also when an assertion fails).
pub struct DaemonSet {
    pub config: PathBuf,
    pub prefix: String,
    pub root: String,
}

impl DaemonSet {
    pub fn run(&self, command: &str) -> std::process::Output {
        Command::new(assist_test_support::workspace_binary("assistctl"))
            .arg(command)
            .arg("--config")
            .arg(&self.config)
            .env(PREFIX_ENV, &self.prefix)
            .env(ROOT_ENV, &self.root)
            .output()
            .unwrap()
    }

    pub fn ctl(&self, command: &str) {
        let out = self.run(command);
        assert!(
            out.status.success(),
            "assistctl {command}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
}

impl Drop for DaemonSet {
    fn drop(&mut self) {
        let _ = self.run("down");
    }
}
