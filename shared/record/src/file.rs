//! Reading a recording (`assistctl record`, written by `assist-viz`): our topics are the channels
//! named after the iceoryx2 services, JSON messages (`crate::json`) with log time = when the
//! recorder received the message; the Foxglove channels beside them (`/tf`, scene updates, …) are
//! skipped. A recording cut short by a crash (no summary, a torn last chunk) reads up to its last
//! complete chunk, with a warning.

use std::path::Path;

use anyhow::{bail, Context, Result};
use assist_msgs::services;
use assist_msgs::{HumanPosture, ObjectPoses};
use serde_json::Value;

use crate::json;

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
    /// The message's own stamp (`header.stamp_ns`), ns since the Unix epoch.
    pub publish_time_ns: u64,
    /// The message, as [`crate::json`] wrote it.
    pub message: Value,
}

/// The acquisition stamp of a recorded message (its `header.stamp_ns`), ns since the Unix epoch;
/// its log time when it has none.
fn stamp_of(message: &Value, log_time_ns: u64) -> u64 {
    message["header"]["stamp_ns"].as_u64().unwrap_or(log_time_ns)
}

/// Every message on our topics (JSON, `assist/…`) of a recording, in log-time order; a malformed
/// message is an error naming the file, the topic and the message's sequence number. A damaged
/// record (a recording cut short) ends the reading there, with a warning naming the file.
pub fn read_messages(path: &Path) -> Result<Vec<Recorded>> {
    let bytes = std::fs::read(path).with_context(|| format!("reading {}", path.display()))?;
    let mut out = Vec::new();
    for message in
        mcap::MessageStream::new(&bytes).with_context(|| format!("{}: not an MCAP file", path.display()))?
    {
        let m = match message {
            Ok(m) => m,
            Err(e) => {
                tracing::warn!(
                    "{}: a damaged record after {} of our messages ({e}); a recording cut short? Reading stops there",
                    path.display(),
                    out.len()
                );
                break;
            }
        };
        let topic = m.channel.topic.clone();
        if !topic.starts_with("assist/") {
            continue;
        }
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
            publish_time_ns: stamp_of(&message, m.log_time),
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

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::BTreeMap;
    use std::io::Cursor;

    /// A chunked, zstd-compressed recording with a foreign (protobuf) channel beside ours, written
    /// with the `mcap` crate's writer: our messages come back in order with their header stamps;
    /// cut inside its last chunk (a recorder killed mid-write), the complete chunks still read.
    #[test]
    fn chunked_recordings_read_our_topics_and_survive_a_torn_end() {
        let mut buf = Cursor::new(Vec::new());
        {
            let options = mcap::WriteOptions::new()
                .compression(Some(mcap::Compression::Zstd))
                .chunk_size(Some(1 << 20));
            let mut w = options.create(&mut buf).unwrap();
            let schema = w.add_schema("assist.HumanPosture", "jsonschema", b"{}").unwrap();
            let ours = w
                .add_channel(schema, services::HUMAN_POSTURE, "json", &BTreeMap::new())
                .unwrap();
            let pb = w
                .add_schema("foxglove.FrameTransforms", "protobuf", b"\x00")
                .unwrap();
            let tf = w.add_channel(pb, "/tf", "protobuf", &BTreeMap::new()).unwrap();
            for i in 0..20u64 {
                let header = |channel_id| mcap::records::MessageHeader {
                    channel_id,
                    sequence: i as u32,
                    log_time: 1_000 + i,
                    publish_time: 1_000 + i,
                };
                let m = format!(r#"{{"header":{{"stamp_ns":{}}},"q":[{i}]}}"#, 500 + i);
                w.write_to_known_channel(&header(ours), m.as_bytes()).unwrap();
                w.write_to_known_channel(&header(tf), b"\x01\x02").unwrap();
                if i == 9 {
                    w.flush().unwrap(); // ends the first chunk
                }
            }
            w.finish().unwrap();
        }
        let dir = std::env::temp_dir().join(format!("assist-record-torn-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let whole = dir.join("whole.mcap");
        std::fs::write(&whole, buf.get_ref()).unwrap();
        let all = read_messages(&whole).unwrap();
        assert_eq!(all.len(), 20, "only our topic");
        assert!(all.iter().all(|r| r.topic == services::HUMAN_POSTURE));
        assert_eq!((all[3].log_time_ns, all[3].publish_time_ns), (1_003, 503));
        // Torn: everything after the middle of the second chunk is lost.
        let bytes = buf.get_ref();
        let summary = mcap::Summary::read(bytes).unwrap().unwrap();
        assert_eq!(summary.chunk_indexes.len(), 2);
        let second = &summary.chunk_indexes[1];
        let cut = (second.chunk_start_offset + second.chunk_length / 2) as usize;
        let torn = dir.join("torn.mcap");
        std::fs::write(&torn, &bytes[..cut]).unwrap();
        let first = read_messages(&torn).unwrap();
        assert_eq!(first.len(), 10, "the first chunk's messages from the torn file");
        assert_eq!(first[9].message["q"][0], 9);
        let _ = std::fs::remove_dir_all(&dir);
    }
}
