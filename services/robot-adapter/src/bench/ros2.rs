//! `robot-adapter bench-ros2`: what the ROS 2 edge adds to a command, beside the simulated driver.
//!
//! A command is a small move of the left arm's joint 1 (±0.01 rad in 20 ms). Timed from
//! [`Driver::start`] until the driver reports the arm at the commanded position: for
//! [`Ros2Driver`] the JointTrajectory out, the controller's JointState back (`scripts/ros2/
//! bench.sh` runs the Cyclone DDS peer in its `--echo` mode: the last point is reported as soon as
//! the trajectory is taken) and our take; for [`SimDriver`] (whose controller has the command
//! once the call returns) the start and the update that moves it. Writes `ros2.json` and `ros2.md`.

use std::path::Path;
use std::time::{Duration, Instant};

use anyhow::{Context, Result};
use assist_robot::arm::{Arm, AXES};
use assist_robot::driver::{Driver, SimDriver};
use assist_robot::{ArmCommand, Planner, PlannerConfig, Robot};
use assist_ros2::{Ros2Config, Ros2Driver};
use assist_stats::quantile_of;
use assist_world::World;
use serde::Serialize;

#[derive(Serialize)]
struct Report {
    commands: usize,
    runs: usize,
    /// Start → the JointState that shows the commanded position, ms.
    ros2_round_trip_ms_p50: f64,
    ros2_round_trip_ms_p99: f64,
    ros2_round_trip_ms_max: f64,
    /// Start and the update that moves the simulated arm, ms.
    sim_ms_p50: f64,
    sim_ms_p99: f64,
    /// What the edge adds at p99 (ROS 2 p99 − simulated p99, all commands), ms.
    added_ms_p99: f64,
    /// The ROS 2 p99 of each run (`runs` runs of `commands` each), ms.
    ros2_round_trip_ms_p99_per_run: Vec<f64>,
    /// The median over the runs of what the edge adds at p99, ms: the figure held against the
    /// target (≤ 2 ms; one run's tail moves with what else the 2 cores do).
    added_ms_p99_median_of_runs: f64,
    target_added_ms_p99: f64,
    domain_id: u16,
    /// `Driver::start` alone (the feedback taken, its freshness and the controllers' matching
    /// checked, the arm's and the gripper's JointTrajectory built, serialised and written), ms.
    ros2_start_ms_p50: f64,
    ros2_start_ms_p99: f64,
    /// Each timed command's start, Unix time s (CLOCK_REALTIME, as the peer's receipts): matched
    /// with the peer's report by `scripts/ros2/bench_legs.py` to split the round trip.
    command_start_unix_s: Vec<f64>,
    /// Each timed command's round trip, ms (in the order of `command_start_unix_s`).
    ros2_round_trip_ms: Vec<f64>,
}

/// One timed command: its start (Unix s), `Driver::start`'s duration and the round trip (ms).
struct Timed {
    start_unix_s: f64,
    start_ms: f64,
    round_trip_ms: f64,
}

fn unix_now_s() -> f64 {
    std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0.0, |d| d.as_secs_f64())
}

/// A 20 ms move of `arm`'s joint 1 by `delta` from `start`.
fn nudge(start: [f64; AXES], arm: Arm, delta: f64, goal_id: u64) -> ArmCommand {
    let mut end = start;
    end[0] += delta;
    ArmCommand {
        goal_id,
        arm,
        points: vec![(0.0, start, [0.0; AXES]), (0.02, end, [0.0; AXES])],
        contact: None,
    }
}

/// Times `n` commands on the ROS 2 driver: from start until its measured joint 1 is within 1e-4
/// rad of the target (the echoing controller's JointState), then until the command has finished.
fn time_commands(driver: &mut Ros2Driver, robot: &Robot, n: usize) -> Result<Vec<Timed>> {
    let clock = Instant::now();
    let mut out = Vec::with_capacity(n);
    for i in 0..n {
        let start = robot.axes(Arm::Left, driver.joint_positions());
        let delta = if i % 2 == 0 { 0.01 } else { -0.01 };
        let start_unix_s = unix_now_s();
        let began = Instant::now();
        driver
            .start(
                nudge(start, Arm::Left, delta, i as u64 + 1),
                clock.elapsed().as_secs_f64(),
            )
            .map_err(|e| anyhow::anyhow!("command {i}: {e}"))?;
        let start_ms = began.elapsed().as_secs_f64() * 1e3;
        let mut reached = None;
        while began.elapsed() < Duration::from_secs(2) {
            let st = driver.update(clock.elapsed().as_secs_f64());
            let a1 = robot.axes(Arm::Left, driver.joint_positions())[0];
            if reached.is_none() && (a1 - (start[0] + delta)).abs() < 1e-4 {
                reached = Some(began.elapsed().as_secs_f64() * 1e3);
            }
            if let Some(f) = driver.fault() {
                anyhow::bail!("command {i}: {f}");
            }
            if st.finished.is_some() && reached.is_some() {
                break;
            }
            // The next JointState wakes the bench (woken at once when one already waits).
            driver.wait_feedback(Duration::from_secs(2).saturating_sub(began.elapsed()));
        }
        let round_trip_ms = reached.with_context(|| format!("command {i} was not seen done within 2 s"))?;
        out.push(Timed {
            start_unix_s,
            start_ms,
            round_trip_ms,
        });
    }
    Ok(out)
}

/// Times `n` commands on the simulated driver (ms each): the start and the update that moves the
/// arm (the simulated controller has the command once the call returns).
fn time_simulated(robot: &Robot, n: usize) -> Result<Vec<f64>> {
    let mut sim = SimDriver::new(robot.clone(), 0);
    let mut out = Vec::with_capacity(n);
    let mut now_s = 0.0;
    for i in 0..n {
        let start = robot.axes(Arm::Left, sim.joint_positions());
        let delta = if i % 2 == 0 { 0.01 } else { -0.01 };
        let began = Instant::now();
        sim.start(nudge(start, Arm::Left, delta, i as u64 + 1), now_s)
            .map_err(|e| anyhow::anyhow!("simulated command {i}: {e}"))?;
        sim.update(now_s + 1e-3);
        out.push(began.elapsed().as_secs_f64() * 1e3);
        now_s += 0.05;
        anyhow::ensure!(
            sim.update(now_s).finished.is_some(),
            "simulated command {i} did not finish"
        );
    }
    Ok(out)
}

/// Runs the bench on DDS domain `domain` (the peer's) and writes the reports into `out`.
pub fn run(
    calibration: &Path,
    scenario: &Path,
    config: &Path,
    ros2_config: &Path,
    domain: u16,
    (n, runs): (usize, usize),
    out: &Path,
) -> Result<()> {
    let world = World::load(scenario, calibration)?;
    let robot = Planner::from_world(&world, PlannerConfig::from_file(config)?)?.robot;
    let mut ros2 = Ros2Config::from_file(ros2_config)?;
    ros2.dds.domain_id = domain;
    let mut driver = Ros2Driver::new(robot.clone(), &ros2)?;
    let clock = Instant::now();
    while let Err(e) = driver.ready(Arm::Left, clock.elapsed().as_secs_f64()) {
        anyhow::ensure!(
            clock.elapsed() < Duration::from_secs(15),
            "no controller on domain {domain}: {e}"
        );
        // Woken by the controllers' JointState (fresh feedback is half of `ready`); the
        // subscriptions' matching raises no event, so at most 20 ms until it is checked again.
        driver.wait_feedback(Duration::from_millis(20));
    }
    let q = |v: &[f64], p: f64| quantile_of(v, p);
    let simulated = time_simulated(&robot, n)?;
    let (mut ros, mut starts, mut start_ms) = (Vec::new(), Vec::new(), Vec::new());
    let mut per_run = Vec::new();
    for _ in 0..runs.max(1) {
        let run = time_commands(&mut driver, &robot, n)?;
        let trips: Vec<f64> = run.iter().map(|t| t.round_trip_ms).collect();
        per_run.push(q(&trips, 0.99));
        ros.extend(trips);
        starts.extend(run.iter().map(|t| t.start_unix_s));
        start_ms.extend(run.iter().map(|t| t.start_ms));
    }
    let added: Vec<f64> = per_run.iter().map(|p| p - q(&simulated, 0.99)).collect();
    let r = Report {
        commands: n,
        runs: per_run.len(),
        ros2_round_trip_ms_p50: q(&ros, 0.5),
        ros2_round_trip_ms_p99: q(&ros, 0.99),
        ros2_round_trip_ms_max: q(&ros, 1.0),
        sim_ms_p50: q(&simulated, 0.5),
        sim_ms_p99: q(&simulated, 0.99),
        added_ms_p99: q(&ros, 0.99) - q(&simulated, 0.99),
        ros2_round_trip_ms_p99_per_run: per_run.clone(),
        added_ms_p99_median_of_runs: q(&added, 0.5),
        target_added_ms_p99: 2.0,
        domain_id: domain,
        ros2_start_ms_p50: q(&start_ms, 0.5),
        ros2_start_ms_p99: q(&start_ms, 0.99),
        command_start_unix_s: starts,
        ros2_round_trip_ms: ros,
    };
    write_reports(out, &r)?;
    println!(
        "ros2: p50 {:.3} ms, p99 {:.3} ms (runs {per_run:.3?}; sim p99 {:.4} ms): added {:.3} ms at p99 (median of runs)",
        r.ros2_round_trip_ms_p50, r.ros2_round_trip_ms_p99, r.sim_ms_p99, r.added_ms_p99_median_of_runs
    );
    Ok(())
}

/// `ros2.json` and `ros2.md` of `r` into `out`.
fn write_reports(out: &Path, r: &Report) -> Result<()> {
    let per_run = &r.ros2_round_trip_ms_p99_per_run;
    std::fs::create_dir_all(out)?;
    std::fs::write(out.join("ros2.json"), serde_json::to_string_pretty(r)? + "\n")?;
    let md = format!(
        "# The ROS 2 edge's latency (robot-adapter bench-ros2)\n\n\
         {} runs of {} commands (joint 1 of the left arm ±0.01 rad in 20 ms), timed from `Driver::start` until the \
         driver reports the commanded position. ROS 2: JointTrajectory out over RustDDS, the Cyclone DDS \
         peer (`scripts/ros2/iiwa_peer.py --echo`, Python) reports the last point in a JointState as soon \
         as it takes the trajectory, our take; loopback in a network namespace of its own \
         (`scripts/ros2/bench.sh`). Simulated: `SimDriver::start` and the update that moves the arm.\n\n\
         | driver | p50 ms | p99 ms | max ms |\n|---|---|---|---|\n\
         | ROS 2 (round trip) | {:.3} | {:.3} | {:.3} |\n| simulated | {:.4} | {:.4} | |\n\n\
         Added at p99: {:.3} ms over all commands; per run the ROS 2 p99 was {} ms, added at p99 \
         **{:.3} ms** (median of the runs; target ≤ 2 ms). The round trip includes the Python peer's \
         own reaction, so the edge itself adds less. `Driver::start` alone (the feedback \
         taken, its freshness and the controllers' matching checked, the arm's and the gripper's \
         JointTrajectory built, serialised and written): p50 {:.3} ms, p99 {:.3} ms.\n",
        r.runs,
        r.commands,
        r.ros2_round_trip_ms_p50,
        r.ros2_round_trip_ms_p99,
        r.ros2_round_trip_ms_max,
        r.sim_ms_p50,
        r.sim_ms_p99,
        r.added_ms_p99,
        per_run.iter().map(|p| format!("{p:.3}")).collect::<Vec<_>>().join(", "),
        r.added_ms_p99_median_of_runs,
        r.ros2_start_ms_p50,
        r.ros2_start_ms_p99
    );
    std::fs::write(out.join("ros2.md"), md)?;
    Ok(())
}
