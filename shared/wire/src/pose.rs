//! Poses on the wire.

use assist_model::{rotation_angle_between, Pose};
use assist_msgs::{PoseMsg, SAME_TARGET_M, SAME_TARGET_RAD};
use nalgebra::{Quaternion, Translation3, UnitQuaternion};

/// Farther than this from the table (any coordinate of the table frame) is out of range, m: the
/// cell is a room, and such a value is a unit or frame mistake.
pub const MAX_POSITION_M: f64 = 10.0;

/// A message pose as a pose: finite, unit quaternion (within 1e-3).
pub fn pose_of(p: &PoseMsg) -> Result<Pose, String> {
    let [x, y, z, w] = p.quaternion_xyzw;
    let all = p.position_m.iter().chain(&p.quaternion_xyzw);
    if all.clone().any(|v| !v.is_finite()) {
        return Err("NaN or infinite pose".into());
    }
    if p.position_m.iter().any(|v| v.abs() > MAX_POSITION_M) {
        return Err(format!(
            "position ({:.3}, {:.3}, {:.3}) m is more than {MAX_POSITION_M} m from the table",
            p.position_m[0], p.position_m[1], p.position_m[2]
        ));
    }
    let q = Quaternion::new(w, x, y, z);
    if (q.norm() - 1.0).abs() > 1e-3 {
        return Err(format!("quaternion of norm {:.4}, not a rotation", q.norm()));
    }
    let r = UnitQuaternion::from_quaternion(q).to_rotation_matrix();
    Ok(Pose::from_parts(
        Translation3::new(p.position_m[0], p.position_m[1], p.position_m[2]),
        r,
    ))
}

/// A pose as a message.
pub fn pose_msg(p: &Pose) -> PoseMsg {
    let q = UnitQuaternion::from_rotation_matrix(&p.rotation);
    PoseMsg {
        position_m: [p.translation.x, p.translation.y, p.translation.z],
        quaternion_xyzw: [q.i, q.j, q.k, q.w],
    }
}

/// Two targets of one goal are the same target: positions within [`SAME_TARGET_M`] and, unless
/// `heading_free` (an object symmetric about its vertical axis, placed at any heading),
/// orientations within [`SAME_TARGET_RAD`] of each other (both `t_table_object`).
pub fn same_target(a: &Pose, b: &Pose, heading_free: bool) -> bool {
    (a.translation.vector - b.translation.vector).norm() < SAME_TARGET_M
        && (heading_free || rotation_angle_between(&a.rotation, &b.rotation) < SAME_TARGET_RAD)
}
