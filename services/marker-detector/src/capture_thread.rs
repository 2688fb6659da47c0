//! A camera device read on its own thread, so that the daemon's WaitSet never blocks in a read: the
//! thread waits for each frame (OpenCV's V4L2 `read` blocks until the driver has one), stamps it
//! when the read returned, converts it to gray, leaves it in a one-frame slot (a frame the daemon has
//! not taken yet is replaced by the newer one and counted as dropped: a camera's old frame is worth
//! less than its newest), and wakes the daemon through one end of a socket pair, which the daemon
//! attaches to its WaitSet ([`CaptureThread::wake_fd`]). A device that cannot be opened or stops
//! giving frames is reported once per attempt and reopened a second later.

use std::io::{ErrorKind, Read, Write};
use std::os::unix::net::UnixStream;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::mpsc::{self, Receiver, RecvTimeoutError, Sender};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::Duration;

use opencv::prelude::*;
use opencv::videoio::{VideoCapture, CAP_ANY, CAP_V4L2};

use crate::frame::Next;
use crate::source::to_gray;

/// Wait between attempts to open a device that is not there.
const REOPEN_PERIOD: Duration = Duration::from_secs(1);

/// What the thread shares with the daemon.
struct Shared {
    /// The newest frame (or failure, or the end) not yet taken.
    slot: Mutex<Option<Next>>,
    /// Frames replaced in the slot before the daemon took them.
    dropped: AtomicU64,
    /// Set by the thread when the source is over (a file's end).
    ended: AtomicBool,
}

/// The capture thread and the daemon's ends of its channels.
pub struct CaptureThread {
    shared: Arc<Shared>,
    /// The daemon's end of the wake-up socket pair (non-blocking).
    wake: UnixStream,
    /// Dropping it stops the thread (after its current read).
    stop: Option<Sender<()>>,
    thread: Option<JoinHandle<()>>,
}

impl CaptureThread {
    /// Starts reading `path` (a V4L2 device when `device`, else a video file) on a thread.
    pub fn spawn(path: PathBuf, device: bool) -> std::io::Result<Self> {
        let (wake, thread_wake) = UnixStream::pair()?;
        wake.set_nonblocking(true)?;
        let shared = Arc::new(Shared {
            slot: Mutex::new(None),
            dropped: AtomicU64::new(0),
            ended: AtomicBool::new(false),
        });
        let (stop, stopped) = mpsc::channel();
        let theirs = Arc::clone(&shared);
        let thread = std::thread::Builder::new()
            .name("camera-read".into())
            .spawn(move || read_loop(&path, device, &theirs, thread_wake, &stopped))?;
        Ok(Self {
            shared,
            wake,
            stop: Some(stop),
            thread: Some(thread),
        })
    }

    /// The descriptor that becomes readable when a frame (or a failure, or the end) is waiting.
    pub fn wake_fd(&self) -> &UnixStream {
        &self.wake
    }

    /// The waiting frame, failure or end, if any (consumes the wake-ups).
    pub fn take(&mut self) -> Next {
        let mut buf = [0u8; 64];
        while matches!(self.wake.read(&mut buf), Ok(n) if n > 0) {}
        let taken = self.shared.slot.lock().map(|mut s| s.take()).unwrap_or(None);
        match taken {
            Some(next) => next,
            None if self.shared.ended.load(Ordering::Acquire) => Next::End,
            None => Next::NotYet,
        }
    }

    /// Frames replaced by a newer one before the daemon took them.
    pub fn dropped(&self) -> u64 {
        self.shared.dropped.load(Ordering::Relaxed)
    }
}

impl Drop for CaptureThread {
    fn drop(&mut self) {
        self.stop = None;
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

/// The thread: opens `path`, reads frames into the slot until the file ends or `stopped` fires;
/// a device that fails is reopened after [`REOPEN_PERIOD`].
fn read_loop(path: &Path, device: bool, shared: &Shared, mut wake: UnixStream, stopped: &Receiver<()>) {
    let put = |next: Next, wake: &mut UnixStream| {
        if let Ok(mut slot) = shared.slot.lock() {
            if matches!(slot.replace(next), Some(Next::Frame(..))) {
                shared.dropped.fetch_add(1, Ordering::Relaxed);
            }
        }
        ring(wake);
    };
    let api = if device { CAP_V4L2 } else { CAP_ANY };
    let _ = wake.set_nonblocking(true);
    loop {
        let mut capture = match VideoCapture::from_file(path, api) {
            Ok(c) if c.is_opened().unwrap_or(false) => c,
            _ => {
                put(
                    Next::Failed(format!("{}: cannot open", path.display())),
                    &mut wake,
                );
                if !wait_or_stop(stopped, REOPEN_PERIOD) {
                    return;
                }
                continue;
            }
        };
        let mut bgr = opencv::core::Mat::default();
        loop {
            if !matches!(stopped.try_recv(), Err(mpsc::TryRecvError::Empty)) {
                return;
            }
            match capture.read(&mut bgr) {
                Ok(true) if !bgr.empty() => {
                    let stamp_ns = assist_ipc::now_ns();
                    match to_gray(std::mem::take(&mut bgr)) {
                        Ok(f) => put(Next::Frame(f, stamp_ns), &mut wake),
                        Err(e) => put(Next::Failed(e), &mut wake),
                    }
                }
                _ if device => break,
                _ => {
                    // The end never replaces a frame not taken yet: it is reported after it.
                    shared.ended.store(true, Ordering::Release);
                    ring(&mut wake);
                    return;
                }
            }
        }
        put(
            Next::Failed(format!("{}: no frame (device gone?)", path.display())),
            &mut wake,
        );
        if !wait_or_stop(stopped, REOPEN_PERIOD) {
            return;
        }
    }
}

/// Wakes the daemon. A full socket means it has wake-ups pending already; a closed one that it
/// is gone (the thread stops at its next check).
fn ring(wake: &mut UnixStream) {
    if let Err(e) = wake.write(&[1]) {
        debug_assert!(
            matches!(e.kind(), ErrorKind::WouldBlock | ErrorKind::BrokenPipe),
            "{e}"
        );
    }
}

/// Waits `period` unless the daemon stops the thread first; whether to go on.
fn wait_or_stop(stopped: &Receiver<()>, period: Duration) -> bool {
    matches!(stopped.recv_timeout(period), Err(RecvTimeoutError::Timeout))
}
