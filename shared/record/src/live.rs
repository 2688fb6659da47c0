//! The iceoryx2 side: [`record`] subscribes to every topic of `assist_msgs::services` and writes
//! what arrives; [`replay`] publishes a file's ObjectPoses and HumanPosture at their recorded
//! pace (stamped anew, `source_pid` kept so consumers still tell the camera from the simulated
//! robot). Both run in the domain of the environment (`ASSIST_IOX2_PREFIX` / `ASSIST_IOX2_ROOT`)
//! until their end, SIGINT or SIGTERM.

use std::collections::BTreeMap;
use std::path::PathBuf;
use std::time::{Duration, Instant};

use anyhow::{bail, Result};
use assist_ipc::{now_ns, Domain, Ipc, TopicPublisher, TopicSubscriber};
use assist_msgs::services;
use assist_msgs::{
    HumanPosture, InterventionGoals, ObjectPoses, Prediction, RobotCommand, RobotState, SCHEMA_VERSION,
};
use iceoryx2::prelude::*;
use iceoryx2::waitset::WaitSetRunResult;

use crate::file::{read_inputs, McapRecorder, RecordedInput};
use crate::json;

/// What [`record`] does.
#[derive(Debug, Clone)]
pub struct RecordOptions {
    /// The MCAP file to write.
    pub out: PathBuf,
    /// Stop after this long (otherwise at SIGINT/SIGTERM).
    pub duration: Option<Duration>,
}

/// What [`replay`] does.
#[derive(Debug, Clone)]
pub struct ReplayOptions {
    /// The MCAP file to read.
    pub input: PathBuf,
    /// Start again at the end.
    pub repeat: bool,
}

/// The subscribers of [`record`], one per topic of `assist_msgs::services`.
struct Topics {
    objects: TopicSubscriber<ObjectPoses>,
    posture: TopicSubscriber<HumanPosture>,
    prediction: TopicSubscriber<Prediction>,
    goals: TopicSubscriber<InterventionGoals>,
    command: TopicSubscriber<RobotCommand>,
    state: TopicSubscriber<RobotState>,
}

impl Topics {
    fn new(node: &Node<Ipc>) -> Result<Self> {
        Ok(Self {
            objects: TopicSubscriber::new(node, services::OBJECT_POSES)?,
            posture: TopicSubscriber::new(node, services::HUMAN_POSTURE)?,
            prediction: TopicSubscriber::new(node, services::PREDICTION)?,
            goals: TopicSubscriber::new(node, services::INTERVENTION_GOALS)?,
            command: TopicSubscriber::new(node, services::ROBOT_COMMAND)?,
            state: TopicSubscriber::new(node, services::ROBOT_STATE)?,
        })
    }

    /// Writes every queued message of every topic to `out`, logged now, published at its stamp.
    fn drain_into(&self, out: &mut McapRecorder) -> Result<()> {
        let mut failed: Option<anyhow::Error> = None;
        let mut write = |topic: &str, type_name: &str, stamp_ns: u64, v: serde_json::Value| {
            if failed.is_none() {
                if let Err(e) = out.write(topic, type_name, now_ns(), stamp_ns, &v) {
                    failed = Some(e);
                }
            }
        };
        use services::*;
        self.objects.drain(|m| {
            write(
                OBJECT_POSES,
                "assist::ObjectPoses",
                m.header.stamp_ns,
                json::object_poses(m),
            )
        })?;
        self.posture.drain(|m| {
            write(
                HUMAN_POSTURE,
                "assist::HumanPosture",
                m.header.stamp_ns,
                json::human_posture(m),
            )
        })?;
        self.prediction.drain(|m| {
            write(
                PREDICTION,
                "assist::Prediction",
                m.header.stamp_ns,
                json::prediction(m),
            )
        })?;
        self.goals.drain(|m| {
            let v = json::intervention_goals(m);
            write(
                INTERVENTION_GOALS,
                "assist::InterventionGoals",
                m.header.stamp_ns,
                v,
            )
        })?;
        self.command.drain(|m| {
            write(
                ROBOT_COMMAND,
                "assist::RobotCommand",
                m.header.stamp_ns,
                json::robot_command(m),
            )
        })?;
        self.state.drain(|m| {
            write(
                ROBOT_STATE,
                "assist::RobotState",
                m.header.stamp_ns,
                json::robot_state(m),
            )
        })?;
        failed.map_or(Ok(()), Err)
    }
}

/// What [`record`] wrote.
#[derive(Debug, Clone, PartialEq)]
pub struct RecordSummary {
    /// Messages written per topic.
    pub counts: BTreeMap<String, u64>,
    /// How long it recorded, s.
    pub seconds: f64,
}

impl RecordSummary {
    /// The summary table: one row per topic with its messages and mean rate, then the total.
    pub fn table(&self) -> String {
        let mut s = format!("{:<28} {:>9} {:>9}\n", "topic", "messages", "rate Hz");
        for (topic, n) in &self.counts {
            s += &format!("{topic:<28} {n:>9} {:>9.1}\n", *n as f64 / self.seconds.max(1e-9));
        }
        let total: u64 = self.counts.values().sum();
        s + &format!(
            "{:<28} {total:>9} {:>9.1}\n",
            "total",
            total as f64 / self.seconds.max(1e-9)
        )
    }
}

/// Records until the duration is over or a signal comes; returns what it wrote. Event-driven: one
/// WaitSet over the topics' listeners, each message logged when it arrives. `progress(elapsed_s,
/// messages)` is called about once a second.
pub fn record(opts: &RecordOptions, progress: &mut dyn FnMut(f64, u64)) -> Result<RecordSummary> {
    let domain = Domain::from_env()?;
    let node = domain.node(&format!("assist-recorder-{}", std::process::id()))?;
    let topics = Topics::new(&node)?;
    let mut out = McapRecorder::create(&opts.out)?;
    let waitset = WaitSetBuilder::new().create::<Ipc>()?;
    let _guards = [
        waitset.attach_notification(&topics.objects.listener)?,
        waitset.attach_notification(&topics.posture.listener)?,
        waitset.attach_notification(&topics.prediction.listener)?,
        waitset.attach_notification(&topics.goals.listener)?,
        waitset.attach_notification(&topics.command.listener)?,
        waitset.attach_notification(&topics.state.listener)?,
    ];
    let start = Instant::now();
    let end = opts.duration.map(|d| start + d);
    let mut next_progress = start + Duration::from_secs(1);
    loop {
        // Until the end or the next progress line, whichever comes first.
        let until = end.map_or(next_progress, |t| t.min(next_progress));
        let timeout = until.saturating_duration_since(Instant::now());
        let run = waitset.wait_and_process_once_with_timeout(|_| CallbackProgression::Continue, timeout)?;
        topics.drain_into(&mut out)?;
        let now = Instant::now();
        if now >= next_progress {
            progress((now - start).as_secs_f64(), out.counts.values().sum());
            next_progress = now + Duration::from_secs(1);
        }
        let over = end.is_some_and(|t| now >= t);
        if over
            || matches!(
                run,
                WaitSetRunResult::TerminationRequest | WaitSetRunResult::Interrupt
            )
        {
            let seconds = start.elapsed().as_secs_f64();
            return Ok(RecordSummary {
                counts: out.finish()?,
                seconds,
            });
        }
    }
}

/// Replays the file's sensor messages until its end (or forever with `repeat`), a signal, or an
/// error; returns the messages sent.
pub fn replay(opts: &ReplayOptions) -> Result<u64> {
    let (inputs, skipped) = read_inputs(&opts.input)?;
    if let Some(first) = skipped.first() {
        tracing::warn!(
            "replay: {} recorded message(s) do not decode and are left out; the first: {first}",
            skipped.len()
        );
    }
    let Some(&(t0, _)) = inputs.first() else {
        bail!(
            "{}: no ObjectPoses or HumanPosture to replay",
            opts.input.display()
        );
    };
    let domain = Domain::from_env()?;
    let node = domain.node(&format!("assist-replay-{}", std::process::id()))?;
    let objects = TopicPublisher::<ObjectPoses>::new(&node, services::OBJECT_POSES)?;
    let posture = TopicPublisher::<HumanPosture>::new(&node, services::HUMAN_POSTURE)?;
    let mut sent = 0u64;
    loop {
        let start = Instant::now();
        for (t, input) in &inputs {
            let due = Duration::from_nanos(t - t0);
            // Paced to the recording: one sleep until the message is due (a frame period at most),
            // ended early by SIGINT/SIGTERM through the node.
            while start.elapsed() < due {
                if node.wait(due.saturating_sub(start.elapsed())).is_err() {
                    return Ok(sent);
                }
            }
            match input {
                RecordedInput::Objects(m) => {
                    let mut m = *m;
                    m.header.schema_version = SCHEMA_VERSION;
                    m.header.seq = objects.next_seq();
                    m.header.stamp_ns = now_ns();
                    objects.send(&m)?;
                }
                RecordedInput::Posture(m) => {
                    let mut m = *m;
                    m.header.schema_version = SCHEMA_VERSION;
                    m.header.seq = posture.next_seq();
                    m.header.stamp_ns = now_ns();
                    posture.send(&m)?;
                }
            }
            sent += 1;
        }
        if !opts.repeat {
            return Ok(sent);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::RecordSummary;

    #[test]
    fn the_summary_lists_each_topic_with_its_rate_and_the_total() {
        let summary = RecordSummary {
            counts: [("assist/a".to_owned(), 10), ("assist/b".to_owned(), 30)].into(),
            seconds: 2.0,
        };
        let table = summary.table();
        let rows: Vec<Vec<&str>> = table.lines().map(|l| l.split_whitespace().collect()).collect();
        assert_eq!(rows[0], ["topic", "messages", "rate", "Hz"]);
        assert_eq!(rows[1], ["assist/a", "10", "5.0"]);
        assert_eq!(rows[2], ["assist/b", "30", "15.0"]);
        assert_eq!(rows[3], ["total", "40", "20.0"]);
    }
}
