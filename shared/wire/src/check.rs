//! Checks of what the daemons receive: schema version, counts, names (the receiver's object names,
//! in its order), finite values, unit quaternions. Each rejection has a kind, so that a daemon logs
//! the first of each kind and counts the rest.

use assist_model::Pose;
pub use assist_msgs::Rejection;
use assist_msgs::{
    HumanPosture, InterventionGoals, ObjectPoses, Prediction, RobotState, MAX_GOALS, MAX_KEYFRAMES,
    MAX_OBJECTS, MAX_REJECTED_GOALS, MAX_ROBOT_JOINTS, SCHEMA_VERSION,
};

use crate::pose::pose_of;

/// A joint value (m for a floating base's position, rad for an angle) beyond this is out of range:
/// no base stands 10 m from the table, no joint turns 10 rad.
pub const MAX_JOINT_VALUE: f64 = 10.0;

/// Every value finite and within ±[`MAX_JOINT_VALUE`].
fn in_range(q: &[f64]) -> bool {
    q.iter().all(|v| v.is_finite() && v.abs() <= MAX_JOINT_VALUE)
}

fn reject(kind: &'static str, message: String) -> Rejection {
    Rejection { kind, message }
}

fn check_schema(what: &str, header: &assist_msgs::Header) -> std::result::Result<(), Rejection> {
    if header.schema_version != SCHEMA_VERSION {
        return Err(reject(
            "schema",
            format!(
                "{what} seq {}: schema version {} (expected {SCHEMA_VERSION})",
                header.seq, header.schema_version
            ),
        ));
    }
    Ok(())
}

fn object_index(
    what: &str,
    seq: u64,
    name: &assist_msgs::Name,
    names: &[String],
) -> std::result::Result<usize, Rejection> {
    let name = name
        .as_str()
        .ok_or_else(|| reject("name", format!("{what} seq {seq}: a name is not UTF-8")))?;
    names.iter().position(|n| n == name).ok_or_else(|| {
        reject(
            "unknown object",
            format!("{what} seq {seq}: unknown object \"{name}\""),
        )
    })
}

/// The object poses of a detector message; `names` are the receiver's object names (the index
/// returned is into them).
pub fn check_object_poses(
    msg: &ObjectPoses,
    names: &[String],
) -> std::result::Result<Vec<(usize, Pose)>, Rejection> {
    check_schema("ObjectPoses", &msg.header)?;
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
        let index = object_index("ObjectPoses", msg.header.seq, &o.name, names)?;
        if out.iter().any(|(i, _)| *i == index) {
            return Err(reject(
                "duplicate",
                format!("ObjectPoses seq {}: {} twice", msg.header.seq, names[index]),
            ));
        }
        let pose = pose_of(&o.pose).map_err(|e| {
            reject(
                "pose",
                format!("ObjectPoses seq {}, {}: {e}", msg.header.seq, names[index]),
            )
        })?;
        out.push((index, pose));
    }
    Ok(out)
}

/// One checked intervention goal.
#[derive(Debug, Clone, PartialEq)]
pub struct CheckedGoal {
    /// The solver's goal id.
    pub id: u64,
    /// Object index (into the receiver's names).
    pub object: usize,
    /// Target pose, table frame.
    pub target: Pose,
    /// Keyframe name before which it must be done.
    pub before_keyframe: String,
    /// Arm index (0 left, 1 right).
    pub arm: u32,
    /// The solver says it may be executed.
    pub valid: bool,
}

/// What a RobotState tells the solver: the goals executed, and the targets rejected (goal id,
/// `t_table_object`, heading free).
pub type RobotFeedback = (Vec<u64>, Vec<(u64, Pose, bool)>);

/// The executed goals and rejected targets of a robot adapter's message.
pub fn check_robot_state(msg: &RobotState) -> std::result::Result<RobotFeedback, Rejection> {
    check_schema("RobotState", &msg.header)?;
    let seq = msg.header.seq;
    if msg.nq as usize > MAX_ROBOT_JOINTS || !in_range(&msg.q[..(msg.nq as usize).min(MAX_ROBOT_JOINTS)]) {
        return Err(reject(
            "joints",
            format!(
                "RobotState seq {seq}: {} joints (at most {MAX_ROBOT_JOINTS}) or a value NaN, infinite or beyond ±{MAX_JOINT_VALUE}",
                msg.nq
            ),
        ));
    }
    if msg.n_done_goals as usize > MAX_GOALS || msg.n_rejected_goals as usize > MAX_REJECTED_GOALS {
        return Err(reject(
            "count",
            format!(
                "RobotState seq {seq}: {} done goals (at most {MAX_GOALS}), {} rejected (at most \
                 {MAX_REJECTED_GOALS})",
                msg.n_done_goals, msg.n_rejected_goals
            ),
        ));
    }
    let rejected = msg.rejected_goals[..msg.n_rejected_goals as usize]
        .iter()
        .map(|r| {
            pose_of(&r.target)
                .map(|p| (r.id, p, r.heading_free != 0))
                .map_err(|e| {
                    reject(
                        "pose",
                        format!("RobotState seq {seq}, rejected goal {}: {e}", r.id),
                    )
                })
        })
        .collect::<std::result::Result<_, _>>()?;
    Ok((msg.done_goals[..msg.n_done_goals as usize].to_vec(), rejected))
}

/// The goals of a solver message; `names` are the receiver's object names.
pub fn check_goals(
    msg: &InterventionGoals,
    names: &[String],
) -> std::result::Result<Vec<CheckedGoal>, Rejection> {
    check_schema("InterventionGoals", &msg.header)?;
    let seq = msg.header.seq;
    if msg.count as usize > MAX_GOALS {
        return Err(reject(
            "count",
            format!("InterventionGoals seq {seq}: count {} > {MAX_GOALS}", msg.count),
        ));
    }
    msg.goals[..msg.count as usize]
        .iter()
        .map(|g| {
            let object = object_index("InterventionGoals", seq, &g.object, names)?;
            let target = pose_of(&g.target)
                .map_err(|e| reject("pose", format!("InterventionGoals seq {seq}, goal {}: {e}", g.id)))?;
            if g.arm > 1 {
                return Err(reject(
                    "arm",
                    format!(
                        "InterventionGoals seq {seq}, goal {}: arm {} (0 left, 1 right)",
                        g.id, g.arm
                    ),
                ));
            }
            Ok(CheckedGoal {
                id: g.id,
                object,
                target,
                before_keyframe: g.before_keyframe.as_str().unwrap_or_default().to_owned(),
                arm: g.arm,
                valid: g.valid == 1,
            })
        })
        .collect()
}

/// Checks a prediction's header and counts against the human model's joint count `nq`.
pub fn check_prediction(msg: &Prediction, nq: usize) -> std::result::Result<(), Rejection> {
    check_schema("Prediction", &msg.header)?;
    let seq = msg.header.seq;
    // No keyframe would leave the person out of the robot's collision model.
    if msg.n_keyframes == 0 || msg.n_keyframes as usize > MAX_KEYFRAMES || msg.nq as usize != nq {
        return Err(reject(
            "count",
            format!(
                "Prediction seq {seq}: {} keyframes (1 to {MAX_KEYFRAMES}), {} human joints (the model has {nq})",
                msg.n_keyframes, msg.nq
            ),
        ));
    }
    let kfs = &msg.keyframes[..msg.n_keyframes as usize];
    if kfs.iter().any(|k| k.human_q[..nq].iter().any(|v| !v.is_finite())) {
        return Err(reject(
            "nan",
            format!("Prediction seq {seq}: NaN or infinite joint value"),
        ));
    }
    if kfs.iter().any(|k| !in_range(&k.human_q[..nq])) {
        return Err(reject(
            "range",
            format!("Prediction seq {seq}: a joint value beyond ±{MAX_JOINT_VALUE} (m or rad)"),
        ));
    }
    if kfs
        .iter()
        .enumerate()
        .any(|(i, k)| (k.parent == u32::MAX) != (i == 0) || (i > 0 && k.parent as usize >= i))
    {
        return Err(reject(
            "graph",
            format!("Prediction seq {seq}: keyframe 0 must be the only root and each parent must precede its keyframe"),
        ));
    }
    Ok(())
}

/// The human configuration of a posture message, checked against the model size.
pub fn check_posture(msg: &HumanPosture, nq: usize) -> std::result::Result<Vec<f64>, Rejection> {
    check_schema("HumanPosture", &msg.header)?;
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
    if !in_range(&q) {
        return Err(reject(
            "range",
            format!(
                "HumanPosture seq {}: a joint value beyond ±{MAX_JOINT_VALUE} (m or rad)",
                msg.header.seq
            ),
        ));
    }
    Ok(q)
}

/// A stamp this far ahead of the receiver's clock is refused (clocks of one lab agree far better),
/// ns.
pub const MAX_FUTURE_NS: u64 = 50_000_000;

/// Checks the acquisition stamp of `what` (a payload's header) against the receiver's clock
/// `now_ns`: refused if more than [`MAX_FUTURE_NS`] in the future (kind `future`) or older than
/// `max_age_ns` (kind `stale`).
pub fn check_stamp(
    what: &str,
    header: &assist_msgs::Header,
    now_ns: u64,
    max_age_ns: u64,
) -> Result<(), Rejection> {
    let (stamp, seq) = (header.stamp_ns, header.seq);
    if stamp > now_ns.saturating_add(MAX_FUTURE_NS) {
        return Err(reject(
            "future",
            format!(
                "{what} seq {seq}: stamped {:.1} ms in the future (more than {} ms: clocks out of step?)",
                (stamp - now_ns) as f64 * 1e-6,
                MAX_FUTURE_NS / 1_000_000
            ),
        ));
    }
    let age = now_ns.saturating_sub(stamp);
    if age > max_age_ns {
        return Err(reject(
            "stale",
            format!(
                "{what} seq {seq}: acquired {:.3} s ago (at most {:.3} s)",
                age as f64 * 1e-9,
                max_age_ns as f64 * 1e-9
            ),
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{pose_msg, same_target};
    use assist_msgs::{Header, Name, Payload, SAME_TARGET_M, SAME_TARGET_RAD, SCHEMA_VERSION};
    use nalgebra::{Rotation3, Translation3, Vector3};

    fn names() -> Vec<String> {
        vec!["bottle".into(), "glass".into()]
    }

    /// The glass of the linear pour, turned a little.
    fn glass_pose() -> Pose {
        Pose::from_parts(
            Translation3::new(-0.2, 0.22, 0.0),
            Rotation3::from_axis_angle(&Vector3::z_axis(), 0.3),
        )
    }

    fn good() -> ObjectPoses {
        let mut m = ObjectPoses::zeroed();
        m.header = Header::new(1, 1);
        m.count = 1;
        m.objects[0].name = Name::new("glass");
        m.objects[0].pose = pose_msg(&glass_pose());
        m
    }

    #[test]
    fn object_poses_are_checked() {
        let names = names();
        let ok = check_object_poses(&good(), &names).unwrap();
        assert_eq!(ok.len(), 1);
        assert_eq!(ok[0].0, 1);
        let kind = |m: ObjectPoses| check_object_poses(&m, &names).unwrap_err().kind;
        let mut m = good();
        m.header.schema_version = SCHEMA_VERSION + 1;
        assert_eq!(kind(m), "schema");
        let mut m = good();
        m.count = 99;
        assert_eq!(kind(m), "count");
        let mut m = good();
        m.objects[0].name = Name::new("teapot");
        assert_eq!(kind(m), "unknown object");
        let mut m = good();
        m.objects[0].pose.quaternion_xyzw = [0.0, 0.0, 0.5, 0.5];
        assert_eq!(kind(m), "pose");
        let mut m = good();
        m.objects[0].pose.position_m[2] = f64::NAN;
        assert_eq!(kind(m), "pose");
        // Out of range (a unit mistake: mm for m), and the same object twice.
        let mut m = good();
        m.objects[0].pose.position_m[0] = -200.0;
        let e = check_object_poses(&m, &names).unwrap_err();
        assert!(e.kind == "pose" && e.message.contains("more than 10 m"), "{e:?}");
        let mut m = good();
        m.count = 2;
        m.objects[1] = m.objects[0];
        assert_eq!(kind(m), "duplicate");
    }

    #[test]
    fn robot_states_are_checked_and_targets_compared() {
        let target = glass_pose();
        let mut m = RobotState::zeroed();
        m.header = Header::new(1, 1);
        m.n_done_goals = 1;
        m.done_goals[0] = 7;
        m.n_rejected_goals = 1;
        m.rejected_goals[0] = assist_msgs::RejectedGoal {
            id: 9,
            target: pose_msg(&target),
            heading_free: 1,
            reserved: 0,
        };
        let (done, rejected) = check_robot_state(&m).unwrap();
        assert_eq!(done, vec![7]);
        let mut bad_q = m;
        bad_q.nq = 16;
        bad_q.q[4] = f64::NAN;
        assert_eq!(check_robot_state(&bad_q).unwrap_err().kind, "joints");
        bad_q.nq = MAX_ROBOT_JOINTS as u32 + 1;
        assert_eq!(check_robot_state(&bad_q).unwrap_err().kind, "joints");
        assert_eq!(rejected.len(), 1);
        assert_eq!((rejected[0].0, rejected[0].2), (9, true));
        // Equal poses are the same target (also through the message's quaternion), half the
        // tolerances apart too; 1.5 times them apart they are not.
        assert!(same_target(&rejected[0].1, &target, false));
        let near = |scale: f64| {
            let shifted = Pose::from_parts(
                Translation3::from(target.translation.vector + Vector3::new(scale * SAME_TARGET_M, 0.0, 0.0)),
                target.rotation,
            );
            let turned = Pose::from_parts(
                target.translation,
                target.rotation * Rotation3::from_axis_angle(&Vector3::z_axis(), scale * SAME_TARGET_RAD),
            );
            (
                same_target(&shifted, &target, false),
                same_target(&turned, &target, false),
                same_target(&turned, &target, true),
            )
        };
        assert_eq!(near(0.5), (true, true, true));
        // A symmetric object turned at the same place is still the same target.
        assert_eq!(near(1.5), (false, false, true));
        let kind = |m: RobotState| check_robot_state(&m).unwrap_err().kind;
        let mut bad = m;
        bad.n_rejected_goals = MAX_REJECTED_GOALS as u32 + 1;
        assert_eq!(kind(bad), "count");
        let mut bad = m;
        bad.rejected_goals[0].target.position_m[0] = f64::NAN;
        assert_eq!(kind(bad), "pose");
        let mut bad = m;
        bad.header.schema_version = SCHEMA_VERSION + 1;
        assert_eq!(kind(bad), "schema");
    }

    #[test]
    fn stamps_in_the_future_or_too_old_are_refused() {
        let now = 10_000_000_000;
        let at = |stamp_ns| Header::new(4, stamp_ns);
        assert!(check_stamp("HumanPosture", &at(now), now, 1_000_000_000).is_ok());
        assert!(check_stamp("HumanPosture", &at(now + 40_000_000), now, 1_000_000_000).is_ok());
        let future = check_stamp("HumanPosture", &at(now + 60_000_000), now, 1_000_000_000).unwrap_err();
        assert_eq!(future.kind, "future");
        assert!(
            future.message.contains("HumanPosture seq 4") && future.message.contains("60.0 ms"),
            "{}",
            future.message
        );
        assert!(check_stamp("ObjectPoses", &at(now - 900_000_000), now, 1_000_000_000).is_ok());
        let stale = check_stamp("ObjectPoses", &at(now - 1_200_000_000), now, 1_000_000_000).unwrap_err();
        assert_eq!(stale.kind, "stale");
        assert!(stale.message.contains("1.200 s ago"), "{}", stale.message);
    }

    #[test]
    fn postures_are_checked() {
        let mut m = HumanPosture::zeroed();
        m.header = Header::new(1, 1);
        m.nq = 47;
        assert_eq!(check_posture(&m, 47).unwrap().len(), 47);
        assert_eq!(check_posture(&m, 41).unwrap_err().kind, "joint count");
        m.q[5] = 1e4;
        assert_eq!(check_posture(&m, 47).unwrap_err().kind, "range");
        m.q[3] = f64::INFINITY;
        assert_eq!(check_posture(&m, 47).unwrap_err().kind, "nan");
        m.header.schema_version = 0;
        assert_eq!(check_posture(&m, 47).unwrap_err().kind, "schema");
    }

    #[test]
    fn goals_and_predictions_are_checked() {
        let names = names();
        let mut g = InterventionGoals::zeroed();
        g.header = Header::new(3, 1);
        g.count = 1;
        g.goals[0].id = 9;
        g.goals[0].object = Name::new("glass");
        g.goals[0].target = pose_msg(&glass_pose());
        g.goals[0].arm = 1;
        g.goals[0].valid = 1;
        let ok = check_goals(&g, &names).unwrap();
        assert_eq!((ok[0].id, ok[0].object, ok[0].valid), (9, 1, true));
        let kind = |m: InterventionGoals| check_goals(&m, &names).unwrap_err().kind;
        let mut m = g;
        m.goals[0].object = Name::new("teapot");
        assert_eq!(kind(m), "unknown object");
        let mut m = g;
        m.goals[0].arm = 4;
        assert_eq!(kind(m), "arm");
        let mut m = g;
        m.goals[0].target.position_m[0] = f64::NAN;
        assert_eq!(kind(m), "pose");
        let mut m = g;
        m.count = 40;
        assert_eq!(kind(m), "count");

        let mut p = Prediction::zeroed();
        p.header = Header::new(1, 1);
        p.n_keyframes = 2;
        p.nq = 47;
        p.keyframes[0].parent = u32::MAX;
        p.keyframes[1].parent = 0;
        check_prediction(&p, 47).unwrap();
        assert_eq!(check_prediction(&p, 41).unwrap_err().kind, "count");
        let mut m = p;
        m.keyframes[1].parent = 1;
        assert_eq!(check_prediction(&m, 47).unwrap_err().kind, "graph");
        let mut m = p;
        m.keyframes[1].parent = u32::MAX;
        assert_eq!(
            check_prediction(&m, 47).unwrap_err().kind,
            "graph",
            "a second root"
        );
        let mut m = p;
        m.keyframes[1].human_q[5] = f64::NAN;
        assert_eq!(check_prediction(&m, 47).unwrap_err().kind, "nan");
        // No keyframe: the person would vanish from the robot's collision model.
        let mut m = p;
        m.n_keyframes = 0;
        assert_eq!(check_prediction(&m, 47).unwrap_err().kind, "count");
    }
}
