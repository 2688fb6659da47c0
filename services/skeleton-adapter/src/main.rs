//! `skeleton-adapter`: the Kinect skeleton adapter. `run` is the daemon (replays a recording or
//! listens for live frames on UDP, retargets every frame, publishes HumanPosture at 10 Hz);
//! `retarget` fits a recording offline; `synthesize` writes a synthetic recording of a scenario's
//! predicted motion (it needs the TCC solver, so it runs `tcc-solver synthesize`, the binary beside
//! this one).

use std::path::{Path, PathBuf};
use std::process::Command as Process;

use anyhow::{bail, Context, Result};
use clap::{Parser, Subcommand};
use skeleton_adapter::retarget_cmd;

#[derive(Parser)]
#[command(version, about = "Azure Kinect skeletons onto the human model")]
struct Cli {
    /// The calibration folder (subjects, scenarios, kinect.toml).
    #[arg(long, default_value = "calibration")]
    calibration: PathBuf,
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Fits a whole offline_processor JSON recording.
    Retarget {
        /// The recording.
        #[arg(long)]
        input: PathBuf,
        /// Subject profile, relative to the calibration folder (its stature is rescaled to the
        /// measured segments); default the scenario's, or subjects/nominal_cane.toml.
        #[arg(long)]
        subject: Option<PathBuf>,
        /// Take the subject of this scenario's cell (name or path), as the solver does.
        #[arg(long, conflicts_with = "subject")]
        scenario: Option<String>,
        /// One JSON object per frame and one for the summary.
        #[arg(long)]
        json: bool,
        /// Also write the timing report `skeleton.json` and `skeleton.md` into this folder.
        #[arg(long)]
        bench_out: Option<PathBuf>,
        /// Passes over the recording (the first is reported; the others give the timing's spread).
        #[arg(long, default_value_t = 1)]
        repeats: usize,
        /// Weight of the Kinect joint orientations in the fit, m per rad (0: positions only).
        #[arg(long, default_value_t = assist_skeleton::orientation::DEFAULT_WEIGHT_M_PER_RAD)]
        orientation_weight: f64,
    },
    /// Writes a synthetic recording of a scenario's predicted motion (offline_processor JSON): runs
    /// `tcc-solver synthesize` (the binary beside this one) with these arguments (`--scenario`,
    /// `--out`, `--seconds-per-keyframe`, `--hold-s`, `--rate-hz`, `--noise-mm`; see its `--help`).
    Synthesize {
        /// The arguments of `tcc-solver synthesize`.
        #[arg(trailing_var_arg = true, allow_hyphen_values = true)]
        args: Vec<String>,
    },
    /// The daemon: retargets every frame of `--input` (replayed at its timestamps, or as fast as
    /// possible with `--fast`), of live JSON frames on `--udp` or of the Kinect ROS driver's body
    /// tracking (`--ros2`), publishes each new fit as
    /// HumanPosture, at most `--rate-hz` times a second; until SIGINT/SIGTERM (or the end of the file without `--loop`).
    Run {
        /// Recording to replay.
        #[arg(long)]
        input: Option<PathBuf>,
        /// Live input: one offline_processor frame object per UDP datagram on this address
        /// (`host:port`, or a port on 127.0.0.1; a non-loopback address needs `--allow-peer`).
        #[arg(long)]
        udp: Option<String>,
        /// Live input from ROS 2: the Azure Kinect ROS driver's body tracking (MarkerArray), as
        /// configured in this file (relative to the calibration folder, e.g. kinect_ros2.toml).
        #[arg(long)]
        ros2: Option<PathBuf>,
        /// A peer allowed to send frames besides loopback (the body-tracking PC; repeat for more).
        #[arg(long)]
        allow_peer: Vec<std::net::IpAddr>,
        /// Most UDP frames taken a second (the Kinect streams 30); more are refused and counted.
        #[arg(long, default_value_t = 60.0)]
        max_frame_rate_hz: f64,
        /// Replay without waiting for the timestamps.
        #[arg(long)]
        fast: bool,
        /// Start the recording again at its end.
        #[arg(long = "loop")]
        repeat: bool,
        /// Highest HumanPosture rate (a new fit waits until 1/rate after the last), Hz. The
        /// default is twice the paper's tracking rate (5 Hz): the robot adapter's watchdog wants a
        /// posture younger than 200 ms during a motion; each posture makes the solver iterate
        /// again, and at 30 Hz on a 2-core machine the solver's share slows the camera's detection.
        #[arg(long, default_value_t = 10.0)]
        rate_hz: f64,
        /// Subject profile, relative to the calibration folder; default the scenario's, or
        /// subjects/nominal_cane.toml.
        #[arg(long)]
        subject: Option<PathBuf>,
        /// Take the subject of this scenario's cell (name or path), as the solver does.
        #[arg(long, conflicts_with = "subject")]
        scenario: Option<String>,
        /// Weight of the Kinect joint orientations in the fit (calibrated on the replayed recording, or on the first 5 s of live UDP input), m per rad (0: positions only).
        #[arg(long, default_value_t = assist_skeleton::orientation::DEFAULT_WEIGHT_M_PER_RAD)]
        orientation_weight: f64,
    },
}

fn main() -> Result<()> {
    assist_ipc::logging::init();
    let cli = Cli::parse();
    match cli.command {
        Command::Retarget {
            input,
            subject,
            scenario,
            json,
            bench_out,
            repeats,
            orientation_weight,
        } => retarget_cmd::run(
            &cli.calibration,
            &input,
            &skeleton_adapter::subject_file(&cli.calibration, subject, scenario.as_deref())?,
            json,
            bench_out,
            repeats.max(1),
            orientation_weight,
        ),
        Command::Synthesize { args } => synthesize_by_solver(&cli.calibration, &args),
        Command::Run {
            input,
            udp,
            ros2,
            allow_peer,
            max_frame_rate_hz,
            fast,
            repeat,
            rate_hz,
            subject,
            scenario,
            orientation_weight,
        } => skeleton_adapter::run(
            &cli.calibration,
            &skeleton_adapter::Source::from_args(
                input,
                udp,
                ros2.map(|p| cli.calibration.join(p)),
                (allow_peer, max_frame_rate_hz),
                (fast, repeat),
            )?,
            rate_hz,
            &skeleton_adapter::subject_file(&cli.calibration, subject, scenario.as_deref())?,
            orientation_weight,
        ),
    }
}

/// `synthesize`: `tcc-solver synthesize` (the binary beside this one) with `args`.
fn synthesize_by_solver(calibration: &Path, args: &[String]) -> Result<()> {
    let solver = std::env::current_exe()?.with_file_name("tcc-solver");
    let status = Process::new(&solver)
        .arg("--calibration")
        .arg(calibration)
        .arg("synthesize")
        .args(args)
        .status()
        .with_context(|| format!("running {}", solver.display()))?;
    if !status.success() {
        bail!("{} synthesize failed ({status})", solver.display());
    }
    Ok(())
}
