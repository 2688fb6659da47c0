//! The ROS 2 edge's configuration (`calibration/robot/ros2.toml`): the DDS domain and networks,
//! each arm's controller topics and joint names, the tolerances that make a controller "not
//! following". SI units (m, rad, s).

use std::net::IpAddr;
use std::path::Path;

use serde::Deserialize;

/// The DDS participant: which domain, which interfaces.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DdsConfig {
    /// The DDS domain (`ROS_DOMAIN_ID` of the other nodes), 0..=232.
    pub domain_id: u16,
    /// The interfaces DDS talks on, by address (empty: all); `["127.0.0.1"]` keeps it on this
    /// machine.
    #[serde(default)]
    pub networks: Vec<IpAddr>,
    /// Our node's namespace and name in the ROS graph.
    pub node_namespace: String,
    /// Node name (a suffix `_<pid>` is not added: two adapters on one domain would clash).
    pub node_name: String,
}

/// The gripper of one arm, driven by its own joint trajectory controller.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GripperTopics {
    /// The controller's trajectory topic (full name).
    pub joint_trajectory: String,
    /// The JointState topic that carries the finger joint (may be the arm's).
    pub joint_states: String,
    /// The finger joint's name, matched as for the arm's joints; its position is the per-finger
    /// opening, m (as our model's gripper axis).
    pub joint: String,
}

/// One arm's controller.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ArmTopics {
    /// `left` or `right` (our model's arm).
    pub arm: String,
    /// Its joint_state_broadcaster's topic (full name), e.g. `/lbr/joint_states`.
    pub joint_states: String,
    /// Its joint trajectory controller's topic, e.g.
    /// `/lbr/joint_trajectory_controller/joint_trajectory`.
    pub joint_trajectory: String,
    /// Joints 1..7 as the stack names them, matched against the JointState's names as the whole
    /// name or its end after `_` or `/` (`A1` matches `A1` and `lbr_A1`: the iiwa stack's releases
    /// differ); the names sent are the ones learned.
    pub joints: [String; 7],
    /// The gripper's controller; none: commands that move the gripper are refused.
    #[serde(default)]
    pub gripper: Option<GripperTopics>,
}

/// When a controller counts as not following, and how the arm is stopped.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FollowConfig {
    /// Largest difference between a measured joint and the commanded path (over the last
    /// `feedback_latency_s` of it) before the motion halts, rad (m for the gripper: /10).
    pub tracking_error_rad: f64,
    /// How far behind the commanded path the feedback may be (controller and network), s.
    pub feedback_latency_s: f64,
    /// Feedback older than this (by arrival) halts a motion and refuses a new one, s.
    pub feedback_timeout_s: f64,
    /// Largest difference between a command's start and the measured joints, rad.
    pub start_tolerance_rad: f64,
    /// Distance to the final point at which a motion counts as done, rad.
    pub goal_tolerance_rad: f64,
    /// After the planned end, how long the arm may take to get within `goal_tolerance_rad`, s.
    pub settle_timeout_s: f64,
    /// A stop (e-stop, abort, speed 0) sends one point where a linear deceleration from the
    /// commanded speed ends, reached after this long, s.
    pub stop_time_s: f64,
    /// A speed-scale change larger than this re-times the rest of the motion and re-sends it.
    pub rescale_step: f64,
    /// A faster speed is re-sent only this long after the last re-send (slower ones at once), s.
    pub faster_after_s: f64,
}

/// The whole file.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Ros2Config {
    /// The DDS participant.
    pub dds: DdsConfig,
    /// Following and stopping.
    pub follow: FollowConfig,
    /// The arms (at least one).
    pub arm: Vec<ArmTopics>,
}

impl Ros2Config {
    /// Reads and checks `path`; an error names the file and the problem.
    pub fn from_file(path: &Path) -> anyhow::Result<Self> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| anyhow::anyhow!("ROS 2 configuration {}: {e}", path.display()))?;
        Self::parse(&text).map_err(|e| anyhow::anyhow!("ROS 2 configuration {}: {e}", path.display()))
    }

    /// Parses and checks the TOML `text`.
    pub fn parse(text: &str) -> anyhow::Result<Self> {
        let config: Self = toml::from_str(text)?;
        config.check()?;
        Ok(config)
    }

    fn check(&self) -> anyhow::Result<()> {
        anyhow::ensure!(
            self.dds.domain_id <= 232,
            "dds.domain_id {} is over 232",
            self.dds.domain_id
        );
        anyhow::ensure!(!self.arm.is_empty(), "no [[arm]]");
        for a in &self.arm {
            anyhow::ensure!(
                a.arm == "left" || a.arm == "right",
                "[[arm]] arm = {:?}: `left` or `right`",
                a.arm
            );
            for topic in [&a.joint_states, &a.joint_trajectory].into_iter().chain(
                a.gripper
                    .iter()
                    .flat_map(|g| [&g.joint_states, &g.joint_trajectory]),
            ) {
                crate::node::split_topic(topic)?;
            }
        }
        let mut arms: Vec<&str> = self.arm.iter().map(|a| a.arm.as_str()).collect();
        arms.sort_unstable();
        anyhow::ensure!(
            arms.windows(2).all(|w| w[0] != w[1]),
            "an arm is configured twice"
        );
        let f = &self.follow;
        for (name, v) in [
            ("tracking_error_rad", f.tracking_error_rad),
            ("feedback_timeout_s", f.feedback_timeout_s),
            ("start_tolerance_rad", f.start_tolerance_rad),
            ("goal_tolerance_rad", f.goal_tolerance_rad),
            ("settle_timeout_s", f.settle_timeout_s),
            ("stop_time_s", f.stop_time_s),
            ("rescale_step", f.rescale_step),
            ("faster_after_s", f.faster_after_s),
        ] {
            anyhow::ensure!(v.is_finite() && v > 0.0, "follow.{name} = {v}: must be > 0");
        }
        anyhow::ensure!(
            f.feedback_latency_s.is_finite() && f.feedback_latency_s >= 0.0,
            "follow.feedback_latency_s = {}: must be ≥ 0",
            f.feedback_latency_s
        );
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const FILE: &str = include_str!("../../../calibration/robot/ros2.toml");

    #[test]
    fn the_calibration_file_parses() {
        let c = Ros2Config::parse(FILE).unwrap();
        assert_eq!(c.arm.len(), 2);
        assert!(c.arm.iter().all(|a| a.gripper.is_some()));
    }

    #[test]
    fn bad_files_say_what_is_wrong() {
        let twice = FILE.replace("arm = \"right\"", "arm = \"left\"");
        let e = Ros2Config::parse(&twice).unwrap_err().to_string();
        assert!(e.contains("twice"), "{e}");
        let bad = FILE.replace("stop_time_s = 0.1", "stop_time_s = -1");
        let e = Ros2Config::parse(&bad).unwrap_err().to_string();
        assert!(e.contains("follow.stop_time_s"), "{e}");
        let topic = FILE.replacen("joint_states = \"/", "joint_states = \"", 1);
        let e = Ros2Config::parse(&topic).unwrap_err().to_string();
        assert!(e.contains("absolute"), "{e}");
    }
}
