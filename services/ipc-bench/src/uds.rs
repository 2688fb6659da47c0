//! The peer transport: as many bytes as each payload over a Unix stream socket, copied into and
//! out of the kernel, the subscriber blocked in `read` (as the iceoryx2 subscriber blocks in its
//! WaitSet). Only the size of the payload type is used, no unsafe byte view of it.

use std::io::{Read, Write};
use std::os::unix::net::{UnixListener, UnixStream};
use std::path::Path;
use std::time::Duration;

use anyhow::{bail, Context, Result};
use assist_ipc::now_ns;
use assist_msgs::Payload;

use crate::child::SubscriberChild;
use crate::Latency;

/// The wire format: as many bytes as the payload `T`, the send time (ns, native endianness) in the
/// first 8, zeros after (the content does not matter to the latency, only the size does).
const STAMP_BYTES: usize = 8;

/// Child mode: connects to `socket`, reads `count` payloads and prints their latencies.
pub fn subscribe<T: Payload>(kind: &str, count: usize, socket: &Path) -> Result<()> {
    let mut stream =
        UnixStream::connect(socket).with_context(|| format!("connecting to {}", socket.display()))?;
    println!("ready");
    std::io::stdout().flush()?;
    let mut buf = vec![0u8; std::mem::size_of::<T>().max(STAMP_BYTES)];
    let mut lat = Vec::with_capacity(count);
    while lat.len() < count && stream.read_exact(&mut buf).is_ok() {
        let stamp_ns = u64::from_ne_bytes(buf[..STAMP_BYTES].try_into().expect("8 bytes"));
        lat.push(now_ns().saturating_sub(stamp_ns) as f64 / 1e3);
    }
    println!(
        "{}",
        serde_json::to_string(&Latency::of(kind, std::mem::size_of::<T>(), lat))?
    );
    Ok(())
}

/// Sends `count` stamped payloads at `rate_hz` to a child subscriber over a Unix socket.
pub fn publish<T: Payload>(kind: &str, count: usize, rate_hz: f64) -> Result<Latency> {
    let path = std::env::temp_dir().join(format!("assist-ipcbench-{}-{kind}.sock", std::process::id()));
    let _ = std::fs::remove_file(&path);
    let listener = UnixListener::bind(&path).with_context(|| format!("binding {}", path.display()))?;
    let spawned = SubscriberChild::spawn(kind, count, Some(&path));
    let accepted = spawned.map(|child| (listener.accept(), child));
    let _ = std::fs::remove_file(&path);
    let (Ok((mut stream, _)), child) = accepted? else {
        bail!("the {kind} socket subscriber did not connect");
    };
    let period = Duration::from_secs_f64(1.0 / rate_hz);
    let mut buf = vec![0u8; std::mem::size_of::<T>().max(STAMP_BYTES)];
    // Kept: paced as the iceoryx2 publisher (`publish` in main.rs).
    std::thread::sleep(Duration::from_millis(50));
    for _ in 0..count {
        buf[..STAMP_BYTES].copy_from_slice(&now_ns().to_ne_bytes());
        stream.write_all(&buf)?;
        // Kept: the pacing, as above.
        std::thread::sleep(period);
    }
    drop(stream);
    child.finish()
}
