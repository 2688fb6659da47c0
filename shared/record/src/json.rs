//! JSON of the payloads, as recorded: units in the keys (`_m`, `_ns`, `_s`), poses as position
//! (m, table frame) and quaternion (x, y, z, w); arrays cut to their used length. ObjectPoses,
//! HumanPosture, Prediction and InterventionGoals are read back exactly (f64 values round-trip
//! through JSON: replay, the planning bench on recorded goals); RobotState and RobotCommand are
//! recorded for viewers and reports only.

use anyhow::{anyhow, bail, Context, Result};
use assist_msgs::{
    Header, HumanPosture, InputStamps, InterventionGoal, InterventionGoals, Name, ObjectPoses, Payload,
    PoseMsg, Prediction, RobotCommand, RobotState, KINECT_JOINTS, MAX_GOALS, MAX_HUMAN_JOINTS, MAX_KEYFRAMES,
    MAX_OBJECTS,
};
use serde_json::{json, Value};

/// A header as JSON.
pub fn header(h: &Header) -> Value {
    json!({ "schema_version": h.schema_version, "seq": h.seq, "stamp_ns": h.stamp_ns, "source_seq": h.source_seq })
}

fn inputs(i: &InputStamps) -> Value {
    json!({
        "objects_stamp_ns": i.objects_stamp_ns,
        "objects_source_seq": i.objects_source_seq,
        "posture_stamp_ns": i.posture_stamp_ns,
        "posture_source_seq": i.posture_source_seq,
    })
}

fn pose(p: &PoseMsg) -> Value {
    json!({ "position_m": p.position_m, "quaternion_xyzw": p.quaternion_xyzw })
}

fn name(n: &Name) -> &str {
    n.as_str().unwrap_or("?")
}

/// ObjectPoses as JSON.
pub fn object_poses(m: &ObjectPoses) -> Value {
    let n = (m.count as usize).min(MAX_OBJECTS);
    json!({
        "header": header(&m.header),
        "source_pid": m.source_pid,
        "objects": m.objects[..n].iter().map(|o| json!({
            "name": name(&o.name),
            "pose": pose(&o.pose),
            "tags_seen": o.tags_seen,
            "reprojection_px": o.reprojection_px,
        })).collect::<Vec<_>>(),
    })
}

/// HumanPosture as JSON.
pub fn human_posture(m: &HumanPosture) -> Value {
    let n = (m.nq as usize).min(MAX_HUMAN_JOINTS);
    json!({
        "header": header(&m.header),
        "q": &m.q[..n],
        "residual_m": &m.residual_m[..],
    })
}

/// InterventionGoals as JSON.
pub fn intervention_goals(m: &InterventionGoals) -> Value {
    let n = (m.count as usize).min(m.goals.len());
    json!({
        "header": header(&m.header),
        "inputs": inputs(&m.inputs),
        "goals": m.goals[..n].iter().map(|g| json!({
            "id": g.id,
            "object": name(&g.object),
            "target": pose(&g.target),
            "before_keyframe": name(&g.before_keyframe),
            "arm": g.arm,
            "valid": g.valid == 1,
            "done": g.done == 1,
            "expected_gain": g.expected_gain,
        })).collect::<Vec<_>>(),
    })
}

/// Prediction as JSON: per keyframe its name, parent, human and robot configuration, objects.
pub fn prediction(m: &Prediction) -> Value {
    let n = (m.n_keyframes as usize).min(m.keyframes.len());
    let (nq, rq, no) = (m.nq as usize, m.robot_nq as usize, m.n_objects as usize);
    json!({
        "header": header(&m.header),
        "inputs": inputs(&m.inputs),
        "iteration": m.iteration,
        "max_error_ratio": m.max_error_ratio,
        "c2": m.c2,
        "keyframes": m.keyframes[..n].iter().map(|k| json!({
            "name": name(&k.name),
            "parent": k.parent,
            "branch": k.branch,
            "human_q": &k.human_q[..nq.min(k.human_q.len())],
            "robot_q": &k.robot_q[..rq.min(k.robot_q.len())],
            "objects": k.objects[..no.min(k.objects.len())].iter().map(pose).collect::<Vec<_>>(),
            "c2": k.c2,
            "weight": k.weight,
        })).collect::<Vec<_>>(),
    })
}

/// RobotState as JSON.
pub fn robot_state(m: &RobotState) -> Value {
    json!({
        "header": header(&m.header),
        "q": &m.q[..(m.nq as usize).min(m.q.len())],
        "mode": m.mode,
        "goal_id": m.goal_id,
        "done_goals": &m.done_goals[..(m.n_done_goals as usize).min(m.done_goals.len())],
        "rejected_goals": m.rejected_goals[..(m.n_rejected_goals as usize).min(m.rejected_goals.len())]
            .iter()
            .map(|r| json!({"id": r.id, "target": pose(&r.target)}))
            .collect::<Vec<_>>(),
    })
}

/// RobotCommand as JSON: the goal, the motion and its trajectory points (time, arm axes, gripper).
pub fn robot_command(m: &RobotCommand) -> Value {
    let n = (m.n_points as usize).min(m.points.len());
    json!({
        "header": header(&m.header),
        "goal_id": m.goal_id,
        "object": name(&m.object),
        "target": pose(&m.target),
        "arm": m.arm,
        "kind": m.kind,
        "contact_s": [m.contact_start_s, m.contact_end_s],
        "points": m.points[..n].iter().map(|p| json!({
            "time_s": p.time_s, "q": p.q, "gripper_m": p.gripper_m,
        })).collect::<Vec<_>>(),
    })
}

fn f64s(v: &Value, key: &str) -> Result<Vec<f64>> {
    v.get(key)
        .and_then(Value::as_array)
        .with_context(|| format!("no array \"{key}\""))?
        .iter()
        .map(|x| x.as_f64().ok_or_else(|| anyhow!("\"{key}\" holds a non-number")))
        .collect()
}

fn u64_of(v: &Value, key: &str) -> Result<u64> {
    v.get(key)
        .and_then(Value::as_u64)
        .with_context(|| format!("no integer \"{key}\""))
}

fn header_of(v: &Value) -> Result<Header> {
    let h = v.get("header").context("no \"header\"")?;
    Ok(Header {
        schema_version: u64_of(h, "schema_version")? as u32,
        reserved: 0,
        seq: u64_of(h, "seq")?,
        stamp_ns: u64_of(h, "stamp_ns")?,
        // Recordings of schema 4 have no source sequence number.
        source_seq: h.get("source_seq").and_then(Value::as_u64).unwrap_or(0),
    })
}

/// A pose message from a recorded pose's JSON: `position_m` (m) and `quaternion_xyzw`, in the
/// payload's frame (the table frame). An error when either is missing, holds a non-number or has
/// the wrong length; the values are taken as they are (the quaternion is not checked to be a
/// rotation).
pub fn pose_msg_of_json(v: &Value) -> Result<PoseMsg> {
    let (p, q) = (f64s(v, "position_m")?, f64s(v, "quaternion_xyzw")?);
    if p.len() != 3 || q.len() != 4 {
        bail!("a pose needs 3 position and 4 quaternion values");
    }
    Ok(PoseMsg {
        position_m: [p[0], p[1], p[2]],
        quaternion_xyzw: [q[0], q[1], q[2], q[3]],
    })
}

/// ObjectPoses from [`object_poses`]'s JSON.
pub fn object_poses_from(v: &Value) -> Result<ObjectPoses> {
    let mut m = ObjectPoses::zeroed();
    m.header = header_of(v)?;
    m.source_pid = u64_of(v, "source_pid")? as u32;
    let objects = v
        .get("objects")
        .and_then(Value::as_array)
        .context("no \"objects\"")?;
    if objects.len() > MAX_OBJECTS {
        bail!("{} objects, at most {MAX_OBJECTS}", objects.len());
    }
    for (slot, o) in m.objects.iter_mut().zip(objects) {
        slot.name = Name::new(
            o.get("name")
                .and_then(Value::as_str)
                .context("an object without \"name\"")?,
        );
        slot.pose = pose_msg_of_json(o.get("pose").context("an object without \"pose\"")?)?;
        slot.tags_seen = u64_of(o, "tags_seen")? as u32;
        slot.reprojection_px = o.get("reprojection_px").and_then(Value::as_f64).unwrap_or(0.0) as f32;
    }
    m.count = objects.len() as u32;
    Ok(m)
}

/// HumanPosture from [`human_posture`]'s JSON.
pub fn human_posture_from(v: &Value) -> Result<HumanPosture> {
    let mut m = HumanPosture::zeroed();
    m.header = header_of(v)?;
    let q = f64s(v, "q")?;
    if q.len() > MAX_HUMAN_JOINTS {
        bail!("{} joints, at most {MAX_HUMAN_JOINTS}", q.len());
    }
    m.q[..q.len()].copy_from_slice(&q);
    m.nq = q.len() as u32;
    let r = f64s(v, "residual_m")?;
    for (d, s) in m.residual_m.iter_mut().zip(r.iter().take(KINECT_JOINTS)) {
        *d = *s as f32;
    }
    Ok(m)
}

fn f64_of(v: &Value, key: &str) -> Result<f64> {
    v.get(key)
        .and_then(Value::as_f64)
        .with_context(|| format!("no number \"{key}\""))
}

fn name_of(v: &Value, key: &str) -> Result<Name> {
    v.get(key)
        .and_then(Value::as_str)
        .map(Name::new)
        .with_context(|| format!("no string \"{key}\""))
}

fn array_of<'a>(v: &'a Value, key: &str, max: usize) -> Result<&'a [Value]> {
    let a = v
        .get(key)
        .and_then(Value::as_array)
        .with_context(|| format!("no array \"{key}\""))?;
    if a.len() > max {
        bail!("\"{key}\" holds {} entries, at most {max}", a.len());
    }
    Ok(a)
}

/// Copies the numbers of array `key` of `v` into the front of `into`; their count.
fn fill_f64s(v: &Value, key: &str, into: &mut [f64]) -> Result<usize> {
    let x = f64s(v, key)?;
    if x.len() > into.len() {
        bail!("\"{key}\" holds {} numbers, at most {}", x.len(), into.len());
    }
    into[..x.len()].copy_from_slice(&x);
    Ok(x.len())
}

fn inputs_of(v: &Value) -> Result<InputStamps> {
    // Recordings of schema 4 carry no input stamps.
    let Some(i) = v.get("inputs") else {
        return Ok(InputStamps::default());
    };
    Ok(InputStamps {
        objects_stamp_ns: u64_of(i, "objects_stamp_ns")?,
        objects_source_seq: u64_of(i, "objects_source_seq")?,
        posture_stamp_ns: u64_of(i, "posture_stamp_ns")?,
        posture_source_seq: u64_of(i, "posture_source_seq")?,
    })
}

/// Prediction from [`prediction`]'s JSON.
pub fn prediction_from(v: &Value) -> Result<Box<Prediction>> {
    let mut m = Box::new(Prediction::zeroed());
    m.header = header_of(v)?;
    m.inputs = inputs_of(v)?;
    m.iteration = u64_of(v, "iteration")?;
    m.max_error_ratio = f64_of(v, "max_error_ratio")?;
    m.c2 = f64_of(v, "c2")?;
    let kfs = array_of(v, "keyframes", MAX_KEYFRAMES)?;
    for (k, (slot, j)) in m.keyframes.iter_mut().zip(kfs).enumerate() {
        let what = || format!("keyframe {k}");
        slot.name = name_of(j, "name").with_context(what)?;
        slot.parent = u64_of(j, "parent").with_context(what)? as u32;
        slot.branch = u64_of(j, "branch").with_context(what)? as u32;
        let nq = fill_f64s(j, "human_q", &mut slot.human_q).with_context(what)?;
        let rq = fill_f64s(j, "robot_q", &mut slot.robot_q).with_context(what)?;
        let objects = array_of(j, "objects", MAX_OBJECTS).with_context(what)?;
        for (d, o) in slot.objects.iter_mut().zip(objects) {
            *d = pose_msg_of_json(o).with_context(what)?;
        }
        slot.c2 = f64_of(j, "c2").with_context(what)?;
        // Recordings before schema 10 have no weight: their keyframes count fully.
        slot.weight = match j.get("weight") {
            None => 1.0,
            Some(_) => f64_of(j, "weight").with_context(what)?,
        };
        if k == 0 {
            (m.nq, m.robot_nq, m.n_objects) = (nq as u32, rq as u32, objects.len() as u32);
        }
    }
    m.n_keyframes = kfs.len() as u32;
    Ok(m)
}

/// InterventionGoals from [`intervention_goals`]'s JSON.
pub fn intervention_goals_from(v: &Value) -> Result<InterventionGoals> {
    let mut m = InterventionGoals::zeroed();
    m.header = header_of(v)?;
    m.inputs = inputs_of(v)?;
    let goals = array_of(v, "goals", MAX_GOALS)?;
    let flag = |g: &Value, key: &str| {
        g.get(key)
            .and_then(Value::as_bool)
            .map(u32::from)
            .with_context(|| format!("no boolean \"{key}\""))
    };
    for (i, (slot, g)) in m.goals.iter_mut().zip(goals).enumerate() {
        let what = || format!("goal {i}");
        *slot = InterventionGoal {
            id: u64_of(g, "id").with_context(what)?,
            object: name_of(g, "object").with_context(what)?,
            target: pose_msg_of_json(g.get("target").context("no \"target\"").with_context(what)?)?,
            before_keyframe: name_of(g, "before_keyframe").with_context(what)?,
            arm: u64_of(g, "arm").with_context(what)? as u32,
            valid: flag(g, "valid").with_context(what)?,
            done: flag(g, "done").with_context(what)?,
            expected_gain: f64_of(g, "expected_gain").with_context(what)?,
        };
    }
    m.count = goals.len() as u32;
    Ok(m)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sensor_payloads_round_trip_exactly_and_bad_json_is_named() {
        let mut o = ObjectPoses::zeroed();
        o.header = Header::new(7, 123_456_789);
        o.source_pid = 42;
        o.count = 2;
        o.objects[0].name = Name::new("glass");
        o.objects[0].pose.position_m = [-0.52, -0.30000000000000004, 1e-17];
        o.objects[0].pose.quaternion_xyzw = [0.0, 0.0, 0.3826834323650898, 0.9238795325112867];
        o.objects[1].name = Name::new("bottle");
        o.objects[1].tags_seen = 3;
        let back = object_poses_from(&object_poses(&o)).unwrap();
        assert_eq!(back.header, o.header);
        assert_eq!((back.count, back.source_pid), (2, 42));
        assert_eq!(back.objects[..2], o.objects[..2]);

        let mut h = HumanPosture::zeroed();
        h.header = Header::new(3, 99);
        h.nq = 5;
        h.q[..5].copy_from_slice(&[0.1, -0.2, std::f64::consts::PI, 1e-300, 7.0]);
        h.residual_m[4] = 0.018;
        let back = human_posture_from(&human_posture(&h)).unwrap();
        assert_eq!(back.header, h.header);
        assert_eq!(back.q[..5], h.q[..5]);
        assert_eq!(back.residual_m, h.residual_m);

        let mut p = Prediction::zeroed();
        p.header = Header::new(11, 5);
        p.inputs.posture_stamp_ns = 4;
        (p.iteration, p.max_error_ratio, p.c2) = (9, 0.25, 6.5);
        (p.n_keyframes, p.nq, p.robot_nq, p.n_objects) = (2, 3, 2, 1);
        p.keyframes[1].name = Name::new("pour");
        p.keyframes[1].parent = 0;
        p.keyframes[0].parent = u32::MAX;
        p.keyframes[1].human_q[..3].copy_from_slice(&[0.1, 1.0 / 3.0, -2.5]);
        p.keyframes[1].robot_q[1] = 0.7;
        p.keyframes[1].objects[0].position_m = [0.2, -0.1, 1e-9];
        p.keyframes[0].c2 = 1.25;
        let back = prediction_from(&prediction(&p)).unwrap();
        assert_eq!((back.header, back.inputs), (p.header, p.inputs));
        assert_eq!(
            (back.n_keyframes, back.nq, back.robot_nq, back.n_objects),
            (2, 3, 2, 1)
        );
        assert_eq!(back.keyframes[..2], p.keyframes[..2]);

        let mut g = InterventionGoals::zeroed();
        g.header = Header::new(12, 6);
        g.count = 1;
        g.goals[0] = InterventionGoal {
            id: 65537,
            object: Name::new("glass"),
            target: o.objects[0].pose,
            before_keyframe: Name::new("pour"),
            arm: 1,
            valid: 1,
            done: 0,
            expected_gain: 0.125,
        };
        let back = intervention_goals_from(&intervention_goals(&g)).unwrap();
        assert_eq!((back.header, back.count), (g.header, 1));
        assert_eq!(back.goals[0], g.goals[0]);
        let mut bad = intervention_goals(&g);
        bad["goals"][0]["valid"] = json!(1);
        let e = format!("{:#}", intervention_goals_from(&bad).unwrap_err());
        assert!(e.contains("goal 0") && e.contains("valid"), "{e}");

        let mut bad = object_poses(&o);
        bad["objects"][0]["pose"]["position_m"] = json!([1.0, "x", 2.0]);
        let e = object_poses_from(&bad).unwrap_err().to_string();
        assert!(e.contains("non-number"), "{e}");
        assert!(human_posture_from(&json!({"q": []})).is_err());
    }
}
