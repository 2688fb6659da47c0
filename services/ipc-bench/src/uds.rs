//! The peer transport: the same payload bytes over a Unix stream socket, copied into and out of
//! the kernel, the subscriber blocked in `read` (as the iceoryx2 subscriber blocks in its WaitSet).

use std::io::{BufRead, BufReader, Read, Write};
use std::os::unix::net::{UnixListener, UnixStream};
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::Duration;

use anyhow::{bail, Context, Result};
use assist_ipc::now_ns;
use assist_msgs::{Header, Payload};

use crate::Latency;

/// The payload's bytes.
fn bytes_of<T: Payload>(m: &T) -> &[u8] {
    // SAFETY: payloads are `#[repr(C)]` plain data (ZeroCopySend: no pointers) that start from
    // `Payload::zeroed()`, so every byte, padding included, is initialised.
    unsafe { std::slice::from_raw_parts((m as *const T).cast::<u8>(), std::mem::size_of::<T>()) }
}

/// The payload's bytes, to overwrite with the bytes of another value of `T`.
fn bytes_of_mut<T: Payload>(m: &mut T) -> &mut [u8] {
    // SAFETY: as `bytes_of`; only bytes written by `bytes_of` of a valid `T` are stored here, and
    // the value is read only after a complete `read_exact`.
    unsafe { std::slice::from_raw_parts_mut((m as *mut T).cast::<u8>(), std::mem::size_of::<T>()) }
}

/// Child mode: connects to `socket`, reads `count` payloads and prints their latencies.
pub fn subscribe<T: Payload>(kind: &str, count: usize, socket: &Path) -> Result<()> {
    let mut stream =
        UnixStream::connect(socket).with_context(|| format!("connecting to {}", socket.display()))?;
    println!("ready");
    std::io::stdout().flush()?;
    let mut m = T::zeroed();
    let mut lat = Vec::with_capacity(count);
    while lat.len() < count && stream.read_exact(bytes_of_mut(&mut m)).is_ok() {
        lat.push(now_ns().saturating_sub(m.header().stamp_ns) as f64 / 1e3);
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
    let mut child = Command::new(std::env::current_exe()?)
        .args([
            "subscriber",
            "--kind",
            kind,
            "--count",
            &count.to_string(),
            "--socket",
        ])
        .arg(&path)
        .stdout(Stdio::piped())
        .spawn()?;
    let mut lines = BufReader::new(child.stdout.take().context("child stdout")?).lines();
    if lines.next().transpose()?.as_deref() != Some("ready") {
        bail!("the {kind} socket subscriber did not start");
    }
    let (mut stream, _) = listener.accept()?;
    let _ = std::fs::remove_file(&path);
    let period = Duration::from_secs_f64(1.0 / rate_hz);
    let mut m = T::zeroed();
    std::thread::sleep(Duration::from_millis(50));
    for seq in 0..count as u64 {
        *m.header_mut() = Header::new(seq, now_ns());
        stream.write_all(bytes_of(&m))?;
        std::thread::sleep(period);
    }
    drop(stream);
    let line = lines
        .next()
        .transpose()?
        .context("no result from the socket subscriber")?;
    child.wait()?;
    Ok(serde_json::from_str(&line)?)
}
