//! Gravity torques and static joint torques for external wrenches.
//!
//! # Sign convention
//! `τ = g(q) − Σₖ Jₖᵀ Fₖ` is the torque (N·m, or N for prismatic joints) each joint must exert to
//! hold the posture still, where `g(q)` is the generalised gravity (Pinocchio's
//! `computeGeneralizedGravity`, the gradient of the potential energy) and `Fₖ = [force; moment]` is
//! the wrench the environment applies to the body at frame k, world-aligned, at the frame origin
//! (a held load of mass m pulls with `F = [0, 0, −9.81·m]`, which raises τ like extra mass would).
//! For a floating base the six base entries are the wrench the base would need; the entries of the
//! other joints are exact from the bodies distal to each joint, without any support forces.

use nalgebra::Vector3;

use crate::data::Data;
use crate::kinematics::frame_placement;
use crate::model::{FrameId, JointKind, Model};
use crate::spatial::Wrench;

/// Generalised gravity g(q) into `tau` (len nq). Call after [`crate::center_of_mass`].
pub fn gravity_torques(model: &Model, data: &Data, tau: &mut [f64]) {
    assert_eq!(tau.len(), model.nq(), "torque vector has the wrong length");
    let gv = model.gravity_mps2;
    for (id, joint) in model.joints.iter().enumerate() {
        let a = data.axis_world[id];
        let m = data.subtree_mass_kg[id];
        tau[id] = match joint.kind {
            JointKind::Revolute => {
                let r = data.subtree_moment_kgm[id] - data.t_world_joint[id].translation.vector * m;
                -a.cross(&r).dot(&gv)
            }
            JointKind::Prismatic => -m * a.dot(&gv),
        };
    }
}

/// Adds `−Jᵀ F` of one wrench at a frame to `tau` (len nq). Call after forward kinematics.
pub fn add_wrench_torques(model: &Model, data: &Data, frame: FrameId, wrench: &Wrench, tau: &mut [f64]) {
    assert_eq!(tau.len(), model.nq(), "torque vector has the wrong length");
    let p = frame_placement(model, data, frame).translation.vector;
    let mut k = model.frames[frame].parent;
    while let Some(j) = k {
        let a = data.axis_world[j];
        tau[j] -= match model.joints[j].kind {
            JointKind::Revolute => {
                let r: Vector3<f64> = p - data.t_world_joint[j].translation.vector;
                a.cross(&r).dot(&wrench.force_n) + a.dot(&wrench.moment_nm)
            }
            JointKind::Prismatic => a.dot(&wrench.force_n),
        };
        k = model.joints[j].parent;
    }
}

/// Static joint torques `τ = g(q) − Σ Jᵀ F` for wrenches at frames (see the module's sign convention).
/// Call after forward kinematics and [`crate::center_of_mass`].
pub fn static_torques(model: &Model, data: &Data, wrenches: &[(FrameId, Wrench)], tau: &mut [f64]) {
    gravity_torques(model, data, tau);
    for (frame, wrench) in wrenches {
        add_wrench_torques(model, data, *frame, wrench, tau);
    }
}
