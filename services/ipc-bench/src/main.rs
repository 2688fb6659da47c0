//! `ipc-bench`: one-way latency publisher → subscriber across processes, the subscriber blocking in
//! a WaitSet on the topic's event (the daemons' mode), for every payload type. The parent publishes
//! stamped messages at a fixed rate; a child process (this binary, `subscriber` mode) records
//! `receive time − stamp` and prints the quantiles. Runs in a private iceoryx2 domain. The same
//! payloads over a Unix stream socket ([`uds`]) are the peer, measured in the same run. Both under
//! two system configurations ([`SystemConfig`]): the default scheduler with idle cores free to
//! halt, and a robot PC's realtime one (SCHED_FIFO, a PM QoS wake-up latency request of 0).

mod child;
mod uds;

use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Duration;

use anyhow::{bail, Result};
use assist_ipc::priority::{set_this_thread_fifo, CpuLatencyRequest};
use assist_ipc::{now_ns, Domain, Ipc, TopicPublisher, TopicSubscriber, PREFIX_ENV, ROOT_ENV};
use assist_msgs::*;
use assist_stats::{quantile_of, Spread};
use clap::{Parser, Subcommand};
use iceoryx2::prelude::*;
use iceoryx2::waitset::WaitSetRunResult;
use serde::{Deserialize, Serialize};

#[derive(Parser)]
#[command(version)]
struct Cli {
    #[command(subcommand)]
    command: Cmd,
}

#[derive(Subcommand)]
enum Cmd {
    /// Measures every type and writes `ipc.json` and `ipc.md` into `--out`.
    Run {
        /// Output folder.
        #[arg(long, default_value = "out/bench")]
        out: PathBuf,
        /// Messages per type.
        #[arg(long, default_value_t = 2000)]
        count: usize,
        /// Publishing rate, Hz.
        #[arg(long, default_value_t = 500.0)]
        rate_hz: f64,
        /// Runs over all message types (interleaved); each quantile is reported as the median and
        /// range over the runs.
        #[arg(long, default_value_t = 3)]
        runs: usize,
    },
    /// Child mode: subscribes `topic` and reports latencies of `count` messages.
    Subscriber {
        /// Payload type name.
        #[arg(long)]
        kind: String,
        /// Messages to wait for.
        #[arg(long)]
        count: usize,
        /// Read from this Unix socket instead of the iceoryx2 topic (the peer transport).
        #[arg(long)]
        socket: Option<PathBuf>,
    },
}

/// Calls `f::<T>(args)` with the payload type named `kind`.
macro_rules! with_payload {
    ($kind:expr, $($f:ident)::+ ($($arg:expr),*)) => {
        match $kind {
            "ObjectPoses" => $($f)::+::<ObjectPoses>($($arg),*),
            "BodySkeleton" => $($f)::+::<BodySkeleton>($($arg),*),
            "HumanPosture" => $($f)::+::<HumanPosture>($($arg),*),
            "Prediction" => $($f)::+::<Prediction>($($arg),*),
            "InterventionGoals" => $($f)::+::<InterventionGoals>($($arg),*),
            "RobotCommand" => $($f)::+::<RobotCommand>($($arg),*),
            "RobotState" => $($f)::+::<RobotState>($($arg),*),
            other => bail!("unknown message type {other}"),
        }
    };
}

/// The quantiles of one type.
#[derive(Debug, Serialize, Deserialize)]
struct Latency {
    message: String,
    payload_bytes: usize,
    received: usize,
    p50_us: f64,
    p99_us: f64,
    max_us: f64,
}

impl Latency {
    /// The quantiles of latencies `lat_us` (µs) of `kind`.
    fn of(kind: &str, payload_bytes: usize, lat_us: Vec<f64>) -> Self {
        let q = |p: f64| quantile_of(&lat_us, p);
        Self {
            message: kind.to_owned(),
            payload_bytes,
            received: lat_us.len(),
            p50_us: q(0.5),
            p99_us: q(0.99),
            max_us: q(1.0),
        }
    }
}

/// A transport's quantiles over the runs: median and range of each run's p50 and p99.
#[derive(Debug, Serialize)]
struct Quantiles {
    /// Messages received over all runs.
    received: usize,
    p50_us: f64,
    p50_us_min: f64,
    p50_us_max: f64,
    p99_us: f64,
    p99_us_min: f64,
    p99_us_max: f64,
    /// Largest latency of any run.
    max_us: f64,
}

impl Quantiles {
    fn of(runs: &[Latency]) -> Self {
        let stat = |f: fn(&Latency) -> f64| {
            let s = Spread::of(&runs.iter().map(f).collect::<Vec<_>>());
            (s.median, s.min, s.max)
        };
        let (p50_us, p50_us_min, p50_us_max) = stat(|l| l.p50_us);
        let (p99_us, p99_us_min, p99_us_max) = stat(|l| l.p99_us);
        Self {
            received: runs.iter().map(|l| l.received).sum(),
            p50_us,
            p50_us_min,
            p50_us_max,
            p99_us,
            p99_us_min,
            p99_us_max,
            max_us: stat(|l| l.max_us).2,
        }
    }
}

/// The system configuration a measurement runs under (publisher and subscriber alike).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
struct SystemConfig {
    /// `default` or `realtime`.
    configuration: &'static str,
    /// SCHED_FIFO priority of publisher and subscriber; none: the default scheduler.
    sched_fifo_priority: Option<i32>,
    /// PM QoS request held on `/dev/cpu_dma_latency` while measuring, µs; none: no request (idle
    /// cores may halt, and waking one costs the wake-up).
    cpu_dma_latency_us: Option<i32>,
}

const DEFAULT_SYSTEM: SystemConfig = SystemConfig {
    configuration: "default",
    sched_fifo_priority: None,
    cpu_dma_latency_us: None,
};

/// What a robot PC runs its daemons under: the systemd units' SCHED_FIFO (the solver's 40 … the
/// robot adapter's 70; 50 here) and a wake-up latency request of 0 (as `tuned`'s
/// latency-performance profile and cyclictest hold).
const REALTIME_SYSTEM: SystemConfig = SystemConfig {
    configuration: "realtime",
    sched_fifo_priority: Some(50),
    cpu_dma_latency_us: Some(0),
};

impl SystemConfig {
    /// Applies the configuration to this thread and the processes it starts until the returned
    /// request is dropped (and [`DEFAULT_SYSTEM`] applied again).
    fn apply(&self) -> std::io::Result<Option<CpuLatencyRequest>> {
        set_this_thread_fifo(self.sched_fifo_priority)?;
        self.cpu_dma_latency_us.map(CpuLatencyRequest::hold).transpose()
    }
}

/// One type over the runs under one system configuration: iceoryx2 (the fields at the top level)
/// and the Unix-socket peer.
#[derive(Debug, Serialize)]
struct Summary {
    #[serde(flatten)]
    system: SystemConfig,
    message: String,
    payload_bytes: usize,
    runs: usize,
    #[serde(flatten)]
    iceoryx2: Quantiles,
    unix_socket: Quantiles,
    /// Unix socket p50 over iceoryx2 p50 (medians over the runs).
    unix_socket_over_iceoryx2_p50: f64,
    /// Issue 20's targets: p99 ≤ [`P99_TARGET_US`]; iceoryx2's p50 at most the socket's for the
    /// large payloads, at most 1.5× the socket's for the small ones.
    p99_target_met: bool,
    socket_target_met: bool,
}

/// Issue 20's one-way p99 target, µs.
const P99_TARGET_US: f64 = 60.0;
/// The payloads for which iceoryx2 must be at least as fast as the socket (the rest: within 1.5×).
const LARGE: [&str; 3] = ["Prediction", "RobotCommand", "RobotState"];

/// The largest iceoryx2 p50 over the socket's p50 that meets the target for payload `kind`.
fn socket_ratio_bound(kind: &str) -> f64 {
    if LARGE.contains(&kind) {
        1.0
    } else {
        1.5
    }
}

impl Summary {
    fn of(system: SystemConfig, runs: &[Latency], uds_runs: &[Latency]) -> Self {
        let (iceoryx2, unix_socket) = (Quantiles::of(runs), Quantiles::of(uds_runs));
        let kind = runs[0].message.as_str();
        Self {
            system,
            p99_target_met: iceoryx2.p99_us <= P99_TARGET_US,
            socket_target_met: iceoryx2.p50_us <= socket_ratio_bound(kind) * unix_socket.p50_us,
            message: runs[0].message.clone(),
            payload_bytes: runs[0].payload_bytes,
            runs: runs.len(),
            unix_socket_over_iceoryx2_p50: unix_socket.p50_us / iceoryx2.p50_us,
            iceoryx2,
            unix_socket,
        }
    }
}

const KINDS: [&str; 7] = [
    "ObjectPoses",
    "BodySkeleton",
    "HumanPosture",
    "Prediction",
    "InterventionGoals",
    "RobotCommand",
    "RobotState",
];

fn topic(kind: &str) -> String {
    format!("bench/{kind}")
}

fn subscribe<T: Payload>(kind: &str, count: usize) -> Result<()> {
    let domain = Domain::from_env()?;
    let node = domain.node(&format!("ipc-bench-sub-{}", std::process::id()))?;
    let sub = TopicSubscriber::<T>::new(&node, &topic(kind))?;
    let waitset = WaitSetBuilder::new()
        .create::<Ipc>()
        .map_err(|e| anyhow::anyhow!("{e:?}"))?;
    let guard = waitset
        .attach_notification(&sub.listener)
        .map_err(|e| anyhow::anyhow!("{e:?}"))?;
    println!("ready");
    std::io::stdout().flush()?;
    let mut lat = Vec::with_capacity(count);
    let mut last_message = std::time::Instant::now();
    while lat.len() < count {
        let before = lat.len();
        let r = waitset.wait_and_process_once_with_timeout(
            |id| {
                if id.has_event_from(&guard) {
                    let _ =
                        sub.drain(|m| lat.push((now_ns().saturating_sub(m.header().stamp_ns)) as f64 / 1e3));
                }
                CallbackProgression::Continue
            },
            Duration::from_secs(5),
        );
        // An error, a signal, or 5 s without a message end the measurement (a wake-up whose
        // sample an earlier drain took already brings none: it goes on).
        if !matches!(r, Ok(WaitSetRunResult::AllEventsHandled)) {
            break;
        }
        if lat.len() > before {
            last_message = std::time::Instant::now();
        } else if last_message.elapsed() >= Duration::from_secs(5) {
            break;
        }
    }
    println!(
        "{}",
        serde_json::to_string(&Latency::of(kind, std::mem::size_of::<T>(), lat))?
    );
    Ok(())
}

fn publish<T: Payload>(kind: &str, count: usize, rate_hz: f64) -> Result<Latency> {
    let child = child::SubscriberChild::spawn(kind, count, None)?;
    let domain = Domain::from_env()?;
    let node = domain.node(&format!("ipc-bench-pub-{}", std::process::id()))?;
    let publisher = TopicPublisher::<T>::new(&node, &topic(kind))?;
    let period = Duration::from_secs_f64(1.0 / rate_hz);
    // The subscriber the bench measures waits in a WaitSet.
    // Kept: the bench paces its publisher (a settle for the subscriber's connection, then the rate).
    std::thread::sleep(Duration::from_millis(50));
    for _ in 0..count {
        let seq = publisher.next_seq();
        // Stamped before the loan: the latency includes loaning and writing the sample in place.
        let sent_ns = now_ns();
        publisher.publish(|m| *m.header_mut() = Header::new(seq, sent_ns))?;
        // Kept: the publisher's pacing (see above).
        std::thread::sleep(period);
    }
    child.finish()
}

fn main() -> Result<()> {
    assist_ipc::logging::init();
    match Cli::parse().command {
        Cmd::Subscriber {
            kind,
            count,
            socket: None,
        } => with_payload!(kind.as_str(), subscribe(&kind, count))?,
        Cmd::Subscriber {
            kind,
            count,
            socket: Some(path),
        } => with_payload!(kind.as_str(), uds::subscribe(&kind, count, &path))?,
        Cmd::Run {
            out,
            count,
            rate_hz,
            runs,
        } => run(&out, count, rate_hz, runs.max(1))?,
    }
    Ok(())
}

/// `run`: measures every type `runs` times (`count` messages at `rate_hz`, Hz, each), over
/// iceoryx2 in a private domain (its files removed afterwards) and over a Unix socket; writes
/// `ipc.json` and `ipc.md` into `out`.
fn run(out: &Path, count: usize, rate_hz: f64, runs: usize) -> Result<()> {
    let prefix = format!("assist_ipcbench_{}_", std::process::id());
    let root = std::env::temp_dir().join(format!("assist-ipcbench-{}", std::process::id()));
    // SAFETY: set before any thread exists; the children inherit the domain.
    unsafe {
        std::env::set_var(PREFIX_ENV, &prefix);
        std::env::set_var(ROOT_ENV, &root);
    }
    let results = measure(count, rate_hz, runs)?;
    for e in std::fs::read_dir("/dev/shm")?.flatten() {
        if e.file_name().to_string_lossy().starts_with(&prefix) {
            let _ = std::fs::remove_file(e.path());
        }
    }
    let _ = std::fs::remove_dir_all(&root);
    std::fs::create_dir_all(out)?;
    std::fs::write(
        out.join("ipc.json"),
        serde_json::to_string_pretty(&results)? + "\n",
    )?;
    std::fs::write(out.join("ipc.md"), markdown(&results, count, rate_hz, runs))?;
    Ok(())
}

/// Runs over all types, interleaved, `runs` times: per type and system configuration `count`
/// messages at `rate_hz` (Hz) over iceoryx2, then over the Unix socket; one line per type,
/// configuration and run on stderr (µs); the summary per configuration and type over the runs.
/// The realtime configuration is left out, said on stderr, where this process may not apply it.
fn measure(count: usize, rate_hz: f64, runs: usize) -> Result<Vec<Summary>> {
    let mut systems = vec![DEFAULT_SYSTEM];
    match REALTIME_SYSTEM.apply() {
        Ok(_held) => systems.push(REALTIME_SYSTEM),
        Err(e) => eprintln!("SKIPPED: the realtime configuration (SCHED_FIFO, /dev/cpu_dma_latency): {e}"),
    }
    DEFAULT_SYSTEM.apply()?;
    let cells = systems.len() * KINDS.len();
    let mut per_cell: Vec<(Vec<Latency>, Vec<Latency>)> =
        (0..cells).map(|_| (Vec::new(), Vec::new())).collect();
    for run in 0..runs {
        for (c, (done, done_uds)) in per_cell.iter_mut().enumerate() {
            let (system, kind) = (systems[c / KINDS.len()], KINDS[c % KINDS.len()]);
            let held = system.apply()?;
            let r = with_payload!(kind, publish(kind, count, rate_hz))?;
            let u = with_payload!(kind, uds::publish(kind, count, rate_hz))?;
            drop(held);
            DEFAULT_SYSTEM.apply()?;
            let (done_cells, all) = (run * cells + c + 1, runs * cells);
            eprintln!(
                "{} {done_cells:2}/{all} run {run}, {:8}: {:18} {:6} B: p50 {:7.1} µs, p99 {:7.1} µs ({} received); Unix socket p50 {:7.1} µs, p99 {:7.1} µs",
                assist_stats::progress_bar(done_cells as f64 / all as f64),
                system.configuration, r.message, r.payload_bytes, r.p50_us, r.p99_us, r.received, u.p50_us, u.p99_us
            );
            done.push(r);
            done_uds.push(u);
        }
    }
    Ok(per_cell
        .iter()
        .enumerate()
        .map(|(c, (r, u))| Summary::of(systems[c / KINDS.len()], r, u))
        .collect())
}

/// `ipc.md`: the table of `results` (µs) of `runs` runs of `count` messages per type at
/// `rate_hz`, Hz.
fn markdown(results: &[Summary], count: usize, rate_hz: f64, runs: usize) -> String {
    let mut md = format!(
        "# IPC latency\n\nWritten by `ipc-bench run` (`scripts/bench.sh`): one-way latency from a stamp taken before the \
         loan, the sample written in place (`TopicPublisher::publish`) and the event notified, in one process, to the \
         sample in the hands of a subscriber blocked in a WaitSet in another (`TopicSubscriber::drain`: queued samples \
         first, then the notification consumed), iceoryx2 0.10, \
         {count} messages per type at {rate_hz} Hz (the subscriber wakes from idle every time), this 2-core VM; \
         {runs} runs over all types, interleaved: each quantile is the median (min–max) over the runs. The peer, \
         in the same runs: the same payload bytes written to a Unix stream socket, the subscriber blocked in \
         `read` (a copy into and out of the kernel). Targets (issue 20): p99 ≤ {P99_TARGET_US} µs; iceoryx2's p50 at \
         most the socket's for Prediction, RobotCommand and RobotState, at most 1.5× it for the others. \
         Configurations: `default` (the default scheduler, no PM QoS request: an idle core halts and \
         waking it costs the wake-up), `realtime` (publisher and subscriber under SCHED_FIFO 50, a \
         request of 0 µs held on /dev/cpu_dma_latency: idle cores poll), each type measured under \
         both in every run.\n\n\
         | configuration | message | payload bytes | iceoryx2 p50 µs | iceoryx2 p99 µs | iceoryx2 max µs | received | Unix socket p50 µs \
         | Unix socket p99 µs | socket p50 / iceoryx2 p50 | p99 target | socket target |\n|---|---|---|---|---|---|---|---|---|---|---|---|\n"
    );
    let met = |m: bool| if m { "met" } else { "not met" };
    let q = |x: &Quantiles| {
        format!(
            "{:.1} ({:.1}–{:.1}) | {:.1} ({:.1}–{:.1})",
            x.p50_us, x.p50_us_min, x.p50_us_max, x.p99_us, x.p99_us_min, x.p99_us_max
        )
    };
    for r in results {
        md += &format!(
            "| {} | {} | {} | {} | {:.1} | {}/{} | {} | {:.2}× | {} | {} |\n",
            r.system.configuration,
            r.message,
            r.payload_bytes,
            q(&r.iceoryx2),
            r.iceoryx2.max_us,
            r.iceoryx2.received,
            count * runs,
            q(&r.unix_socket),
            r.unix_socket_over_iceoryx2_p50,
            met(r.p99_target_met),
            met(r.socket_target_met)
        );
    }
    md
}
