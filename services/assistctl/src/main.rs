//! `assistctl`: `status` (every daemon alive or dead, pid, uptime, inputs, solver timing, goals,
//! robot mode and goal counters, marker detection counts and latency, errors; `--json` for scripts), `estop [--release]` (halt all robot
//! motion, latched until released: [`assistctl::estop`]), `up` / `down` (the daemon set of `calibration/daemons.toml`, supervised: logs per
//! daemon, crashed daemons restarted), `supervise` (the supervisor in the foreground), `record`
//! and `view` (Foxglove MCAP and live WebSocket view, `assist-viz`), `topics`, `echo`, `hz`, `replay` (`assist-record`) and `cleanup` (remove what dead nodes left behind). Talks in the
//! iceoryx2 domain of ASSIST_IOX2_PREFIX / ASSIST_IOX2_ROOT.

use std::time::Duration;

use anyhow::{Context, Result};
use assist_ipc::{query_status, Domain};
use assist_msgs::services::daemons;
use assistctl::estop;
use assistctl::status::{print_table, report, Health};
use assistctl::supervisor::{self, DaemonSetConfig};
use assistctl::{ros2_out, topics, view};
use clap::{Parser, Subcommand};
use std::path::{Path, PathBuf};

#[derive(Parser)]
#[command(version, about = "Status of the assistive-robot daemons")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Every daemon: alive or dead, and what it reports. Exits 0 when every daemon runs, answered
    /// and reports nothing degraded; 1 when one is degraded; 2 when one runs but did not answer; 3
    /// when one is not running (the worst counts; as `systemctl status`, 3 = not running).
    Status {
        /// One JSON object instead of the table.
        #[arg(long)]
        json: bool,
        /// How long to wait for each daemon's answer, ms.
        #[arg(long, default_value_t = 300)]
        timeout_ms: u64,
    },
    /// Removes the resources of dead nodes (crashed daemons).
    Cleanup,
    /// Starts the daemon set in the background (a supervisor that restarts crashed daemons).
    Up {
        /// The daemon set.
        #[arg(long, default_value = "calibration/daemons.toml")]
        config: PathBuf,
        /// How long to wait for every daemon to be alive, s.
        #[arg(long, default_value_t = 30.0)]
        wait_s: f64,
    },
    /// Stops the daemon set started by `up`.
    Down {
        /// The daemon set.
        #[arg(long, default_value = "calibration/daemons.toml")]
        config: PathBuf,
    },
    /// The supervisor itself, in the foreground (what `up` starts; also for systemd).
    Supervise {
        /// The daemon set.
        #[arg(long, default_value = "calibration/daemons.toml")]
        config: PathBuf,
    },
    /// Writes the systemd units of the daemon set (scripts/systemd), or with `--check` exits 1
    /// when they differ from it.
    Units {
        /// The daemon set.
        #[arg(long, default_value = "calibration/daemons.toml")]
        config: PathBuf,
        /// Where the units go.
        #[arg(long, default_value = "scripts/systemd")]
        out: PathBuf,
        /// Compare only.
        #[arg(long)]
        check: bool,
    },
    /// E-stop: halts all robot motion at once and latches (persistent, across restarts) until
    /// `--release`. Exits 0 only when a robot adapter acknowledged it (2 otherwise).
    Estop {
        /// Release the latched halt instead (logged with who released it).
        #[arg(long)]
        release: bool,
        /// Why (goes to the latch's history).
        #[arg(long, default_value = "")]
        reason: String,
        /// How long to wait for a robot adapter's acknowledgement, ms.
        #[arg(long, default_value_t = 1000)]
        timeout_ms: u64,
    },
    /// Records every topic to an MCAP file until `--seconds` are over or SIGINT/SIGTERM: the 3-D
    /// scene (frames of the person, the robot and the objects; predicted keyframes, goals, the
    /// planned path), joint states, and every message as JSON with its schema; the URDFs, the
    /// scenario and the calibration attached (Foxglove opens it).
    Record {
        /// The MCAP file to write.
        #[arg(long)]
        out: PathBuf,
        /// Stop after this many seconds.
        #[arg(long)]
        seconds: Option<f64>,
        #[command(flatten)]
        scene: SceneArgs,
    },
    /// The live view: the same channels as `record`, served over the Foxglove WebSocket protocol
    /// on 127.0.0.1 (open `ws://127.0.0.1:PORT` in Foxglove; `docs/foxglove/assist.json` is the
    /// layout), until `--seconds` are over or SIGINT/SIGTERM.
    View {
        /// The port (0: any free one, printed).
        #[arg(long, default_value_t = 8765)]
        port: u16,
        /// Also record to this MCAP file.
        #[arg(long)]
        out: Option<PathBuf>,
        /// Stop after this many seconds.
        #[arg(long)]
        seconds: Option<f64>,
        #[command(flatten)]
        scene: SceneArgs,
    },
    /// The person, the goals and the prediction out to ROS 2 (JointState, PoseArray, MarkerArray
    /// in the table frame; docs/ROS2.md), until `--seconds` are over or SIGINT/SIGTERM.
    Ros2Out {
        /// The outputs' configuration.
        #[arg(long, default_value = "calibration/ros2_out.toml")]
        ros2_config: PathBuf,
        /// Stop after this many seconds.
        #[arg(long)]
        seconds: Option<f64>,
        #[command(flatten)]
        scene: SceneArgs,
    },
    /// Our topics: type, producer, nodes attached (`-`: the service does not exist yet), and any
    /// other topic of the domain.
    Topics,
    /// Prints each message of a topic as one JSON line.
    Echo {
        /// The topic (`assistctl topics` lists them), e.g. assist/intervention_goals.
        topic: String,
        /// Stop after this many messages.
        #[arg(long)]
        count: Option<u64>,
        /// Stop after this many seconds.
        #[arg(long)]
        seconds: Option<f64>,
    },
    /// The rate of a topic: a line each second (mean rate, min/max interval, stamp age), until
    /// `--seconds` are over or SIGINT.
    Hz {
        /// The topic.
        topic: String,
        /// Stop after this many seconds.
        #[arg(long)]
        seconds: Option<f64>,
    },
    /// Holds a CPU wake-up latency request (PM QoS, /dev/cpu_dma_latency; root) until SIGTERM or
    /// SIGINT: the robot PC's `assist-cpu-latency.service`.
    HoldCpuLatency {
        /// The requested latency, µs (0: idle cores poll instead of halting).
        #[arg(long, default_value_t = 0)]
        us: i32,
    },
    /// Publishes a recording's ObjectPoses and HumanPosture at their recorded pace, as the camera
    /// and skeleton daemons would (run the solver and the robot adapter on a recording).
    Replay {
        /// The MCAP file (from `record`).
        #[arg(long)]
        mcap: PathBuf,
        /// Start again at the end.
        #[arg(long = "loop")]
        repeat: bool,
    },
}

/// The scene the recording and the live view draw.
#[derive(clap::Args)]
struct SceneArgs {
    /// The calibration folder (models, scenarios, sensor calibration).
    #[arg(long, default_value = "calibration")]
    calibration: PathBuf,
    /// The scenario (name or .toml path); default: the tcc-solver's in `--config`.
    #[arg(long)]
    scenario: Option<String>,
    /// The daemon set whose tcc-solver names the scenario.
    #[arg(long, default_value = "calibration/daemons.toml")]
    config: PathBuf,
}

impl SceneArgs {
    fn source(self) -> view::SceneSource {
        view::SceneSource {
            calibration: self.calibration,
            scenario: self.scenario,
            daemons: self.config,
        }
    }
}

/// The folder of this executable (the daemons are built beside it).
fn bin_dir() -> Result<PathBuf> {
    let exe = std::env::current_exe()?;
    Ok(exe.parent().map(PathBuf::from).unwrap_or_default())
}

/// `assistctl status`: every daemon of the set, alive or not, and what it reports (`json`: one
/// JSON object); each answer awaited at most `timeout_ms`. Returns the set's [`Health`] (the exit
/// code).
fn status(domain: &Domain, json: bool, timeout_ms: u64) -> Result<Health> {
    let nodes = domain.list_nodes()?;
    let node = domain.node(&format!("assistctl-{}", std::process::id()))?;
    let mut reports = Vec::new();
    for daemon in daemons::ALL {
        let alive = nodes.iter().any(|n| n.name == daemon && n.alive);
        let status = if alive {
            query_status(&node, daemon, Duration::from_millis(timeout_ms))?
        } else {
            None
        };
        reports.push(report(daemon, &nodes, status));
    }
    if json {
        println!("{}", serde_json::to_string_pretty(&reports)?);
    } else {
        print_table(&reports);
    }
    Ok(Health::of(&reports))
}

/// `assistctl units`: writes (or with `check` compares) the systemd units of the daemon set
/// `config` in `out`; exits 1 when they differ.
fn units(config: &std::path::Path, out: &std::path::Path, check: bool) -> Result<()> {
    let cfg = DaemonSetConfig::load(config)?;
    let differing = assistctl::units::write_or_check(&cfg, out, check)?;
    if check && !differing.is_empty() {
        eprintln!(
            "{} differ from {}: {differing:?}",
            out.display(),
            config.display()
        );
        std::process::exit(1);
    }
    let done = if check { "match" } else { "written to" };
    println!("units of {} {done} {}", config.display(), out.display());
    Ok(())
}

/// `assistctl hold-cpu-latency`: holds the request of `us` µs until SIGTERM or SIGINT (waited
/// for in `sigwait`: no wake-ups meanwhile).
fn hold_cpu_latency(us: i32) -> Result<()> {
    // SAFETY: a local signal set, filled by the libc calls made for it; blocking SIGTERM and
    // SIGINT on this (the only) thread before the request, so that sigwait receives them.
    let set = unsafe {
        let mut set = std::mem::zeroed::<libc::sigset_t>();
        libc::sigemptyset(&mut set);
        libc::sigaddset(&mut set, libc::SIGTERM);
        libc::sigaddset(&mut set, libc::SIGINT);
        libc::pthread_sigmask(libc::SIG_BLOCK, &set, std::ptr::null_mut());
        set
    };
    let held = assist_ipc::priority::CpuLatencyRequest::hold(us)
        .context("requesting a CPU wake-up latency on /dev/cpu_dma_latency")?;
    println!(
        "holding a CPU wake-up latency of {} µs until SIGTERM",
        held.latency_us
    );
    std::io::Write::flush(&mut std::io::stdout())?;
    let mut signal = 0;
    // SAFETY: `set` and `signal` outlive the call.
    unsafe { libc::sigwait(&set, &mut signal) };
    drop(held);
    println!("released the CPU wake-up latency request (signal {signal})");
    Ok(())
}

/// `assistctl record`: the session to an MCAP file, then its summary.
fn record(out: PathBuf, seconds: Option<f64>, scene: SceneArgs) -> Result<()> {
    let summary = view::run(&scene.source(), Some(out.clone()), None, seconds)?;
    println!(
        "recorded {:.1} s to {}\n{}",
        summary.seconds,
        out.display(),
        summary.table()
    );
    Ok(())
}

/// `assistctl view`: the session served live (and recorded with `out`), then its summary.
fn live_view(port: u16, out: Option<PathBuf>, seconds: Option<f64>, scene: SceneArgs) -> Result<()> {
    let summary = view::run(&scene.source(), out, Some(port), seconds)?;
    println!("viewed {:.1} s\n{}", summary.seconds, summary.table());
    Ok(())
}

/// `assistctl ros2-out`: forwards, then says how much went out.
fn ros2_out_cmd(config: &Path, seconds: Option<f64>, scene: SceneArgs) -> Result<()> {
    let p = ros2_out::run(&scene.source(), config, seconds)?;
    let [posture, goals, prediction] = p.counts;
    println!(
        "ros2-out: {posture} JointState, {goals} PoseArray, {prediction} MarkerArray published, {} failed{}",
        p.failed,
        p.first_failure
            .map(|f| format!(" (first: {f})"))
            .unwrap_or_default()
    );
    Ok(())
}

fn main() -> Result<()> {
    assist_ipc::logging::init();
    let cli = Cli::parse();
    let domain = Domain::from_env()?;
    match cli.command {
        Command::Status { json, timeout_ms } => {
            let health = status(&domain, json, timeout_ms)?;
            if health != Health::Ok {
                std::process::exit(health as i32);
            }
        }
        Command::Up { config, wait_s } => {
            let up = supervisor::up(&domain, &config, &std::env::current_exe()?, wait_s)?;
            println!(
                "up: {} daemons alive (supervisor started as pid {}, logs in {})",
                up.daemons,
                up.pid,
                up.log_dir.display()
            );
        }
        Command::Down { config } => match supervisor::down(&domain, &config)? {
            Some((pid, cleaned)) => {
                println!("down: supervisor {pid} stopped, {cleaned} dead node(s) cleaned")
            }
            None => println!("down: the daemon set is not up"),
        },
        Command::Supervise { config } => {
            let cfg = DaemonSetConfig::load(&config)?;
            supervisor::supervise(&cfg, &bin_dir()?)?;
        }
        Command::Estop {
            release,
            reason,
            timeout_ms,
        } => {
            let acked = estop::run(&domain, release, &reason, Duration::from_millis(timeout_ms))?;
            if !acked {
                std::process::exit(2);
            }
        }
        Command::Record { out, seconds, scene } => record(out, seconds, scene)?,
        Command::View {
            port,
            out,
            seconds,
            scene,
        } => live_view(port, out, seconds, scene)?,
        Command::Replay { mcap, repeat } => {
            let sent = assist_record::replay(&assist_record::ReplayOptions { input: mcap, repeat })?;
            println!("replayed {sent} messages");
        }
        Command::Ros2Out {
            ros2_config,
            seconds,
            scene,
        } => ros2_out_cmd(&ros2_config, seconds, scene)?,
        Command::Topics => print!("{}", topics::list(&domain)?),
        Command::Echo {
            topic,
            count,
            seconds,
        } => {
            let listen = topics::Listen { seconds, count };
            topics::listen(&domain, &topic, listen, &mut |_, v| println!("{v}"))?;
        }
        Command::Hz { topic, seconds } => {
            let rate = topics::hz(&domain, &topic, seconds)?;
            println!("{}", rate.line());
        }
        Command::Units { config, out, check } => units(&config, &out, check)?,
        Command::HoldCpuLatency { us } => hold_cpu_latency(us)?,
        Command::Cleanup => {
            let n = domain.cleanup_dead_nodes()?;
            println!("cleaned up {n} dead node(s)");
        }
    }
    Ok(())
}
