//! A child process's exit as an event: a Linux pidfd (`pidfd_open`, Linux ≥ 5.3), readable once
//! the process has exited, its descriptor attached to a WaitSet ([`crate::ExternalFd`]) so that a
//! supervisor wakes when a daemon dies instead of polling for it.

use std::os::fd::{AsRawFd, FromRawFd, OwnedFd, RawFd};
use std::time::Duration;

use iceoryx2::prelude::*;
use iceoryx2::waitset::WaitSetRunResult;

use crate::{ExternalFd, Ipc, IpcError, Result};

/// The pidfd of one process.
#[derive(Debug)]
pub struct ExitFd {
    fd: OwnedFd,
}

impl ExitFd {
    /// The pidfd of process `pid` (a child of ours, so that its pid is not reused before we
    /// reap it).
    pub fn of(pid: u32) -> Result<Self> {
        let pid = libc::pid_t::try_from(pid)
            .map_err(|_| IpcError::new(format!("opening the pidfd of {pid}"), "not a pid"))?;
        // SAFETY: pidfd_open takes a pid and flags, no memory; the result is checked.
        let raw = unsafe { libc::syscall(libc::SYS_pidfd_open, pid, 0) };
        if raw < 0 {
            return Err(IpcError::new(
                format!("opening the pidfd of {pid}"),
                std::io::Error::last_os_error(),
            ));
        }
        // SAFETY: `raw` is a new descriptor we own from here on.
        Ok(Self {
            fd: unsafe { OwnedFd::from_raw_fd(raw as RawFd) },
        })
    }
}

impl ExitFd {
    /// Blocks until the process has exited or `timeout` passed; whether it exited. A plain
    /// `poll(2)` on the pidfd, outside iceoryx2's signal handling (for a caller that is already
    /// stopping, after its SIGTERM).
    pub fn wait(&self, timeout: Duration) -> bool {
        let mut pfd = libc::pollfd {
            fd: self.fd.as_raw_fd(),
            events: libc::POLLIN,
            revents: 0,
        };
        let ms = libc::c_int::try_from(timeout.as_millis()).unwrap_or(libc::c_int::MAX);
        // SAFETY: one pollfd that lives for the call.
        unsafe { libc::poll(&mut pfd, 1, ms) > 0 }
    }
}

impl AsRawFd for ExitFd {
    fn as_raw_fd(&self) -> RawFd {
        self.fd.as_raw_fd()
    }
}

/// Blocks until one of `exits` fires (its process exited) or `timeout` passed (at least 1 ms);
/// `false` once SIGTERM/SIGINT asked the caller to stop (iceoryx2's signal handling). With no
/// process and no timeout there is nothing to wait for: an error.
pub fn wait_for_exits(exits: &[ExitFd], timeout: Duration) -> Result<bool> {
    let fds = exits.iter().map(ExternalFd::of).collect::<Result<Vec<_>>>()?;
    let waitset = WaitSetBuilder::new()
        .create::<Ipc>()
        .map_err(|e| IpcError::new("creating the WaitSet", e))?;
    let _guards = fds
        .iter()
        .map(|fd| waitset.attach_notification(fd))
        .collect::<std::result::Result<Vec<_>, _>>()
        .map_err(|e| IpcError::new("attaching a pidfd", e))?;
    // A WaitSet needs an attachment: the timeout is one too (so an empty `exits` waits for it).
    let _deadline = (timeout < Duration::MAX)
        .then(|| waitset.attach_interval(timeout.max(Duration::from_millis(1))))
        .transpose()
        .map_err(|e| IpcError::new("attaching the timeout", e))?;
    let run = waitset
        .wait_and_process_once_with_timeout(|_| CallbackProgression::Continue, timeout)
        .map_err(|e| IpcError::new("waiting for a process to exit", e))?;
    Ok(!matches!(
        run,
        WaitSetRunResult::TerminationRequest | WaitSetRunResult::Interrupt
    ))
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::time::Instant;

    /// The wait ends when the child exits (not at its timeout, and not before the exit); with no
    /// process to wait for, at the timeout.
    #[test]
    fn the_wait_ends_when_the_child_exits() {
        let mut child = std::process::Command::new("sleep").arg("0.3").spawn().unwrap();
        let exits = [ExitFd::of(child.id()).unwrap()];
        let t0 = Instant::now();
        assert!(wait_for_exits(&exits, Duration::from_secs(10)).unwrap());
        let waited = t0.elapsed();
        assert!(
            waited >= Duration::from_millis(250),
            "woke after {waited:?}, before the exit"
        );
        assert!(
            waited < Duration::from_secs(5),
            "woke after {waited:?}, at the timeout"
        );
        assert!(
            child.try_wait().unwrap().is_some(),
            "woke, but the child has not exited"
        );
        let t0 = Instant::now();
        assert!(wait_for_exits(&[], Duration::from_millis(100)).unwrap());
        assert!(t0.elapsed() >= Duration::from_millis(100));
        // `ExitFd::wait`: at the timeout while the process runs, at once when it has exited (it
        // blocks in poll on the pidfd: the event, not a polling loop).
        let mut child = std::process::Command::new("sleep").arg("0.3").spawn().unwrap();
        let exit = ExitFd::of(child.id()).unwrap();
        // Kept: this tests that very wait, in a one-off test, not a daemon.
        assert!(!exit.wait(Duration::from_millis(50)), "exited before its time");
        // Kept: the same wait, now until the process has exited.
        assert!(exit.wait(Duration::from_secs(10)), "not seen exiting");
        assert!(child.try_wait().unwrap().is_some());
    }
}
