//! The loop's state out to ROS 2, for RViz or Foxglove on another PC (`assistctl ros2-out`): the
//! sensed person as `sensor_msgs/JointState` (the human model's joints), the valid intervention
//! goals' targets as `geometry_msgs/PoseArray`, the prediction's object poses per keyframe as
//! `visualization_msgs/MarkerArray` (one cylinder per object and keyframe, namespace = keyframe,
//! after a DELETEALL), all in the table frame, stamped with the data's acquisition time.

use std::path::Path;

use anyhow::{Context as _, Result};
use ros2_client::Publisher;
use serde::Deserialize;

use crate::config::DdsConfig;
use crate::messages::{
    type_names, ColorRgba, Header, JointState, Marker, MarkerArray, Point, Pose, PoseArray, Quaternion, Time,
};
use crate::node::{system_default_qos, Ros2Node};

/// Which topics, in which frame (`calibration/ros2_out.toml`).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OutputsConfig {
    /// The DDS participant.
    pub dds: DdsConfig,
    /// The frame every output is expressed in (our table frame).
    pub frame_id: String,
    /// The person's JointState topic.
    pub posture_topic: String,
    /// The goals' PoseArray topic.
    pub goals_topic: String,
    /// The prediction's MarkerArray topic.
    pub prediction_topic: String,
}

impl OutputsConfig {
    /// Reads `path`; an error names the file and the problem.
    pub fn from_file(path: &Path) -> Result<Self> {
        let text =
            std::fs::read_to_string(path).with_context(|| format!("ROS 2 outputs {}", path.display()))?;
        let c: Self = toml::from_str(&text).with_context(|| format!("ROS 2 outputs {}", path.display()))?;
        for t in [&c.posture_topic, &c.goals_topic, &c.prediction_topic] {
            crate::node::split_topic(t)?;
        }
        Ok(c)
    }
}

/// A pose as position (m) and quaternion (x, y, z, w) in the table frame.
pub type PoseXyzw = ([f64; 3], [f64; 4]);

/// The publishers.
pub struct Outputs {
    posture: Publisher<JointState>,
    goals: Publisher<PoseArray>,
    prediction: Publisher<MarkerArray>,
    frame_id: String,
    // Dropped last.
    _node: Ros2Node,
}

fn pose((p, q): &PoseXyzw) -> Pose {
    Pose {
        position: Point {
            x: p[0],
            y: p[1],
            z: p[2],
        },
        orientation: Quaternion {
            x: q[0],
            y: q[1],
            z: q[2],
            w: q[3],
        },
    }
}

impl Outputs {
    /// Joins the configured domain and opens the three topics (ROS 2 default QoS).
    pub fn open(config: &OutputsConfig) -> Result<Self> {
        let mut node = Ros2Node::new(&config.dds)?;
        let qos = system_default_qos();
        Ok(Self {
            posture: node.publisher(&config.posture_topic, type_names::JOINT_STATE, &qos)?,
            goals: node.publisher(&config.goals_topic, type_names::POSE_ARRAY, &qos)?,
            prediction: node.publisher(&config.prediction_topic, type_names::MARKER_ARRAY, &qos)?,
            frame_id: config.frame_id.clone(),
            _node: node,
        })
    }

    fn header(&self, stamp_ns: u64) -> Header {
        Header {
            stamp: Time::from_unix_ns(stamp_ns),
            frame_id: self.frame_id.clone(),
        }
    }

    /// The person: joint `names` (the human model's, in q order) at `q` (rad, m), acquired at
    /// `stamp_ns`.
    pub fn posture(&self, names: &[String], q: &[f64], stamp_ns: u64) -> Result<()> {
        anyhow::ensure!(
            names.len() == q.len(),
            "{} joint names for {} values",
            names.len(),
            q.len()
        );
        let m = JointState {
            header: self.header(stamp_ns),
            name: names.to_vec(),
            position: q.to_vec(),
            velocity: Vec::new(),
            effort: Vec::new(),
        };
        self.posture
            .publish(m)
            .map_err(|e| anyhow::anyhow!("JointState: {e:?}"))
    }

    /// The goals' targets.
    pub fn goals(&self, targets: &[PoseXyzw], stamp_ns: u64) -> Result<()> {
        let m = PoseArray {
            header: self.header(stamp_ns),
            poses: targets.iter().map(pose).collect(),
        };
        self.goals
            .publish(m)
            .map_err(|e| anyhow::anyhow!("PoseArray: {e:?}"))
    }

    /// The predicted keyframes: (name, the objects' poses), colours by keyframe.
    pub fn prediction(&self, keyframes: &[(String, Vec<PoseXyzw>)], stamp_ns: u64) -> Result<()> {
        let header = self.header(stamp_ns);
        let mut markers = vec![Marker {
            header: header.clone(),
            action: 3,
            ..Default::default()
        }];
        for (k, (name, objects)) in keyframes.iter().enumerate() {
            let hue = k as f32 / keyframes.len().max(1) as f32;
            for (o, p) in objects.iter().enumerate() {
                markers.push(Marker {
                    header: header.clone(),
                    ns: name.clone(),
                    id: o as i32,
                    kind: 3,
                    action: 0,
                    pose: pose(p),
                    scale: Point {
                        x: 0.07,
                        y: 0.07,
                        z: 0.12,
                    },
                    color: ColorRgba {
                        r: 1.0 - hue,
                        g: 0.4,
                        b: hue,
                        a: 0.6,
                    },
                    ..Default::default()
                });
            }
        }
        self.prediction
            .publish(MarkerArray { markers })
            .map_err(|e| anyhow::anyhow!("MarkerArray: {e:?}"))
    }
}
