//! Forward kinematics: joint and frame placements in the world.

use nalgebra::{Point3, Rotation3, Translation3, Vector3};

use crate::data::Data;
use crate::error::Result;
use crate::model::{FrameId, JointId, JointKind, Model};
use crate::spatial::{rotation_about, Pose};

/// Places every joint frame for configuration `q` (rad / m), with the root at the world origin.
/// Fills `t_world_joint` and `axis_world`. Checks q's length and finiteness; never allocates.
pub fn forward_kinematics(model: &Model, data: &mut Data, q: &[f64]) -> Result<()> {
    forward_kinematics_with_base(model, data, &Pose::identity(), q)
}

/// As [`forward_kinematics`], with the root link placed at `t_world_root`.
pub fn forward_kinematics_with_base(
    model: &Model,
    data: &mut Data,
    t_world_root: &Pose,
    q: &[f64],
) -> Result<()> {
    model.check_configuration(q)?;
    data.t_world_root = *t_world_root;
    place_joints(model, data, q, 0..model.nq());
    Ok(())
}

/// As [`forward_kinematics_with_base`] for the subtree of joint `first` only (joints
/// `first..subtree_end`: an arm and its fingers): for a `q` that differs from the one of the last
/// full forward kinematics in that subtree alone. The other joints' placements, the root's and
/// every placement above `first` must be current (`t_world_root` is the root's placement then);
/// the subtree's placements come out exactly as a full pass computes them. Checks q's length and
/// finiteness; never allocates.
pub fn forward_kinematics_subtree(model: &Model, data: &mut Data, q: &[f64], first: JointId) -> Result<()> {
    model.check_configuration(q)?;
    place_joints(model, data, q, first..model.joints[first].subtree_end);
    Ok(())
}

/// Places `joints` (parents before children) from their parents' placements.
fn place_joints(model: &Model, data: &mut Data, q: &[f64], joints: std::ops::Range<JointId>) {
    for id in joints {
        let joint = &model.joints[id];
        let t_world_parent = match joint.parent {
            Some(p) => data.t_world_joint[p],
            None => data.t_world_root,
        };
        let motion = match joint.kind {
            JointKind::Revolute => {
                Pose::from_parts(Translation3::identity(), rotation_about(&joint.axis, q[id]))
            }
            JointKind::Prismatic => {
                Pose::from_parts(Translation3::from(joint.axis * q[id]), Rotation3::identity())
            }
        };
        let t = t_world_parent * joint.t_parent_joint * motion;
        data.axis_world[id] = t.rotation * joint.axis;
        data.t_world_joint[id] = t;
    }
}

/// World pose of every frame from the joint placements (call after forward kinematics).
pub fn update_frame_placements(model: &Model, data: &mut Data) {
    for fid in 0..model.frames.len() {
        data.t_world_frame[fid] = frame_placement(model, data, fid);
    }
}

/// World pose of one frame from the joint placements (call after forward kinematics).
#[inline]
pub fn frame_placement(model: &Model, data: &Data, frame: FrameId) -> Pose {
    let f = &model.frames[frame];
    match f.parent {
        Some(j) => data.t_world_joint[j] * f.t_joint_frame,
        None => data.t_world_root * f.t_joint_frame,
    }
}

/// World position of a point given in a frame's coordinates (call after forward kinematics).
#[inline]
pub fn point_in_world(model: &Model, data: &Data, frame: FrameId, p_frame_m: &Point3<f64>) -> Point3<f64> {
    frame_placement(model, data, frame) * p_frame_m
}

/// The stick figure of a model (world frame, m; call after forward kinematics): one segment from
/// each joint to its parent joint and from each frame to the joint that carries it, without the
/// zero-length ones (coincident joints of a floating base or a spherical joint).
pub fn stick_figure(model: &Model, data: &Data) -> Vec<[Vector3<f64>; 2]> {
    let mut out = Vec::new();
    for (j, joint) in model.joints.iter().enumerate() {
        if let Some(p) = joint.parent {
            out.push([
                data.t_world_joint[p].translation.vector,
                data.t_world_joint[j].translation.vector,
            ]);
        }
    }
    for (f, frame) in model.frames.iter().enumerate() {
        if let Some(j) = frame.parent {
            out.push([
                data.t_world_joint[j].translation.vector,
                frame_placement(model, data, f).translation.vector,
            ]);
        }
    }
    out.retain(|[a, b]| (a - b).norm() > 1e-6);
    out
}
