//! The status every daemon answers: request-response ([`StatusQuery`] → [`DaemonStatus`]) with two
//! companion event services, so that neither side polls. A client notifies the request event
//! (`status_service(daemon)`) after sending its query, which wakes the daemon's WaitSet; the daemon
//! notifies the reply event (`status_reply_event(daemon)`) when its server comes up and after it
//! answered, which wakes a waiting client.

use std::time::{Duration, Instant};

use assist_msgs::services::{status_reply_event, status_service};
use assist_msgs::{DaemonStatus, Header, Name, StatusQuery};
use iceoryx2::port::listener::Listener;
use iceoryx2::port::notifier::Notifier;
use iceoryx2::port::server::Server;
use iceoryx2::prelude::*;

use crate::{now_ns, service_name, Ipc, IpcError, Result};

type StatusFactory =
    iceoryx2::service::port_factory::request_response::PortFactory<Ipc, StatusQuery, (), DaemonStatus, ()>;

fn status_factory(node: &Node<Ipc>, daemon: &str) -> Result<StatusFactory> {
    let name = status_service(daemon);
    node.service_builder(&service_name(&name)?)
        .request_response::<StatusQuery, DaemonStatus>()
        .max_clients(8)
        .open_or_create()
        .map_err(|e| IpcError::new(format!("opening {name}"), e))
}

fn event(node: &Node<Ipc>, name: &str) -> Result<iceoryx2::service::port_factory::event::PortFactory<Ipc>> {
    node.service_builder(&service_name(name)?)
        .event()
        .open_or_create()
        .map_err(|e| IpcError::new(format!("opening event service {name}"), e))
}

/// Answers [`StatusQuery`]s of daemon `daemon`; attach [`Self::listener`] to the daemon's WaitSet.
pub struct StatusServer {
    server: Server<Ipc, StatusQuery, (), DaemonStatus, ()>,
    /// Wakes up when a client has sent a query.
    pub listener: Listener<Ipc>,
    replied: Notifier<Ipc>,
}

impl StatusServer {
    /// The server of `daemon`'s status service; announces itself to waiting clients.
    pub fn new(node: &Node<Ipc>, daemon: &str) -> Result<Self> {
        // The listener before the server: a client that finds the server has its query's wake-up
        // heard.
        let listener = event(node, &status_service(daemon))?
            .listener_builder()
            .create()
            .map_err(|e| IpcError::new("creating the status listener", e))?;
        let replied = event(node, &status_reply_event(daemon))?
            .notifier_builder()
            .create()
            .map_err(|e| IpcError::new("creating the status reply notifier", e))?;
        let server = status_factory(node, daemon)?
            .server_builder()
            .create()
            .map_err(|e| IpcError::new("creating the status server", e))?;
        let _ = replied.notify();
        Ok(Self {
            server,
            listener,
            replied,
        })
    }

    /// Consumes the wake-ups and answers every pending query, each reply written in place by
    /// `fill(request_id, reply)` (the reply zeroed); returns how many.
    pub fn serve(&self, mut fill: impl FnMut(u64, &mut DaemonStatus)) -> Result<usize> {
        let _ = self.listener.try_wait(|_| {});
        let mut n = 0;
        while let Some(request) = self
            .server
            .receive()
            .map_err(|e| IpcError::new("receiving a status query", e))?
        {
            let mut reply = request
                .loan_uninit()
                .map_err(|e| IpcError::new("loaning a status reply", e))?;
            // SAFETY: the chunk holds one DaemonStatus; all-zero bytes are a valid one (the
            // `Payload` contract), so after the zeroing it is initialised.
            let mut reply = unsafe {
                reply.payload_mut().as_mut_ptr().write_bytes(0, 1);
                reply.assume_init()
            };
            fill(request.payload().request_id, reply.payload_mut());
            reply
                .send()
                .map_err(|e| IpcError::new("answering a status query", e))?;
            n += 1;
        }
        if n > 0 {
            self.replied
                .notify()
                .map_err(|e| IpcError::new("notifying the status clients", e))?;
        }
        Ok(n)
    }
}

/// Asks daemon `daemon` for its status; `None` if it does not answer within `timeout` (waiting
/// first for its status server to come up, then for the answer, each on the reply event).
pub fn query_status(node: &Node<Ipc>, daemon: &str, timeout: Duration) -> Result<Option<DaemonStatus>> {
    let start = Instant::now();
    let remaining = || timeout.saturating_sub(start.elapsed());
    // The listener first: a server that comes up after the check below still wakes it.
    let woken = event(node, &status_reply_event(daemon))?
        .listener_builder()
        .create()
        .map_err(|e| IpcError::new("creating the status reply listener", e))?;
    let wait = |left: Duration| {
        woken
            .timed_wait(|_| {}, left)
            .map_err(|e| IpcError::new("waiting for the status reply event", e))
    };
    let factory = status_factory(node, daemon)?;
    while factory.dynamic_config().number_of_servers() == 0 {
        if remaining().is_zero() {
            return Ok(None);
        }
        wait(remaining())?;
    }
    let client = factory
        .client_builder()
        .create()
        .map_err(|e| IpcError::new("creating a status client", e))?;
    let request_id = u64::from(std::process::id()) << 32 | (now_ns() & 0xffff_ffff);
    let query = client
        .loan_uninit()
        .map_err(|e| IpcError::new("loaning a status query", e))?
        .write_payload(StatusQuery { request_id });
    let pending = query
        .send()
        .map_err(|e| IpcError::new("sending a status query", e))?;
    let wake = event(node, &status_service(daemon))?
        .notifier_builder()
        .create()
        .map_err(|e| IpcError::new("creating the status request notifier", e))?;
    wake.notify().map_err(|e| IpcError::new("waking the daemon", e))?;
    loop {
        if let Some(r) = pending
            .receive()
            .map_err(|e| IpcError::new("receiving a status answer", e))?
        {
            return Ok(Some(*r.payload()));
        }
        if remaining().is_zero() {
            return Ok(None);
        }
        wait(remaining())?;
    }
}

/// A status reply of `daemon` (this process) to request `request_id`, up since `started`:
/// header stamped now, pid and uptime filled, everything else zero for the daemon to fill.
pub(crate) fn status_reply(st: &mut DaemonStatus, daemon: &str, request_id: u64, started: Instant) {
    st.header = Header::new(0, now_ns());
    st.request_id = request_id;
    st.daemon = Name::new(daemon);
    st.pid = std::process::id();
    st.uptime_s = started.elapsed().as_secs_f64();
    st.cpu_s = process_cpu_s();
}

/// CPU time this process used so far (user + system, all threads), s; 0 if the clock cannot be
/// read.
fn process_cpu_s() -> f64 {
    let mut t = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: writes one timespec that lives for the call.
    let r = unsafe { libc::clock_gettime(libc::CLOCK_PROCESS_CPUTIME_ID, &mut t) };
    if r == 0 {
        t.tv_sec as f64 + t.tv_nsec as f64 * 1e-9
    } else {
        0.0
    }
}
