//! JSON schemas (draft-07) of our own messages as `assist_record::json` writes them: the shape is
//! read off a sample message with one entry in every array, so schema and writer cannot drift
//! apart, and every field carries its meaning and unit from [`DESCRIPTIONS`] (a field without one
//! is a test failure). A recorded NaN is JSON `null` (serde_json's rendering; the daemons reject
//! such a message), so numbers are `number` or `null`.

use assist_msgs::{
    HumanPosture, InterventionGoals, ObjectPoses, Payload, Prediction, RobotCommand, RobotState,
};
use assist_record::json;
use serde_json::{json, Map, Value};

/// Field name → meaning and unit. Frames: `table` (x away from the person, z up, top at 0).
pub const DESCRIPTIONS: &[(&str, &str)] = &[
    ("header", "message header"),
    ("schema_version", "payload layout version"),
    ("seq", "publisher's sequence number"),
    ("stamp_ns", "acquisition time of the data (the newest input for derived messages), ns since the Unix epoch"),
    ("source_seq", "sequence number of the source frame the data comes from"),
    ("inputs", "the measurements this was computed from"),
    ("objects_stamp_ns", "stamp of the ObjectPoses used, ns since the Unix epoch"),
    ("objects_source_seq", "camera frame of the ObjectPoses used"),
    ("posture_stamp_ns", "stamp of the HumanPosture used, ns since the Unix epoch"),
    ("posture_source_seq", "Kinect frame of the HumanPosture used"),
    ("source_pid", "process id of the publisher (the camera's detector or the simulated robot)"),
    ("objects", "object poses, scenario order"),
    ("name", "name (object or keyframe)"),
    ("pose", "pose in the table frame"),
    ("target", "target pose of the object, t_table_object"),
    ("position_m", "position, m, table frame"),
    ("quaternion_xyzw", "orientation as a unit quaternion (x, y, z, w), table frame"),
    ("tags_seen", "AprilTags of the object detected in the frame"),
    ("reprojection_px", "RMS reprojection error of the tags' corners, pixels"),
    ("q", "joint positions in model order: rad; m for prismatic joints (fingers, the floating base's position in the table frame)"),
    ("residual_m", "per Kinect joint, distance between the fitted model and the measured joint, m"),
    ("iteration", "solver iteration that produced the prediction"),
    ("max_error_ratio", "largest constraint error relative to its tolerance (<= 1: all constraints met)"),
    ("c2", "weighted ergonomic cost c2 (dimensionless)"),
    ("keyframes", "predicted keyframes, parents before children"),
    ("parent", "index of the parent keyframe (4294967295 for the first)"),
    ("branch", "branch label of the keyframe"),
    ("weight", "weight of the keyframe in c2: its branch's probability, or the branch belief's (dimensionless)"),
    ("human_q", "the person's joint positions in model order: rad; m for the floating base's position, table frame"),
    ("robot_q", "the robot's joint positions in model order: rad; m for the fingers"),
    ("goals", "intervention goals"),
    ("id", "goal id (the same for the same object and keyframe while the solver runs)"),
    ("object", "the object to move"),
    ("before_keyframe", "the keyframe before which the object must be at its target"),
    ("arm", "arm: 0 left, 1 right"),
    ("valid", "the goal may be executed (fresh inputs, converged solve)"),
    ("done", "the robot finished this goal"),
    ("expected_gain", "c2 without the intervention minus c2 with it (dimensionless)"),
    ("goal_id", "the goal carried out (0: none)"),
    ("kind", "motion: 1 push, 2 pick and place"),
    ("contact_s", "contact with the object starts and ends, s from the command's start"),
    ("points", "the joint trajectory"),
    ("time_s", "time from the command's start, s"),
    ("gripper_m", "finger position (each finger; the opening is twice this), m"),
    ("mode", "robot mode: 0 idle, 1 executing, 2 halted, 3 fault, 4 planning"),
    ("done_goals", "goals finished, oldest first"),
    ("rejected_goals", "goals the adapter refused (no plan) with their targets, newest last"),
];

fn description(key: &str) -> Option<&'static str> {
    DESCRIPTIONS.iter().find(|(k, _)| *k == key).map(|(_, d)| *d)
}

/// The schema of `value`, `key` its field name (for the description).
fn schema_of(key: Option<&str>, value: &Value) -> Value {
    let mut s = match value {
        Value::Object(fields) => {
            let properties: Map<String, Value> = fields
                .iter()
                .map(|(k, v)| (k.clone(), schema_of(Some(k), v)))
                .collect();
            json!({
                "type": "object",
                "properties": properties,
                "required": fields.keys().collect::<Vec<_>>(),
            })
        }
        Value::Array(items) => match items.first() {
            Some(first) => json!({ "type": "array", "items": schema_of(None, first) }),
            None => json!({ "type": "array" }),
        },
        Value::Number(_) | Value::Null => json!({ "type": ["number", "null"] }),
        Value::Bool(_) => json!({ "type": "boolean" }),
        Value::String(_) => json!({ "type": "string" }),
    };
    if let Some(d) = key.and_then(description) {
        s["description"] = d.into();
    }
    s
}

/// The draft-07 schema of a message whose JSON looks like `sample`, titled `title`.
pub fn schema(title: &str, sample: &Value) -> Value {
    let mut s = schema_of(None, sample);
    s["$schema"] = "http://json-schema.org/draft-07/schema#".into();
    s["title"] = title.into();
    s
}

/// Our topics: (iceoryx2 service name, schema name, schema).
pub fn topic_schemas() -> Vec<(&'static str, &'static str, Value)> {
    use assist_msgs::services::*;
    let mut objects = ObjectPoses::zeroed();
    objects.count = 1;
    let mut posture = HumanPosture::zeroed();
    posture.nq = 1;
    let mut prediction = Prediction::zeroed();
    (
        prediction.n_keyframes,
        prediction.nq,
        prediction.robot_nq,
        prediction.n_objects,
    ) = (1, 1, 1, 1);
    let mut goals = InterventionGoals::zeroed();
    goals.count = 1;
    let mut command = RobotCommand::zeroed();
    command.n_points = 1;
    let mut state = RobotState::zeroed();
    (state.nq, state.n_done_goals, state.n_rejected_goals) = (1, 1, 1);
    let topics = [
        (OBJECT_POSES, "assist.ObjectPoses", json::object_poses(&objects)),
        (
            HUMAN_POSTURE,
            "assist.HumanPosture",
            json::human_posture(&posture),
        ),
        (PREDICTION, "assist.Prediction", json::prediction(&prediction)),
        (
            INTERVENTION_GOALS,
            "assist.InterventionGoals",
            json::intervention_goals(&goals),
        ),
        (
            ROBOT_COMMAND,
            "assist.RobotCommand",
            json::robot_command(&command),
        ),
        (ROBOT_STATE, "assist.RobotState", json::robot_state(&state)),
    ];
    topics
        .into_iter()
        .map(|(topic, name, sample)| (topic, name, schema(name, &sample)))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn undocumented(key: Option<&str>, s: &Value, path: &str, out: &mut Vec<String>) {
        if key.is_some() && s.get("description").is_none() {
            out.push(path.to_owned());
        }
        if let Some(p) = s.get("properties").and_then(Value::as_object) {
            for (k, v) in p {
                undocumented(Some(k), v, &format!("{path}.{k}"), out);
            }
        }
        if let Some(items) = s.get("items") {
            undocumented(None, items, &format!("{path}[]"), out);
        }
    }

    /// Every field of every topic has a description, and arrays say what they hold.
    #[test]
    fn every_field_is_described_and_typed() {
        for (topic, _, s) in topic_schemas() {
            let mut missing = Vec::new();
            undocumented(None, &s, topic, &mut missing);
            assert!(missing.is_empty(), "fields without a description: {missing:?}");
            let text = s.to_string();
            assert!(
                !text.contains(r#"{"type":"array"}"#),
                "{topic}: an array without items: {text}"
            );
        }
    }

    #[test]
    fn a_schema_types_fields_and_marks_them_required() {
        let s = schema(
            "T",
            &json!({ "seq": 1, "name": "glass", "valid": true, "q": [0.5] }),
        );
        assert_eq!(s["properties"]["name"]["type"], "string");
        assert_eq!(s["properties"]["valid"]["type"], "boolean");
        assert_eq!(s["properties"]["q"]["items"]["type"], json!(["number", "null"]));
        assert_eq!(s["required"], json!(["name", "q", "seq", "valid"]));
        assert_eq!(s["title"], "T");
    }
}
