//! The skeleton of every daemon's loop, after iceoryx2's WaitSet examples: one WaitSet over the
//! daemon's subscribers, its status service, its e-stop and its timers; each wake-up dispatches the
//! attachments that fired to short handlers.
//!
//! - [`DaemonCore`]: the daemon's node, its status server and its start time. [`DaemonCore::wait`]
//!   blocks until an attachment fires or the daemon's next timed work is due, and says when
//!   SIGINT/SIGTERM asks the daemon to stop; [`DaemonCore::answer_status`] answers the pending
//!   status queries.
//! - [`receive_checked`]: drains one subscriber: each sample checked, counted as accepted or
//!   rejected, the first rejection of each kind logged.
//! - [`Problems`]: what went wrong: logged once per kind, counted, the last one kept for the
//!   status.

use std::collections::HashSet;
use std::fmt::Display;
use std::time::{Duration, Instant};

use assist_msgs::{fixed_text, DaemonStatus, Payload, Rejection};
use iceoryx2::prelude::*;
use iceoryx2::waitset::{WaitSetAttachmentId, WaitSetGuard, WaitSetRunResult};

use crate::{Domain, InputMeter, Ipc, IpcError, Result, StatusServer, TopicSubscriber};

/// A file descriptor the daemon does not own (a UDP socket, a V4L2 device, a timerfd), to attach
/// to its WaitSet beside the iceoryx2 listeners. The reactor is level-triggered: the handler must
/// read the source until it would block, or the WaitSet wakes again at once.
#[derive(Debug)]
pub struct ExternalFd(FileDescriptor);

impl ExternalFd {
    /// The descriptor of `source` (borrowed: it is not closed when this is dropped; `source` must
    /// outlive it).
    pub fn of(source: &impl std::os::fd::AsRawFd) -> Result<Self> {
        FileDescriptor::non_owning_new(source.as_raw_fd())
            .map(Self)
            .ok_or_else(|| IpcError::new("attaching a file descriptor", "not a valid descriptor"))
    }
}

impl FileDescriptorBased for ExternalFd {
    fn file_descriptor(&self) -> &FileDescriptor {
        &self.0
    }
}

impl SynchronousMultiplexing for ExternalFd {}

/// What went wrong in a daemon: every problem is kept as the last error (for the status), errors
/// are counted, and the first problem of each kind is logged (the rest only counted).
#[derive(Debug)]
pub struct Problems {
    daemon: &'static str,
    logged: HashSet<String>,
    /// Errors counted (failed solves, plans, publishes, bad frames).
    pub errors: u64,
    /// The last problem, for the status.
    pub last_error: String,
}

impl Problems {
    /// No problems yet, for daemon `daemon` (the prefix of its log lines).
    pub fn new(daemon: &'static str) -> Self {
        Self {
            daemon,
            logged: HashSet::new(),
            errors: 0,
            last_error: String::new(),
        }
    }

    /// A problem of `kind`: logged the first time, kept as the last error.
    pub fn note(&mut self, kind: &str, message: impl Into<String>) {
        let message = message.into();
        if self.logged.insert(kind.to_owned()) {
            tracing::warn!(
                daemon = self.daemon,
                kind,
                "{message} (further ones of this kind only counted)"
            );
        }
        self.last_error = message;
    }

    /// An error of `kind`: counted, and [`Self::note`]d.
    pub fn error(&mut self, kind: &str, message: impl Into<String>) {
        self.errors += 1;
        self.note(kind, message);
    }

    /// A state change that is also the status's last error (a stalled solve, another start):
    /// logged every time (the caller logs it once per change).
    pub fn report(&mut self, message: impl Into<String>) {
        let message = message.into();
        tracing::warn!(daemon = self.daemon, "{message}");
        self.last_error = message;
    }

    /// Counts the failure of `result` as an error of `kind`.
    pub fn count<T>(&mut self, kind: &str, result: Result<T>) {
        if let Err(e) = result {
            self.error(kind, e.to_string());
        }
    }

    /// A state change of the daemon: always logged, one line.
    pub fn log(&self, message: impl Display) {
        tracing::info!(daemon = self.daemon, "{message}");
    }
}

/// Drains `sub` (published on `topic`): each sample is checked by `check`; an accepted one is
/// counted in `meter` (with its stamp) and handed to `on` with what `check` made of it (the
/// sample still in place: a daemon that keeps a payload copies it once), a rejected one counted, its first of each kind logged
/// and kept as the last error; `Ok(None)` from `check` (a daemon's own message echoed back on a
/// topic it also publishes) is neither counted nor used. Returns how many were accepted.
pub fn receive_checked<T, U>(
    sub: &TopicSubscriber<T>,
    topic: &str,
    meter: &mut InputMeter,
    problems: &mut Problems,
    mut check: impl FnMut(&T) -> std::result::Result<Option<U>, Rejection>,
    mut on: impl FnMut(&T, U),
) -> usize
where
    T: Payload,
{
    let mut accepted = 0;
    let mut rejections = Vec::new();
    let drained = sub.drain(|m| match check(m) {
        Ok(None) => {}
        Ok(Some(v)) => {
            meter.accept_stamped(m.header().stamp_ns);
            accepted += 1;
            on(m, v);
        }
        Err(r) => {
            meter.reject();
            rejections.push(r);
        }
    });
    for r in rejections {
        problems.note(
            &format!("{topic}: {}", r.kind),
            format!("rejected on {topic}: {}", r.message),
        );
    }
    if let Err(e) = drained {
        problems.error(&format!("{topic}: receive"), e.to_string());
    }
    accepted
}

/// Whether the attachment of `guard` is among the `fired` ones of a [`DaemonCore::wait`].
pub fn fired_from(fired: &[WaitSetAttachmentId<Ipc>], guard: &WaitSetGuard<Ipc>) -> bool {
    fired.iter().any(|id| id.has_event_from(guard))
}

/// What every daemon has: its name, its node in the domain of `ASSIST_IOX2_PREFIX` /
/// `ASSIST_IOX2_ROOT`, its status server and when it started. Immutable once made, so that the
/// WaitSet's guards can borrow its status listener while the loop runs.
pub struct DaemonCore {
    /// The daemon's name (its node name, its status service, the prefix of its log lines).
    pub name: &'static str,
    /// The daemon's node.
    pub node: Node<Ipc>,
    /// Its status server (attach `status.listener` to the WaitSet).
    pub status: StatusServer,
    /// When it started.
    pub started: Instant,
}

impl DaemonCore {
    /// The node and status server of daemon `name` in the environment's domain; logs the domain.
    pub fn new(name: &'static str) -> Result<Self> {
        let domain = Domain::from_env()?;
        let node = domain.node(name)?;
        let status = StatusServer::new(&node, name)?;
        tracing::info!(
            daemon = name,
            "domain prefix {}, pid {}",
            domain.prefix,
            std::process::id()
        );
        Ok(Self {
            name,
            node,
            status,
            started: Instant::now(),
        })
    }

    /// A WaitSet (iceoryx2's signal handling: SIGINT/SIGTERM end [`Self::wait`]).
    pub fn waitset(&self) -> Result<WaitSet<Ipc>> {
        WaitSetBuilder::new()
            .create::<Ipc>()
            .map_err(|e| IpcError::new("creating the WaitSet", e))
    }

    /// Blocks in `waitset` until an attachment fires (their ids in `fired`, cleared first) or
    /// until `due` (then `fired` is empty). `false` once SIGINT/SIGTERM asked the daemon to stop.
    pub fn wait(
        &self,
        waitset: &WaitSet<Ipc>,
        due: Option<Instant>,
        fired: &mut Vec<WaitSetAttachmentId<Ipc>>,
    ) -> Result<bool> {
        fired.clear();
        let timeout = due.map_or(Duration::MAX, |t| t.saturating_duration_since(Instant::now()));
        let collect = |id| {
            fired.push(id);
            CallbackProgression::Continue
        };
        // Due already (a zero timeout): take what is ready without sleeping.
        let r = waitset.wait_and_process_once_with_timeout(collect, timeout);
        match r.map_err(|e| IpcError::new("waiting in the WaitSet", e))? {
            WaitSetRunResult::TerminationRequest | WaitSetRunResult::Interrupt => Ok(false),
            WaitSetRunResult::StopRequest | WaitSetRunResult::AllEventsHandled => Ok(true),
        }
    }

    /// Answers the pending status queries of daemon state `d`: pid and uptime, its `problems`'
    /// count and last error, then `fill` adds the daemon's own fields; returns how many were
    /// answered (count a failure with [`Problems::count`]).
    pub fn answer_status<S>(
        &self,
        d: &S,
        problems: fn(&S) -> &Problems,
        fill: fn(&S, &mut DaemonStatus),
    ) -> Result<usize> {
        self.status.serve(|rid, st| {
            crate::status_reply(st, self.name, rid, self.started);
            let p = problems(d);
            st.errors = p.errors;
            st.last_error = fixed_text(&p.last_error);
            fill(d, st);
        })
    }
}
