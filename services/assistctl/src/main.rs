//! `assistctl`: `status` (every daemon alive or dead, pid, uptime, inputs, solver timing, goals,
//! robot mode and goal counters, marker detection counts and latency, errors; `--json` for scripts), `estop [--release]` (halt all robot
//! motion, latched until released: [`assistctl::estop`]), `up` / `down` (the daemon set of `calibration/daemons.toml`, supervised: logs per
//! daemon, crashed daemons restarted), `supervise` (the supervisor in the foreground), `record` /
//! `replay` (MCAP, `assist-record`) and `cleanup` (remove what dead nodes left behind). Talks in the
//! iceoryx2 domain of ASSIST_IOX2_PREFIX / ASSIST_IOX2_ROOT.

use std::time::Duration;

use anyhow::{Context, Result};
use assist_ipc::{query_status, Domain};
use assist_msgs::services::daemons;
use assist_msgs::{robot_mode, text_of, DaemonStatus};
use assistctl::estop;
use assistctl::supervisor::{self, DaemonSetConfig};
use clap::{Parser, Subcommand};
use serde::Serialize;
use std::path::PathBuf;

#[derive(Parser)]
#[command(about = "Status of the assistive-robot daemons")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Every daemon: alive or dead, and what it reports.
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
    /// Records every topic to an MCAP file (JSON messages; Foxglove and other MCAP viewers open
    /// it) until `--seconds` are over or SIGINT/SIGTERM.
    Record {
        /// The MCAP file to write.
        #[arg(long)]
        out: PathBuf,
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

#[derive(Serialize)]
struct InputReport {
    topic: String,
    received: u64,
    rejected: u64,
    rate_hz: f64,
    last_age_s: Option<f64>,
}

#[derive(Serialize)]
struct DaemonReport {
    daemon: String,
    alive: bool,
    dead_nodes: usize,
    pid: Option<i64>,
    answered: bool,
    uptime_s: Option<f64>,
    /// CPU time the daemon used since its start, s.
    cpu_s: Option<f64>,
    degraded: Option<bool>,
    inputs: Vec<InputReport>,
    iterations: Option<u64>,
    iteration_ms_p50: Option<f64>,
    iteration_ms_p99: Option<f64>,
    goals_valid: Option<u32>,
    /// Solver: the start of its coupled solve, 0-based (moves on when the robot rejects a target).
    start: Option<u32>,
    errors: Option<u64>,
    c2: Option<f64>,
    max_error_ratio: Option<f64>,
    last_error: Option<String>,
    goals: Vec<GoalReport>,
    robot: Option<RobotReport>,
    marker: Option<MarkerReport>,
}

#[derive(Serialize)]
struct MarkerReport {
    frames: u64,
    frames_failed: u64,
    unknown_tags: u64,
    latency_ms_p50: f64,
    latency_ms_p99: f64,
    detect_ms_p50: f64,
    objects_seen: u32,
    full_frames: u64,
    frames_dropped: u64,
}

#[derive(Serialize)]
struct RobotReport {
    mode: &'static str,
    active_goal: u64,
    queued: u32,
    completed: u64,
    rejected: u64,
    preempted: u64,
    satisfied: u64,
    aborted: u64,
    plan_ms_p50: f64,
    plan_ms_max: f64,
    estop_latched: bool,
    person_unknown: bool,
    watchdog_trips: u64,
    separation_stops: u64,
    /// Separation of the moving arm from the person now and the smallest so far, m.
    separation_m: Option<f64>,
    separation_min_m: Option<f64>,
    speed_scale: f64,
    /// The moving arm's speed at full scale (its fastest point), measured, m/s.
    arm_full_speed_mps: Option<f64>,
}

fn robot_report(r: &assist_msgs::RobotAdapterStatus) -> RobotReport {
    RobotReport {
        mode: match r.mode {
            robot_mode::IDLE => "idle",
            robot_mode::EXECUTING => "executing",
            robot_mode::HALTED => "HALTED (e-stop)",
            robot_mode::PLANNING => "planning",
            _ => "fault",
        },
        active_goal: r.active_goal,
        queued: r.queued,
        completed: r.completed,
        rejected: r.rejected,
        preempted: r.preempted,
        satisfied: r.satisfied,
        aborted: r.aborted,
        plan_ms_p50: r.plan_ms_p50,
        plan_ms_max: r.plan_ms_max,
        estop_latched: r.estop_latched != 0,
        person_unknown: r.person_unknown != 0,
        watchdog_trips: r.watchdog_trips,
        separation_stops: r.separation_stops,
        separation_m: r.separation_m.is_finite().then_some(r.separation_m),
        separation_min_m: r.separation_min_m.is_finite().then_some(r.separation_min_m),
        speed_scale: r.speed_scale,
        arm_full_speed_mps: r.arm_full_speed_mps.is_finite().then_some(r.arm_full_speed_mps),
    }
}

#[derive(Serialize)]
struct GoalReport {
    id: u64,
    object: String,
    target_m: [f64; 3],
    before_keyframe: String,
    valid: bool,
    done: bool,
    expected_gain: f64,
}

fn report(daemon: &str, nodes: &[assist_ipc::NodeInfo], status: Option<DaemonStatus>) -> DaemonReport {
    let alive = nodes.iter().find(|n| n.name == daemon && n.alive);
    let dead_nodes = nodes.iter().filter(|n| n.name == daemon && !n.alive).count();
    let s = status.as_ref();
    DaemonReport {
        daemon: daemon.to_owned(),
        alive: alive.is_some(),
        dead_nodes,
        pid: alive.map(|n| n.pid),
        answered: s.is_some(),
        uptime_s: s.map(|s| s.uptime_s),
        cpu_s: s.map(|s| s.cpu_s),
        degraded: s.map(|s| s.degraded != 0),
        inputs: s
            .map(|s| {
                s.inputs[..s.n_inputs as usize]
                    .iter()
                    .map(|i| InputReport {
                        topic: i.topic.as_str().unwrap_or("?").to_owned(),
                        received: i.received,
                        rejected: i.rejected,
                        rate_hz: i.rate_hz,
                        last_age_s: (i.last_age_s >= 0.0).then_some(i.last_age_s),
                    })
                    .collect()
            })
            .unwrap_or_default(),
        iterations: s.filter(|_| daemon == daemons::TCC_SOLVER).map(|s| s.iterations),
        iteration_ms_p50: s.map(|s| s.iteration_ms_p50),
        iteration_ms_p99: s.map(|s| s.iteration_ms_p99),
        goals_valid: s.map(|s| s.goals_valid),
        start: s.filter(|_| daemon == daemons::TCC_SOLVER).map(|s| s.start),
        errors: s.map(|s| s.errors),
        c2: s.map(|s| s.c2),
        max_error_ratio: s.map(|s| s.max_error_ratio),
        last_error: s.map(|s| text_of(&s.last_error)).filter(|e| !e.is_empty()),
        goals: s
            .map(|s| {
                s.goals[..s.n_goals as usize]
                    .iter()
                    .map(|g| GoalReport {
                        id: g.id,
                        object: g.object.as_str().unwrap_or("?").to_owned(),
                        target_m: g.target.position_m,
                        before_keyframe: g.before_keyframe.as_str().unwrap_or("?").to_owned(),
                        valid: g.valid != 0,
                        done: g.done != 0,
                        expected_gain: g.expected_gain,
                    })
                    .collect()
            })
            .unwrap_or_default(),
        robot: s
            .filter(|_| daemon == daemons::ROBOT_ADAPTER)
            .map(|s| robot_report(&s.robot)),
        marker: s.filter(|_| daemon == daemons::MARKER_DETECTOR).map(|s| {
            let m = &s.marker;
            MarkerReport {
                frames: m.frames,
                frames_failed: m.frames_failed,
                unknown_tags: m.unknown_tags,
                latency_ms_p50: m.latency_ms_p50,
                latency_ms_p99: m.latency_ms_p99,
                detect_ms_p50: m.detect_ms_p50,
                objects_seen: m.objects_seen,
                full_frames: m.full_frames,
                frames_dropped: m.frames_dropped,
            }
        }),
    }
}

/// Prints the status table: per daemon its state and, when it answered, what it reports.
fn print_table(reports: &[DaemonReport]) {
    for r in reports {
        print_daemon(r);
    }
}

/// Prints one daemon's lines of the status table: alive or not, uptime (s), inputs (rates in Hz,
/// ages in s), and its own part (solver, robot, markers), last error.
fn print_daemon(r: &DaemonReport) {
    let state = match (r.alive, r.dead_nodes) {
        (true, _) => "alive".to_owned(),
        (false, 0) => "not running".to_owned(),
        (false, n) => format!("dead ({n} stale node(s): assistctl cleanup)"),
    };
    println!(
        "{:18} {state}{}",
        r.daemon,
        r.pid.map(|p| format!(", pid {p}")).unwrap_or_default()
    );
    if !r.answered {
        if r.alive {
            println!("    no answer to the status query");
        }
        return;
    }
    println!(
        "    uptime {:.1} s, CPU {:.2} s ({:.1} % of a core), {}, errors {}",
        r.uptime_s.unwrap_or(0.0),
        r.cpu_s.unwrap_or(0.0),
        100.0 * r.cpu_s.unwrap_or(0.0) / r.uptime_s.unwrap_or(0.0).max(1e-9),
        if r.degraded == Some(true) {
            "DEGRADED"
        } else {
            "ok"
        },
        r.errors.unwrap_or(0)
    );
    for i in &r.inputs {
        println!(
            "    input {:28} {:6} received {:4} rejected {:6.1} Hz, last {}",
            i.topic,
            i.received,
            i.rejected,
            i.rate_hz,
            i.last_age_s
                .map(|a| format!("{a:.2} s ago"))
                .unwrap_or_else(|| "never".into())
        );
    }
    print_solver(r);
    if let Some(b) = &r.robot {
        print_robot(b);
    }
    if let Some(m) = &r.marker {
        println!(
            "    markers: {} frames ({} failed, {} searched whole, {} dropped), {} objects in the newest, unknown tags {}, detection p50 {:.1} ms, frame→message p50 {:.1} ms p99 {:.1} ms",
            m.frames, m.frames_failed, m.full_frames, m.frames_dropped, m.objects_seen, m.unknown_tags, m.detect_ms_p50, m.latency_ms_p50, m.latency_ms_p99
        );
    }
    if let Some(e) = &r.last_error {
        println!("    last error: {e}");
    }
}

/// Prints the solver's lines: its iterations (times in ms), cost and error ratio if it is the
/// solver, then each of its goals (target in the table frame, m).
fn print_solver(r: &DaemonReport) {
    if let Some(it) = r.iterations {
        println!(
            "    solver: {it} iterations, p50 {:.2} ms, p99 {:.2} ms, c2 {:.4}, max error/tolerance {:.2}, valid goals {}, start index {}",
            r.iteration_ms_p50.unwrap_or(0.0),
            r.iteration_ms_p99.unwrap_or(0.0),
            r.c2.unwrap_or(0.0),
            r.max_error_ratio.unwrap_or(0.0),
            r.goals_valid.unwrap_or(0),
            r.start.unwrap_or(0)
        );
    }
    for g in &r.goals {
        println!(
            "    goal {}: {} to ({:.3}, {:.3}, {:.3}) before {}, gain {:.3}, {}",
            g.id,
            g.object,
            g.target_m[0],
            g.target_m[1],
            g.target_m[2],
            g.before_keyframe,
            g.expected_gain,
            match (g.done, g.valid) {
                (true, _) => "done",
                (false, true) => "valid",
                (false, false) => "not valid",
            }
        );
    }
}

/// Prints the robot adapter's line: its mode and goal counters, plan time (ms).
fn print_robot(b: &RobotReport) {
    println!(
        "    robot: {}{}, queued {}, completed {}, rejected {}, preempted {}, already there {}, aborted {}, plan p50 {:.1} ms (max {:.1})",
        b.mode,
        if b.active_goal != 0 {
            format!(" goal {}", b.active_goal)
        } else {
            String::new()
        },
        b.queued,
        b.completed,
        b.rejected,
        b.preempted,
        b.satisfied,
        b.aborted,
        b.plan_ms_p50,
        b.plan_ms_max
    );
    let m = |v: Option<f64>| v.map_or_else(|| "-".to_owned(), |v| format!("{v:.3} m"));
    println!(
        "    safety: e-stop {}, person {}, watchdog trips {}, separation stops {}, separation {} (min {}), speed {:.0} % of {}",
        if b.estop_latched { "LATCHED" } else { "released" },
        if b.person_unknown { "UNKNOWN (no motion starts)" } else { "sensed" },
        b.watchdog_trips,
        b.separation_stops,
        m(b.separation_m),
        m(b.separation_min_m),
        100.0 * b.speed_scale,
        b.arm_full_speed_mps.map_or_else(|| "-".to_owned(), |v| format!("{v:.2} m/s"))
    );
}

/// The folder of this executable (the daemons are built beside it).
fn bin_dir() -> Result<PathBuf> {
    let exe = std::env::current_exe()?;
    Ok(exe.parent().map(PathBuf::from).unwrap_or_default())
}

/// `assistctl status`: every daemon of the set, alive or not, and what it reports (`json`: one
/// JSON object); each answer awaited at most `timeout_ms`.
fn status(domain: &Domain, json: bool, timeout_ms: u64) -> Result<()> {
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
    Ok(())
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

fn main() -> Result<()> {
    let cli = Cli::parse();
    let domain = Domain::from_env()?;
    match cli.command {
        Command::Status { json, timeout_ms } => status(&domain, json, timeout_ms)?,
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
        Command::Record { out, seconds } => {
            let counts = assist_record::record(&assist_record::RecordOptions {
                out: out.clone(),
                duration: seconds.map(Duration::from_secs_f64),
            })?;
            let total: u64 = counts.values().sum();
            println!("recorded {total} messages to {}: {counts:?}", out.display());
        }
        Command::Replay { mcap, repeat } => {
            let sent = assist_record::replay(&assist_record::ReplayOptions { input: mcap, repeat })?;
            println!("replayed {sent} messages");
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
