//! `assistctl topics`, `echo TOPIC`, `hz TOPIC`: what flows on the topics, as `ros2 topic` shows
//! it. `topics` lists our topics (type, producer, whether the service exists and how many nodes
//! are attached) and any other topic of the domain; `echo` prints each message as one JSON line
//! (`assist_record::json`; a camera image as its size and tags); `hz` counts messages per second
//! and reports the rate, the intervals and the stamps' age. Each waits on the topic's event.

use std::time::{Duration, Instant};

use anyhow::{bail, Result};
use assist_ipc::{now_ns, Domain, Ipc, TopicSubscriber};
use assist_msgs::services::*;
use assist_msgs::{
    BodySkeleton, CameraImage, HumanPosture, InterventionGoals, ObjectPoses, Payload, Prediction,
    RobotCommand, RobotState,
};
use assist_record::json;
use iceoryx2::prelude::*;
use iceoryx2::waitset::WaitSetRunResult;
use serde_json::{json, Value};

/// Our topics: name, payload type, who publishes it.
pub const TOPICS: [(&str, &str, &str); 8] = [
    (
        OBJECT_POSES,
        "ObjectPoses",
        "marker-detector, robot-adapter (moved objects)",
    ),
    (CAMERA_IMAGE, "CameraImage", "marker-detector"),
    (BODY_SKELETON, "BodySkeleton", "skeleton-adapter"),
    (HUMAN_POSTURE, "HumanPosture", "skeleton-adapter"),
    (PREDICTION, "Prediction", "tcc-solver"),
    (INTERVENTION_GOALS, "InterventionGoals", "tcc-solver"),
    (ROBOT_COMMAND, "RobotCommand", "robot-adapter"),
    (ROBOT_STATE, "RobotState", "robot-adapter"),
];

/// The `topics` table.
pub fn list(domain: &Domain) -> Result<String> {
    let present = domain.list_topics()?;
    let mut s = format!(
        "{:<28} {:<18} {:>5}  {}\n",
        "topic", "type", "nodes", "published by"
    );
    for (name, ty, by) in TOPICS {
        let nodes = present
            .iter()
            .find(|t| t.name == name)
            .map_or("-".to_owned(), |t| t.nodes.to_string());
        s += &format!("{name:<28} {ty:<18} {nodes:>5}  {by}\n");
    }
    for t in present
        .iter()
        .filter(|t| !TOPICS.iter().any(|(n, ..)| *n == t.name))
    {
        s += &format!("{:<28} {:<18} {:>5}  (not ours)\n", t.name, "?", t.nodes);
    }
    Ok(s)
}

/// How long to listen: until `seconds` are over (if given) and at most `count` messages.
#[derive(Debug, Clone, Copy)]
pub struct Listen {
    /// Stop after this long.
    pub seconds: Option<f64>,
    /// Stop after this many messages.
    pub count: Option<u64>,
}

/// Calls `f` with each message of `topic` (header, JSON) until `listen` is met or a signal.
fn each<T: Payload>(
    node: &Node<Ipc>,
    topic: &str,
    listen: Listen,
    to_json: fn(&T) -> Value,
    f: &mut dyn FnMut(&assist_msgs::Header, Value),
) -> Result<()> {
    let sub = TopicSubscriber::<T>::new(node, topic)?;
    let end = listen
        .seconds
        .map(|s| Instant::now() + Duration::from_secs_f64(s));
    // One WaitSet on the topic's event: a message wakes it, SIGINT/SIGTERM end it.
    let waitset = WaitSetBuilder::new().create::<Ipc>()?;
    let _guard = waitset.attach_notification(&sub.listener)?;
    let mut n = 0u64;
    loop {
        sub.drain(|m: &T| {
            if listen.count.is_none_or(|c| n < c) {
                f(m.header(), to_json(m));
                n += 1;
            }
        })?;
        if listen.count.is_some_and(|c| n >= c) || end.is_some_and(|e| Instant::now() >= e) {
            return Ok(());
        }
        let run = match end {
            Some(e) => waitset.wait_and_process_once_with_timeout(
                |_| CallbackProgression::Continue,
                e.saturating_duration_since(Instant::now()),
            )?,
            None => waitset.wait_and_process_once(|_| CallbackProgression::Continue)?,
        };
        if matches!(
            run,
            WaitSetRunResult::TerminationRequest | WaitSetRunResult::Interrupt
        ) {
            return Ok(());
        }
    }
}

fn camera_json(m: &CameraImage) -> Value {
    let n = (m.n_tags as usize).min(m.tags.len());
    json!({
        "header": json::header(&m.header),
        "width": m.width, "height": m.height, "jpeg_bytes": m.jpeg_len,
        "tags": m.tags[..n].iter().map(|t| json!({ "id": t.id, "corners_px": t.corners_px })).collect::<Vec<_>>(),
    })
}

fn skeleton_json(m: &BodySkeleton) -> Value {
    json!({
        "header": json::header(&m.header),
        "body_id": m.body_id,
        "joints_m": m.joints.iter().map(|j| j.position_m).collect::<Vec<_>>(),
    })
}

/// Every message of `topic` until `listen` is met, to `f`.
pub fn listen(
    domain: &Domain,
    topic: &str,
    listen: Listen,
    f: &mut dyn FnMut(&assist_msgs::Header, Value),
) -> Result<()> {
    let node = domain.node(&format!("assistctl-topic-{}", std::process::id()))?;
    match topic {
        OBJECT_POSES => each::<ObjectPoses>(&node, topic, listen, json::object_poses, f),
        CAMERA_IMAGE => each::<CameraImage>(&node, topic, listen, camera_json, f),
        BODY_SKELETON => each::<BodySkeleton>(&node, topic, listen, skeleton_json, f),
        HUMAN_POSTURE => each::<HumanPosture>(&node, topic, listen, json::human_posture, f),
        PREDICTION => each::<Prediction>(&node, topic, listen, json::prediction, f),
        INTERVENTION_GOALS => each::<InterventionGoals>(&node, topic, listen, json::intervention_goals, f),
        ROBOT_COMMAND => each::<RobotCommand>(&node, topic, listen, json::robot_command, f),
        ROBOT_STATE => each::<RobotState>(&node, topic, listen, json::robot_state, f),
        _ => bail!(
            "unknown topic \"{topic}\"; ours: {}",
            TOPICS.map(|(n, ..)| n).join(", ")
        ),
    }
}

/// What `hz` measured.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Rate {
    /// Messages.
    pub messages: u64,
    /// Intervals between arrivals, s.
    pub intervals_s: Vec<f64>,
    /// Ages of the stamps at arrival, s.
    pub ages_s: Vec<f64>,
}

impl Rate {
    /// Adds a message that arrived at `at_ns` stamped `stamp_ns` (ns since the Unix epoch), the
    /// previous one having arrived at `last_ns`.
    pub fn add(&mut self, at_ns: u64, stamp_ns: u64, last_ns: Option<u64>) {
        self.messages += 1;
        if let Some(l) = last_ns {
            self.intervals_s.push(at_ns.saturating_sub(l) as f64 * 1e-9);
        }
        self.ages_s.push(at_ns.saturating_sub(stamp_ns) as f64 * 1e-9);
    }

    /// One line: mean rate, min/max interval, stamp age p50/p99.
    pub fn line(&self) -> String {
        if self.intervals_s.is_empty() {
            return format!("{} message(s): no rate yet", self.messages);
        }
        let mean = self.intervals_s.iter().sum::<f64>() / self.intervals_s.len() as f64;
        let assist_stats::Spread { min: lo, max: hi, .. } = assist_stats::Spread::of(&self.intervals_s);
        let [p50, p99] = [0.5, 0.99].map(|q| assist_stats::quantile_of(&self.ages_s, q));
        format!(
            "average rate {:.2} Hz over {} messages; interval min {:.1} ms, max {:.1} ms; stamp age p50 {:.1} ms, p99 {:.1} ms",
            1.0 / mean,
            self.messages,
            lo * 1e3,
            hi * 1e3,
            p50 * 1e3,
            p99 * 1e3
        )
    }
}

/// `hz`: the rate of `topic` over `seconds`, a line each second. The first message is not counted
/// (it may be the topic's history, sent before `hz` listened).
pub fn hz(domain: &Domain, topic: &str, seconds: Option<f64>) -> Result<Rate> {
    let mut rate = Rate::default();
    let mut last = None;
    let mut first = true;
    let mut next_line = Instant::now() + Duration::from_secs(1);
    listen(domain, topic, Listen { seconds, count: None }, &mut |h, _| {
        let at = now_ns();
        if std::mem::take(&mut first) {
            last = Some(at);
            return;
        }
        rate.add(at, h.stamp_ns, last);
        last = Some(at);
        if Instant::now() >= next_line {
            println!("{}", rate.line());
            next_line += Duration::from_secs(1);
        }
    })?;
    Ok(rate)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_rate_line_gives_the_mean_rate_and_the_extremes() {
        let mut r = Rate::default();
        let mut last = None;
        for (k, at) in [0u64, 100, 200, 350].iter().enumerate() {
            let at_ns = 1_000_000_000 + at * 1_000_000;
            r.add(at_ns, at_ns - 5_000_000 * (k as u64 + 1), last);
            last = Some(at_ns);
        }
        let line = r.line();
        assert!(line.starts_with("average rate 8.57 Hz over 4 messages"), "{line}");
        assert!(line.contains("min 100.0 ms, max 150.0 ms"), "{line}");
    }
}
