//! One frame tree rooted at `table`: every URDF link of a model becomes a frame
//! `{prefix}/{link}` (the prefix names the body: `human`, `robot`, an object's name), hung from
//! the link that carries its joint's parent (the root link from `table`). A transform is the
//! child link's pose in its parent link, from our forward kinematics, so the tree is the one the
//! solver computes with, whatever the URDF layer of a viewer makes of the same files.

use assist_model::{frame_placement, Data, FrameId, FrameKind, Model};
use foxglove::messages::{FrameTransform, Timestamp};

use crate::convert::{quaternion, vector};

/// The root of the tree: the table frame of the whole system.
pub const ROOT_FRAME: &str = "table";

/// A link of a body: its frame in the model and the link it hangs from.
#[derive(Debug, Clone)]
struct Link {
    frame: FrameId,
    /// `{prefix}/{link}`.
    name: String,
    /// Index into [`BodyFrames::links`] of its parent; `None`: [`ROOT_FRAME`].
    parent: Option<usize>,
}

/// The frames of one body (immutable, built once per model).
#[derive(Debug, Clone)]
pub struct BodyFrames {
    /// The frame prefix (`human`, `robot`, `glass`, …).
    pub prefix: String,
    links: Vec<Link>,
}

impl BodyFrames {
    /// The links of `model` under `prefix`: a link hangs from the first link of its own body (the
    /// body its joint moves), the first link of a body from the first link of the nearest
    /// ancestor body that has one, and the first link of the root body from [`ROOT_FRAME`].
    pub fn new(model: &Model, prefix: &str) -> Self {
        let mut links: Vec<Link> = model
            .frames
            .iter()
            .enumerate()
            .filter(|(_, f)| f.kind == FrameKind::Link)
            .map(|(i, f)| Link {
                frame: i,
                name: format!("{prefix}/{}", f.name),
                parent: None,
            })
            .collect();
        let first_of_joint = |joint: Option<usize>, links: &[Link]| {
            links.iter().position(|l| model.frames[l.frame].parent == joint)
        };
        for i in 0..links.len() {
            let mut joint = model.frames[links[i].frame].parent;
            // Another link on the same body first, then the bodies of the ancestor joints.
            let parent = loop {
                match first_of_joint(joint, &links) {
                    Some(l) if l != i => break Some(l),
                    _ => match joint {
                        Some(j) => joint = model.joints[j].parent,
                        None => break None,
                    },
                }
            };
            links[i].parent = parent;
        }
        Self {
            prefix: prefix.to_owned(),
            links,
        }
    }

    /// The frame names, `{prefix}/{link}`, in model order.
    pub fn names(&self) -> impl Iterator<Item = &str> {
        self.links.iter().map(|l| l.name.as_str())
    }

    /// Appends the transform of every link (child in parent, m) to `out`, from `data` after
    /// forward kinematics with the body's root placed in the table frame.
    pub fn transforms(&self, model: &Model, data: &Data, stamp: Timestamp, out: &mut Vec<FrameTransform>) {
        self.transforms_under("", model, data, stamp, out);
    }

    /// As [`Self::transforms`] with every frame name (but the root's) prefixed by `under` (a
    /// predicted keyframe's copy of the body: `keyframe/pour/` + `human/r_hand`).
    pub fn transforms_under(
        &self,
        under: &str,
        model: &Model,
        data: &Data,
        stamp: Timestamp,
        out: &mut Vec<FrameTransform>,
    ) {
        for l in &self.links {
            let t_table_link = frame_placement(model, data, l.frame);
            let (parent, t_parent_link) = match l.parent {
                Some(p) => {
                    let parent = &self.links[p];
                    let t_table_parent = frame_placement(model, data, parent.frame);
                    (
                        format!("{under}{}", parent.name),
                        t_table_parent.inverse() * t_table_link,
                    )
                }
                None => (ROOT_FRAME.to_owned(), t_table_link),
            };
            out.push(FrameTransform {
                timestamp: Some(stamp),
                parent_frame_id: parent,
                child_frame_id: format!("{under}{}", l.name),
                translation: Some(vector(&t_parent_link.translation.vector)),
                rotation: Some(quaternion(&t_parent_link)),
            });
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use assist_model::{forward_kinematics, load_urdf_str, RootJoint};
    use std::collections::HashMap;

    const ARM: &str = r#"<robot name="arm">
      <link name="base"/><link name="upper"/><link name="lower"/><link name="tool"/>
      <joint name="shoulder" type="revolute"><parent link="base"/><child link="upper"/>
        <origin xyz="0 0 0.1"/><axis xyz="0 1 0"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
      <joint name="elbow" type="revolute"><parent link="upper"/><child link="lower"/>
        <origin xyz="0 0 0.3"/><axis xyz="0 1 0"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
      <joint name="tool_mount" type="fixed"><parent link="lower"/><child link="tool"/>
        <origin xyz="0 0 0.2"/></joint>
    </robot>"#;

    /// Composing the transforms from the root reproduces each link's pose from forward kinematics,
    /// and every frame has one parent on a path to `table`.
    #[test]
    fn the_transforms_compose_to_the_kinematics() {
        let model = load_urdf_str(ARM, "arm.urdf", RootJoint::Fixed).unwrap();
        let frames = BodyFrames::new(&model, "arm");
        let mut data = Data::new(&model);
        forward_kinematics(&model, &mut data, &[0.4, -0.9]).unwrap();
        let mut out = Vec::new();
        frames.transforms(&model, &data, Timestamp::new(1, 0), &mut out);
        let parent: HashMap<&str, &FrameTransform> =
            out.iter().map(|t| (t.child_frame_id.as_str(), t)).collect();
        assert_eq!(parent.len(), 4);
        for link in ["base", "upper", "lower", "tool"] {
            let mut name = format!("arm/{link}");
            let mut pose = assist_model::Pose::identity();
            let mut depth = 0;
            while name != ROOT_FRAME {
                let t = parent[name.as_str()];
                let v = t.translation.unwrap();
                let q = t.rotation.unwrap();
                let r =
                    nalgebra::UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(q.w, q.x, q.y, q.z));
                let step = assist_model::Pose::from_parts(
                    nalgebra::Translation3::new(v.x, v.y, v.z),
                    r.to_rotation_matrix(),
                );
                pose = step * pose;
                name = t.parent_frame_id.clone();
                depth += 1;
                assert!(depth < 10, "a cycle at {name}");
            }
            let fk = frame_placement(&model, &data, model.frame_id(link).unwrap());
            assert!(
                (pose.translation.vector - fk.translation.vector).norm() < 1e-12,
                "{link}"
            );
            assert!(
                (pose.rotation.matrix() - fk.rotation.matrix()).norm() < 1e-12,
                "{link}"
            );
        }
        assert_eq!(parent["arm/base"].parent_frame_id, ROOT_FRAME);
        assert_eq!(parent["arm/lower"].parent_frame_id, "arm/upper");
        assert_eq!(parent["arm/tool"].parent_frame_id, "arm/lower");
    }
}
