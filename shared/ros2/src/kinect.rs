//! The Azure Kinect ROS driver's body tracking (microsoft/Azure_Kinect_ROS_Driver,
//! `k4a_ros_device_node` with `body_tracking_enabled:=true`) as a source of Kinect frames: one
//! `visualization_msgs/MarkerArray` per body frame on `/body_tracking_data`, 32 sphere markers per
//! body with `id = body_id × 100 + joint` (joints as `k4abt_joint_id_t`), positions in metres and
//! joint orientations in the depth camera's frame (`depth_camera_link`: the SDK's depth camera
//! coordinates, x right, y down, z forward), stamped with the capture time. An empty array: no
//! body. Confidences are not on the wire.

use std::os::fd::{AsRawFd, RawFd};
use std::path::Path;

use anyhow::{Context as _, Result};
use assist_skeleton::joints::JOINT_COUNT;
use assist_skeleton::recording::{Body, Frame};
use nalgebra::{Quaternion, Vector3};
use ros2_client::dds::rustdds::mio1;
use ros2_client::Subscription;
use serde::Deserialize;

use crate::config::DdsConfig;
use crate::messages::{type_names, MarkerArray};
use crate::node::{system_default_qos, Ros2Node};

/// The body tracking input's configuration (`calibration/kinect_ros2.toml`).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BodyTrackingConfig {
    /// The DDS participant (the Kinect PC's domain).
    pub dds: DdsConfig,
    /// The driver's topic (full name), `/body_tracking_data` by default.
    pub topic: String,
    /// Largest number of bodies in one array (the SDK tracks up to 6).
    pub max_bodies: usize,
}

impl BodyTrackingConfig {
    /// Reads `path`; an error names the file and the problem.
    pub fn from_file(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path)
            .with_context(|| format!("body tracking configuration {}", path.display()))?;
        let c: Self = toml::from_str(&text)
            .with_context(|| format!("body tracking configuration {}", path.display()))?;
        crate::node::split_topic(&c.topic)?;
        anyhow::ensure!(c.max_bodies > 0, "{}: max_bodies must be > 0", path.display());
        Ok(c)
    }
}

/// The frame of MarkerArray `m` (`index`: its number in the stream); `Ok(None)` for an empty array
/// (nobody tracked). An error says what is wrong: a marker id that is not body × 100 + joint 0..31,
/// a joint twice or missing, a non-finite position, a marker that is not "add", too many bodies.
pub fn frame_from_markers(m: &MarkerArray, index: usize, max_bodies: usize) -> Result<Option<Frame>> {
    if m.markers.is_empty() {
        return Ok(None);
    }
    let mut bodies: Vec<(Body, [bool; JOINT_COUNT])> = Vec::new();
    for marker in &m.markers {
        anyhow::ensure!(
            marker.action == 0,
            "marker {} has action {}, not add (0)",
            marker.id,
            marker.action
        );
        anyhow::ensure!(marker.id >= 0, "marker id {} is negative", marker.id);
        let (id, joint) = ((marker.id / 100) as u32, (marker.id % 100) as usize);
        anyhow::ensure!(
            joint < JOINT_COUNT,
            "marker {}: joint {joint} is not one of 0..{JOINT_COUNT}",
            marker.id
        );
        let p = marker.pose.position;
        let o = marker.pose.orientation;
        anyhow::ensure!(
            [p.x, p.y, p.z, o.w, o.x, o.y, o.z].iter().all(|v| v.is_finite()),
            "body {id}, joint {joint}: not finite"
        );
        let k = match bodies.iter().position(|(b, _)| b.id == id) {
            Some(k) => k,
            None => {
                anyhow::ensure!(bodies.len() < max_bodies, "more than {max_bodies} bodies");
                bodies.push((
                    Body {
                        id,
                        positions_m: [Vector3::zeros(); JOINT_COUNT],
                        orientations: Some([Quaternion::identity(); JOINT_COUNT]),
                        confidences: None,
                    },
                    [false; JOINT_COUNT],
                ));
                bodies.len() - 1
            }
        };
        let (body, seen) = &mut bodies[k];
        anyhow::ensure!(!seen[joint], "body {id}: joint {joint} twice");
        seen[joint] = true;
        body.positions_m[joint] = Vector3::new(p.x, p.y, p.z);
        if let Some(q) = body.orientations.as_mut() {
            q[joint] = Quaternion::new(o.w, o.x, o.y, o.z);
        }
    }
    for (b, seen) in &bodies {
        let n = seen.iter().filter(|s| **s).count();
        anyhow::ensure!(
            n == JOINT_COUNT,
            "body {} has {n} joints, not {JOINT_COUNT}",
            b.id
        );
    }
    let stamp = m.markers[0].header.stamp;
    Ok(Some(Frame {
        index,
        timestamp_us: stamp.unix_ns() / 1000,
        bodies: bodies.into_iter().map(|(b, _)| b).collect(),
    }))
}

/// The subscription to the driver's topic, with a descriptor that is readable while arrays wait
/// (for a WaitSet): a mio poll the subscription is registered with.
pub struct BodyTrackingInput {
    poll: mio1::Poll,
    events: mio1::Events,
    subscription: Subscription<MarkerArray>,
    config: BodyTrackingConfig,
    taken: usize,
    // Dropped last.
    _node: Ros2Node,
}

impl BodyTrackingInput {
    /// Joins the configured domain and subscribes (reliable, keep last 10: the driver's QoS).
    pub fn open(config: &BodyTrackingConfig) -> Result<Self> {
        let mut node = Ros2Node::new(&config.dds)?;
        let mut subscription =
            node.subscription(&config.topic, type_names::MARKER_ARRAY, &system_default_qos())?;
        let poll = mio1::Poll::new()?;
        poll.registry()
            .register(&mut subscription, mio1::Token(0), mio1::Interest::READABLE)?;
        Ok(Self {
            poll,
            events: mio1::Events::with_capacity(4),
            subscription,
            config: config.clone(),
            taken: 0,
            _node: node,
        })
    }

    /// The topic.
    pub fn topic(&self) -> &str {
        &self.config.topic
    }

    /// Every array that arrived, each as its frame (`None`: nobody tracked) or why it is refused.
    pub fn take(&mut self) -> Vec<Result<Option<Frame>>> {
        // Clears the descriptor's readiness; the arrays are then taken until none is left.
        let _ = self.poll.poll(&mut self.events, Some(std::time::Duration::ZERO));
        let mut out = Vec::new();
        loop {
            match self.subscription.take() {
                Ok(Some((m, _))) => {
                    self.taken += 1;
                    out.push(frame_from_markers(&m, self.taken, self.config.max_bodies));
                }
                Ok(None) => break,
                Err(e) => {
                    out.push(Err(anyhow::anyhow!("reading {}: {e:?}", self.config.topic)));
                    break;
                }
            }
        }
        out
    }
}

impl AsRawFd for BodyTrackingInput {
    fn as_raw_fd(&self) -> RawFd {
        self.poll.as_raw_fd()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::messages::{Marker, Pose, Quaternion as Q, Time};

    fn body_markers(body: i32, joints: std::ops::Range<i32>) -> Vec<Marker> {
        joints
            .map(|j| {
                let mut m = Marker {
                    id: body * 100 + j,
                    kind: 2,
                    ..Default::default()
                };
                m.header.stamp = Time {
                    sec: 10,
                    nanosec: 500_000,
                };
                m.pose = Pose {
                    position: crate::messages::Point {
                        x: 0.01 * f64::from(j),
                        y: 0.0,
                        z: 2.0,
                    },
                    orientation: Q {
                        w: 1.0,
                        ..Default::default()
                    },
                };
                m
            })
            .collect()
    }

    #[test]
    fn ids_decode_into_bodies_and_joints() {
        let mut markers = body_markers(1, 0..32);
        markers.extend(body_markers(3, 0..32));
        let f = frame_from_markers(&MarkerArray { markers }, 5, 6)
            .unwrap()
            .unwrap();
        assert_eq!(f.bodies.len(), 2);
        assert_eq!((f.bodies[0].id, f.bodies[1].id), (1, 3));
        assert!((f.bodies[1].positions_m[31].x - 0.31).abs() < 1e-12);
        assert_eq!(f.timestamp_us, 10_000_500);
        assert!(frame_from_markers(&MarkerArray::default(), 6, 6)
            .unwrap()
            .is_none());
    }

    #[test]
    fn wrong_arrays_say_what_is_wrong() {
        let e = |markers: Vec<Marker>| {
            frame_from_markers(&MarkerArray { markers }, 1, 1)
                .unwrap_err()
                .to_string()
        };
        assert!(e(body_markers(1, 0..31)).contains("has 31 joints"));
        let mut twice = body_markers(1, 0..32);
        twice.push(body_markers(1, 4..5).remove(0));
        assert!(e(twice).contains("joint 4 twice"));
        let mut nan = body_markers(1, 0..32);
        nan[7].pose.position.y = f64::NAN;
        assert!(e(nan).contains("not finite"));
        let mut far = body_markers(1, 0..32);
        far[0].id = 150;
        assert!(e(far).contains("joint 50"));
        let mut two = body_markers(1, 0..32);
        two.extend(body_markers(2, 0..32));
        assert!(e(two).contains("more than 1 bodies"));
    }
}
