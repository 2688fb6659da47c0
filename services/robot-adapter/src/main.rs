//! `robot-adapter`: the robot command adapter. `run` is the daemon (intervention goals to motions
//! of the simulated bimanual robot); `bench` measures planning on random goals. The e-stop is
//! `assistctl estop`.

use std::path::PathBuf;
use std::time::Duration;

use anyhow::Result;
use clap::{Parser, Subcommand};
use robot_adapter::{AdapterOptions, DriverChoice};

#[derive(Parser)]
#[command(version, about = "Intervention goals to bimanual robot motions")]
struct Cli {
    /// The calibration folder (scenarios, robot, objects).
    #[arg(long, default_value = "calibration")]
    calibration: PathBuf,
    /// Planner configuration, relative to the calibration folder.
    #[arg(long, default_value = "robot/adapter.toml")]
    config: PathBuf,
    /// Scenario (name in `calibration/scenarios/` or a path): robot placement, objects, person.
    #[arg(long, default_value = "linear_pour")]
    scenario: String,
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// The daemon; until SIGINT/SIGTERM.
    Run {
        /// The robot: `sim` (simulated) or `ros2` (the arms' ROS 2 controllers, `--ros2-config`).
        #[arg(long, default_value = "sim", value_parser = ["sim", "ros2"])]
        driver: String,
        /// The ROS 2 edge's configuration, relative to the calibration folder.
        #[arg(long, default_value = "robot/ros2.toml")]
        ros2_config: PathBuf,
        /// Control tick, ms.
        #[arg(long, default_value_t = 10)]
        tick_ms: u64,
        /// RobotState rate, Hz.
        #[arg(long, default_value_t = 30.0)]
        state_rate_hz: f64,
        /// Do not publish the simulated objects' poses on ObjectPoses.
        #[arg(long)]
        no_object_poses: bool,
        /// The motion journal: each motion's start is recorded before its first command point and
        /// its end after the last; read at start, so that a restarted adapter never executes a
        /// goal twice (a motion started and never ended is reported aborted).
        #[arg(long)]
        journal: Option<PathBuf>,
        /// Goals, predictions and object poses acquired longer ago than this are refused, s.
        #[arg(long, default_value_t = 1.0)]
        max_input_age_s: f64,
        /// The watchdog's deadline, ms: a motion is aborted when a control cycle comes this late
        /// or the person's posture gets this old, and no motion starts with an older posture.
        #[arg(long, default_value_t = (robot_adapter::adapter::DEFAULT_DEADLINE_S * 1e3) as u64)]
        deadline_ms: u64,
    },
    /// Plans random reachable goals (repeats × goals) of one object and writes `robot.json` and
    /// `robot.md`.
    Bench {
        /// The object moved.
        #[arg(long, default_value = "glass")]
        object: String,
        /// Output folder.
        #[arg(long, default_value = "out/bench")]
        out: PathBuf,
        /// Goals per repeat.
        #[arg(long, default_value_t = 50)]
        goals: usize,
        /// Repeats (different seeds).
        #[arg(long, default_value_t = 5)]
        repeats: usize,
        /// A recording (MCAP) whose valid goals are planned too, in the world it showed (repeat
        /// for several).
        #[arg(long)]
        recording: Vec<PathBuf>,
    },
    /// What the ROS 2 edge adds to a command, beside the simulated driver: writes `ros2.json` and
    /// `ros2.md` (needs the controller peer of scripts/ros2/bench.sh on `--domain`).
    BenchRos2 {
        /// The ROS 2 configuration (its domain replaced by `--domain`), relative to the calibration
        /// folder.
        #[arg(long, default_value = "robot/ros2.toml")]
        ros2_config: PathBuf,
        /// The DDS domain of the peer.
        #[arg(long)]
        domain: u16,
        /// Commands timed per run.
        #[arg(long, default_value_t = 500)]
        commands: usize,
        /// Runs.
        #[arg(long, default_value_t = 3)]
        runs: usize,
        /// Output folder.
        #[arg(long, default_value = "out/bench")]
        out: PathBuf,
    },
}

fn main() -> Result<()> {
    assist_ipc::logging::init();
    let cli = Cli::parse();
    let scenario = assist_world::scenario_file(&cli.calibration, &cli.scenario);
    let config = cli.calibration.join(&cli.config);
    match cli.command {
        Command::Run {
            driver,
            ros2_config,
            tick_ms,
            state_rate_hz,
            no_object_poses,
            journal,
            max_input_age_s,
            deadline_ms,
        } => robot_adapter::run(
            &cli.calibration,
            &scenario,
            &config,
            AdapterOptions {
                driver: if driver == "ros2" {
                    DriverChoice::Ros2(cli.calibration.join(ros2_config))
                } else {
                    DriverChoice::Sim
                },
                tick: Duration::from_millis(tick_ms.max(1)),
                state_rate_hz,
                publish_object_poses: !no_object_poses,
                journal,
                max_input_age: Duration::from_secs_f64(max_input_age_s.max(0.0)),
                deadline: Duration::from_millis(deadline_ms.max(1)),
            },
        ),
        Command::BenchRos2 {
            ros2_config,
            domain,
            commands,
            runs,
            out,
        } => robot_adapter::bench::ros2::run(
            &cli.calibration,
            &scenario,
            &config,
            &cli.calibration.join(ros2_config),
            domain,
            (commands, runs),
            &out,
        ),
        Command::Bench {
            object,
            out,
            goals,
            repeats,
            recording,
        } => robot_adapter::bench::run(
            &cli.calibration,
            &scenario,
            &config,
            &out,
            &robot_adapter::bench::BenchOptions {
                object: &object,
                goals,
                repeats,
                recordings: &recording,
            },
        ),
    }
}
