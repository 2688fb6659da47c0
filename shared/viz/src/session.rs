//! The view's session: subscribed to every topic of `assist_msgs::services` in the environment's
//! iceoryx2 domain (`ASSIST_IOX2_PREFIX` / `ASSIST_IOX2_ROOT`), each message converted when it
//! arrives (one WaitSet over the topics' listeners) and logged to the sinks: an MCAP file (zstd
//! chunks, ended every [`FLUSH_PERIOD`] so that a killed recorder loses at most that much; the
//! URDFs and the scenario attached; metadata) and/or a Foxglove WebSocket server on 127.0.0.1.
//! Runs until its duration is over, SIGINT or SIGTERM.

use std::collections::BTreeMap;
use std::fs::File;
use std::io::BufWriter;
use std::path::PathBuf;
use std::sync::Arc;
use std::time::{Duration, Instant};

use anyhow::{Context as _, Result};
use assist_ipc::{now_ns, Domain, Ipc, TopicSubscriber};
use assist_msgs::services;
use assist_msgs::{
    CameraImage, HumanPosture, InterventionGoals, ObjectPoses, Prediction, RobotCommand, RobotState,
};
use foxglove::websocket::{ChannelView, Client, ServerListener};
use foxglove::{Context, McapAttachment, McapWriteOptions, McapWriterHandle, WebSocketServerHandle};
use iceoryx2::prelude::*;
use iceoryx2::waitset::WaitSetRunResult;

use crate::channels::{Channels, Latched};
use crate::scene::{SceneData, SceneModel};

/// How often the MCAP file's open chunk is written out, at most the data a `kill -9` loses.
pub const FLUSH_PERIOD: Duration = Duration::from_millis(500);

/// What [`run`] does.
#[derive(Debug, Clone)]
pub struct SessionOptions {
    /// Write the MCAP file here (created or truncated).
    pub mcap: Option<PathBuf>,
    /// Serve the Foxglove WebSocket protocol on 127.0.0.1 at this port (0: any free port).
    pub port: Option<u16>,
    /// Stop after this long (otherwise at SIGINT/SIGTERM).
    pub duration: Option<Duration>,
    /// Metadata written into the MCAP file (`assist` record): the commit, the calibration, …
    pub metadata: BTreeMap<String, String>,
}

/// What [`run`] did.
#[derive(Debug, Clone, PartialEq)]
pub struct SessionSummary {
    /// Messages received per iceoryx2 topic.
    pub counts: BTreeMap<String, u64>,
    /// Messages that did not convert for the 3-D view.
    pub errors: u64,
    /// How long it ran, s.
    pub seconds: f64,
}

impl SessionSummary {
    /// The summary table: one row per topic with its messages and mean rate, then the total.
    pub fn table(&self) -> String {
        let rate = |n: u64| n as f64 / self.seconds.max(1e-9);
        let mut s = format!("{:<28} {:>9} {:>9}\n", "topic", "messages", "rate Hz");
        for (topic, n) in &self.counts {
            s += &format!("{topic:<28} {n:>9} {:>9.1}\n", rate(*n));
        }
        let total: u64 = self.counts.values().sum();
        s += &format!("{:<28} {total:>9} {:>9.1}\n", "total", rate(total));
        if self.errors > 0 {
            s += &format!(
                "{} message(s) not drawn (malformed; kept on their JSON topics)\n",
                self.errors
            );
        }
        s
    }
}

/// The subscribers, one per topic.
struct Topics {
    objects: TopicSubscriber<ObjectPoses>,
    posture: TopicSubscriber<HumanPosture>,
    prediction: TopicSubscriber<Prediction>,
    goals: TopicSubscriber<InterventionGoals>,
    command: TopicSubscriber<RobotCommand>,
    state: TopicSubscriber<RobotState>,
    camera: TopicSubscriber<CameraImage>,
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
            camera: TopicSubscriber::new(node, services::CAMERA_IMAGE)?,
        })
    }

    /// Hands every queued message to its handler, logged now (the scene's robot and object state
    /// first, so that goals and paths start from the newest measurement).
    fn drain(&self, ch: &mut Channels, model: &SceneModel, data: &mut SceneData) -> Result<()> {
        self.state.drain(|m| ch.robot_state(model, data, m, now_ns()))?;
        self.objects
            .drain(|m| ch.object_poses(model, data, m, now_ns()))?;
        self.posture.drain(|m| ch.posture(model, data, m, now_ns()))?;
        self.prediction.drain(|m| ch.prediction(m, now_ns()))?;
        self.goals.drain(|m| ch.goals(model, data, m, now_ns()))?;
        self.command.drain(|m| ch.command(model, data, m, now_ns()))?;
        self.camera.drain(|m| ch.camera_image(m, now_ns()))?;
        ch.draw_prediction(model, data, now_ns());
        Ok(())
    }
}

/// Sends the latched topics to each client that subscribes to one.
struct Latch(Arc<Vec<Latched>>);

impl ServerListener for Latch {
    fn on_subscribe(&self, client: Client, channel: ChannelView) {
        for l in self.0.iter().filter(|l| l.id() == channel.id()) {
            l.send_to(client.sink_id());
        }
    }
}

type Mcap = McapWriterHandle<BufWriter<File>>;

fn open_mcap(ctx: &Arc<Context>, model: &SceneModel, opts: &SessionOptions, path: &PathBuf) -> Result<Mcap> {
    let file = File::create(path).with_context(|| format!("creating {}", path.display()))?;
    let options = McapWriteOptions::new()
        .profile("assist")
        .compression(Some(foxglove::McapCompression::Zstd))
        .chunk_size(Some(1 << 20));
    let mcap = ctx
        .mcap_writer_with_options(options)
        .create(BufWriter::new(file))
        .with_context(|| format!("starting the MCAP file {}", path.display()))?;
    let mut metadata = opts.metadata.clone();
    metadata.insert("scenario".into(), model.scenario.clone());
    mcap.write_metadata("assist", metadata)?;
    let t = now_ns();
    for a in &model.attachments {
        mcap.attach(&McapAttachment {
            log_time: t,
            create_time: t,
            name: a.name.clone(),
            media_type: a.media_type.clone(),
            data: std::borrow::Cow::Borrowed(a.text.as_bytes()),
        })?;
    }
    Ok(mcap)
}

fn start_server(ctx: &Arc<Context>, latched: &Arc<Vec<Latched>>, port: u16) -> Result<WebSocketServerHandle> {
    ctx.websocket_server()
        .name("assist")
        .bind("127.0.0.1", port)
        .listener(Arc::new(Latch(latched.clone())))
        .start_blocking()
        .with_context(|| format!("serving the live view on 127.0.0.1:{port}"))
}

/// Runs the session; `started(port)` is called once the sinks are up (with the WebSocket port,
/// if serving), `progress(elapsed_s, messages)` about once a second.
pub fn run(
    model: &SceneModel,
    opts: &SessionOptions,
    started: &mut dyn FnMut(Option<u16>),
    progress: &mut dyn FnMut(f64, u64),
) -> Result<SessionSummary> {
    let domain = Domain::from_env()?;
    let node = domain.node(&format!("assist-view-{}", std::process::id()))?;
    let topics = Topics::new(&node)?;
    let ctx = Context::new();
    let mut channels = Channels::new(&ctx, model, now_ns())?;
    let mut data = SceneData::new(model);
    let mcap = opts
        .mcap
        .as_ref()
        .map(|p| open_mcap(&ctx, model, opts, p))
        .transpose()?;
    let server = opts
        .port
        .map(|p| start_server(&ctx, &channels.latched, p))
        .transpose()?;
    for l in channels.latched.iter() {
        l.send_to(None);
    }
    started(server.as_ref().map(|s| s.port()));
    let start = Instant::now();
    serve(
        &topics,
        &mut channels,
        model,
        &mut data,
        mcap.as_ref(),
        opts.duration,
        progress,
    )?;
    if let Some(m) = mcap {
        m.close().context("finishing the MCAP file")?;
    }
    if let Some(s) = server {
        s.stop().wait_blocking();
    }
    Ok(SessionSummary {
        counts: channels.counts,
        errors: channels.errors,
        seconds: start.elapsed().as_secs_f64(),
    })
}

/// The session's loop: one WaitSet over the topics, each wake-up draining them into the
/// channels; the MCAP file flushed every [`FLUSH_PERIOD`], progress every second, until
/// `duration` is over or a signal comes.
fn serve(
    topics: &Topics,
    channels: &mut Channels,
    model: &SceneModel,
    data: &mut SceneData,
    mcap: Option<&Mcap>,
    duration: Option<Duration>,
    progress: &mut dyn FnMut(f64, u64),
) -> Result<()> {
    let waitset = WaitSetBuilder::new().create::<Ipc>()?;
    let _guards = [
        waitset.attach_notification(&topics.objects.listener)?,
        waitset.attach_notification(&topics.posture.listener)?,
        waitset.attach_notification(&topics.prediction.listener)?,
        waitset.attach_notification(&topics.goals.listener)?,
        waitset.attach_notification(&topics.command.listener)?,
        waitset.attach_notification(&topics.state.listener)?,
        waitset.attach_notification(&topics.camera.listener)?,
    ];
    let start = Instant::now();
    let end = duration.map(|d| start + d);
    let (mut next_progress, mut next_flush) = (start + Duration::from_secs(1), start + FLUSH_PERIOD);
    loop {
        let mut until = end
            .map_or(next_progress, |t| t.min(next_progress))
            .min(next_flush);
        if let Some(due_ns) = channels.prediction_due_ns() {
            until = until.min(Instant::now() + Duration::from_nanos(due_ns.saturating_sub(now_ns())));
        }
        let timeout = until.saturating_duration_since(Instant::now());
        let run = waitset.wait_and_process_once_with_timeout(|_| CallbackProgression::Continue, timeout)?;
        topics.drain(channels, model, data)?;
        let now = Instant::now();
        if now >= next_flush {
            if let Some(m) = mcap {
                m.flush()?;
            }
            next_flush = now + FLUSH_PERIOD;
        }
        if now >= next_progress {
            progress((now - start).as_secs_f64(), channels.counts.values().sum());
            next_progress = now + Duration::from_secs(1);
        }
        let over = end.is_some_and(|t| now >= t);
        if over
            || matches!(
                run,
                WaitSetRunResult::TerminationRequest | WaitSetRunResult::Interrupt
            )
        {
            return Ok(());
        }
    }
}

#[cfg(test)]
mod tests {
    use super::SessionSummary;

    #[test]
    fn the_summary_lists_each_topic_with_its_rate_and_the_total() {
        let summary = SessionSummary {
            counts: [("assist/a".to_owned(), 10), ("assist/b".to_owned(), 30)].into(),
            errors: 2,
            seconds: 2.0,
        };
        let table = summary.table();
        let rows: Vec<Vec<&str>> = table.lines().map(|l| l.split_whitespace().collect()).collect();
        assert_eq!(rows[0], ["topic", "messages", "rate", "Hz"]);
        assert_eq!(rows[1], ["assist/a", "10", "5.0"]);
        assert_eq!(rows[2], ["assist/b", "30", "15.0"]);
        assert_eq!(rows[3], ["total", "40", "20.0"]);
        assert!(rows[4].starts_with(&["2", "message(s)"]));
    }
}
