//! What happened in a recorded live run: the events in order, the input rates, and the latency
//! from each camera frame's stamp (ObjectPoses `header.stamp_ns`: when the frame was acquired) to
//! the first InterventionGoals whose stamp (the newest input it used) is at or after it.

use std::path::Path;

use anyhow::{Context, Result};
use assist_model::Pose;
use assist_record::{read_messages, Recorded};
use assist_scenario::Scenario;
use assist_tcc::state::KeyframeState;
use nalgebra::{Quaternion, Translation3, UnitQuaternion, Vector3};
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
    /// The object poses of the camera's first message (scenario order; the scenario's where unseen).
    pub first_objects: Vec<Pose>,
    /// The prediction published with the first valid goal.
    pub first_valid_prediction: Option<Vec<KeyframeState>>,
    /// The last feasible prediction.
    pub last_prediction: Option<Vec<KeyframeState>>,
    /// The robot reported the goal done.
    pub done: bool,
}

fn f64s(v: &Value) -> Vec<f64> {
    v.as_array()
        .map(|a| a.iter().filter_map(Value::as_f64).collect())
        .unwrap_or_default()
}

fn pose_of(v: &Value) -> Pose {
    let (p, q) = (f64s(&v["position_m"]), f64s(&v["quaternion_xyzw"]));
    if p.len() != 3 || q.len() != 4 {
        return Pose::identity();
    }
    Pose::from_parts(
        Translation3::new(p[0], p[1], p[2]),
        UnitQuaternion::from_quaternion(Quaternion::new(q[3], q[0], q[1], q[2])).to_rotation_matrix(),
    )
}

fn position(v: &Value) -> Vector3<f64> {
    pose_of(v).translation.vector
}

fn states_of(p: &Value) -> Option<Vec<KeyframeState>> {
    p["keyframes"].as_array().map(|kfs| {
        kfs.iter()
            .map(|k| KeyframeState {
                human_q: f64s(&k["human_q"]),
                robot_q: f64s(&k["robot_q"]),
                objects: k["objects"]
                    .as_array()
                    .map(|o| o.iter().map(pose_of).collect())
                    .unwrap_or_default(),
            })
            .collect()
    })
}

fn rate(msgs: &[&Recorded]) -> f64 {
    match (msgs.first(), msgs.last()) {
        (Some(a), Some(b)) if msgs.len() > 1 && b.log_time_ns > a.log_time_ns => {
            (msgs.len() - 1) as f64 / ((b.log_time_ns - a.log_time_ns) as f64 * 1e-9)
        }
        _ => 0.0,
    }
}

impl Timeline {
    /// Reads the recording `path` of a run of scenario `scn`.
    pub fn read(path: &Path, scn: &Scenario) -> Result<Self> {
        use assist_msgs::services::{
            HUMAN_POSTURE, INTERVENTION_GOALS, OBJECT_POSES, PREDICTION, ROBOT_COMMAND, ROBOT_STATE,
        };
        let all = read_messages(path)?;
        let t0 = all.first().context("the recording is empty")?.log_time_ns;
        let s = |r: &Recorded| (r.log_time_ns.saturating_sub(t0)) as f64 * 1e-9;
        let on = |topic: &str| all.iter().filter(|r| r.topic == topic).collect::<Vec<_>>();
        let objects = on(OBJECT_POSES);
        // The camera's messages carry tags; the simulated robot's do not.
        let seen_by_camera = |r: &Recorded| {
            r.message["objects"]
                .as_array()
                .is_some_and(|o| o.iter().any(|x| x["tags_seen"].as_u64() > Some(0)))
        };
        let camera: Vec<&Recorded> = objects.iter().copied().filter(|r| seen_by_camera(r)).collect();
        let robot_objects: Vec<&Recorded> = objects.iter().copied().filter(|r| !seen_by_camera(r)).collect();
        let posture = on(HUMAN_POSTURE);
        let goals = on(INTERVENTION_GOALS);
        let predictions = on(PREDICTION);
        let commands = on(ROBOT_COMMAND);
        let states = on(ROBOT_STATE);
        let mut t = Timeline {
            messages: all.len(),
            duration_s: s(all.last().expect("non-empty")),
            camera_hz: rate(&camera),
            robot_objects_hz: rate(&robot_objects),
            posture_hz: rate(&posture),
            goals_hz: rate(&goals),
            first_objects: scn.world.object_poses(),
            ..Timeline::default()
        };
        let mut event = |what, at: &Recorded, details: String| {
            t.events.push(TimelineEvent {
                what,
                t_s: s(at),
                details,
            })
        };
        if let Some(c) = camera.first() {
            event(
                "first ObjectPoses from the camera",
                c,
                format!("{} objects", c.message["objects"].as_array().map_or(0, Vec::len)),
            );
        }
        if let Some(p) = posture.first() {
            event("first HumanPosture", p, String::new());
        }
        let valid = goals
            .iter()
            .find(|g| g.message["goals"][0]["valid"].as_bool() == Some(true));
        if let Some(g) = valid {
            let goal = &g.message["goals"][0];
            let p = position(&goal["target"]);
            event(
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
            t.first_valid_prediction = predictions
                .iter()
                .find(|p| {
                    p.log_time_ns >= g.log_time_ns
                        && p.message["max_error_ratio"].as_f64().is_some_and(|r| r <= 1.0)
                })
                .and_then(|p| states_of(&p.message));
        }
        let command = commands.first();
        if let Some(c) = command {
            let p = position(&c.message["target"]);
            let points = c.message["points"].as_array().map_or(0, Vec::len);
            let duration = c.message["points"]
                .as_array()
                .and_then(|a| a.last())
                .and_then(|x| x["time_s"].as_f64());
            event(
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
        }
        let goal_id = command.and_then(|c| c.message["goal_id"].as_u64());
        let done = goal_id.and_then(|id| {
            states.iter().find(|r| {
                r.message["done_goals"]
                    .as_array()
                    .is_some_and(|d| d.iter().any(|x| x.as_u64() == Some(id)))
            })
        });
        if let (Some(d), Some(c)) = (done, command) {
            t.done = true;
            event(
                "goal done (RobotState)",
                d,
                format!("goal {}", c.message["goal_id"]),
            );
            let target = position(&c.message["target"]);
            let name = c.message["object"].as_str().unwrap_or("");
            let seen = camera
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
                event(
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
        }
        if let Some(first) = camera.first() {
            for o in first.message["objects"].as_array().into_iter().flatten() {
                if let Some(i) = o["name"].as_str().and_then(|n| scn.world.object_index(n)) {
                    t.first_objects[i] = pose_of(&o["pose"]);
                }
            }
        }
        t.last_prediction = predictions
            .iter()
            .rev()
            .find(|p| p.message["max_error_ratio"].as_f64().is_some_and(|r| r <= 1.0))
            .and_then(|p| states_of(&p.message));
        // Frame → goal latency.
        let goal_stamps: Vec<(u64, u64)> = goals.iter().map(|g| (g.publish_time_ns, g.log_time_ns)).collect();
        let lat: Vec<f64> = camera
            .iter()
            .filter_map(|c| {
                goal_stamps
                    .iter()
                    .find(|(stamp, _)| *stamp >= c.publish_time_ns)
                    .map(|(_, logged)| logged.saturating_sub(c.publish_time_ns) as f64 * 1e-6)
            })
            .collect();
        t.latency_ms = [0.5, 0.99].map(|q| assist_stats::quantile_of(&lat, q));
        t.latency_frames = lat.len();
        t.events.sort_by(|a, b| a.t_s.total_cmp(&b.t_s));
        Ok(t)
    }
}
