//! The MCAP file: one channel per topic (the iceoryx2 service name), JSON messages with a JSON
//! schema named after the payload type, log time = when the recorder received the message,
//! publish time = the message's own stamp (ns since the Unix epoch). Unchunked and uncompressed,
//! so a recording cut short by a crash is readable up to its last message with a streaming reader.

use std::collections::{BTreeMap, HashMap};
use std::fs::File;
use std::io::BufWriter;
use std::path::Path;

use anyhow::{bail, Context, Result};
use assist_msgs::services;
use assist_msgs::{HumanPosture, ObjectPoses};
use serde_json::Value;

use crate::json;

/// Writes messages of any topic into an MCAP file.
pub struct McapRecorder {
    writer: mcap::Writer<BufWriter<File>>,
    channels: HashMap<String, u16>,
    sequence: u32,
    /// Messages written per topic.
    pub counts: BTreeMap<String, u64>,
}

impl McapRecorder {
    /// Creates (or truncates) `path`.
    pub fn create(path: &Path) -> Result<Self> {
        let file = File::create(path).with_context(|| format!("creating {}", path.display()))?;
        let options = mcap::WriteOptions::new()
            .profile("assist")
            .library("assist-record")
            .use_chunks(false);
        let writer = options
            .create(BufWriter::new(file))
            .with_context(|| format!("starting the MCAP file {}", path.display()))?;
        Ok(Self {
            writer,
            channels: HashMap::new(),
            sequence: 0,
            counts: BTreeMap::new(),
        })
    }

    /// Writes `message` (JSON of a payload of type `type_name`) on `topic`; times in ns since the
    /// Unix epoch.
    pub fn write(
        &mut self,
        topic: &str,
        type_name: &str,
        log_time_ns: u64,
        publish_time_ns: u64,
        message: &Value,
    ) -> Result<()> {
        let channel = match self.channels.get(topic) {
            Some(c) => *c,
            None => {
                let schema = serde_json::json!({ "title": type_name, "type": "object" }).to_string();
                let schema_id = self
                    .writer
                    .add_schema(type_name, "jsonschema", schema.as_bytes())?;
                let c = self
                    .writer
                    .add_channel(schema_id, topic, "json", &BTreeMap::new())?;
                self.channels.insert(topic.to_owned(), c);
                c
            }
        };
        self.sequence += 1;
        let header = mcap::records::MessageHeader {
            channel_id: channel,
            sequence: self.sequence,
            log_time: log_time_ns,
            publish_time: publish_time_ns,
        };
        self.writer
            .write_to_known_channel(&header, message.to_string().as_bytes())
            .with_context(|| format!("writing a {topic} message"))?;
        *self.counts.entry(topic.to_owned()).or_default() += 1;
        Ok(())
    }

    /// Writes the summary and closes the file.
    pub fn finish(mut self) -> Result<BTreeMap<String, u64>> {
        self.writer.finish().context("finishing the MCAP file")?;
        Ok(self.counts)
    }
}

/// A recorded sensor message.
#[derive(Debug, Clone, Copy)]
pub enum RecordedInput {
    /// On [`services::OBJECT_POSES`].
    Objects(ObjectPoses),
    /// On [`services::HUMAN_POSTURE`].
    Posture(HumanPosture),
}

/// One recorded message.
#[derive(Debug, Clone)]
pub struct Recorded {
    /// The topic (iceoryx2 service name).
    pub topic: String,
    /// When the recorder received it, ns since the Unix epoch.
    pub log_time_ns: u64,
    /// The message's own stamp, ns since the Unix epoch.
    pub publish_time_ns: u64,
    /// The message, as [`crate::json`] wrote it.
    pub message: Value,
}

/// Every message of an MCAP file written by [`McapRecorder`], in log-time order; a malformed
/// record or message is an error naming the file, the topic and the message's sequence number.
pub fn read_messages(path: &Path) -> Result<Vec<Recorded>> {
    let bytes = std::fs::read(path).with_context(|| format!("reading {}", path.display()))?;
    let mut out = Vec::new();
    for message in
        mcap::MessageStream::new(&bytes).with_context(|| format!("{}: not an MCAP file", path.display()))?
    {
        let m = message.with_context(|| format!("{}: a damaged record", path.display()))?;
        let topic = m.channel.topic.clone();
        let what = || format!("{}: {topic} message {}", path.display(), m.sequence);
        if m.channel.message_encoding != "json" {
            bail!(
                "{}: encoding {} (expected json)",
                what(),
                m.channel.message_encoding
            );
        }
        let message: Value = serde_json::from_slice(&m.data).with_context(what)?;
        out.push(Recorded {
            topic: topic.clone(),
            log_time_ns: m.log_time,
            publish_time_ns: m.publish_time,
            message,
        });
    }
    out.sort_by_key(|r| r.log_time_ns);
    Ok(out)
}

/// A recorded sensor message and its log time, ns since the Unix epoch.
pub type TimedInput = (u64, RecordedInput);

/// The sensor messages (ObjectPoses, HumanPosture) of an MCAP file, with their log times (ns),
/// in log-time order; other topics are skipped. A sensor message that does not decode (garbage
/// the daemons rejected live, e.g. a NaN pose, which JSON records as null) is left out and
/// reported in the second list, naming the file, the topic and the log time.
pub fn read_inputs(path: &Path) -> Result<(Vec<TimedInput>, Vec<String>)> {
    let mut out = Vec::new();
    let mut skipped = Vec::new();
    for r in read_messages(path)? {
        let decoded = match r.topic.as_str() {
            services::OBJECT_POSES => json::object_poses_from(&r.message).map(RecordedInput::Objects),
            services::HUMAN_POSTURE => json::human_posture_from(&r.message).map(RecordedInput::Posture),
            _ => continue,
        };
        match decoded {
            Ok(input) => out.push((r.log_time_ns, input)),
            Err(e) => skipped.push(format!(
                "{}: the {} message logged at {} ns: {e:#}",
                path.display(),
                r.topic,
                r.log_time_ns
            )),
        }
    }
    Ok((out, skipped))
}
