//! iceoryx2 plumbing shared by the daemons.
//!
//! - [`Domain`]: which iceoryx2 "domain" (root path and prefix) a process talks in. Tests and
//!   several daemon sets on one machine use different prefixes and never see each other. Set by
//!   `ASSIST_IOX2_PREFIX` (default `assist_`) and `ASSIST_IOX2_ROOT` (default iceoryx2's
//!   `/tmp/iceoryx2/`; `/run/iceoryx2/` on the robot PC).
//! - [`Domain::node`]: a named node; dead nodes of crashed processes are cleaned up at creation.
//! - [`TopicPublisher`] / [`TopicSubscriber`]: publish-subscribe with the companion event service,
//!   so receivers block in a WaitSet and never busy-poll. QoS from [`assist_msgs::services`].
//! - [`StatusServer`] / [`query_status`]: the request-response status every daemon answers;
//!   [`InputMeter`] counts what it reports per input (counts, rates, ages).
//! - [`PeriodicTimer`]: a timerfd for control cycles (a WaitSet's own intervals are ~1 ms
//!   accurate), attached like any external descriptor; [`ExitFd`] a child's exit (a pidfd), so a
//!   supervisor wakes when a daemon dies.
//! - [`TokenBucket`]: a rate limit over time.
//! - [`EstopLatch`]: the persistent e-stop (a file per domain in `ASSIST_STATE_DIR`).
//! - SIGINT/SIGTERM: the WaitSet returns `TerminationRequest`/`Interrupt` (iceoryx2's default signal
//!   handling); the daemons leave their loop and drop their ports, which removes their resources.

pub mod bucket;
pub mod daemon;
pub mod exit_fd;
pub mod latch;
pub mod logging;
pub mod meter;
pub mod priority;
mod status;
pub mod timer;

pub use bucket::TokenBucket;
pub use daemon::{fired_from, receive_checked, DaemonCore, ExternalFd, Problems};
pub use exit_fd::{wait_for_exits, ExitFd};
pub use latch::{state_dir, EstopLatch, STATE_DIR_ENV};
pub use meter::InputMeter;
pub(crate) use status::status_reply;
pub use status::{query_status, StatusServer};
pub use timer::PeriodicTimer;

use std::fmt::Debug;
use std::time::{Duration, SystemTime, UNIX_EPOCH};

use assist_msgs::services::TOPIC_QOS;
use assist_msgs::Payload;
use iceoryx2::port::listener::Listener;
use iceoryx2::port::notifier::Notifier;
use iceoryx2::port::publisher::Publisher;
use iceoryx2::port::subscriber::Subscriber;
use iceoryx2::prelude::*;
use thiserror::Error;

/// The inter-process service variant every daemon uses.
pub type Ipc = ipc::Service;

/// An iceoryx2 failure, with what was being done.
#[derive(Debug, Error)]
#[error("iceoryx2: {context}: {message}")]
pub struct IpcError {
    /// What was being done.
    pub context: String,
    /// iceoryx2's error.
    pub message: String,
}

impl IpcError {
    pub(crate) fn new(context: impl Into<String>, e: impl Debug) -> Self {
        Self {
            context: context.into(),
            message: format!("{e:?}"),
        }
    }
}

/// Result of this crate.
pub type Result<T> = std::result::Result<T, IpcError>;

/// Environment variable naming the domain's prefix.
pub const PREFIX_ENV: &str = "ASSIST_IOX2_PREFIX";
/// Environment variable naming the domain's root path.
pub const ROOT_ENV: &str = "ASSIST_IOX2_ROOT";
/// The default prefix.
pub const DEFAULT_PREFIX: &str = "assist_";

/// An iceoryx2 domain: its configuration (prefix and root path).
#[derive(Debug, Clone)]
pub struct Domain {
    /// The configuration every node of this process uses.
    pub config: Config,
    /// The prefix (shared memory files are `/dev/shm/<prefix>*`).
    pub prefix: String,
}

impl Domain {
    /// The domain of `prefix`, under `root` (iceoryx2's default root when `None`).
    pub fn new(prefix: &str, root: Option<&str>) -> Result<Self> {
        let mut config = Config::default();
        config.global.prefix =
            FileName::new(prefix.as_bytes()).map_err(|e| IpcError::new(format!("prefix \"{prefix}\""), e))?;
        if let Some(root) = root {
            let mut r = root.to_owned();
            if !r.ends_with('/') {
                r.push('/');
            }
            let path =
                Path::new(r.as_bytes()).map_err(|e| IpcError::new(format!("root path \"{root}\""), e))?;
            config.global.set_root_path(&path);
        }
        Ok(Self {
            config,
            prefix: prefix.to_owned(),
        })
    }

    /// The domain named by `ASSIST_IOX2_PREFIX` and `ASSIST_IOX2_ROOT`.
    pub fn from_env() -> Result<Self> {
        let prefix = std::env::var(PREFIX_ENV).unwrap_or_else(|_| DEFAULT_PREFIX.to_owned());
        let root = std::env::var(ROOT_ENV).ok();
        Self::new(&prefix, root.as_deref())
    }

    /// A node named `name`. Creating it cleans up the nodes of dead processes of this domain.
    pub fn node(&self, name: &str) -> Result<Node<Ipc>> {
        let node_name: NodeName = name
            .try_into()
            .map_err(|e| IpcError::new(format!("node name \"{name}\""), e))?;
        let node = NodeBuilder::new()
            .name(&node_name)
            .config(&self.config)
            .create::<Ipc>()
            .map_err(|e| IpcError::new(format!("creating node \"{name}\""), e))?;
        let _ = node.try_cleanup_dead_nodes();
        Ok(node)
    }
}

pub(crate) fn service_name(name: &str) -> Result<ServiceName> {
    name.try_into()
        .map_err(|e| IpcError::new(format!("service name \"{name}\""), e))
}

type TopicFactories<T> = (
    iceoryx2::service::port_factory::publish_subscribe::PortFactory<Ipc, T, ()>,
    iceoryx2::service::port_factory::event::PortFactory<Ipc>,
);

/// Opens (or creates) topic `name` with the project's QoS, and its companion event service.
fn open_topic<T: Debug + ZeroCopySend + 'static>(node: &Node<Ipc>, name: &str) -> Result<TopicFactories<T>> {
    let sn = service_name(name)?;
    let q = TOPIC_QOS;
    let service = node
        .service_builder(&sn)
        .publish_subscribe::<T>()
        .history_size(q.history)
        .subscriber_max_buffer_size(q.buffer)
        .max_publishers(q.max_publishers)
        .max_subscribers(q.max_subscribers)
        .open_or_create()
        .map_err(|e| IpcError::new(format!("opening topic {name}"), e))?;
    let event = node
        .service_builder(&sn)
        .event()
        .open_or_create()
        .map_err(|e| IpcError::new(format!("opening the event of {name}"), e))?;
    Ok((service, event))
}

/// A publisher with its companion notifier.
pub struct TopicPublisher<T: Debug + ZeroCopySend + 'static> {
    publisher: Publisher<Ipc, T, ()>,
    notifier: Notifier<Ipc>,
    seq: std::cell::Cell<u64>,
}

impl<T: Debug + ZeroCopySend + Copy + 'static> TopicPublisher<T> {
    /// Opens (or creates) topic `name` with the project's QoS and its event service.
    pub fn new(node: &Node<Ipc>, name: &str) -> Result<Self> {
        let (service, event) = open_topic::<T>(node, name)?;
        let publisher = service
            .publisher_builder()
            .create()
            .map_err(|e| IpcError::new(format!("creating a publisher on {name}"), e))?;
        let notifier = event
            .notifier_builder()
            .create()
            .map_err(|e| IpcError::new(format!("creating a notifier on {name}"), e))?;
        Ok(Self {
            publisher,
            notifier,
            seq: std::cell::Cell::new(0),
        })
    }

    /// The next sequence number (starting at 1) for the message about to be sent.
    pub fn next_seq(&self) -> u64 {
        self.seq.set(self.seq.get() + 1);
        self.seq.get()
    }
}

impl<T: Payload> TopicPublisher<T> {
    /// Publishes in place: loans a sample in shared memory, zeroes it (a valid value of every
    /// [`Payload`]), lets `fill` write it, sends it and wakes the subscribers; returns how many
    /// received it. Nothing is built on the stack.
    pub fn publish(&self, fill: impl FnOnce(&mut T)) -> Result<usize> {
        let mut sample = self
            .publisher
            .loan_uninit()
            .map_err(|e| IpcError::new("loaning a sample", e))?;
        // SAFETY: the chunk holds one `T`; all-zero bytes are a valid `T` (the `Payload` contract:
        // numbers and arrays of them only), so after the zeroing the payload is initialised.
        let mut sample = unsafe {
            sample.payload_mut().as_mut_ptr().write_bytes(0, 1);
            sample.assume_init()
        };
        fill(sample.payload_mut());
        let n = sample.send().map_err(|e| IpcError::new("sending a sample", e))?;
        self.notifier
            .notify()
            .map_err(|e| IpcError::new("notifying", e))?;
        Ok(n)
    }

    /// Sends `value` (copied once, into a loaned sample) and wakes the subscribers; returns how many
    /// received it. For the large payloads, [`Self::publish`] writes in place.
    pub fn send(&self, value: &T) -> Result<usize> {
        self.publish(|p| *p = *value)
    }
}

/// A subscriber with its companion listener (attach [`Self::listener`] to a WaitSet).
pub struct TopicSubscriber<T: Debug + ZeroCopySend + 'static> {
    subscriber: Subscriber<Ipc, T, ()>,
    /// Wakes up when a publisher notifies.
    pub listener: Listener<Ipc>,
}

impl<T: Debug + ZeroCopySend + Copy + 'static> TopicSubscriber<T> {
    /// Opens (or creates) topic `name` with the project's QoS and its event service.
    pub fn new(node: &Node<Ipc>, name: &str) -> Result<Self> {
        let (service, event) = open_topic::<T>(node, name)?;
        let subscriber = service
            .subscriber_builder()
            .create()
            .map_err(|e| IpcError::new(format!("creating a subscriber on {name}"), e))?;
        let listener = event
            .listener_builder()
            .create()
            .map_err(|e| IpcError::new(format!("creating a listener on {name}"), e))?;
        Ok(Self { subscriber, listener })
    }

    /// Hands every queued sample to `f` (in place, in shared memory) and consumes the pending
    /// notifications; returns how many. The samples already queued come first, before the
    /// notification's syscall; those that arrive while the notifications are consumed are taken
    /// after it, so no sample waits for a wake-up that was consumed.
    pub fn drain(&self, mut f: impl FnMut(&T)) -> Result<usize> {
        let mut n = self.receive_all(&mut f)?;
        let _ = self.listener.try_wait(|_| {});
        n += self.receive_all(&mut f)?;
        Ok(n)
    }

    /// Waits up to `timeout` for the publisher's notification (returns at once when one is
    /// pending), then [`Self::drain`]s: for a thread with no WaitSet of its own (a test's
    /// observer). Samples that arrived before the wait are drained too.
    pub fn wait_drain(&self, timeout: Duration, mut f: impl FnMut(&T)) -> Result<usize> {
        let mut n = self.receive_all(&mut f)?;
        if n == 0 {
            self.listener
                .timed_wait(|_| {}, timeout)
                .map_err(|e| IpcError::new("waiting for a sample", e))?;
        }
        n += self.drain(f)?;
        Ok(n)
    }

    fn receive_all(&self, f: &mut impl FnMut(&T)) -> Result<usize> {
        let mut n = 0;
        while let Some(sample) = self
            .subscriber
            .receive()
            .map_err(|e| IpcError::new("receiving a sample", e))?
        {
            f(sample.payload());
            n += 1;
        }
        Ok(n)
    }
}

/// A bare event service (no topic), e.g. the e-stop: listens for event ids.
pub struct EventListener {
    /// Wakes up when an event arrives (attach it to a WaitSet).
    pub listener: Listener<Ipc>,
}

impl EventListener {
    /// Opens (or creates) event service `name`.
    pub fn new(node: &Node<Ipc>, name: &str) -> Result<Self> {
        let event = node
            .service_builder(&service_name(name)?)
            .event()
            .open_or_create()
            .map_err(|e| IpcError::new(format!("opening event service {name}"), e))?;
        let listener = event
            .listener_builder()
            .create()
            .map_err(|e| IpcError::new(format!("creating a listener on {name}"), e))?;
        Ok(Self { listener })
    }

    /// The event ids received since the last call, in order (without blocking).
    pub fn drain(&self) -> Result<Vec<usize>> {
        let mut ids = Vec::new();
        self.listener
            .try_wait(|a| ids.push(a.id.as_value()))
            .map_err(|e| IpcError::new("waiting for events", e))?;
        Ok(ids)
    }
}

/// Sends event `id` on event service `name`; returns how many listeners were woken.
pub fn notify_event(node: &Node<Ipc>, name: &str, id: usize) -> Result<usize> {
    let event = node
        .service_builder(&service_name(name)?)
        .event()
        .open_or_create()
        .map_err(|e| IpcError::new(format!("opening event service {name}"), e))?;
    let notifier = event
        .notifier_builder()
        .create()
        .map_err(|e| IpcError::new(format!("creating a notifier on {name}"), e))?;
    notifier
        .notify_with_custom_event_id(EventId::new(id))
        .map_err(|e| IpcError::new(format!("notifying {name}"), e))
}

/// Nanoseconds since the Unix epoch.
pub fn now_ns() -> u64 {
    SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map(|d| d.as_nanos() as u64)
        .unwrap_or(0)
}

/// A node of the domain as the node list shows it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct NodeInfo {
    /// Node name ("" if unnamed or unreadable).
    pub name: String,
    /// Process id (0 if unknown).
    pub pid: i64,
    /// Alive (its process holds the node's lock) or dead (crashed, resources left behind).
    pub alive: bool,
}

/// A publish-subscribe service (a topic) of the domain as the service list shows it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct TopicInfo {
    /// Service name (`assist/object_poses`).
    pub name: String,
    /// Nodes attached to it (publishers' and subscribers').
    pub nodes: usize,
}

impl Domain {
    /// Every publish-subscribe service of the domain.
    pub fn list_topics(&self) -> Result<Vec<TopicInfo>> {
        use iceoryx2::service::static_config::messaging_pattern::MessagingPattern;
        let mut out = Vec::new();
        ipc::Service::list(&self.config, |svc| {
            let s = &svc.static_details;
            if matches!(s.messaging_pattern(), MessagingPattern::PublishSubscribe(_)) {
                out.push(TopicInfo {
                    name: s.name().as_str().to_owned(),
                    nodes: svc.dynamic_details.as_ref().map_or(0, |d| d.nodes.len()),
                });
            }
            CallbackProgression::Continue
        })
        .map_err(|e| IpcError::new("listing services", e))?;
        out.sort_by(|a, b| a.name.cmp(&b.name));
        Ok(out)
    }

    /// Every node of the domain, alive or dead.
    pub fn list_nodes(&self) -> Result<Vec<NodeInfo>> {
        use iceoryx2::node::NodeView;
        let mut out = Vec::new();
        Node::<Ipc>::list(&self.config, |state| {
            let (details, alive) = match &state {
                NodeState::Alive(v) => (v.details().clone(), true),
                NodeState::Dead(v) => (v.details().clone(), false),
                NodeState::Inaccessible(_) | NodeState::Undefined(_) => (None, false),
            };
            out.push(NodeInfo {
                name: details
                    .as_ref()
                    .map(|d| d.name().as_str().to_owned())
                    .unwrap_or_default(),
                pid: details
                    .as_ref()
                    .map(|d| i64::from(d.process_id().value()))
                    .unwrap_or(0),
                alive,
            });
            CallbackProgression::Continue
        })
        .map_err(|e| IpcError::new("listing nodes", e))?;
        Ok(out)
    }

    /// Removes what dead nodes left behind; returns how many were cleaned.
    pub fn cleanup_dead_nodes(&self) -> Result<usize> {
        let mut dead = Vec::new();
        Node::<Ipc>::list(&self.config, |state| {
            if let NodeState::Dead(v) = state {
                dead.push(v);
            }
            CallbackProgression::Continue
        })
        .map_err(|e| IpcError::new("listing nodes", e))?;
        let mut cleaned = 0;
        for v in dead {
            if v.try_remove_stale_resources().is_ok() {
                cleaned += 1;
            }
        }
        Ok(cleaned)
    }
}
