//! What happened in a recorded live run: the events in order, the input rates, and the latency
//! from each camera frame's stamp (ObjectPoses `header.stamp_ns`: when the frame was acquired) to
//! the first InterventionGoals that used it: logged after the frame and computed from object poses
//! (`inputs.objects_stamp_ns`) at least as new.

use std::path::Path;

use anyhow::{Context, Result};
use assist_model::Pose;
use assist_record::json::pose_msg_of_json;
use assist_record::{read_messages, Recorded};
use assist_scenario::Scenario;
use assist_tcc::state::KeyframeState;
use nalgebra::Vector3;
use serde_json::Value;

/// One event of the run.
#[derive(Debug, Clone)]
pub struct TimelineEvent {
    /// What happened.
    pub what: &'static str,
    /// When, s after the first recorded message.
    pub t_s: f64,
    /// Numbers that go with it.
    pub details: String,
}

/// The run as read from its recording.
#[derive(Debug, Clone, Default)]
pub struct Timeline {
    /// Messages in the file.
    pub messages: usize,
    /// First to last message, s.
    pub duration_s: f64,
    /// The events, in time order.
    pub events: Vec<TimelineEvent>,
    /// Rates over the recording, Hz.
    pub camera_hz: f64,
    /// ObjectPoses of the simulated robot (objects it moved), Hz.
    pub robot_objects_hz: f64,
    /// HumanPosture, Hz.
    pub posture_hz: f64,
    /// InterventionGoals, Hz.
    pub goals_hz: f64,
    /// Camera frame → goal latency, p50 and p99, ms.
    pub latency_ms: [f64; 2],
    /// Frames the latency is over.
    pub latency_frames: usize,
    /// Per camera frame a goal used: s after the first recorded message, and its latency, ms.
    pub latency_series: Vec<(f64, f64)>,
    /// Per point of `latency_series`: the part of its latency until the recorder logged the
    /// frame's ObjectPoses (detection and IPC; the rest is the solve and IPC), ms.
    pub frame_to_objects_ms: Vec<f64>,
    /// From the first valid goal to the first RobotCommand (log times), s.
    pub first_goal_to_command_s: Option<f64>,
    /// The object poses of the camera's first message (scenario order; the scenario's where unseen).
    pub first_objects: Vec<Pose>,
    /// The prediction published with the first valid goal.
    pub first_valid_prediction: Option<Vec<KeyframeState>>,
    /// The last feasible prediction.
    pub last_prediction: Option<Vec<KeyframeState>>,
    /// The robot reported the goal done.
    pub done: bool,
}

/// The numbers of a recorded array (`human_q`, `robot_q`); what is not a number is left out, and
/// what is not an array is empty.
fn f64s(v: &Value) -> Vec<f64> {
    v.as_array()
        .map(|a| a.iter().filter_map(Value::as_f64).collect())
        .unwrap_or_default()
}

/// A recorded pose (table frame) as a pose; the identity when it is malformed (missing or
/// non-number values, a quaternion that is not a rotation).
fn pose_or_identity(v: &Value) -> Pose {
    pose_msg_of_json(v)
        .ok()
        .and_then(|m| assist_wire::pose_of(&m).ok())
        .unwrap_or_else(Pose::identity)
}

/// The position of a recorded pose (table frame), m; the origin when the pose is malformed.
fn position(v: &Value) -> Vector3<f64> {
    pose_or_identity(v).translation.vector
}

/// The keyframe states of a recorded Prediction (configurations in the models' order, object
/// poses in the table frame), or `None` when it has no keyframes.
fn states_of(p: &Value) -> Option<Vec<KeyframeState>> {
    p["keyframes"].as_array().map(|kfs| {
        kfs.iter()
            .map(|k| KeyframeState {
                human_q: f64s(&k["human_q"]),
                robot_q: f64s(&k["robot_q"]),
                objects: k["objects"]
                    .as_array()
                    .map(|o| o.iter().map(pose_or_identity).collect())
                    .unwrap_or_default(),
            })
            .collect()
    })
}

/// Messages per second between the first and the last of `msgs` (log times), Hz; 0 for fewer than
/// two.
fn rate(msgs: &[&Recorded]) -> f64 {
    match (msgs.first(), msgs.last()) {
        (Some(a), Some(b)) if msgs.len() > 1 && b.log_time_ns > a.log_time_ns => {
            (msgs.len() - 1) as f64 / ((b.log_time_ns - a.log_time_ns) as f64 * 1e-9)
        }
        _ => 0.0,
    }
}

/// The recorded messages the timeline reads, per topic, in recorded order.
struct Topics<'a> {
    /// ObjectPoses from the camera (they carry tags).
    camera: Vec<&'a Recorded>,
    /// ObjectPoses from the simulated robot (without tags).
    robot_objects: Vec<&'a Recorded>,
    /// HumanPosture.
    posture: Vec<&'a Recorded>,
    /// InterventionGoals.
    goals: Vec<&'a Recorded>,
    /// Prediction.
    predictions: Vec<&'a Recorded>,
    /// RobotCommand.
    commands: Vec<&'a Recorded>,
    /// RobotState.
    states: Vec<&'a Recorded>,
}

impl<'a> Topics<'a> {
    /// Sorts `all` by topic, and ObjectPoses by sender: the camera's messages carry tags, the
    /// simulated robot's do not.
    fn of(all: &'a [Recorded]) -> Self {
        use assist_msgs::services::{
            HUMAN_POSTURE, INTERVENTION_GOALS, OBJECT_POSES, PREDICTION, ROBOT_COMMAND, ROBOT_STATE,
        };
        let on = |topic: &str| all.iter().filter(|r| r.topic == topic).collect::<Vec<_>>();
        let objects = on(OBJECT_POSES);
        let seen_by_camera = |r: &Recorded| {
            r.message["objects"]
                .as_array()
                .is_some_and(|o| o.iter().any(|x| x["tags_seen"].as_u64() > Some(0)))
        };
        Topics {
            camera: objects.iter().copied().filter(|r| seen_by_camera(r)).collect(),
            robot_objects: objects.iter().copied().filter(|r| !seen_by_camera(r)).collect(),
            posture: on(HUMAN_POSTURE),
            goals: on(INTERVENTION_GOALS),
            predictions: on(PREDICTION),
            commands: on(ROBOT_COMMAND),
            states: on(ROBOT_STATE),
        }
    }
}

/// The events found so far, each stamped in s after the first recorded message (log time `t0_ns`,
/// ns).
struct Events {
    /// Log time of the first recorded message, ns.
    t0_ns: u64,
    /// The events in the order they were found.
    list: Vec<TimelineEvent>,
}

impl Events {
    /// Seconds from the first recorded message to `r`'s log time.
    fn s(&self, r: &Recorded) -> f64 {
        (r.log_time_ns.saturating_sub(self.t0_ns)) as f64 * 1e-9
    }

    /// Adds event `what` at `at`'s log time.
    fn add(&mut self, what: &'static str, at: &Recorded, details: String) {
        let t_s = self.s(at);
        self.list.push(TimelineEvent { what, t_s, details });
    }
}

impl Timeline {
    /// Reads the recording `path` of a run of scenario `scn`.
    pub fn read(path: &Path, scn: &Scenario) -> Result<Self> {
        let all = read_messages(path)?;
        let t0_ns = all.first().context("the recording is empty")?.log_time_ns;
        let topics = Topics::of(&all);
        let mut ev = Events {
            t0_ns,
            list: Vec::new(),
        };
        let mut t = Timeline {
            messages: all.len(),
            duration_s: ev.s(all.last().expect("non-empty")),
            camera_hz: rate(&topics.camera),
            robot_objects_hz: rate(&topics.robot_objects),
            posture_hz: rate(&topics.posture),
            goals_hz: rate(&topics.goals),
            first_objects: first_objects(&topics, scn),
            ..Timeline::default()
        };
        if let Some(c) = topics.camera.first() {
            ev.add(
                "first ObjectPoses from the camera",
                c,
                format!("{} objects", c.message["objects"].as_array().map_or(0, Vec::len)),
            );
        }
        if let Some(p) = topics.posture.first() {
            ev.add("first HumanPosture", p, String::new());
        }
        let (first_goal, prediction) = first_valid_goal(&topics, &mut ev).unzip();
        t.first_valid_prediction = prediction.flatten();
        let command = robot_command(&topics, &mut ev);
        if let (Some(g), Some(c)) = (first_goal, command) {
            t.first_goal_to_command_s = Some(c.log_time_ns.saturating_sub(g.log_time_ns) as f64 * 1e-9);
        }
        t.done = goal_done(&topics, command, &mut ev);
        t.last_prediction = topics
            .predictions
            .iter()
            .rev()
            .find(|p| p.message["max_error_ratio"].as_f64().is_some_and(|r| r <= 1.0))
            .and_then(|p| states_of(&p.message));
        let per_frame = frame_to_goal_ms(&topics);
        t.frame_to_objects_ms = per_frame
            .iter()
            .map(|(frame, _)| frame.log_time_ns.saturating_sub(frame.publish_time_ns) as f64 * 1e-6)
            .collect();
        t.latency_series = per_frame
            .into_iter()
            .map(|(frame, ms)| (ev.s(frame), ms))
            .collect();
        let lat: Vec<f64> = t.latency_series.iter().map(|p| p.1).collect();
        t.latency_ms = [0.5, 0.99].map(|q| assist_stats::quantile_of(&lat, q));
        t.latency_frames = lat.len();
        t.events = ev.list;
        t.events.sort_by(|a, b| a.t_s.total_cmp(&b.t_s));
        Ok(t)
    }
}

/// Every object's pose (table frame, scenario order) in the camera's first message; the
/// scenario's where the camera did not report it.
fn first_objects(topics: &Topics, scn: &Scenario) -> Vec<Pose> {
    let mut poses = scn.world.object_poses();
    if let Some(first) = topics.camera.first() {
        for o in first.message["objects"].as_array().into_iter().flatten() {
            if let Some(i) = o["name"].as_str().and_then(|n| scn.world.object_index(n)) {
                poses[i] = pose_or_identity(&o["pose"]);
            }
        }
    }
    poses
}

/// Adds the event of the first valid intervention goal; returns it and the first prediction within
/// tolerance logged at or after it.
fn first_valid_goal<'a>(
    topics: &Topics<'a>,
    ev: &mut Events,
) -> Option<(&'a Recorded, Option<Vec<KeyframeState>>)> {
    let g = *topics
        .goals
        .iter()
        .find(|g| g.message["goals"][0]["valid"].as_bool() == Some(true))?;
    let goal = &g.message["goals"][0];
    let p = position(&goal["target"]);
    ev.add(
        "first valid intervention goal",
        g,
        format!(
            "goal {}: {} to ({:.3}, {:.3}) before {}, expected gain {:.3}",
            goal["id"],
            goal["object"].as_str().unwrap_or("?"),
            p.x,
            p.y,
            goal["before_keyframe"].as_str().unwrap_or("?"),
            goal["expected_gain"].as_f64().unwrap_or(f64::NAN)
        ),
    );
    let prediction = topics
        .predictions
        .iter()
        .find(|p| {
            p.log_time_ns >= g.log_time_ns && p.message["max_error_ratio"].as_f64().is_some_and(|r| r <= 1.0)
        })
        .and_then(|p| states_of(&p.message));
    Some((g, prediction))
}

/// Adds the event of the first RobotCommand (its motion and target, table frame, m) and returns
/// it.
fn robot_command<'a>(topics: &Topics<'a>, ev: &mut Events) -> Option<&'a Recorded> {
    let c = *topics.commands.first()?;
    let p = position(&c.message["target"]);
    let points = c.message["points"].as_array().map_or(0, Vec::len);
    let duration = c.message["points"]
        .as_array()
        .and_then(|a| a.last())
        .and_then(|x| x["time_s"].as_f64());
    ev.add(
        "robot command",
        c,
        format!(
            "goal {}, kind {}, {points} points over {:.1} s, to ({:.3}, {:.3})",
            c.message["goal_id"],
            c.message["kind"],
            duration.unwrap_or(0.0),
            p.x,
            p.y
        ),
    );
    Some(c)
}

/// Whether the robot reported `command`'s goal done; adds that event and, if the camera later saw
/// the object within 1 cm of the command's target, that one too.
fn goal_done(topics: &Topics, command: Option<&Recorded>, ev: &mut Events) -> bool {
    let Some(c) = command else {
        return false;
    };
    let Some(id) = c.message["goal_id"].as_u64() else {
        return false;
    };
    let Some(d) = topics.states.iter().find(|r| {
        r.message["done_goals"]
            .as_array()
            .is_some_and(|d| d.iter().any(|x| x.as_u64() == Some(id)))
    }) else {
        return false;
    };
    ev.add(
        "goal done (RobotState)",
        d,
        format!("goal {}", c.message["goal_id"]),
    );
    let target = position(&c.message["target"]);
    let name = c.message["object"].as_str().unwrap_or("");
    let seen = topics
        .camera
        .iter()
        .filter(|r| r.log_time_ns >= d.log_time_ns)
        .find_map(|r| {
            r.message["objects"]
                .as_array()?
                .iter()
                .find(|o| o["name"].as_str() == Some(name))
                .and_then(|o| {
                    let p = position(&o["pose"]);
                    ((p - target).norm() < 0.01).then_some((r, p))
                })
        });
    if let Some((r, p)) = seen {
        ev.add(
            "the camera sees the object at its target",
            r,
            format!(
                "{name} at ({:.3}, {:.3}), {:.1} mm from the target",
                p.x,
                p.y,
                (p - target).norm() * 1e3
            ),
        );
    }
    true
}

/// Per camera frame a goal used, the frame and the ms from its stamp to the log time of the first
/// InterventionGoals logged after the frame and computed from object poses stamped at or after it
/// (`inputs.objects_stamp_ns`; frames no goal used are left out). Goals and frames are each in
/// log order.
fn frame_to_goal_ms<'a>(topics: &Topics<'a>) -> Vec<(&'a Recorded, f64)> {
    let goals: Vec<(u64, u64)> = topics
        .goals
        .iter()
        .map(|g| {
            (
                g.message["inputs"]["objects_stamp_ns"].as_u64().unwrap_or(0),
                g.log_time_ns,
            )
        })
        .collect();
    let mut first = 0;
    topics
        .camera
        .iter()
        .filter_map(|c| {
            let (stamp, logged) = (c.publish_time_ns, c.log_time_ns);
            while first < goals.len() && goals[first].1 < logged {
                first += 1;
            }
            goals[first..]
                .iter()
                .find(|(used, _)| *used >= stamp)
                .map(|(_, goal_logged)| (*c, goal_logged.saturating_sub(stamp) as f64 * 1e-6))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    /// A recorded pose decodes to its position (m) and rotation; a short, non-number, missing or
    /// non-unit one to the identity.
    #[test]
    fn recorded_poses_decode_and_malformed_ones_are_the_identity() {
        let p = pose_or_identity(&json!({
            "position_m": [0.1, -0.2, 0.3],
            "quaternion_xyzw": [0.0, 0.0, std::f64::consts::FRAC_1_SQRT_2, std::f64::consts::FRAC_1_SQRT_2],
        }));
        assert_eq!(p.translation.vector, Vector3::new(0.1, -0.2, 0.3));
        assert!((p.rotation.euler_angles().2 - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
        for bad in [
            json!({ "position_m": [0.1, 0.2], "quaternion_xyzw": [0.0, 0.0, 0.0, 1.0] }),
            json!({ "position_m": [0.1, null, 0.3], "quaternion_xyzw": [0.0, 0.0, 0.0, 1.0] }),
            json!({ "position_m": [0.1, 0.2, 0.3], "quaternion_xyzw": [0.0, 0.0, 0.0, 2.0] }),
            json!({ "quaternion_xyzw": [0.0, 0.0, 0.0, 1.0] }),
        ] {
            assert_eq!(pose_or_identity(&bad), Pose::identity(), "{bad}");
        }
    }

    fn recorded(topic: &str, log_ms: u64, stamp_ms: u64, message: Value) -> Recorded {
        Recorded {
            topic: topic.to_owned(),
            log_time_ns: log_ms * 1_000_000,
            publish_time_ns: stamp_ms * 1_000_000,
            message,
        }
    }

    /// A frame's latency runs from its stamp to the first goal logged after the frame that used
    /// object poses at least as new; a goal on older poses, or logged before the frame arrived
    /// (even on a newer pose of another source), does not count; a frame no goal used is left out.
    #[test]
    fn a_frame_counts_until_the_first_goal_that_used_it() {
        use assist_msgs::services::{INTERVENTION_GOALS, OBJECT_POSES};
        let frame = |log, stamp| {
            let m = json!({"objects": [{"name": "glass", "tags_seen": 2}]});
            recorded(OBJECT_POSES, log, stamp, m)
        };
        let goal = |log, objects_ms: u64| {
            let m = json!({"inputs": {"objects_stamp_ns": objects_ms * 1_000_000}});
            recorded(INTERVENTION_GOALS, log, objects_ms, m)
        };
        let all = vec![
            goal(95, 101), // before frame 1 arrived: another source's newer pose
            frame(100, 70),
            goal(105, 60), // on older poses
            goal(112, 70), // frame 1 used: 112 - 70 = 42 ms
            frame(140, 110),
            goal(150, 110),  // frame 2: 40 ms
            frame(170, 150), // no goal after it
        ];
        let topics = Topics::of(&all);
        let lat: Vec<f64> = frame_to_goal_ms(&topics).into_iter().map(|(_, ms)| ms).collect();
        assert_eq!(lat, vec![42.0, 40.0]);
    }
}
