//! The live UDP input, made hard to steer by a stranger: the socket binds loopback unless peers
//! are allowed by name; a datagram is taken only from an allowed peer (loopback, or the
//! `--allow-peer` addresses), only up to [`MAX_DATAGRAM_BYTES`], only as exactly one frame object,
//! and only up to `max_rate_hz` frames a second (a token bucket of one second's frames). Every
//! refusal says which peer and why, and is counted by the caller.

use std::net::{IpAddr, SocketAddr, UdpSocket};
use std::time::Instant;

use anyhow::{bail, Context, Result};
use assist_ipc::TokenBucket;

/// Largest datagram taken, bytes: a frame of one body with orientations and confidences is about
/// 3 kB, of six bodies about 18 kB.
pub const MAX_DATAGRAM_BYTES: usize = 24 * 1024;

/// Who may send frames, and how fast.
#[derive(Debug, Clone)]
pub struct UdpPolicy {
    /// Peers allowed besides loopback.
    pub allowed: Vec<IpAddr>,
    /// Most frames a second (the Kinect streams 30).
    pub max_rate_hz: f64,
}

/// The socket and its gate.
pub struct UdpInput {
    /// The bound socket (non-blocking).
    pub socket: UdpSocket,
    policy: UdpPolicy,
    /// The rate limit: `max_rate_hz` frames a second, a second's worth at once.
    rate: TokenBucket,
}

impl UdpInput {
    /// Binds `addr` (`host:port`, or a port alone for 127.0.0.1). A non-loopback address is bound
    /// only when `policy` allows some peer: else anyone on that network could steer the posture.
    pub fn bind(addr: &str, policy: UdpPolicy) -> Result<Self> {
        let addr: SocketAddr = match addr.parse::<u16>() {
            Ok(port) => SocketAddr::from(([127, 0, 0, 1], port)),
            Err(_) => addr
                .parse()
                .with_context(|| format!("--udp {addr:?}: not host:port or a port"))?,
        };
        if !addr.ip().is_loopback() && policy.allowed.is_empty() {
            bail!("--udp {addr}: a non-loopback address needs --allow-peer (the body-tracking PC's address)");
        }
        if !(policy.max_rate_hz.is_finite() && policy.max_rate_hz > 0.0) {
            bail!(
                "--max-frame-rate-hz {} must be a positive number",
                policy.max_rate_hz
            );
        }
        let socket = UdpSocket::bind(addr).with_context(|| format!("binding {addr}"))?;
        socket.set_nonblocking(true)?;
        Ok(Self {
            socket,
            rate: TokenBucket::new(policy.max_rate_hz, policy.max_rate_hz, Instant::now()),
            policy,
        })
    }

    /// Whether a datagram of `len` bytes (of a `buf_len` buffer) from `peer`, received at `now`,
    /// may be parsed; the reason (kind, message naming the peer) when not. Takes a token of the
    /// rate limit.
    pub fn admit(
        &mut self,
        peer: &SocketAddr,
        len: usize,
        buf_len: usize,
        now: Instant,
    ) -> Result<(), (&'static str, String)> {
        if !peer.ip().is_loopback() && !self.policy.allowed.contains(&peer.ip()) {
            return Err((
                "peer",
                format!("a UDP datagram from {peer}, which is not an allowed peer"),
            ));
        }
        if len > MAX_DATAGRAM_BYTES || len >= buf_len {
            return Err((
                "size",
                format!("a UDP datagram of {len}+ bytes from {peer} (at most {MAX_DATAGRAM_BYTES})"),
            ));
        }
        if !self.rate.take(now) {
            return Err((
                "rate",
                format!(
                    "UDP frames from {peer} faster than {} a second",
                    self.policy.max_rate_hz
                ),
            ));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn policy(allowed: Vec<IpAddr>) -> UdpPolicy {
        UdpPolicy {
            allowed,
            max_rate_hz: 5.0,
        }
    }

    #[test]
    fn strangers_big_datagrams_and_floods_are_refused() {
        assert!(
            UdpInput::bind("0.0.0.0:0", policy(vec![])).is_err(),
            "a wildcard bind without peers"
        );
        let t0 = Instant::now();
        let mut input = UdpInput::bind("0", policy(vec!["10.0.0.7".parse().unwrap()])).unwrap();
        assert!(input.socket.local_addr().unwrap().ip().is_loopback());
        let local: SocketAddr = "127.0.0.1:5000".parse().unwrap();
        let allowed: SocketAddr = "10.0.0.7:5000".parse().unwrap();
        let stranger: SocketAddr = "10.0.0.8:5000".parse().unwrap();
        assert_eq!(input.admit(&stranger, 100, 65536, t0).unwrap_err().0, "peer");
        assert_eq!(
            input
                .admit(&local, MAX_DATAGRAM_BYTES + 1, 65536, t0)
                .unwrap_err()
                .0,
            "size"
        );
        assert_eq!(
            input.admit(&local, 100, 100, t0).unwrap_err().0,
            "size",
            "a truncated datagram"
        );
        // Five a second: the bucket holds five, the sixth at once is refused.
        for _ in 0..4 {
            input.admit(&local, 100, 65536, t0).unwrap();
        }
        input.admit(&allowed, 100, 65536, t0).unwrap();
        assert_eq!(input.admit(&local, 100, 65536, t0).unwrap_err().0, "rate");
        // One token per 200 ms at five a second: 250 ms later the next one passes.
        let later = t0 + std::time::Duration::from_millis(250);
        input.admit(&local, 100, 65536, later).unwrap();
        assert_eq!(input.admit(&local, 100, 65536, later).unwrap_err().0, "rate");
    }
}
