//! `tcc-solver run`: the solver daemon. Subscribes ObjectPoses and HumanPosture and maps them onto
//! keyframe 0 (each measured posture projected onto the sensed keyframe's tasks, objects resting
//! on the table put on it); runs the anytime loop (each tick of `budget` runs iterations for most
//! of the tick, coupled and, for the expected gain, without intervention); publishes Prediction
//! and InterventionGoals; answers status queries. RobotState's executed goals mark interventions
//! done: from then on the published prediction is the no-intervention one (the objects where the
//! robot put them). A converged target that RobotState lists as rejected is not valid, and the
//! coupled solve starts again from the next initial guess (`starts`). Inputs older than `max_input_age` (a WaitSet deadline per input topic) mark the
//! status degraded and the goals not valid. Bad input is logged once per kind, counted and
//! dropped; the loop keeps serving. A scenario that fails to load is reported in the status
//! (degraded, with the error) and tried again every 2 s. SIGINT/SIGTERM end the loop cleanly.

use std::path::Path;
use std::time::{Duration, Instant};

use anyhow::Result;
use assist_ipc::{status_reply, Domain, Ipc, StatusServer, TopicPublisher, TopicSubscriber, Window};
use assist_msgs::services::{self, daemons};
use assist_msgs::{
    fixed_text, DaemonStatus, Header, HumanPosture, InterventionGoal, InterventionGoals, KeyframeMsg, Name,
    ObjectPoses, Payload, Prediction, RobotState, MAX_GOALS, MAX_HUMAN_JOINTS, MAX_KEYFRAMES, MAX_OBJECTS,
    MAX_ROBOT_JOINTS,
};
use assist_scenario::Scenario;
use assist_tcc::solver::TccSolver;
use assist_tcc::state::KeyframeState;
use iceoryx2::prelude::*;

use crate::input_stats::InputStats;
use crate::load::{wait_for_scenario, Loaded};
use crate::starts::Starts;
use assist_scenario::inputs::{
    check_object_poses, check_posture, check_robot_state, pose_msg, rest_on_table, Rejection,
};

/// Iterations allowed for projecting one measured posture onto the sensed keyframe's tasks.
const PROJECTION_ITERATIONS: usize = 40;

/// Options of the daemon.
#[derive(Debug, Clone, Copy)]
pub struct DaemonOptions {
    /// Tick of the anytime loop (iterations run for 80 % of it).
    pub budget: Duration,
    /// Inputs older than this mark the status degraded and the goals not valid.
    pub max_input_age: Duration,
}

/// The daemon's state between wake-ups.
struct Daemon {
    scn: Scenario,
    coupled: TccSolver,
    none: TccSolver,
    /// Projects each measured posture onto the sensed keyframe's tasks.
    projector: TccSolver,
    measured: KeyframeState,
    objects_in: InputStats,
    posture_in: InputStats,
    iteration_ms: Window,
    iterations: u64,
    errors: u64,
    last_error: String,
    logged_rejections: std::collections::HashSet<(&'static str, &'static str)>,
    started: Instant,
    newest_stamp_ns: u64,
    /// Coupled and reference solves have converged at least once.
    settled: [bool; 2],
    /// The last measured posture could not be projected onto the sensed keyframe's tasks.
    projection_failing: bool,
    /// The published solve's stall has been logged (until it recovers).
    stall_logged: bool,
    /// Goal ids the robot adapter reports executed (RobotState `done_goals`).
    done: std::collections::HashSet<u64>,
    /// The coupled solve's starts and the targets the robot rejected.
    starts: Starts,
    /// Every start's target was rejected (logged once).
    starts_exhausted: bool,
    /// A measurement arrived since the last tick.
    measurement_pending: bool,
    opts: DaemonOptions,
}

impl Daemon {
    fn note_error(&mut self, e: String) {
        eprintln!("tcc-solver: {e}");
        self.last_error = e;
    }

    /// Logs the first rejection of each (topic, kind); every one is counted and kept as the last
    /// error.
    fn note_rejection(&mut self, topic: &'static str, r: Rejection) {
        if self.logged_rejections.insert((topic, r.kind)) {
            eprintln!(
                "tcc-solver: rejected ({} on {topic}; further ones are only counted): {}",
                r.kind, r.message
            );
        }
        self.last_error = format!("rejected: {}", r.message);
    }

    /// Goals may be executed: fresh inputs, a feasible prediction, and both solves (coupled and the
    /// no-intervention reference of the expected gain) have converged at least once. A goal the
    /// robot has done is not valid any more.
    fn goals_valid(&self) -> bool {
        self.fresh()
            && self.settled[0]
            && self.settled[1]
            && self.coupled.report().max_error_ratio <= 1.0
            && self.rejected_goal().is_none()
    }

    /// A goal (not done) whose current target the robot adapter lists as rejected.
    fn rejected_goal(&self) -> Option<u64> {
        let states = self.coupled.states();
        let targets = self
            .scn
            .interventions
            .iter()
            .zip(self.goal_ids())
            .filter(|(_, id)| !self.done.contains(id))
            .map(|(&(o, k, _), id)| (id, &states[k].objects[o]));
        self.starts.rejected_goal(targets)
    }

    /// Once the coupled solve has converged to a target the robot rejected, or a restarted solve
    /// stalls before converging (its start leads nowhere feasible): the next start (or, with none
    /// left, the goals stay not valid and the status says so).
    fn restart_if_rejected(&mut self) {
        let why = match self.rejected_goal() {
            Some(id) if self.settled[0] => format!("goal {id}: the robot rejected its target"),
            _ if self.starts.restarted() && !self.settled[0] && self.coupled.report().stalled => {
                format!("start {}: infeasible (stalled)", self.starts.current)
            }
            _ => return,
        };
        match self.starts.next(&self.coupled, &self.measured) {
            Ok(Some(solver)) => {
                self.coupled = solver;
                self.settled[0] = false;
                self.note_error(format!(
                    "{why}; solving again from start {} (of 0–{}: the intervened objects turned by {:.0}°)",
                    self.starts.current,
                    self.starts.count - 1,
                    360.0 * self.starts.current as f64 / self.starts.count as f64
                ));
            }
            Ok(None) => {
                if !self.starts_exhausted {
                    self.starts_exhausted = true;
                    self.note_error(format!(
                        "{why}; every start (0–{}) rejected by the robot or infeasible: no \
                         executable intervention",
                        self.starts.count - 1
                    ));
                }
            }
            Err(e) => {
                self.errors += 1;
                self.note_error(format!("{why}; restarting the solve failed: {e}"));
            }
        }
    }

    /// Every intervention has been executed by the robot: the published prediction is then the
    /// no-intervention one (the objects stay where they now are).
    fn all_done(&self) -> bool {
        self.goal_ids().all(|id| self.done.contains(&id))
    }

    /// Goal id of each intervention: the object and keyframe (stable across restarts).
    fn goal_ids(&self) -> impl Iterator<Item = u64> + '_ {
        self.scn
            .interventions
            .iter()
            .map(|&(o, k, _)| ((o as u64 + 1) << 16) | k as u64)
    }

    /// The solve whose prediction is published (0 coupled, 1 no intervention).
    fn published(&self) -> usize {
        usize::from(self.all_done())
    }

    fn solver(&self, which: usize) -> &TccSolver {
        if which == 0 {
            &self.coupled
        } else {
            &self.none
        }
    }

    fn fresh(&self) -> bool {
        let fresh = |s: &InputStats| s.age().is_some_and(|a| a <= self.opts.max_input_age);
        fresh(&self.objects_in) && fresh(&self.posture_in)
    }

    /// The measured posture `q` projected onto the sensed keyframe's tasks (feet on the floor, cane
    /// tip down, balance: a retargeted skeleton meets them only within its fit residual), warm-
    /// started from the last projection. A posture the tasks cannot be met near is kept as
    /// projected so far and reported.
    fn project(&mut self, q: Vec<f64>) -> Vec<f64> {
        let mut m = self.measured.clone();
        m.human_q = q;
        let report = self
            .projector
            .set_measurement(&m)
            .and_then(|_| self.projector.solve(PROJECTION_ITERATIONS));
        match report {
            Ok(r) if r.max_error_ratio <= 1.0 => self.projection_failing = false,
            Ok(r) => {
                if !self.projection_failing {
                    self.note_error(format!(
                        "the measured posture is {:.1}× a tolerance away from the sensed keyframe's \
                         tasks after {PROJECTION_ITERATIONS} iterations",
                        r.max_error_ratio
                    ));
                }
                self.projection_failing = true;
            }
            Err(e) => {
                self.errors += 1;
                self.note_error(format!("projecting the measured posture failed: {e}"));
                return m.human_q;
            }
        }
        self.projector.states()[1].human_q.clone()
    }

    fn apply_measurement(&mut self) {
        for solver in [&mut self.coupled, &mut self.none] {
            if let Err(e) = solver.set_measurement(&self.measured) {
                self.errors += 1;
                eprintln!("tcc-solver: measurement refused: {e}");
            }
        }
    }

    /// Runs iterations for 80 % of the budget (60 % coupled, 20 % reference).
    fn run_iterations(&mut self) {
        let start = Instant::now();
        let (coupled_until, none_until) = (self.opts.budget.mul_f64(0.6), self.opts.budget.mul_f64(0.8));
        let published = self.published();
        for (which, until) in [(0, coupled_until), (1, none_until)] {
            if which == 0 && published == 1 {
                continue;
            }
            loop {
                let solver = if which == 0 {
                    &mut self.coupled
                } else {
                    &mut self.none
                };
                let r = solver.report();
                if r.converged {
                    self.settled[which] = true;
                }
                if which == published && r.stalled && !self.stall_logged {
                    // Once per stall: name the row that keeps the prediction infeasible.
                    self.stall_logged = true;
                    let worst = solver
                        .worst_row()
                        .map(|(n, r)| format!("{n} at {r:.1}× its tolerance"))
                        .unwrap_or_default();
                    self.note_error(format!(
                        "the prediction is infeasible (stalled): worst row {worst}"
                    ));
                    break;
                }
                if which == published && !r.stalled {
                    self.stall_logged = false;
                }
                if r.converged || r.stalled || start.elapsed() >= until {
                    break;
                }
                let t = Instant::now();
                if let Err(e) = solver.iterate() {
                    self.errors += 1;
                    self.note_error(format!("solve failed: {e}; restarting from the measurement"));
                    let m = self.measured.clone();
                    let solver = if which == 0 {
                        &mut self.coupled
                    } else {
                        &mut self.none
                    };
                    let _ = solver.set_measurement(&m);
                    break;
                }
                if which == published {
                    self.iterations += 1;
                    self.iteration_ms.push(t.elapsed().as_secs_f64() * 1e3);
                }
            }
        }
    }

    fn prediction(&self, seq: u64) -> Prediction {
        let s = self.solver(self.published());
        let mut p = Prediction::zeroed();
        p.header = Header::new(seq, self.newest_stamp_ns);
        p.iteration = self.iterations;
        let kfs = s.problem.graph.keyframes();
        p.n_keyframes = kfs.len().min(MAX_KEYFRAMES) as u32;
        p.nq = s.states()[0].human_q.len().min(MAX_HUMAN_JOINTS) as u32;
        p.robot_nq = s.states()[0].robot_q.len().min(MAX_ROBOT_JOINTS) as u32;
        p.n_objects = s.states()[0].objects.len().min(MAX_OBJECTS) as u32;
        p.max_error_ratio = s.report().max_error_ratio;
        p.c2 = s.report().cost.ergonomic;
        let weights = &s.cost.ergonomic.weights;
        for (k, (kf, msg)) in kfs.iter().zip(p.keyframes.iter_mut()).enumerate() {
            let st = &s.states()[k];
            let mut m = KeyframeMsg::zeroed_keyframe();
            m.name = Name::new(&kf.name);
            m.parent = kf.parent.map_or(u32::MAX, |x| x as u32);
            m.branch = kf.branch;
            for (d, v) in m.human_q.iter_mut().zip(&st.human_q) {
                *d = *v;
            }
            for (d, v) in m.robot_q.iter_mut().zip(&st.robot_q) {
                *d = *v;
            }
            for (d, v) in m.objects.iter_mut().zip(&st.objects) {
                *d = pose_msg(v);
            }
            m.c2 = s.ergonomic_terms()[k].weighted(weights);
            *msg = m;
        }
        p
    }

    fn goals(&self, seq: u64) -> InterventionGoals {
        let s = &self.coupled;
        let valid = self.goals_valid();
        let gain = self.none.report().cost.ergonomic - s.report().cost.ergonomic;
        let mut g = InterventionGoals::zeroed();
        g.header = Header::new(seq, self.newest_stamp_ns);
        let ids: Vec<u64> = self.goal_ids().collect();
        for (i, (&(o, k, arm), id)) in self.scn.interventions.iter().zip(ids).take(MAX_GOALS).enumerate() {
            let done = self.done.contains(&id);
            g.goals[i] = InterventionGoal {
                id,
                object: Name::new(&self.scn.names[o]),
                // A done goal: where the robot put the object.
                target: pose_msg(if done {
                    &self.measured.objects[o]
                } else {
                    &s.states()[k].objects[o]
                }),
                before_keyframe: Name::new(&s.problem.graph.keyframes()[k].name),
                arm: u32::from(arm == assist_model::human::profile::Hand::Right),
                valid: u32::from(valid && !done),
                done: u32::from(done),
                expected_gain: if done { 0.0 } else { gain },
            };
            g.count += 1;
        }
        g
    }

    fn status(&self, request_id: u64) -> DaemonStatus {
        let mut st = status_reply(daemons::TCC_SOLVER, request_id, self.started);
        st.n_inputs = 2;
        st.inputs[0] = self.objects_in.status();
        st.inputs[1] = self.posture_in.status();
        let published = self.published();
        let report = self.solver(published).report();
        // Degraded: stale inputs, a prediction that has not converged or misses its constraints, or
        // a target the robot rejected with no start left.
        let rejected_for_good = published == 0 && self.starts.exhausted() && self.rejected_goal().is_some();
        st.degraded = u32::from(
            !(self.fresh() && self.settled[published] && report.max_error_ratio <= 1.0) || rejected_for_good,
        );
        let goals = self.goals(0);
        st.goals_valid = goals.goals[..goals.count as usize]
            .iter()
            .filter(|g| g.valid == 1)
            .count() as u32;
        st.iterations = self.iterations;
        [st.iteration_ms_p50, st.iteration_ms_p99] = self.iteration_ms.percentiles([0.5, 0.99]);
        st.errors = self.errors;
        st.c2 = report.cost.ergonomic;
        st.max_error_ratio = report.max_error_ratio;
        st.last_error = fixed_text(&self.last_error);
        st.goals = goals.goals;
        st.n_goals = goals.count;
        st.start = self.starts.current as u32;
        st
    }
}

/// Helper for a zeroed keyframe message.
trait ZeroedKeyframe {
    fn zeroed_keyframe() -> Self;
}

impl ZeroedKeyframe for KeyframeMsg {
    fn zeroed_keyframe() -> Self {
        // SAFETY: numbers and byte arrays only; all-zero is a valid value.
        unsafe { std::mem::zeroed() }
    }
}

/// Runs the daemon until SIGINT/SIGTERM.
pub fn run(calibration: &Path, scenario: &Path, opts: DaemonOptions) -> Result<()> {
    let domain = Domain::from_env()?;
    let node = domain.node(daemons::TCC_SOLVER)?;
    let status = StatusServer::new(&node, daemons::TCC_SOLVER)?;
    let Some(Loaded {
        scn,
        measured,
        coupled,
        none,
        projector,
    }) = wait_for_scenario(&node, &status, calibration, scenario)?
    else {
        eprintln!("tcc-solver: stopping before the scenario loaded");
        return Ok(());
    };
    let objects_sub = TopicSubscriber::<ObjectPoses>::new(&node, services::OBJECT_POSES)?;
    let posture_sub = TopicSubscriber::<HumanPosture>::new(&node, services::HUMAN_POSTURE)?;
    let robot_sub = TopicSubscriber::<RobotState>::new(&node, services::ROBOT_STATE)?;
    let mut prediction_pub = TopicPublisher::<Prediction>::new(&node, services::PREDICTION)?;
    let mut goals_pub = TopicPublisher::<InterventionGoals>::new(&node, services::INTERVENTION_GOALS)?;
    let waitset = WaitSetBuilder::new()
        .create::<Ipc>()
        .map_err(|e| anyhow::anyhow!("creating the WaitSet: {e:?}"))?;
    // Each input with a deadline: a topic silent for longer than the allowed age wakes the loop,
    // which logs it (once per silence) and reports the status degraded.
    let objects_guard = waitset
        .attach_deadline(&objects_sub.listener, opts.max_input_age)
        .map_err(|e| anyhow::anyhow!("attaching ObjectPoses: {e:?}"))?;
    let posture_guard = waitset
        .attach_deadline(&posture_sub.listener, opts.max_input_age)
        .map_err(|e| anyhow::anyhow!("attaching HumanPosture: {e:?}"))?;
    let tick = waitset
        .attach_interval(opts.budget)
        .map_err(|e| anyhow::anyhow!("attaching the tick: {e:?}"))?;
    eprintln!(
        "tcc-solver: scenario {} ({} keyframes, {} unknowns), domain prefix {}, pid {}",
        scn.spec.name,
        coupled.problem.graph.len(),
        coupled.problem.layout.n(),
        domain.prefix,
        std::process::id()
    );
    let starts = Starts::new(&scn, &coupled);
    let mut d = Daemon {
        starts,
        starts_exhausted: false,
        scn,
        coupled,
        none,
        projector,
        projection_failing: false,
        stall_logged: false,
        done: Default::default(),
        measurement_pending: false,
        measured,
        objects_in: InputStats::new(services::OBJECT_POSES),
        posture_in: InputStats::new(services::HUMAN_POSTURE),
        iteration_ms: Window::new(2000),
        iterations: 0,
        errors: 0,
        last_error: String::new(),
        logged_rejections: Default::default(),
        started: Instant::now(),
        newest_stamp_ns: 0,
        settled: [false; 2],
        opts,
    };
    let nq = d.scn.scene.subject.model.nq();
    let result = waitset.wait_and_process(|id| {
        let mut changed = d.measurement_pending;
        for (guard, stats) in [
            (&objects_guard, &mut d.objects_in),
            (&posture_guard, &mut d.posture_in),
        ] {
            if id.has_missed_deadline(guard) && !stats.silent {
                stats.silent = true;
                eprintln!(
                    "tcc-solver: no {} for {:.1} s: inputs stale, goals not valid",
                    stats.meter.name,
                    d.opts.max_input_age.as_secs_f64()
                );
            }
        }
        if id.has_event_from(&objects_guard) {
            let mut msgs = Vec::new();
            if let Err(e) = objects_sub.drain(|m| msgs.push(*m)) {
                d.errors += 1;
                d.note_error(e.to_string());
            }
            for m in msgs {
                match check_object_poses(&m, &d.scn.names) {
                    Ok(poses) => {
                        for (o, p) in poses {
                            d.measured.objects[o] = rest_on_table(&p);
                        }
                        d.objects_in.accept();
                        d.newest_stamp_ns = d.newest_stamp_ns.max(m.header.stamp_ns);
                        changed = true;
                    }
                    Err(e) => {
                        d.objects_in.meter.reject();
                        d.note_rejection(services::OBJECT_POSES, e);
                    }
                }
            }
        }
        if id.has_event_from(&posture_guard) {
            let mut msgs = Vec::new();
            if let Err(e) = posture_sub.drain(|m| msgs.push(*m)) {
                d.errors += 1;
                d.note_error(e.to_string());
            }
            for m in msgs {
                match check_posture(&m, nq) {
                    Ok(q) => {
                        d.measured.human_q = d.project(q);
                        d.posture_in.accept();
                        d.newest_stamp_ns = d.newest_stamp_ns.max(m.header.stamp_ns);
                        changed = true;
                    }
                    Err(e) => {
                        d.posture_in.meter.reject();
                        d.note_rejection(services::HUMAN_POSTURE, e);
                    }
                }
            }
        }
        // The robot's executed goals and rejected targets (read at every wake-up; RobotState comes
        // at its own rate; the newest message's rejections are the adapter's current ones).
        let mut newly_done = Vec::new();
        let mut robot_msgs = Vec::new();
        if let Err(e) = robot_sub.drain(|m| robot_msgs.push(*m)) {
            d.errors += 1;
            d.note_error(e.to_string());
        }
        for m in robot_msgs {
            match check_robot_state(&m) {
                Ok((done, rejected)) => {
                    newly_done.extend(done);
                    d.starts.set_rejected(rejected);
                    if d.starts_exhausted && !d.starts.exhausted() {
                        d.starts_exhausted = false;
                    }
                }
                Err(e) => {
                    d.errors += 1;
                    d.note_rejection(services::ROBOT_STATE, e);
                }
            }
        }
        for id in newly_done {
            if d.goal_ids().any(|g| g == id) && d.done.insert(id) {
                eprintln!("tcc-solver: goal {id} executed by the robot; predicting without it from now on");
                changed = true;
            }
        }
        // Measurements are applied once per tick (the camera and the simulated robot together
        // send ~50 messages a second; each application re-evaluates both problems).
        d.measurement_pending = changed;
        if id.has_event_from(&tick) {
            if d.measurement_pending {
                d.measurement_pending = false;
                d.apply_measurement();
            }
            d.run_iterations();
            d.restart_if_rejected();
            let seq = prediction_pub.next_seq();
            let p = d.prediction(seq);
            let seq = goals_pub.next_seq();
            let g = d.goals(seq);
            if let Err(e) = prediction_pub.send(&p).and_then(|_| goals_pub.send(&g)) {
                d.errors += 1;
                d.note_error(e.to_string());
            }
        }
        if let Err(e) = status.serve(|rid| d.status(rid)) {
            d.errors += 1;
            d.note_error(e.to_string());
        }
        CallbackProgression::Continue
    });
    match result {
        Ok(r) => eprintln!("tcc-solver: stopping ({r:?}) after {} iterations", d.iterations),
        Err(e) => return Err(anyhow::anyhow!("WaitSet failed: {e:?}")),
    }
    drop((tick, objects_guard, posture_guard));
    Ok(())
}
