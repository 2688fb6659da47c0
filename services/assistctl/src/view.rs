//! `assistctl record` and `assistctl view`: the Foxglove session of `assist-viz` on the scenario
//! the daemon set runs (the tcc-solver's `--scenario` in `calibration/daemons.toml`, unless named),
//! writing MCAP, serving the live view, or both. The recording's metadata names the commit, the
//! version and the calibration; the calibration's camera and Kinect files are attached beside the
//! URDFs and the scenario.

use std::collections::BTreeMap;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Duration;

use anyhow::{bail, Context, Result};
use assist_viz::{SceneModel, SessionOptions, SessionSummary};

use crate::supervisor::DaemonSetConfig;

/// Where the session's scene comes from.
#[derive(Debug, Clone)]
pub struct SceneSource {
    /// The calibration folder.
    pub calibration: PathBuf,
    /// The scenario (name or `.toml` path); `None`: the tcc-solver's of `daemons`.
    pub scenario: Option<String>,
    /// The daemon set consulted when no scenario is named.
    pub daemons: PathBuf,
}

/// The value after `--scenario` in the tcc-solver's arguments of the daemon set `config`.
pub fn solver_scenario(config: &DaemonSetConfig) -> Option<String> {
    let solver = config.daemon.iter().find(|d| d.name == "tcc-solver")?;
    let at = solver.args.iter().position(|a| a == "--scenario")?;
    solver.args.get(at + 1).cloned()
}

impl SceneSource {
    /// The scene model.
    pub fn load(&self) -> Result<SceneModel> {
        let scenario = match &self.scenario {
            Some(s) => s.clone(),
            None => match solver_scenario(&DaemonSetConfig::load(&self.daemons).with_context(|| {
                format!(
                    "no --scenario given, and the daemon set {} (whose tcc-solver names it) does not read",
                    self.daemons.display()
                )
            })?) {
                Some(s) => s,
                None => bail!(
                    "{}: the tcc-solver has no --scenario; name one with --scenario",
                    self.daemons.display()
                ),
            },
        };
        SceneModel::load(&self.calibration, &scenario)
    }
}

/// The commit of the working directory's repository (`unknown` outside one).
fn commit() -> String {
    std::process::Command::new("git")
        .args(["rev-parse", "HEAD"])
        .output()
        .ok()
        .filter(|o| o.status.success())
        .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_owned())
        .unwrap_or_else(|| "unknown".into())
}

/// The calibration files that say how the sensors were calibrated, attached to a recording.
const CALIBRATION_FILES: [&str; 4] = ["camera.yml", "camera_extrinsics.toml", "kinect.toml", "tags.toml"];

fn metadata(calibration: &Path) -> BTreeMap<String, String> {
    let absolute = std::fs::canonicalize(calibration).unwrap_or_else(|_| calibration.to_owned());
    BTreeMap::from([
        ("commit".to_owned(), commit()),
        ("version".to_owned(), env!("CARGO_PKG_VERSION").to_owned()),
        ("calibration".to_owned(), absolute.display().to_string()),
    ])
}

/// Runs a session: `mcap` to record, `port` to serve; prints the port when serving and a summary
/// table at the end.
pub fn run(
    source: &SceneSource,
    mcap: Option<PathBuf>,
    port: Option<u16>,
    seconds: Option<f64>,
) -> Result<SessionSummary> {
    let mut model = source.load()?;
    for name in CALIBRATION_FILES {
        let path = source.calibration.join(name);
        if let Ok(text) = std::fs::read_to_string(&path) {
            model.attachments.push(assist_viz::scene::Attachment {
                name: format!("calibration/{name}"),
                media_type: "text/plain".into(),
                text,
            });
        }
    }
    let opts = SessionOptions {
        mcap: mcap.clone(),
        port,
        duration: seconds.map(Duration::from_secs_f64),
        metadata: metadata(&source.calibration),
    };
    let tty = std::io::IsTerminal::is_terminal(&std::io::stderr());
    let mut started = |port: Option<u16>| {
        if let Some(p) = port {
            println!("live view on ws://127.0.0.1:{p} (Foxglove: Open connection → Foxglove WebSocket)");
            let _ = std::io::stdout().flush();
        }
    };
    let what = mcap
        .as_ref()
        .map_or("viewing".to_owned(), |p| format!("recording to {}", p.display()));
    let mut progress = |t: f64, n: u64| {
        if tty {
            // A bar when the duration is known.
            let bar = seconds.map_or(String::new(), |s| {
                assist_stats::progress_bar(t / s.max(1e-9)) + " "
            });
            eprint!("\r{what}: {bar}{t:.0} s, {n} messages");
        }
    };
    let summary = assist_viz::run(&model, &opts, &mut started, &mut progress)?;
    if tty {
        eprintln!();
    }
    Ok(summary)
}
