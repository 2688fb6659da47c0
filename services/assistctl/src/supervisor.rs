//! The daemon set (`assistctl up` / `down` / `supervise`): [`DaemonSetConfig`] is the one
//! configuration (`calibration/daemons.toml`); [`supervise`] starts every daemon in order with its
//! output appended to `<log_dir>/<name>.log`, restarts a daemon that exits (after cleaning the
//! resources its dead node left), and on SIGTERM/SIGINT stops them in reverse order (SIGTERM, then
//! SIGKILL after a grace period). Its pid is in `<run_dir>/supervisor.pid`.

use std::fs::OpenOptions;
use std::os::unix::process::CommandExt;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use anyhow::{bail, Context, Result};
use assist_ipc::{wait_for_exits, ExitFd};
use serde::Deserialize;

/// One daemon of the set.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DaemonSpec {
    /// Daemon (and binary) name, e.g. `tcc-solver`.
    pub name: String,
    /// Command-line arguments.
    #[serde(default)]
    pub args: Vec<String>,
    /// SCHED_FIFO priority (1–99) of the daemon's systemd unit on the robot PC (`assistctl
    /// units`); none: the default scheduler. `assistctl up` (development runs) leaves every
    /// daemon on the default scheduler.
    #[serde(default)]
    pub rt_priority: Option<u8>,
}

/// The daemon set.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DaemonSetConfig {
    /// Folder of the per-daemon logs (relative paths: to the working directory).
    pub log_dir: PathBuf,
    /// Folder of `supervisor.pid` and of `session/`, the daemons' state of this start of the set
    /// (the robot adapter's executed-goal journal): kept while the supervisor restarts crashed
    /// daemons, emptied when the set is started again.
    pub run_dir: PathBuf,
    /// Wait before restarting a daemon that exited, s.
    pub restart_delay_s: f64,
    /// Grace period between SIGTERM and SIGKILL when stopping, s.
    pub stop_grace_s: f64,
    /// On the robot PC, the CPU wake-up latency requested (PM QoS, `/dev/cpu_dma_latency`) while
    /// the daemon set runs, µs (0: idle cores poll instead of halting, so a message wakes its
    /// subscriber without the halted core's wake-up); none: no request. `assistctl units` makes a
    /// unit that holds it (`assistctl hold-cpu-latency`); `assistctl up` ignores it.
    #[serde(default)]
    pub cpu_wakeup_latency_us: Option<i32>,
    /// The daemons, in start order.
    pub daemon: Vec<DaemonSpec>,
}

impl DaemonSetConfig {
    /// Reads and checks the file.
    pub fn load(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
        let c: Self = toml::from_str(&text).with_context(|| format!("{}", path.display()))?;
        if c.daemon.is_empty() {
            bail!("{}: no [[daemon]]", path.display());
        }
        if let Some(d) = c
            .daemon
            .iter()
            .find(|d| d.rt_priority.is_some_and(|p| !(1..=99).contains(&p)))
        {
            bail!(
                "{}: daemon {}: rt_priority must be 1–99 (SCHED_FIFO)",
                path.display(),
                d.name
            );
        }
        if c.cpu_wakeup_latency_us.is_some_and(|us| us < 0) {
            bail!("{}: cpu_wakeup_latency_us must be ≥ 0", path.display());
        }
        if !(c.restart_delay_s >= 0.0 && c.stop_grace_s > 0.0) {
            bail!(
                "{}: restart_delay_s must be ≥ 0 and stop_grace_s > 0",
                path.display()
            );
        }
        Ok(c)
    }

    /// The folder of the daemons' state of this start of the set (see [`DaemonSetConfig::run_dir`]).
    pub fn session_dir(&self) -> PathBuf {
        self.run_dir.join("session")
    }

    /// The supervisor's pid file.
    pub fn pid_file(&self) -> PathBuf {
        self.run_dir.join("supervisor.pid")
    }
}

/// The pid in the pid file, if the process is alive.
pub fn running_supervisor(config: &DaemonSetConfig) -> Option<u32> {
    let pid: u32 = std::fs::read_to_string(config.pid_file())
        .ok()?
        .trim()
        .parse()
        .ok()?;
    Path::new(&format!("/proc/{pid}")).exists().then_some(pid)
}

/// Sends `signal` (e.g. `TERM`, `KILL`) to `pid`.
pub fn signal(pid: u32, signal: &str) -> bool {
    Command::new("kill")
        .args([format!("-{signal}"), pid.to_string()])
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|s| s.success())
}

struct Slot {
    spec: DaemonSpec,
    child: Option<Child>,
    start_at: Instant,
    restarts: u32,
}

fn log(line: &str) {
    tracing::info!("{line}");
}

fn spawn(bin_dir: &Path, spec: &DaemonSpec, log_dir: &Path) -> Result<Child> {
    let log_path = log_dir.join(format!("{}.log", spec.name));
    let file = OpenOptions::new()
        .create(true)
        .append(true)
        .open(&log_path)
        .with_context(|| format!("opening {}", log_path.display()))?;
    let err = file.try_clone()?;
    let mut cmd = Command::new(bin_dir.join(&spec.name));
    cmd.args(&spec.args).stdin(Stdio::null()).stdout(file).stderr(err);
    // A daemon outlives no supervisor: when the supervisor dies (even by SIGKILL) the kernel sends
    // its daemons SIGTERM, so that none runs unsupervised (and a robot adapter stops mid-motion,
    // its journal then reporting the motion aborted at the next start).
    let supervisor = std::process::id();
    // SAFETY: between fork and exec the closure calls only prctl and getppid (async-signal-safe)
    // and allocates nothing.
    unsafe {
        cmd.pre_exec(move || {
            if libc::prctl(libc::PR_SET_PDEATHSIG, libc::SIGTERM) != 0 {
                return Err(std::io::Error::last_os_error());
            }
            // The supervisor died before the prctl: do not start.
            if libc::getppid() as u32 != supervisor {
                return Err(std::io::Error::from_raw_os_error(libc::ESRCH));
            }
            Ok(())
        });
    }
    cmd.spawn()
        .with_context(|| format!("starting {}", bin_dir.join(&spec.name).display()))
}

fn stop(child: &mut Child, grace: Duration) {
    signal(child.id(), "TERM");
    if ExitFd::of(child.id()).is_ok_and(|e| e.wait(grace)) {
        let _ = child.wait();
        return;
    }
    let _ = child.kill();
    let _ = child.wait();
}

/// Prepares a new start of the set: the log and run folders, the pid file, and an empty session
/// folder (the last start's daemon state goes).
fn start_session(config: &DaemonSetConfig) -> Result<()> {
    std::fs::create_dir_all(&config.log_dir)?;
    std::fs::create_dir_all(&config.run_dir)?;
    std::fs::write(config.pid_file(), format!("{}\n", std::process::id()))?;
    match std::fs::remove_dir_all(config.session_dir()) {
        Ok(()) => {}
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
        Err(e) => return Err(e).with_context(|| format!("emptying {}", config.session_dir().display())),
    }
    std::fs::create_dir_all(config.session_dir())?;
    Ok(())
}

impl Slot {
    /// One look at the slot: if its daemon exited, logs it, cleans the dead nodes of `domain` and
    /// schedules the restart after `delay`; if none runs and its start is due, starts it (binary
    /// from `bin_dir`, output to `log_dir`), or on failure tries again after `delay` (at least 1 s).
    fn tend(&mut self, domain: &assist_ipc::Domain, bin_dir: &Path, log_dir: &Path, delay: Duration) {
        if let Some(c) = self.child.as_mut() {
            if let Ok(Some(status)) = c.try_wait() {
                log(&format!(
                    "{} (pid {}) exited: {status}; restarting in {:.1} s",
                    self.spec.name,
                    c.id(),
                    delay.as_secs_f64()
                ));
                self.child = None;
                self.start_at = Instant::now() + delay;
                self.restarts += 1;
                // What the dead process left (its node, ports) must go before it starts again.
                if let Err(e) = domain.cleanup_dead_nodes() {
                    log(&format!("cleaning dead nodes: {e}"));
                }
            }
        } else if Instant::now() >= self.start_at {
            match spawn(bin_dir, &self.spec, log_dir) {
                Ok(c) => {
                    log(&format!(
                        "{} started, pid {} (restarts {})",
                        self.spec.name,
                        c.id(),
                        self.restarts
                    ));
                    self.child = Some(c);
                }
                Err(e) => {
                    log(&format!(
                        "{e:#}; retrying in {:.1} s",
                        delay.max(Duration::from_secs(1)).as_secs_f64()
                    ));
                    self.start_at = Instant::now() + delay.max(Duration::from_secs(1));
                }
            }
        }
    }
}

/// Blocks until a running daemon of `slots` exits (its pidfd fires) or the next start is due;
/// `false` once SIGTERM/SIGINT asked the supervisor to stop. The pidfds are opened anew per wait
/// (the daemons come and go); the supervisor wakes only at those events.
fn wait_for_exit_or_start(slots: &[Slot]) -> Result<bool> {
    let exits = slots
        .iter()
        .filter_map(|s| s.child.as_ref())
        .map(|c| ExitFd::of(c.id()))
        .collect::<assist_ipc::Result<Vec<_>>>()?;
    let next_start = slots
        .iter()
        .filter(|s| s.child.is_none())
        .map(|s| s.start_at)
        .min();
    let timeout = next_start.map_or(Duration::MAX, |t| t.saturating_duration_since(Instant::now()));
    Ok(wait_for_exits(&exits, timeout)?)
}

/// Runs the set until SIGTERM/SIGINT: binaries from `bin_dir`, iceoryx2 domain from the
/// environment (inherited by the daemons).
pub fn supervise(config: &DaemonSetConfig, bin_dir: &Path) -> Result<()> {
    start_session(config)?;
    let domain = assist_ipc::Domain::from_env()?;
    // The node only marks the supervisor in the domain; SIGTERM/SIGINT end its WaitSet.
    let node = domain.node(&format!("assist-supervisor-{}", std::process::id()))?;
    let delay = Duration::from_secs_f64(config.restart_delay_s);
    let mut slots: Vec<Slot> = config
        .daemon
        .iter()
        .map(|spec| Slot {
            spec: spec.clone(),
            child: None,
            start_at: Instant::now(),
            restarts: 0,
        })
        .collect();
    log(&format!(
        "supervising {} daemons, logs in {}",
        slots.len(),
        config.log_dir.display()
    ));
    while wait_for_exit_or_start(&slots)? {
        for s in &mut slots {
            s.tend(&domain, bin_dir, &config.log_dir, delay);
        }
    }
    log("stopping");
    let grace = Duration::from_secs_f64(config.stop_grace_s);
    for s in slots.iter_mut().rev() {
        if let Some(c) = s.child.as_mut() {
            stop(c, grace);
            log(&format!("{} stopped", s.spec.name));
        }
    }
    drop(node);
    let _ = domain.cleanup_dead_nodes();
    let _ = std::fs::remove_file(config.pid_file());
    Ok(())
}

/// What [`up`] started.
#[derive(Debug, Clone, PartialEq)]
pub struct Up {
    /// Daemons alive.
    pub daemons: usize,
    /// Pid of the process started (`setsid`, which runs the supervisor).
    pub pid: u32,
    /// Where the logs are.
    pub log_dir: PathBuf,
}

/// Starts `<supervisor> supervise --config <config>` in its own session (Ctrl-C in the caller's
/// terminal does not reach it; output to `<log_dir>/supervisor.log`) and waits at most `wait_s`
/// until every daemon of the set is alive in `domain`.
pub fn up(domain: &assist_ipc::Domain, config: &Path, supervisor: &Path, wait_s: f64) -> Result<Up> {
    let cfg = DaemonSetConfig::load(config)?;
    if let Some(pid) = running_supervisor(&cfg) {
        bail!("the daemon set is already up (supervisor pid {pid}); `assistctl down` first");
    }
    std::fs::create_dir_all(&cfg.log_dir)?;
    let log_path = cfg.log_dir.join("supervisor.log");
    let log = OpenOptions::new().create(true).append(true).open(&log_path)?;
    let child = Command::new("setsid")
        .arg(supervisor)
        .arg("supervise")
        .arg("--config")
        .arg(config)
        .stdin(Stdio::null())
        .stdout(log.try_clone()?)
        .stderr(log)
        .spawn()
        .context("starting the supervisor (setsid)")?;
    let start = Instant::now();
    let names: Vec<&str> = cfg.daemon.iter().map(|d| d.name.as_str()).collect();
    loop {
        let nodes = domain.list_nodes()?;
        let missing: Vec<&str> = names
            .iter()
            .copied()
            .filter(|n| !nodes.iter().any(|x| x.name == *n && x.alive))
            .collect();
        if missing.is_empty() {
            return Ok(Up {
                daemons: names.len(),
                pid: child.id(),
                log_dir: cfg.log_dir,
            });
        }
        if start.elapsed().as_secs_f64() > wait_s {
            bail!(
                "not alive after {wait_s} s: {} (see {})",
                missing.join(", "),
                cfg.log_dir.display()
            );
        }
        // A node appearing in the domain raises no event to wait on.
        // Kept: `up` is a one-off command, not a daemon.
        std::thread::sleep(Duration::from_millis(200));
    }
}

/// Stops the set started by [`up`]: SIGTERM to the supervisor, wait until it has stopped every
/// daemon, clean dead nodes. `None` if it was not up; else the supervisor's pid and the nodes cleaned.
pub fn down(domain: &assist_ipc::Domain, config: &Path) -> Result<Option<(u32, usize)>> {
    let cfg = DaemonSetConfig::load(config)?;
    let Some(pid) = running_supervisor(&cfg) else {
        return Ok(None);
    };
    signal(pid, "TERM");
    let wait = Duration::from_secs_f64(cfg.stop_grace_s * cfg.daemon.len() as f64 + 5.0);
    // The supervisor is not our child: its pidfd still becomes readable when it exits.
    if let Ok(exit) = ExitFd::of(pid) {
        exit.wait(wait);
    }
    Ok(Some((pid, domain.cleanup_dead_nodes()?)))
}
