//! `skeleton-adapter run`: the daemon. Frames come from a recording (replayed at their timestamps,
//! or as fast as possible), from the Azure Kinect ROS driver's body tracking over ROS 2
//! ([`assist_ros2::kinect`]), or live from a body-tracking bridge: one offline_processor frame object
//! (`{"timestamp_usec": …, "bodies": [{"body_id": …, "joint_positions": [[x,y,z] ×32 mm], …}]}`) per
//! UDP datagram on loopback, since the Kinect SDK is not available here. Every frame is retargeted
//! (warm start, `fit`); each new fit is published as HumanPosture (with its residual per joint and
//! its frame's stamp) as soon as it is made, at most `rate_hz` times a second; the status reports the input rate, rejected frames and the REBA score of the newest
//! posture. Malformed frames are logged once per kind and counted. SIGINT/SIGTERM stop it.
//!
//! One WaitSet: the status service, the UDP socket or the ROS 2 subscription's descriptor, and the next replayed frame (or a fit held
//! back by the rate limit) as the wake-up deadline.

mod fit;
mod udp;

use std::io::ErrorKind;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use anyhow::{bail, Result};
use assist_ipc::{now_ns, DaemonCore, ExternalFd, InputMeter, Problems, TopicPublisher};
use assist_msgs::services::{self, daemons};
use assist_msgs::{DaemonStatus, Header, HumanPosture};
use assist_ros2::kinect::{BodyTrackingConfig, BodyTrackingInput};
use assist_skeleton::clock::DeviceClock;
use assist_skeleton::recording::{Frame, Recording};

use fit::Fitter;

/// Where frames come from.
pub enum Source {
    /// A recording.
    File {
        /// The file.
        path: PathBuf,
        /// Do not wait for the timestamps.
        fast: bool,
        /// Start again at the end.
        repeat: bool,
    },
    /// Live frames on UDP: the address (`host:port` or a port on loopback) and who may send.
    Udp(String, udp::UdpPolicy),
    /// Live frames from the Azure Kinect ROS driver, configured by this file.
    Ros2(PathBuf),
}

impl Source {
    /// From the command line: exactly one of `input`, `udp` (with the peers allowed besides
    /// loopback and the most frames a second) and `ros2`; `(fast, repeat)` for a recording.
    pub fn from_args(
        input: Option<PathBuf>,
        udp: Option<String>,
        ros2: Option<PathBuf>,
        (allowed, max_rate_hz): (Vec<std::net::IpAddr>, f64),
        (fast, repeat): (bool, bool),
    ) -> Result<Self> {
        match (input, udp, ros2) {
            (Some(path), None, None) => Ok(Source::File { path, fast, repeat }),
            (None, Some(addr), None) => Ok(Source::Udp(addr, udp::UdpPolicy { allowed, max_rate_hz })),
            (None, None, Some(config)) => Ok(Source::Ros2(config)),
            _ => bail!("give exactly one of --input FILE, --udp ADDRESS and --ros2 CONFIG"),
        }
    }
}

/// A recording replayed at its timestamps (or as fast as it is fitted).
struct Replay {
    recording: Recording,
    cursor: usize,
    started: Instant,
    /// The same instant on the realtime clock, ns since the Unix epoch: a frame was acquired at
    /// it plus its device time since the first frame.
    started_ns: u64,
    fast: bool,
    repeat: bool,
}

impl Replay {
    /// When the next frame is due (now when fast or at the end).
    fn due(&self) -> Instant {
        let frames = &self.recording.frames;
        match frames.get(self.cursor) {
            Some(f) if !self.fast => {
                self.started + Duration::from_micros(f.timestamp_us.saturating_sub(frames[0].timestamp_us))
            }
            _ => Instant::now(),
        }
    }

    /// The next frame if it is due, with its acquisition time (ns since the Unix epoch; now when
    /// replaying fast); `Err(())` at the end of a recording that does not repeat.
    fn next(&mut self) -> std::result::Result<Option<(Frame, u64)>, ()> {
        if self.cursor >= self.recording.frames.len() {
            if !self.repeat || self.recording.frames.is_empty() {
                return Err(());
            }
            self.cursor = 0;
            self.started = Instant::now();
            self.started_ns = now_ns();
        }
        if self.due() > Instant::now() {
            return Ok(None);
        }
        let frames = &self.recording.frames;
        let f = frames[self.cursor].clone();
        self.cursor += 1;
        let stamp_ns = if self.fast {
            now_ns()
        } else {
            self.started_ns + f.timestamp_us.saturating_sub(frames[0].timestamp_us) * 1000
        };
        Ok(Some((f, stamp_ns)))
    }
}

/// The daemon's state between wake-ups.
struct State {
    fitter: Fitter,
    replay: Option<Replay>,
    frames_in: InputMeter,
    /// Frames taken from the source so far (the source sequence number of the newest).
    frames_taken: u64,
    /// The live stream's device clock on the host's.
    device_clock: DeviceClock,
    problems: Problems,
    /// Earliest time of the next publication (the rate limit).
    next_publish: Instant,
    /// Shortest time between publications.
    period: Duration,
    /// Source sequence number of the fit published last (0: none yet).
    published_seq: u64,
    buf: Vec<u8>,
}

/// Runs the daemon; `orientation_weight` (m per rad) weighs the Kinect joint orientations in the
/// fit, calibrated on the replayed recording, or on a live stream's first bodies.
pub fn run(
    calibration: &Path,
    source: &Source,
    rate_hz: f64,
    subject: &Path,
    orientation_weight: f64,
) -> Result<()> {
    let problems = Problems::new(daemons::SKELETON_ADAPTER);
    let replay = match source {
        Source::File { path, fast, repeat } => Some(Replay {
            recording: Recording::load(path)?,
            cursor: 0,
            started: Instant::now(),
            started_ns: now_ns(),
            fast: *fast,
            repeat: *repeat,
        }),
        Source::Udp(..) | Source::Ros2(_) => None,
    };
    let recording = replay.as_ref().map(|r| &r.recording);
    let fitter = Fitter::new(calibration, subject, recording, orientation_weight, &problems)?;
    let core = DaemonCore::new(daemons::SKELETON_ADAPTER)?;
    let posture_pub = TopicPublisher::<HumanPosture>::new(&core.node, services::HUMAN_POSTURE)?;
    let mut socket = match source {
        Source::Udp(addr, policy) => Some(udp::UdpInput::bind(addr, policy.clone())?),
        Source::File { .. } | Source::Ros2(_) => None,
    };
    let mut body_tracking = match source {
        Source::Ros2(config) => Some(BodyTrackingInput::open(&BodyTrackingConfig::from_file(config)?)?),
        _ => None,
    };
    let mut d = State {
        fitter,
        replay,
        frames_in: InputMeter::new("kinect frames"),
        frames_taken: 0,
        device_clock: DeviceClock::new(),
        problems,
        next_publish: Instant::now(),
        period: Duration::from_secs_f64(1.0 / rate_hz.max(0.1)),
        published_seq: 0,
        buf: vec![0u8; 65536],
    };
    let waitset = core.waitset()?;
    let _status = waitset.attach_notification(&core.status.listener)?;
    let udp_fd = socket.as_ref().map(|s| ExternalFd::of(&s.socket)).transpose()?;
    let _udp = udp_fd
        .as_ref()
        .map(|fd| waitset.attach_notification(fd))
        .transpose()?;
    let ros2_fd = body_tracking.as_ref().map(ExternalFd::of).transpose()?;
    let _ros2 = ros2_fd
        .as_ref()
        .map(|fd| waitset.attach_notification(fd))
        .transpose()?;
    let mut fired = Vec::new();
    while core.wait(&waitset, d.next_due(), &mut fired)? {
        if let Some(s) = socket.as_mut() {
            d.on_datagrams(s);
        }
        if let Some(input) = body_tracking.as_mut() {
            d.on_marker_arrays(input);
        }
        if d.replay.is_some() && !d.on_replay() {
            break;
        }
        if d.unpublished_fit() && Instant::now() >= d.next_publish {
            d.next_publish = Instant::now() + d.period;
            d.publish(&posture_pub);
        }
        let served = core.answer_status(&d, |d| &d.problems, State::status);
        d.problems.count("status", served);
    }
    d.problems
        .log(format_args!("stopping after {} frames", d.frames_in.received));
    Ok(())
}

impl State {
    /// Whether the newest fit has not been published yet.
    fn unpublished_fit(&self) -> bool {
        self.fitter
            .fitted
            .as_ref()
            .is_some_and(|f| f.source_seq != self.published_seq)
    }

    /// The next replayed frame, or the publication of a fit the rate limit held back if that
    /// comes first (`None`: nothing is due; the socket or the status wakes the daemon).
    fn next_due(&self) -> Option<Instant> {
        let publish = self.unpublished_fit().then_some(self.next_publish);
        let frame = self.replay.as_ref().map(Replay::due);
        match (publish, frame) {
            (Some(a), Some(b)) => Some(a.min(b)),
            (a, b) => a.or(b),
        }
    }

    /// Fits every datagram waiting on the socket that its gate admits (one frame object each).
    fn on_datagrams(&mut self, input: &mut udp::UdpInput) {
        loop {
            let (n, peer) = match input.socket.recv_from(&mut self.buf) {
                Ok(r) => r,
                Err(e) if e.kind() == ErrorKind::WouldBlock => return,
                Err(e) => return self.problems.error("udp", format!("receiving on UDP: {e}")),
            };
            if let Err((kind, why)) = input.admit(&peer, n, self.buf.len(), Instant::now()) {
                self.frames_in.reject();
                self.problems.note(kind, format!("rejected {why}"));
                continue;
            }
            let text = String::from_utf8_lossy(&self.buf[..n]);
            match Recording::parse(&format!("{{\"frames\": [{text}]}}"), "udp frame") {
                Ok(r) if r.frames_read > 1 => {
                    self.frames_in.reject();
                    self.problems.note(
                        "frames",
                        format!(
                            "rejected a UDP datagram from {peer} with {} frames (one per datagram)",
                            r.frames_read
                        ),
                    );
                }
                Ok(mut r) if !r.frames.is_empty() => {
                    let frame = r.frames.pop().expect("not empty");
                    let stamp_ns = self.device_clock.acquired_ns(frame.timestamp_us, now_ns());
                    self.fit(&frame, stamp_ns);
                }
                Ok(r) => {
                    self.frames_in.reject();
                    let why = r
                        .skipped
                        .first()
                        .map_or("empty frame".to_owned(), |s| s.1.clone());
                    self.problems
                        .note("malformed", format!("rejected a UDP frame: {why}"));
                }
                Err(e) => {
                    self.frames_in.reject();
                    self.problems
                        .note("json", format!("rejected a UDP datagram: {e}"));
                }
            }
        }
    }

    /// Fits every MarkerArray that arrived from the Kinect ROS driver (an empty one: nobody
    /// tracked, nothing to fit); a malformed one is refused, counted and noted.
    fn on_marker_arrays(&mut self, input: &mut BodyTrackingInput) {
        for r in input.take() {
            match r {
                Ok(Some(frame)) => {
                    let stamp_ns = self.device_clock.acquired_ns(frame.timestamp_us, now_ns());
                    self.fit(&frame, stamp_ns);
                }
                Ok(None) => self
                    .problems
                    .note("empty", format!("nobody tracked on {}", input.topic())),
                Err(e) => {
                    self.frames_in.reject();
                    self.problems.note(
                        "markers",
                        format!("rejected a MarkerArray on {}: {e:#}", input.topic()),
                    );
                }
            }
        }
    }

    /// Fits the replay's frame if one is due; false at the end of a recording without repeat.
    fn on_replay(&mut self) -> bool {
        let Some(replay) = self.replay.as_mut() else {
            return true;
        };
        match replay.next() {
            Ok(Some((frame, stamp_ns))) => self.fit(&frame, stamp_ns),
            Ok(None) => {}
            Err(()) => {
                self.problems.log(format_args!(
                    "end of the recording after {} frames",
                    self.frames_in.received
                ));
                return false;
            }
        }
        true
    }

    /// Fits `frame`, acquired at `stamp_ns` (ns since the Unix epoch).
    fn fit(&mut self, frame: &Frame, stamp_ns: u64) {
        self.frames_taken += 1;
        if self
            .fitter
            .fit(frame, stamp_ns, self.frames_taken, &mut self.problems)
        {
            self.frames_in.accept_stamped(stamp_ns);
        }
    }

    fn publish(&mut self, out: &TopicPublisher<HumanPosture>) {
        let Some(f) = &self.fitter.fitted else {
            return;
        };
        let nq = f.q.len();
        let sent = out.publish(|m| {
            m.header = Header::from_source(out.next_seq(), f.stamp_ns, f.source_seq);
            m.nq = nq as u32;
            m.q[..nq].copy_from_slice(&f.q);
            m.residual_m = f.residual_m;
        });
        self.published_seq = f.source_seq;
        self.problems.count("publish", sent);
    }
}

impl State {
    /// The daemon's part of its status (the skeleton fills pid, uptime, errors and the last
    /// error).
    fn status(&self, st: &mut DaemonStatus) {
        st.n_inputs = 1;
        st.inputs[0] = self.frames_in.status();
        st.degraded = u32::from(self.frames_in.age().is_none_or(|a| a > Duration::from_secs(1)));
        st.reba = self.fitter.reba;
    }
}
