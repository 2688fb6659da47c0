//! The view's channels in one Foxglove context, and a handler per message kind that converts it
//! and logs it to every sink of the context (the MCAP file, each WebSocket client):
//!
//! | topic | schema | from |
//! |---|---|---|
//! | `/tf` | `foxglove.FrameTransforms` | HumanPosture, RobotState, ObjectPoses |
//! | `/human/joint_states`, `/robot/joint_states` | `foxglove.JointStates` | HumanPosture, RobotState |
//! | `/human/figure` | `foxglove.SceneUpdate` | HumanPosture (the measured person's stick figure) |
//! | `/prediction/keyframes` | `foxglove.SceneUpdate` | Prediction |
//! | `/prediction/tf` | `foxglove.FrameTransforms` (under `keyframe/{name}/`) | Prediction |
//! | `/goals` | `foxglove.SceneUpdate` | InterventionGoals |
//! | `/robot/plan` | `foxglove.SceneUpdate` | RobotCommand |
//! | `/table` (latched) | `foxglove.SceneUpdate` | the scenario |
//! | `/human_description`, `/robot_description`, `/{object}_description` (latched) | `std_msgs/String` (JSON) | the URDFs |
//! | `/camera/image`, `/camera/tags` | `foxglove.CompressedImage`, `ImageAnnotations` | CameraImage ([`camera`]) |
//! | `/camera/calibration`, `/camera/tf` (latched) | `foxglove.CameraCalibration`, `FrameTransforms` (`table` → `camera`) | the calibration |
//! | `/view/ergonomics`, `/view/latency` | JSON schema | drawn predictions, goals ([`metrics`]) |
//! | `assist/…` (the iceoryx2 names) | `assist.<Type>` (JSON schema) | each message as recorded |
//!
//! A latched topic is logged once to every sink that exists and again to each client that
//! subscribes later ([`Latched::send_to`]). The keyframes are drawn from the newest prediction at
//! most every [`KEYFRAME_VIEW_PERIOD_NS`]. A message that does not convert (garbage) is still
//! logged on its own JSON topic, counted and reported once per kind of problem.

use std::borrow::Cow;
use std::collections::BTreeMap;
use std::sync::Arc;

use anyhow::{Context as _, Result};
use assist_msgs::{
    CameraImage, HumanPosture, InterventionGoals, ObjectPoses, Prediction, RobotCommand, RobotState,
};
use assist_record::json;
use foxglove::messages::{
    CameraCalibration, CompressedImage, FrameTransforms, ImageAnnotations, JointStates, SceneUpdate,
};
use foxglove::{Channel, ChannelId, Context, Encode, PartialMetadata, RawChannel, Schema, SinkId};
use serde_json::Value;

use crate::convert::timestamp;
use crate::scene::{self, SceneData, SceneModel};
use crate::{camera, entities, metrics, schema};

/// A topic whose one message every subscriber gets, however late.
pub struct Latched {
    channel: Arc<RawChannel>,
    payload: Vec<u8>,
}

impl Latched {
    /// Logs the message to `sink` (every sink: `None`).
    pub fn send_to(&self, sink: Option<SinkId>) {
        self.channel.log_to_sink(&self.payload, sink);
    }

    /// The channel's id.
    pub fn id(&self) -> ChannelId {
        self.channel.id()
    }
}

fn protobuf_channel<T: Encode>(ctx: &Arc<Context>, topic: &str) -> Result<Arc<RawChannel>> {
    Ok(ctx
        .channel_builder(topic)
        .message_encoding(T::get_message_encoding())
        .schema(T::get_schema())
        .build_raw()?)
}

fn json_channel(
    ctx: &Arc<Context>,
    topic: &str,
    name: &str,
    schema: impl Into<Cow<'static, [u8]>>,
) -> Result<Arc<RawChannel>> {
    Ok(ctx
        .channel_builder(topic)
        .message_encoding("json")
        .schema(Schema::new(name, "jsonschema", schema))
        .build_raw()?)
}

fn log_json(channel: &RawChannel, value: &Value, log_ns: u64) {
    channel.log_with_meta(
        value.to_string().as_bytes(),
        PartialMetadata::with_log_time(log_ns),
    );
}

const STRING_SCHEMA: &str = r#"{"$schema":"http://json-schema.org/draft-07/schema#","title":"std_msgs/String","type":"object","properties":{"data":{"type":"string","description":"the URDF (XML)"}},"required":["data"]}"#;

/// The predicted keyframes are drawn at most this often, ns (10 Hz: the solver published ~118
/// predictions a second and each drawing is ~90 kB of entities and frames in
/// `docs/foxglove/check_output.txt`; every prediction stays on its JSON topic).
pub const KEYFRAME_VIEW_PERIOD_NS: u64 = 100_000_000;

/// The one-shot topics: the table, the URDFs, and (with a calibrated camera) the camera's
/// calibration and its frame.
fn latched_topics(ctx: &Arc<Context>, model: &SceneModel, now_ns: u64) -> Result<Vec<Latched>> {
    let stamp = timestamp(now_ns);
    let mut latched = Vec::new();
    let mut encoded = |topic: &str, channel: Arc<RawChannel>, msg: &dyn Fn(&mut Vec<u8>) -> Result<()>| {
        let mut payload = Vec::new();
        msg(&mut payload).with_context(|| format!("encoding {topic}"))?;
        latched.push(Latched { channel, payload });
        anyhow::Ok(())
    };
    let table = entities::table(model, stamp);
    encoded("/table", protobuf_channel::<SceneUpdate>(ctx, "/table")?, &|b| {
        Ok(table.encode(b)?)
    })?;
    if let Some(c) = &model.camera {
        let calibration = c.calibration(stamp);
        let channel = protobuf_channel::<CameraCalibration>(ctx, "/camera/calibration")?;
        encoded("/camera/calibration", channel, &|b| Ok(calibration.encode(b)?))?;
        let tf = FrameTransforms {
            transforms: vec![c.transform(stamp)],
        };
        let channel = protobuf_channel::<FrameTransforms>(ctx, "/camera/tf")?;
        encoded("/camera/tf", channel, &|b| Ok(tf.encode(b)?))?;
    }
    for a in model.attachments.iter().filter(|a| a.name.ends_with(".urdf")) {
        let body = a.name.trim_end_matches(".urdf");
        let channel = json_channel(
            ctx,
            &format!("/{body}_description"),
            "std_msgs/String",
            STRING_SCHEMA.as_bytes(),
        )?;
        let payload = serde_json::to_vec(&serde_json::json!({ "data": a.text }))?;
        latched.push(Latched { channel, payload });
    }
    Ok(latched)
}

/// The channels and what was logged.
pub struct Channels {
    tf: Channel<FrameTransforms>,
    human_joints: Channel<JointStates>,
    person: Channel<SceneUpdate>,
    robot_joints: Channel<JointStates>,
    keyframes: Channel<SceneUpdate>,
    keyframe_tf: Channel<FrameTransforms>,
    goals: Channel<SceneUpdate>,
    plan: Channel<SceneUpdate>,
    /// The shared camera frames and their tags.
    image: Channel<CompressedImage>,
    image_tags: Channel<ImageAnnotations>,
    /// REBA of the drawn predictions.
    ergonomics: Arc<RawChannel>,
    /// The goals' input ages.
    latency: Arc<RawChannel>,
    /// Our topics by iceoryx2 name.
    ours: BTreeMap<&'static str, Arc<RawChannel>>,
    /// The table and the URDFs.
    pub latched: Arc<Vec<Latched>>,
    /// Messages received per iceoryx2 topic.
    pub counts: BTreeMap<String, u64>,
    /// Messages that did not convert for the 3-D view (each still on its JSON topic).
    pub errors: u64,
    /// Topics whose first failure was reported.
    reported: Vec<String>,
    /// The newest prediction not drawn yet (when `pending_log_ns` is set).
    pending: Box<Prediction>,
    /// When it arrived, ns since the Unix epoch.
    pending_log_ns: Option<u64>,
    /// When the keyframes were last drawn, ns since the Unix epoch.
    drawn_ns: Option<u64>,
}

impl Channels {
    /// Every channel of the view of `model` in `ctx`.
    pub fn new(ctx: &Arc<Context>, model: &SceneModel, now_ns: u64) -> Result<Self> {
        let typed = |topic: &str| ctx.channel_builder(topic);
        let mut ours = BTreeMap::new();
        for (topic, name, s) in schema::topic_schemas() {
            ours.insert(
                topic,
                json_channel(ctx, topic, name, serde_json::to_vec_pretty(&s)?)?,
            );
        }
        let latched = latched_topics(ctx, model, now_ns)?;
        Ok(Self {
            tf: typed("/tf").build(),
            human_joints: typed("/human/joint_states").build(),
            person: typed("/human/figure").build(),
            robot_joints: typed("/robot/joint_states").build(),
            keyframes: typed("/prediction/keyframes").build(),
            keyframe_tf: typed("/prediction/tf").build(),
            image: typed("/camera/image").build(),
            image_tags: typed("/camera/tags").build(),
            goals: typed("/goals").build(),
            plan: typed("/robot/plan").build(),
            ergonomics: json_channel(
                ctx,
                "/view/ergonomics",
                "assist.view.Ergonomics",
                metrics::ERGONOMICS_SCHEMA.as_bytes(),
            )?,
            latency: json_channel(
                ctx,
                "/view/latency",
                "assist.view.Latency",
                metrics::LATENCY_SCHEMA.as_bytes(),
            )?,
            ours,
            latched: Arc::new(latched),
            counts: BTreeMap::new(),
            errors: 0,
            reported: Vec::new(),
            pending: Box::new(<Prediction as assist_msgs::Payload>::zeroed()),
            pending_log_ns: None,
            drawn_ns: None,
        })
    }

    /// Logs `value` on our topic `topic` at `log_ns` and counts it.
    fn ours(&mut self, topic: &'static str, value: &Value, log_ns: u64) {
        if let Some(c) = self.ours.get(topic) {
            log_json(c, value, log_ns);
        }
        *self.counts.entry(topic.to_owned()).or_default() += 1;
    }

    /// The converted message, or `None` for one that did not convert: counted, and the first of
    /// each topic reported.
    fn converted<V>(&mut self, topic: &str, r: Result<V>) -> Option<V> {
        let e = match r {
            Ok(v) => return Some(v),
            Err(e) => e,
        };
        self.errors += 1;
        if !self.reported.iter().any(|t| t == topic) {
            tracing::warn!(
                "view: {topic}: {e:#} (on its JSON topic only; further ones of {topic} are counted)"
            );
            self.reported.push(topic.to_owned());
        }
        None
    }

    /// A posture: the person's frames and joint states.
    pub fn posture(&mut self, model: &SceneModel, data: &mut SceneData, m: &HumanPosture, log_ns: u64) {
        use assist_msgs::services::HUMAN_POSTURE;
        self.ours(HUMAN_POSTURE, &json::human_posture(m), log_ns);
        if let Some((tf, joints)) = self.converted(HUMAN_POSTURE, scene::posture(model, data, m)) {
            self.tf.log_with_time(&tf, log_ns);
            self.human_joints.log_with_time(&joints, log_ns);
            let figure = entities::measured_person(model, data, timestamp(m.header.stamp_ns));
            self.person.log_with_time(&figure, log_ns);
        }
    }

    /// A robot state: the robot's frames and joint states.
    pub fn robot_state(&mut self, model: &SceneModel, data: &mut SceneData, m: &RobotState, log_ns: u64) {
        use assist_msgs::services::ROBOT_STATE;
        self.ours(ROBOT_STATE, &json::robot_state(m), log_ns);
        if let Some((tf, joints)) = self.converted(ROBOT_STATE, scene::robot_state(model, data, m)) {
            self.tf.log_with_time(&tf, log_ns);
            self.robot_joints.log_with_time(&joints, log_ns);
        }
    }

    /// Object poses: the objects' frames.
    pub fn object_poses(&mut self, model: &SceneModel, data: &mut SceneData, m: &ObjectPoses, log_ns: u64) {
        use assist_msgs::services::OBJECT_POSES;
        self.ours(OBJECT_POSES, &json::object_poses(m), log_ns);
        if let Some(tf) = self.converted(OBJECT_POSES, scene::object_poses(model, data, m)) {
            self.tf.log_with_time(&tf, log_ns);
        }
    }

    /// A prediction: logged on its JSON topic now; its keyframes are drawn by
    /// [`Self::draw_prediction`] (the newest one, at most every [`KEYFRAME_VIEW_PERIOD_NS`]).
    pub fn prediction(&mut self, m: &Prediction, log_ns: u64) {
        use assist_msgs::services::PREDICTION;
        self.ours(PREDICTION, &json::prediction(m), log_ns);
        *self.pending = *m;
        self.pending_log_ns = Some(log_ns);
    }

    /// When the newest prediction is to be drawn, ns since the Unix epoch (`None`: nothing new).
    pub fn prediction_due_ns(&self) -> Option<u64> {
        self.pending_log_ns
            .map(|_| self.drawn_ns.map_or(0, |t| t + KEYFRAME_VIEW_PERIOD_NS))
    }

    /// Draws the newest prediction's keyframes (entities and frames) if one came since the last
    /// drawing and the period is over at `now_ns`; logged at the prediction's arrival.
    pub fn draw_prediction(&mut self, model: &SceneModel, data: &mut SceneData, now_ns: u64) {
        use assist_msgs::services::PREDICTION;
        let (Some(due), Some(log_ns)) = (self.prediction_due_ns(), self.pending_log_ns) else {
            return;
        };
        if now_ns < due {
            return;
        }
        self.pending_log_ns = None;
        self.drawn_ns = Some(now_ns);
        let drawn = entities::prediction(model, data, &self.pending);
        if let Some((u, tf)) = self.converted(PREDICTION, drawn) {
            self.keyframes.log_with_time(&u, log_ns);
            self.keyframe_tf.log_with_time(&tf, log_ns);
            let ergonomics = metrics::ergonomics(model, data, &self.pending);
            if let Some(v) = self.converted(PREDICTION, ergonomics) {
                log_json(&self.ergonomics, &v, log_ns);
            }
        }
    }

    /// Goals: arrows to the targets.
    pub fn goals(&mut self, model: &SceneModel, data: &SceneData, m: &InterventionGoals, log_ns: u64) {
        use assist_msgs::services::INTERVENTION_GOALS;
        self.ours(INTERVENTION_GOALS, &json::intervention_goals(m), log_ns);
        log_json(&self.latency, &metrics::latency(m, log_ns), log_ns);
        if let Some(u) = self.converted(INTERVENTION_GOALS, entities::goals(model, data, m)) {
            self.goals.log_with_time(&u, log_ns);
        }
    }

    /// A shared camera frame: the image and its tags (the calibration and the camera's frame are
    /// latched).
    pub fn camera_image(&mut self, m: &CameraImage, log_ns: u64) {
        use assist_msgs::services::CAMERA_IMAGE;
        *self.counts.entry(CAMERA_IMAGE.to_owned()).or_default() += 1;
        if let Some((image, tags)) = self.converted(CAMERA_IMAGE, camera::image(m)) {
            self.image.log_with_time(&image, log_ns);
            self.image_tags.log_with_time(&tags, log_ns);
        }
    }

    /// A command: the planned path.
    pub fn command(&mut self, model: &SceneModel, data: &mut SceneData, m: &RobotCommand, log_ns: u64) {
        use assist_msgs::services::ROBOT_COMMAND;
        self.ours(ROBOT_COMMAND, &json::robot_command(m), log_ns);
        if let Some(u) = self.converted(ROBOT_COMMAND, entities::plan(model, data, m)) {
            self.plan.log_with_time(&u, log_ns);
        }
    }
}
