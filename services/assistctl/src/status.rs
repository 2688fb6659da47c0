//! `assistctl status`: what each daemon of the set reports (alive or not, pid, uptime, inputs,
//! solver timing, goals, robot mode, marker detection, errors), as a table or JSON, and the exit
//! code that sums it up ([`Health`]).

use assist_msgs::services::daemons;
use assist_msgs::{robot_mode, text_of, DaemonStatus};
use serde::Serialize;

/// How the daemon set is, worst first; the exit code of `assistctl status` (`as i32`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Health {
    /// Every daemon runs, answered its status query and reports nothing degraded: exit 0.
    Ok = 0,
    /// Every daemon runs and answered, but one reports itself degraded (stale or rejected input,
    /// an error): exit 1.
    Degraded = 1,
    /// A daemon runs (its node is alive) but did not answer within the timeout: exit 2.
    NotAnswering = 2,
    /// A daemon is not running (no live node, or only a dead one): exit 3, as `systemctl status`.
    NotRunning = 3,
}

impl Health {
    /// The worst state over the reports.
    pub fn of(reports: &[DaemonReport]) -> Self {
        reports
            .iter()
            .map(|r| {
                if !r.alive {
                    Health::NotRunning
                } else if !r.answered {
                    Health::NotAnswering
                } else if r.degraded == Some(true) {
                    Health::Degraded
                } else {
                    Health::Ok
                }
            })
            .max()
            .unwrap_or(Health::Ok)
    }
}

#[derive(Serialize)]
pub struct InputReport {
    topic: String,
    received: u64,
    rejected: u64,
    rate_hz: f64,
    last_age_s: Option<f64>,
}

/// One daemon's report (the JSON object of `assistctl status --json`).
#[derive(Serialize)]
pub struct DaemonReport {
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
    /// Solver on a tree: the branch belief.
    belief: Option<BeliefReport>,
}

/// The solver's branch belief (issue 26).
#[derive(Serialize)]
struct BeliefReport {
    branches: Vec<String>,
    belief: Vec<f64>,
    /// The branch weights the coupled solve uses (0: pruned).
    weights: Vec<f64>,
    /// Runs in which this person took each branch before.
    taken_before: Vec<u32>,
    onset: bool,
    decided: Option<String>,
}

fn belief_report(b: &assist_msgs::BeliefStatus) -> Option<BeliefReport> {
    let n = (b.n_branches as usize).min(assist_msgs::MAX_BRANCHES);
    let names: Vec<String> = b.names[..n]
        .iter()
        .map(|x| x.as_str().unwrap_or("?").to_owned())
        .collect();
    (n > 0).then(|| BeliefReport {
        decided: names.get(b.decided as usize).cloned(),
        belief: b.belief[..n].to_vec(),
        weights: b.weights[..n].to_vec(),
        taken_before: b.taken_before[..n].to_vec(),
        onset: b.onset != 0,
        branches: names,
    })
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

/// The report of `daemon` from the domain's nodes and its status answer, if any.
pub fn report(daemon: &str, nodes: &[assist_ipc::NodeInfo], status: Option<DaemonStatus>) -> DaemonReport {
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
        belief: s
            .filter(|_| daemon == daemons::TCC_SOLVER)
            .and_then(|s| belief_report(&s.belief)),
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
/// The human-readable table of `assistctl status`.
pub fn print_table(reports: &[DaemonReport]) {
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
    if let Some(b) = &r.belief {
        let each: Vec<String> = (0..b.branches.len())
            .map(|i| {
                format!(
                    "{} {:.3} (weight {:.3}, taken {}×)",
                    b.branches[i], b.belief[i], b.weights[i], b.taken_before[i]
                )
            })
            .collect();
        println!(
            "    belief: {}; {}, {}",
            each.join(", "),
            if b.onset { "moving" } else { "at rest" },
            b.decided
                .as_deref()
                .map_or("undecided".to_owned(), |d| format!("decided {d}"))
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

#[cfg(test)]
mod tests {
    use super::*;
    use assist_ipc::NodeInfo;
    use assist_msgs::Payload;

    fn node(name: &str, alive: bool) -> NodeInfo {
        NodeInfo {
            name: name.to_owned(),
            pid: 42,
            alive,
        }
    }

    fn answer(degraded: bool) -> DaemonStatus {
        let mut s = DaemonStatus::zeroed();
        s.degraded = u32::from(degraded);
        s
    }

    #[test]
    fn the_exit_code_is_the_worst_daemons() {
        let healthy: Vec<DaemonReport> = daemons::ALL
            .iter()
            .map(|d| report(d, &[node(d, true)], Some(answer(false))))
            .collect();
        assert_eq!(Health::of(&healthy), Health::Ok);
        let with = |i: usize, nodes: Vec<NodeInfo>, s: Option<DaemonStatus>| {
            let mut r: Vec<DaemonReport> = daemons::ALL
                .iter()
                .map(|d| report(d, &[node(d, true)], Some(answer(false))))
                .collect();
            r[i] = report(daemons::ALL[i], &nodes, s);
            Health::of(&r)
        };
        let d = daemons::ALL[1];
        assert_eq!(with(1, vec![node(d, true)], Some(answer(true))), Health::Degraded);
        assert_eq!(with(1, vec![node(d, true)], None), Health::NotAnswering);
        assert_eq!(with(1, vec![node(d, false)], None), Health::NotRunning);
        assert_eq!(with(1, vec![], None), Health::NotRunning);
        // Another daemon's node does not count for this one.
        assert_eq!(
            with(1, vec![node(daemons::ALL[0], true)], None),
            Health::NotRunning
        );
        assert_eq!(Health::NotRunning as i32, 3);
    }
}
