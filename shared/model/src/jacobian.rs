//! Geometric Jacobians, world-aligned (Pinocchio's LOCAL_WORLD_ALIGNED): rows `[v; ω]`, the linear
//! velocity of a point (m/s per unit q̇) and the angular velocity of its body (rad/s), world axes.

use nalgebra::{Matrix6xX, Point3};

use crate::data::Data;
use crate::model::{FrameId, JointId, JointKind, Model};

/// Jacobian of a point `p_world_m` rigidly attached to the body of `joint` (or the root if `None`).
/// Columns of joints that do not move the point are zero. Call after forward kinematics.
pub fn point_jacobian(
    model: &Model,
    data: &Data,
    joint: Option<JointId>,
    p_world_m: &Point3<f64>,
    jacobian: &mut Matrix6xX<f64>,
) {
    assert_eq!(
        jacobian.ncols(),
        model.nq(),
        "Jacobian has the wrong number of columns"
    );
    jacobian.fill(0.0);
    let mut k = joint;
    while let Some(j) = k {
        let a = data.axis_world[j];
        let mut col = jacobian.column_mut(j);
        match model.joints[j].kind {
            JointKind::Revolute => {
                let r = p_world_m.coords - data.t_world_joint[j].translation.vector;
                let v = a.cross(&r);
                col.fixed_rows_mut::<3>(0).copy_from(&v);
                col.fixed_rows_mut::<3>(3).copy_from(&a);
            }
            JointKind::Prismatic => col.fixed_rows_mut::<3>(0).copy_from(&a),
        }
        k = model.joints[j].parent;
    }
}

/// Jacobian of a frame, reference point at the frame origin, world-aligned. Call after forward kinematics.
pub fn frame_jacobian(model: &Model, data: &Data, frame: FrameId, jacobian: &mut Matrix6xX<f64>) {
    let p = crate::kinematics::frame_placement(model, data, frame)
        .translation
        .vector;
    point_jacobian(
        model,
        data,
        model.frames[frame].parent,
        &Point3::from(p),
        jacobian,
    );
}
