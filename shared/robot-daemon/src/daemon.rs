//! `robot-adapter run`: the daemon. Subscribes InterventionGoals, ObjectPoses and Prediction;
//! plans and executes goals through the simulated robot ([`assist_robot::driver::SimDriver`]);
//! publishes each RobotCommand as it starts, RobotState at `state_rate_hz`, and (simulation) the
//! poses of the objects it moved on ObjectPoses, so that the solver sees the result; halts on the
//! e-stop event service (`assist/estop`: id 1 halt, 2 release; halt wins if both are pending).
//! Until perception reports an object, its scenario pose is assumed (as the solver does).
//! Malformed messages are logged once per kind, counted, and dropped. SIGINT/SIGTERM stop it.

use std::path::Path;
use std::time::{Duration, Instant};

use anyhow::Result;
use assist_ipc::{
    now_ns, status_reply, Domain, EventListener, InputMeter, StatusServer, TopicPublisher, TopicSubscriber,
};
use assist_model::Pose;
use assist_msgs::services::{self, daemons};
use assist_msgs::{
    fixed_text, Header, InterventionGoals, Name, ObjectPoses, Payload, Prediction, RejectedGoal,
    RobotCommand, RobotState, TrajectoryPoint, MAX_GOALS, MAX_OBJECTS, MAX_ROBOT_JOINTS,
};
use assist_robot::driver::{ArmCommand, SimDriver};
use assist_robot::{Planner, PlannerConfig};
use assist_scenario::inputs::{check_object_poses, pose_msg};
use assist_scenario::Scenario;

use crate::adapter::{motion_code, Adapter};
use crate::journal::Journal;

/// Options of the daemon.
#[derive(Debug, Clone)]
pub struct AdapterOptions {
    /// Control tick: the driver is advanced and inputs read this often.
    pub tick: Duration,
    /// RobotState (and simulated object poses) publication rate, Hz.
    pub state_rate_hz: f64,
    /// Publish the poses of objects the simulated robot moved on ObjectPoses.
    pub publish_object_poses: bool,
    /// The executed-goal journal ([`crate::journal`]); none: a restart forgets what was done.
    pub journal: Option<std::path::PathBuf>,
}

impl Default for AdapterOptions {
    fn default() -> Self {
        Self {
            tick: Duration::from_millis(10),
            state_rate_hz: 30.0,
            publish_object_poses: true,
            journal: None,
        }
    }
}

/// The command message of a driver command.
pub fn command_msg(cmd: &ArmCommand, object: &str, target: &Pose, seq: u64) -> RobotCommand {
    let mut m = RobotCommand::zeroed();
    m.header = Header::new(seq, now_ns());
    m.goal_id = cmd.goal_id;
    m.object = Name::new(object);
    m.target = pose_msg(target);
    m.arm = cmd.arm.index() as u32;
    if let Some(c) = cmd.contact {
        m.kind = motion_code(c.kind);
        m.contact_start_s = c.start_s;
        m.contact_end_s = c.end_s;
    }
    m.n_points = cmd.points.len().min(m.points.len()) as u32;
    for (d, (t, p, v)) in m.points.iter_mut().zip(&cmd.points) {
        let mut q = [0.0; 7];
        let mut qd = [0.0; 7];
        q.copy_from_slice(&p[..7]);
        qd.copy_from_slice(&v[..7]);
        *d = TrajectoryPoint {
            time_s: *t,
            q,
            qd,
            gripper_m: p[7],
            gripper_mps: v[7],
        };
    }
    m
}

/// Runs the daemon until SIGINT/SIGTERM.
pub fn run(calibration: &Path, scenario: &Path, config: &Path, opts: AdapterOptions) -> Result<()> {
    let scn = Scenario::load(scenario, calibration)?;
    let cfg = PlannerConfig::from_file(config)?;
    let planner = Planner::from_scenario(&scn, calibration, cfg)?;
    let nq = planner.robot.model.nq();
    anyhow::ensure!(
        nq <= MAX_ROBOT_JOINTS,
        "the robot has {nq} joints, RobotState carries {MAX_ROBOT_JOINTS}"
    );
    let sim = SimDriver::new(planner.robot.clone(), scn.names.len());
    let mut adapter = Adapter::new(planner, sim, scn.names.clone(), scn.scene.subject.model.clone());
    for (o, p) in scn.measured_objects.iter().enumerate() {
        adapter.observe_object(o, p);
    }
    let mut journal = match &opts.journal {
        Some(path) => {
            let (j, problems) = Journal::open(path)?;
            for p in problems {
                eprintln!("robot-adapter: journal: {p}");
            }
            if !j.ids().is_empty() {
                eprintln!(
                    "robot-adapter: {} goal(s) already executed (journal {})",
                    j.ids().len(),
                    path.display()
                );
            }
            adapter.mark_executed(j.ids().iter().copied());
            Some(j)
        }
        None => None,
    };

    let domain = Domain::from_env()?;
    let node = domain.node(daemons::ROBOT_ADAPTER)?;
    let goals_in = TopicSubscriber::<InterventionGoals>::new(&node, services::INTERVENTION_GOALS)?;
    let objects_in = TopicSubscriber::<ObjectPoses>::new(&node, services::OBJECT_POSES)?;
    let prediction_in = TopicSubscriber::<Prediction>::new(&node, services::PREDICTION)?;
    let mut command_out = TopicPublisher::<RobotCommand>::new(&node, services::ROBOT_COMMAND)?;
    let mut state_out = TopicPublisher::<RobotState>::new(&node, services::ROBOT_STATE)?;
    let mut objects_out = if opts.publish_object_poses {
        Some(TopicPublisher::<ObjectPoses>::new(&node, services::OBJECT_POSES)?)
    } else {
        None
    };
    let estop = EventListener::new(&node, services::ESTOP)?;
    let status = StatusServer::new(&node, daemons::ROBOT_ADAPTER)?;
    eprintln!(
        "robot-adapter: scenario {}, domain prefix {}, pid {}",
        scn.spec.name,
        domain.prefix,
        std::process::id()
    );

    let started = Instant::now();
    // Executed goals in the order they were seen (the journal's first, in id order).
    let mut done: Vec<u64> = adapter.executed().iter().copied().collect();
    done.sort_unstable();
    let period = Duration::from_secs_f64(1.0 / opts.state_rate_hz.max(0.1));
    let mut next_state = Instant::now();
    let mut goals_stat = InputMeter::new(services::INTERVENTION_GOALS);
    let mut objects_stat = InputMeter::new(services::OBJECT_POSES);
    let mut prediction_stat = InputMeter::new(services::PREDICTION);
    let mut errors = 0u64;
    let mut log = Vec::new();
    loop {
        if node.wait(opts.tick).is_err() {
            eprintln!("robot-adapter: stopping");
            break;
        }
        let now_s = started.elapsed().as_secs_f64();
        let ids = estop.drain().unwrap_or_else(|e| {
            errors += 1;
            adapter.last_error = e.to_string();
            Vec::new()
        });
        if ids.contains(&services::ESTOP_HALT) {
            adapter.halt(&mut log);
        } else if ids.contains(&services::ESTOP_RELEASE) {
            adapter.release(&mut log);
        }
        let own_pid = std::process::id();
        let r = objects_in.drain(|m| {
            // Our own simulated poses come back on the same topic.
            if m.source_pid == own_pid {
                return;
            }
            match check_object_poses(m, adapter.names()) {
                Ok(poses) => {
                    objects_stat.accept();
                    for (o, p) in poses {
                        adapter.observe_object(o, &p);
                    }
                }
                Err(e) => {
                    objects_stat.reject();
                    log.push(format!("ObjectPoses rejected: {}", e.message));
                }
            }
        });
        let r2 = prediction_in.drain(|m| {
            let before = adapter.rejected_inputs;
            adapter.on_prediction(m, &mut log);
            if adapter.rejected_inputs > before {
                prediction_stat.reject();
            } else {
                prediction_stat.accept();
            }
        });
        let r3 = goals_in.drain(|m| {
            let before = adapter.rejected_inputs;
            adapter.on_goals(m, now_s, &mut log);
            if adapter.rejected_inputs > before {
                goals_stat.reject();
            } else {
                goals_stat.accept();
            }
        });
        for e in [r, r2, r3].into_iter().filter_map(|r| r.err()) {
            errors += 1;
            adapter.last_error = e.to_string();
        }
        let ev = adapter.step(now_s);
        log.extend(ev.log);
        if adapter.executed().len() != done.len() {
            let mut new: Vec<u64> = adapter
                .executed()
                .difference(&done.iter().copied().collect())
                .copied()
                .collect();
            new.sort_unstable();
            done.extend(new);
            if let Some(j) = journal.as_mut() {
                if let Err(e) = j.record(adapter.executed()) {
                    errors += 1;
                    adapter.last_error = format!("journal: {e:#}");
                }
            }
        }
        if let Some((cmd, object, target)) = ev.started {
            let m = command_msg(&cmd, &object, &target, command_out.next_seq());
            if let Err(e) = command_out.send(&m) {
                errors += 1;
                adapter.last_error = e.to_string();
            }
        }
        if Instant::now() >= next_state {
            next_state += period;
            let mut st = RobotState::zeroed();
            st.header = Header::new(state_out.next_seq(), now_ns());
            let q = adapter.driver_positions();
            st.nq = q.len() as u32;
            st.q[..q.len()].copy_from_slice(q);
            let a = adapter.status();
            st.mode = a.mode;
            st.goal_id = a.active_goal;
            let recent = &done[done.len().saturating_sub(MAX_GOALS)..];
            st.done_goals[..recent.len()].copy_from_slice(recent);
            st.n_done_goals = recent.len() as u32;
            let rejected = adapter.rejected_targets();
            for (slot, &(id, target, heading_free)) in st.rejected_goals.iter_mut().zip(&rejected) {
                *slot = RejectedGoal {
                    id,
                    target: pose_msg(&target),
                    heading_free: u32::from(heading_free),
                    reserved: 0,
                };
            }
            st.n_rejected_goals = rejected.len() as u32;
            let mut sent = state_out.send(&st).map(|_| ());
            if let Some(out) = objects_out.as_mut() {
                let moved = adapter.moved_objects();
                if !moved.is_empty() {
                    let mut m = ObjectPoses::zeroed();
                    m.header = Header::new(out.next_seq(), now_ns());
                    m.source_pid = own_pid;
                    for (slot, (o, p)) in m.objects.iter_mut().zip(moved.iter().take(MAX_OBJECTS)) {
                        slot.name = Name::new(&adapter.names()[*o]);
                        slot.pose = pose_msg(p);
                        m.count += 1;
                    }
                    sent = sent.and(out.send(&m).map(|_| ()));
                }
            }
            if let Err(e) = sent {
                errors += 1;
                adapter.last_error = e.to_string();
            }
        }
        for line in log.drain(..) {
            eprintln!("robot-adapter: {line}");
        }
        let answered = status.serve(|rid| {
            let mut st = status_reply(daemons::ROBOT_ADAPTER, rid, started);
            st.n_inputs = 3;
            st.inputs[0] = goals_stat.status();
            st.inputs[1] = objects_stat.status();
            st.inputs[2] = prediction_stat.status();
            st.robot = adapter.status();
            st.degraded = u32::from(st.robot.mode == assist_msgs::robot_mode::HALTED);
            st.errors = errors;
            st.last_error = fixed_text(&adapter.last_error);
            st
        });
        if let Err(e) = answered {
            errors += 1;
            adapter.last_error = e.to_string();
        }
    }
    Ok(())
}
