//! One arm's controller on ROS 2: its JointState feedback (joint names learned and checked, bad
//! messages rejected with a reason) and its trajectory topics (arm and gripper).

use anyhow::Result;
use assist_robot::arm::AXES;
use ros2_client::dds::rustdds::mio1;
use ros2_client::{Publisher, Subscription};

use crate::config::ArmTopics;
use crate::messages::{type_names, Duration, Header, JointState, JointTrajectory, JointTrajectoryPoint};
use crate::node::{system_default_qos, Ros2Node};

/// Whether a stack's joint name `name` is the configured `wanted` (the whole name, or its end
/// after `_` or `/`).
pub fn name_matches(name: &str, wanted: &str) -> bool {
    name == wanted
        || name
            .strip_suffix(wanted)
            .is_some_and(|head| head.ends_with('_') || head.ends_with('/'))
}

/// The newest measurement of one arm.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Measured {
    /// Joints 1..7 (rad) and the gripper (m per finger; the last commanded value when the gripper
    /// has no feedback).
    pub axes: [f64; AXES],
    /// Joint velocities, rad/s (zero where the JointState has none).
    pub velocity: [f64; 7],
    /// When the arm's JointState arrived, s on the driver's clock.
    pub arrived_s: f64,
}

/// The topics of one arm and what was learned from them.
pub struct ArmLink {
    topics: ArmTopics,
    trajectory: Publisher<JointTrajectory>,
    gripper_trajectory: Option<Publisher<JointTrajectory>>,
    states: Subscription<JointState>,
    /// The gripper's JointState topic when it is not the arm's.
    gripper_states: Option<Subscription<JointState>>,
    /// The stack's names of joints 1..7, learned from the first good JointState.
    names: Option<[String; 7]>,
    gripper_name: Option<String>,
    /// The newest arm joints (positions, velocities, arrival s) and gripper opening (m).
    joints: Option<([f64; 7], [f64; 7], f64)>,
    gripper_m: Option<f64>,
}

impl ArmLink {
    /// Opens `topics` on `node`.
    pub fn open(node: &mut Ros2Node, topics: &ArmTopics) -> Result<Self> {
        let qos = system_default_qos();
        let gripper = topics.gripper.as_ref();
        Ok(Self {
            trajectory: node.publisher(&topics.joint_trajectory, type_names::JOINT_TRAJECTORY, &qos)?,
            gripper_trajectory: gripper
                .map(|g| node.publisher(&g.joint_trajectory, type_names::JOINT_TRAJECTORY, &qos))
                .transpose()?,
            states: node.subscription(&topics.joint_states, type_names::JOINT_STATE, &qos)?,
            gripper_states: gripper
                .filter(|g| g.joint_states != topics.joint_states)
                .map(|g| node.subscription(&g.joint_states, type_names::JOINT_STATE, &qos))
                .transpose()?,
            topics: topics.clone(),
            names: None,
            gripper_name: None,
            joints: None,
            gripper_m: None,
        })
    }

    /// Registers the JointState subscriptions with `registry` (readable while one waits).
    pub fn register(&mut self, registry: &mio1::Registry) -> Result<()> {
        let token = mio1::Token(0);
        registry.register(&mut self.states, token, mio1::Interest::READABLE)?;
        if let Some(g) = self.gripper_states.as_mut() {
            registry.register(g, token, mio1::Interest::READABLE)?;
        }
        Ok(())
    }

    /// The arm's JointState topic.
    pub fn state_topic(&self) -> &str {
        &self.topics.joint_states
    }

    /// Whether the gripper has a controller.
    pub fn has_gripper(&self) -> bool {
        self.topics.gripper.is_some()
    }

    /// The learned names of joints 1..7 (none before the first good JointState).
    pub fn joint_names(&self) -> Option<&[String; 7]> {
        self.names.as_ref()
    }

    /// Takes every JointState that arrived, stamped with `clock()` (s) when taken; each bad one
    /// adds a reason to `problems`.
    pub fn poll(&mut self, clock: impl Fn() -> f64, problems: &mut Vec<String>) {
        loop {
            match self.states.take() {
                Ok(Some((m, _))) => {
                    if let Err(e) = self.on_state(&m, clock(), true) {
                        problems.push(format!(
                            "JointState on {}: {e}; ignored",
                            self.topics.joint_states
                        ));
                    }
                }
                Ok(None) => break,
                Err(e) => {
                    problems.push(format!("JointState on {}: {e:?}", self.topics.joint_states));
                    break;
                }
            }
        }
        let Some(sub) = &self.gripper_states else { return };
        let mut taken = Vec::new();
        loop {
            match sub.take() {
                Ok(Some((m, _))) => taken.push(m),
                Ok(None) => break,
                Err(e) => {
                    problems.push(format!("gripper JointState: {e:?}"));
                    break;
                }
            }
        }
        for m in taken {
            if let Err(e) = self.on_state(&m, clock(), false) {
                problems.push(format!("gripper JointState: {e}; ignored"));
            }
        }
    }

    /// The newest measurement; `commanded_gripper_m` stands in for a gripper without feedback.
    pub fn measured(&self, commanded_gripper_m: f64) -> Option<Measured> {
        let (q, v, arrived_s) = self.joints?;
        let mut axes = [0.0; AXES];
        axes[..7].copy_from_slice(&q);
        axes[7] = self.gripper_m.unwrap_or(commanded_gripper_m);
        Some(Measured {
            axes,
            velocity: v,
            arrived_s,
        })
    }

    /// Checks JointState `m` and keeps its values; `arm_topic`: it came on the arm's topic (it must
    /// carry joints 1..7; the gripper's joint is taken from either).
    fn on_state(&mut self, m: &JointState, now_s: f64, arm_topic: bool) -> Result<()> {
        let n = m.name.len();
        anyhow::ensure!(
            m.position.len() == n,
            "{n} names but {} positions",
            m.position.len()
        );
        anyhow::ensure!(
            m.velocity.is_empty() || m.velocity.len() == n,
            "{n} names but {} velocities",
            m.velocity.len()
        );
        if let Some(k) =
            (0..n).find(|&k| !m.position[k].is_finite() || m.velocity.get(k).is_some_and(|v| !v.is_finite()))
        {
            anyhow::bail!(
                "joint {:?} is not finite ({}, velocity {:?})",
                m.name[k],
                m.position[k],
                m.velocity.get(k)
            );
        }
        if let Some(g) = &self.topics.gripper {
            if let Some(k) = find(&m.name, &g.joint, self.gripper_name.as_deref())? {
                self.gripper_name.get_or_insert_with(|| m.name[k].clone());
                self.gripper_m = Some(m.position[k]);
            }
        }
        if !arm_topic {
            return Ok(());
        }
        let mut q = [0.0; 7];
        let mut v = [0.0; 7];
        let mut names: [String; 7] = Default::default();
        for (j, wanted) in self.topics.joints.iter().enumerate() {
            let learned = self.names.as_ref().map(|l| l[j].as_str());
            let k = find(&m.name, wanted, learned)?
                .ok_or_else(|| anyhow::anyhow!("no joint {wanted} among {:?}", m.name))?;
            (q[j], v[j]) = (m.position[k], m.velocity.get(k).copied().unwrap_or(0.0));
            names[j] = m.name[k].clone();
        }
        self.names.get_or_insert(names);
        self.joints = Some((q, v, now_s));
        Ok(())
    }

    /// Whether every controller (arm, gripper) subscribes to its trajectory topic, matched on
    /// `node`.
    pub fn matched(&self, node: &Ros2Node) -> Result<()> {
        let check = |p: &Publisher<JointTrajectory>, topic: &str| {
            anyhow::ensure!(
                node.subscription_count(p) > 0,
                "no controller subscribes to {topic}"
            );
            Ok(())
        };
        check(&self.trajectory, &self.topics.joint_trajectory)?;
        if let (Some(p), Some(g)) = (&self.gripper_trajectory, &self.topics.gripper) {
            check(p, &g.joint_trajectory)?;
        }
        Ok(())
    }

    /// Sends `points` (time from now s, axes, axis velocities) to the arm's controller and, when it
    /// has one, the gripper's. Fails before the names are learned and while a controller's
    /// subscription is not matched on `node` (a trajectory sent then could be lost).
    pub fn send(&self, node: &Ros2Node, points: &[(f64, [f64; AXES], [f64; AXES])]) -> Result<()> {
        let names = self
            .names
            .as_ref()
            .ok_or_else(|| anyhow::anyhow!("no JointState on {} yet", self.topics.joint_states))?;
        self.matched(node)?;
        let arm = trajectory(names.to_vec(), points, 0..7);
        self.trajectory
            .publish(arm)
            .map_err(|e| anyhow::anyhow!("JointTrajectory on {}: {e:?}", self.topics.joint_trajectory))?;
        if let (Some(p), Some(g)) = (&self.gripper_trajectory, &self.topics.gripper) {
            let name = self.gripper_name.clone().unwrap_or_else(|| g.joint.clone());
            p.publish(trajectory(vec![name], points, 7..8))
                .map_err(|e| anyhow::anyhow!("JointTrajectory on {}: {e:?}", g.joint_trajectory))?;
        }
        Ok(())
    }
}

/// The index of `wanted` in `names`: the learned name if there is one, else the one name that
/// matches (two that match are an error).
fn find(names: &[String], wanted: &str, learned: Option<&str>) -> Result<Option<usize>> {
    if let Some(l) = learned {
        return Ok(names.iter().position(|n| n == l));
    }
    let mut hits = names.iter().enumerate().filter(|(_, n)| name_matches(n, wanted));
    let first = hits.next().map(|(k, _)| k);
    if let Some((_, other)) = hits.next() {
        anyhow::bail!(
            "joint {wanted} is ambiguous: {:?} and {other:?}",
            names[first.unwrap_or(0)]
        );
    }
    Ok(first)
}

/// A trajectory of the axes `axes` of `points`, starting on arrival (zero stamp).
fn trajectory(
    joint_names: Vec<String>,
    points: &[(f64, [f64; AXES], [f64; AXES])],
    axes: std::ops::Range<usize>,
) -> JointTrajectory {
    JointTrajectory {
        header: Header::default(),
        joint_names,
        points: points
            .iter()
            .map(|(t, p, v)| JointTrajectoryPoint {
                positions: p[axes.clone()].to_vec(),
                velocities: v[axes.clone()].to_vec(),
                accelerations: Vec::new(),
                effort: Vec::new(),
                time_from_start: Duration::from_secs_f64(*t),
            })
            .collect(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_match_whole_or_by_suffix() {
        assert!(name_matches("A1", "A1"));
        assert!(name_matches("lbr_A1", "A1"));
        assert!(name_matches("left/A1", "A1"));
        assert!(!name_matches("A11", "A1"));
        assert!(!name_matches("lbrA1", "A1"));
        let names: Vec<String> = ["lbr_A1", "lbr_A2"].map(String::from).to_vec();
        assert_eq!(find(&names, "A2", None).unwrap(), Some(1));
        assert_eq!(find(&names, "A3", None).unwrap(), None);
        let twice: Vec<String> = ["x_A1", "y_A1"].map(String::from).to_vec();
        assert!(find(&twice, "A1", None)
            .unwrap_err()
            .to_string()
            .contains("ambiguous"));
    }
}
