//! Checks of the daemon's inputs: schema version, counts, names, finite values, unit quaternions.
//! Each rejection has a kind, so that the daemon logs the first of each kind and counts the rest.

use assist_model::Pose;
use assist_msgs::{HumanPosture, ObjectPoses, PoseMsg, MAX_OBJECTS, SCHEMA_VERSION};
use assist_scenario::Scenario;
use nalgebra::{Quaternion, Translation3, UnitQuaternion};

/// Why an input was rejected: a kind (logged once) and the message.
#[derive(Debug, Clone, PartialEq)]
pub struct Rejection {
    /// Kind of problem: `schema`, `count`, `name`, `unknown object`, `pose`, `joint count`, `nan`.
    pub kind: &'static str,
    /// What exactly.
    pub message: String,
}

fn reject(kind: &'static str, message: String) -> Rejection {
    Rejection { kind, message }
}

/// The object poses of a detector message, checked against the scenario.
pub fn check_object_poses(
    msg: &ObjectPoses,
    scn: &Scenario,
) -> std::result::Result<Vec<(usize, Pose)>, Rejection> {
    if msg.header.schema_version != SCHEMA_VERSION {
        return Err(reject(
            "schema",
            format!(
                "ObjectPoses seq {}: schema version {} (expected {SCHEMA_VERSION})",
                msg.header.seq, msg.header.schema_version
            ),
        ));
    }
    if msg.count as usize > MAX_OBJECTS {
        return Err(reject(
            "count",
            format!(
                "ObjectPoses seq {}: count {} > {MAX_OBJECTS}",
                msg.header.seq, msg.count
            ),
        ));
    }
    let mut out = Vec::new();
    for o in &msg.objects[..msg.count as usize] {
        let name = o.name.as_str().ok_or_else(|| {
            reject(
                "name",
                format!("ObjectPoses seq {}: a name is not UTF-8", msg.header.seq),
            )
        })?;
        let Some(index) = scn.names.iter().position(|n| n == name) else {
            return Err(reject(
                "unknown object",
                format!("ObjectPoses seq {}: unknown object \"{name}\"", msg.header.seq),
            ));
        };
        let pose = pose_of(&o.pose)
            .map_err(|e| reject("pose", format!("ObjectPoses seq {}, {name}: {e}", msg.header.seq)))?;
        out.push((index, pose));
    }
    Ok(out)
}

/// The human configuration of a posture message, checked against the model size.
pub fn check_posture(msg: &HumanPosture, nq: usize) -> std::result::Result<Vec<f64>, Rejection> {
    if msg.header.schema_version != SCHEMA_VERSION {
        return Err(reject(
            "schema",
            format!(
                "HumanPosture seq {}: schema version {} (expected {SCHEMA_VERSION})",
                msg.header.seq, msg.header.schema_version
            ),
        ));
    }
    if msg.nq as usize != nq {
        return Err(reject(
            "joint count",
            format!(
                "HumanPosture seq {}: {} joints, the model has {nq}",
                msg.header.seq, msg.nq
            ),
        ));
    }
    let q = msg.q[..nq].to_vec();
    if q.iter().any(|v| !v.is_finite()) {
        return Err(reject(
            "nan",
            format!("HumanPosture seq {}: NaN or infinite joint value", msg.header.seq),
        ));
    }
    Ok(q)
}

fn pose_of(p: &PoseMsg) -> std::result::Result<Pose, String> {
    let [x, y, z, w] = p.quaternion_xyzw;
    let all = p.position_m.iter().chain(&p.quaternion_xyzw);
    if all.clone().any(|v| !v.is_finite()) {
        return Err("NaN or infinite pose".into());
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

#[cfg(test)]
mod tests {
    use super::*;
    use assist_msgs::{Header, Name, Payload};
    use std::path::Path;

    fn scenario() -> Scenario {
        let cal = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../calibration");
        Scenario::load(cal.join("scenarios/linear_pour.toml"), &cal).unwrap()
    }

    fn good(scn: &Scenario) -> ObjectPoses {
        let mut m = ObjectPoses::zeroed();
        m.header = Header::new(1, 1);
        m.count = 1;
        m.objects[0].name = Name::new(&scn.names[1]);
        m.objects[0].pose = pose_msg(&scn.measured_objects[1]);
        m
    }

    #[test]
    fn object_poses_are_checked() {
        let scn = scenario();
        let ok = check_object_poses(&good(&scn), &scn).unwrap();
        assert_eq!(ok.len(), 1);
        assert_eq!(ok[0].0, 1);
        let kind = |m: ObjectPoses| check_object_poses(&m, &scn).unwrap_err().kind;
        let mut m = good(&scn);
        m.header.schema_version = 7;
        assert_eq!(kind(m), "schema");
        let mut m = good(&scn);
        m.count = 99;
        assert_eq!(kind(m), "count");
        let mut m = good(&scn);
        m.objects[0].name = Name::new("teapot");
        assert_eq!(kind(m), "unknown object");
        let mut m = good(&scn);
        m.objects[0].pose.quaternion_xyzw = [0.0, 0.0, 0.5, 0.5];
        assert_eq!(kind(m), "pose");
        let mut m = good(&scn);
        m.objects[0].pose.position_m[2] = f64::NAN;
        assert_eq!(kind(m), "pose");
    }

    #[test]
    fn postures_are_checked() {
        let mut m = HumanPosture::zeroed();
        m.header = Header::new(1, 1);
        m.nq = 47;
        assert_eq!(check_posture(&m, 47).unwrap().len(), 47);
        assert_eq!(check_posture(&m, 41).unwrap_err().kind, "joint count");
        m.q[3] = f64::INFINITY;
        assert_eq!(check_posture(&m, 47).unwrap_err().kind, "nan");
        m.header.schema_version = 0;
        assert_eq!(check_posture(&m, 47).unwrap_err().kind, "schema");
    }
}
