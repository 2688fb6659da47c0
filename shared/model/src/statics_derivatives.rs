//! Derivatives of the static torques, `∂τ/∂q` for `τ = g(q) − Σ Jᵀ F` (see [`crate::static_torques`]),
//! for the analytic gradients of the ergonomic costs (static effort, spine loading).
//!
//! Uses the subtree sums of [`crate::center_of_mass`]: a rate of joint k moves every point x of its
//! subtree by `a_k × (x − o_k)` (revolute) or `a_k` (prismatic), and turns every direction u there by
//! `a_k × u`. The external wrenches are fixed in the world.

use nalgebra::{DMatrix, Vector3};

use crate::data::Data;
use crate::kinematics::frame_placement;
use crate::model::{FrameId, JointId, JointKind, Model};
use crate::spatial::Wrench;

/// Velocity of the world point `x` (moved by joint k) for a unit rate of k.
#[inline]
fn point_rate(model: &Model, data: &Data, k: JointId, x: &Vector3<f64>) -> Vector3<f64> {
    match model.joints[k].kind {
        JointKind::Revolute => data.axis_world[k].cross(&(x - data.t_world_joint[k].translation.vector)),
        JointKind::Prismatic => data.axis_world[k],
    }
}

/// Rate of a world direction `u` (moved by joint k) for a unit rate of k.
#[inline]
fn direction_rate(model: &Model, data: &Data, k: JointId, u: &Vector3<f64>) -> Vector3<f64> {
    match model.joints[k].kind {
        JointKind::Revolute => data.axis_world[k].cross(u),
        JointKind::Prismatic => Vector3::zeros(),
    }
}

/// Rate of the first mass moment of j's subtree, `h_j = Σ m c`, for a unit rate of joint k.
fn subtree_moment_rate(model: &Model, data: &Data, j: JointId, k: JointId) -> Vector3<f64> {
    // The part of j's subtree that k moves: all of it if k is an ancestor of j, else k's own subtree.
    let moved = if model.is_ancestor_or_self(k, j) {
        j
    } else if model.is_ancestor_or_self(j, k) {
        k
    } else {
        return Vector3::zeros();
    };
    let m = data.subtree_mass_kg[moved];
    match model.joints[k].kind {
        JointKind::Revolute => data.axis_world[k]
            .cross(&(data.subtree_moment_kgm[moved] - data.t_world_joint[k].translation.vector * m)),
        JointKind::Prismatic => data.axis_world[k] * m,
    }
}

/// `∂g/∂q` of the generalised gravity into `out` (nq×nq, row j = torque, column k = joint).
/// Call after forward kinematics and [`crate::center_of_mass`].
pub fn gravity_torque_derivatives(model: &Model, data: &Data, out: &mut DMatrix<f64>) {
    let n = model.nq();
    assert_eq!(out.shape(), (n, n), "derivative matrix has the wrong shape");
    let gv = model.gravity_mps2;
    for j in 0..n {
        let a = data.axis_world[j];
        let o = data.t_world_joint[j].translation.vector;
        let m = data.subtree_mass_kg[j];
        let r = data.subtree_moment_kgm[j] - o * m;
        for k in 0..n {
            let strict_ancestor = k != j && model.is_ancestor_or_self(k, j);
            let da = if strict_ancestor {
                direction_rate(model, data, k, &a)
            } else {
                Vector3::zeros()
            };
            out[(j, k)] = match model.joints[j].kind {
                JointKind::Revolute => {
                    let do_ = if strict_ancestor {
                        point_rate(model, data, k, &o)
                    } else {
                        Vector3::zeros()
                    };
                    let dr = subtree_moment_rate(model, data, j, k) - do_ * m;
                    -gv.dot(&(da.cross(&r) + a.cross(&dr)))
                }
                JointKind::Prismatic => -m * gv.dot(&da),
            };
        }
    }
}

/// Adds `∂(−Jᵀ F)/∂q` of one wrench at a frame to `out` (nq×nq). Call after forward kinematics.
pub fn add_wrench_torque_derivatives(
    model: &Model,
    data: &Data,
    frame: FrameId,
    wrench: &Wrench,
    out: &mut DMatrix<f64>,
) {
    let p = frame_placement(model, data, frame).translation.vector;
    let (f, nm) = (wrench.force_n, wrench.moment_nm);
    let mut jj = model.frames[frame].parent;
    while let Some(j) = jj {
        let a = data.axis_world[j];
        let o = data.t_world_joint[j].translation.vector;
        let mut kk = model.frames[frame].parent;
        while let Some(k) = kk {
            let strict_ancestor = k < j;
            let da = if strict_ancestor {
                direction_rate(model, data, k, &a)
            } else {
                Vector3::zeros()
            };
            out[(j, k)] -= match model.joints[j].kind {
                JointKind::Revolute => {
                    let do_ = if strict_ancestor {
                        point_rate(model, data, k, &o)
                    } else {
                        Vector3::zeros()
                    };
                    let dp = point_rate(model, data, k, &p);
                    (da.cross(&(p - o)) + a.cross(&(dp - do_))).dot(&f) + da.dot(&nm)
                }
                JointKind::Prismatic => da.dot(&f),
            };
            kk = model.joints[k].parent;
        }
        jj = model.joints[j].parent;
    }
}

/// `∂τ/∂q` of [`crate::static_torques`] into `out` (nq×nq).
/// Call after forward kinematics and [`crate::center_of_mass`].
pub fn static_torque_derivatives(
    model: &Model,
    data: &Data,
    wrenches: &[(FrameId, Wrench)],
    out: &mut DMatrix<f64>,
) {
    gravity_torque_derivatives(model, data, out);
    for (frame, wrench) in wrenches {
        add_wrench_torque_derivatives(model, data, *frame, wrench, out);
    }
}
