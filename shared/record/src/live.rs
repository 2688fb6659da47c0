//! The iceoryx2 side: [`replay`] publishes a file's ObjectPoses and HumanPosture at their
//! recorded pace (stamped anew, `source_pid` kept so consumers still tell the camera from the
//! simulated robot), in the domain of the environment (`ASSIST_IOX2_PREFIX` / `ASSIST_IOX2_ROOT`)
//! until its end, SIGINT or SIGTERM. (Recording is `assist-viz`'s session.)

use std::path::PathBuf;
use std::time::{Duration, Instant};

use anyhow::{bail, Result};
use assist_ipc::{now_ns, Domain, TopicPublisher};
use assist_msgs::services;
use assist_msgs::{HumanPosture, ObjectPoses, SCHEMA_VERSION};

use crate::file::{read_inputs, RecordedInput};

/// What [`replay`] does.
#[derive(Debug, Clone)]
pub struct ReplayOptions {
    /// The MCAP file to read.
    pub input: PathBuf,
    /// Start again at the end.
    pub repeat: bool,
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
