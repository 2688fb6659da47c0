//! `tcc-solver run`: the solver daemon. Subscribes ObjectPoses and HumanPosture and maps them onto
//! keyframe 0 (each measured posture projected onto the sensed keyframe's tasks, objects resting
//! on the table put on it); runs the anytime loop (each tick of `budget` runs iterations for most
//! of the tick, coupled and, for the expected gain, without intervention); publishes Prediction
//! and InterventionGoals; answers status queries. RobotState's executed goals mark interventions
//! done: from then on the published prediction is the no-intervention one (the objects where the
//! robot put them). A converged target that RobotState lists as rejected is not valid, and the
//! coupled solve starts again from the next initial guess (`starts`). Inputs older than
//! `max_input_age` (a WaitSet deadline per input topic) mark the status degraded and the goals not
//! valid. Bad input is logged once per kind, counted and dropped; the loop keeps serving. A
//! scenario that fails to load is reported in the status (degraded, with the error) and tried
//! again every 2 s (`load`). SIGINT/SIGTERM end the loop cleanly.
//!
//! One WaitSet: the three subscribers (the two inputs with their deadlines), the status service and
//! the tick; `solve` holds the solving, `publish` what is published.

mod input_stats;
mod load;
mod publish;
mod solve;
mod starts;

use std::collections::HashSet;
use std::path::Path;
use std::time::Duration;

use anyhow::Result;
use assist_ipc::{fired_from, receive_checked, DaemonCore, Ipc, Problems, TopicPublisher, TopicSubscriber};
use assist_msgs::services::{self, daemons};
use assist_msgs::{HumanPosture, InterventionGoals, ObjectPoses, Prediction, RobotState};
use assist_scenario::Scenario;
use assist_stats::Window;
use assist_tcc::solver::TccSolver;
use assist_tcc::state::KeyframeState;
use assist_wire::{check_object_poses, check_posture, check_robot_state};
use assist_world::rest_on_table;
use iceoryx2::prelude::*;

use input_stats::InputStats;
use load::{wait_for_scenario, Loaded};
use starts::Starts;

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
    /// The cell's object names (the order of ObjectPoses checks and goals).
    names: Vec<String>,
    coupled: TccSolver,
    none: TccSolver,
    /// Projects each measured posture onto the sensed keyframe's tasks.
    projector: TccSolver,
    measured: KeyframeState,
    objects_in: InputStats,
    posture_in: InputStats,
    robot_in: assist_ipc::InputMeter,
    iteration_ms: Window,
    iterations: u64,
    problems: Problems,
    newest_stamp_ns: u64,
    /// Coupled and reference solves have converged at least once.
    settled: [bool; 2],
    /// The last measured posture could not be projected onto the sensed keyframe's tasks.
    projection_failing: bool,
    /// The published solve's stall has been logged (until it recovers).
    stall_logged: bool,
    /// Goal ids the robot adapter reports executed (RobotState `done_goals`).
    done: HashSet<u64>,
    /// The coupled solve's starts and the targets the robot rejected.
    starts: Starts,
    /// Every start's target was rejected (logged once).
    starts_exhausted: bool,
    /// A measurement arrived since the last tick.
    measurement_pending: bool,
    opts: DaemonOptions,
}

/// The daemon's ports.
struct Ports {
    objects: TopicSubscriber<ObjectPoses>,
    posture: TopicSubscriber<HumanPosture>,
    robot: TopicSubscriber<RobotState>,
    prediction: TopicPublisher<Prediction>,
    goals: TopicPublisher<InterventionGoals>,
}

impl Ports {
    fn new(node: &Node<Ipc>) -> Result<Self> {
        Ok(Self {
            objects: TopicSubscriber::new(node, services::OBJECT_POSES)?,
            posture: TopicSubscriber::new(node, services::HUMAN_POSTURE)?,
            robot: TopicSubscriber::new(node, services::ROBOT_STATE)?,
            prediction: TopicPublisher::new(node, services::PREDICTION)?,
            goals: TopicPublisher::new(node, services::INTERVENTION_GOALS)?,
        })
    }
}

/// Runs the daemon until SIGINT/SIGTERM.
pub fn run(calibration: &Path, scenario: &Path, opts: DaemonOptions) -> Result<()> {
    let core = DaemonCore::new(daemons::TCC_SOLVER)?;
    let mut problems = Problems::new(daemons::TCC_SOLVER);
    let Some(loaded) = wait_for_scenario(&core, &mut problems, calibration, scenario)? else {
        problems.log("stopping before the scenario loaded");
        return Ok(());
    };
    let mut d = Daemon::new(loaded, problems, opts);
    let ports = Ports::new(&core.node)?;
    let waitset = core.waitset()?;
    // Each input with a deadline: a topic silent for longer than the allowed age wakes the loop,
    // which logs it (once per silence) and reports the status degraded.
    let g_objects = waitset.attach_deadline(&ports.objects.listener, opts.max_input_age)?;
    let g_posture = waitset.attach_deadline(&ports.posture.listener, opts.max_input_age)?;
    let _robot = waitset.attach_notification(&ports.robot.listener)?;
    let _status = waitset.attach_notification(&core.status.listener)?;
    let g_tick = waitset.attach_interval(opts.budget)?;
    // What the topics' history holds arrives without a notification: read it once.
    d.on_objects(&ports.objects);
    d.on_posture(&ports.posture);
    let mut fired = Vec::new();
    while core.wait(&waitset, None, &mut fired)? {
        for id in &fired {
            if id.has_missed_deadline(&g_objects) {
                d.objects_in.missed_deadline(&d.problems, opts.max_input_age);
            }
            if id.has_missed_deadline(&g_posture) {
                d.posture_in.missed_deadline(&d.problems, opts.max_input_age);
            }
            if id.has_event_from(&g_objects) {
                d.on_objects(&ports.objects);
            }
            if id.has_event_from(&g_posture) {
                d.on_posture(&ports.posture);
            }
        }
        // The robot's executed goals and rejected targets (read at every wake-up; RobotState comes
        // at its own rate; the newest message's rejections are the adapter's current ones).
        d.on_robot(&ports.robot);
        if fired_from(&fired, &g_tick) {
            d.on_tick(&ports);
        }
        let served = core.answer_status(&d, |d| &d.problems, Daemon::status);
        d.problems.count("status", served);
    }
    d.problems
        .log(format_args!("stopping after {} iterations", d.iterations));
    Ok(())
}

impl Daemon {
    fn new(l: Loaded, problems: Problems, opts: DaemonOptions) -> Self {
        problems.log(format_args!(
            "scenario {} ({} keyframes, {} unknowns)",
            l.scn.spec.name,
            l.coupled.problem().graph.len(),
            l.coupled.problem().layout.n()
        ));
        let starts = Starts::new(&l.scn, &l.coupled);
        Self {
            names: l.scn.world.object_names(),
            scn: l.scn,
            coupled: l.coupled,
            none: l.none,
            projector: l.projector,
            measured: l.measured,
            objects_in: InputStats::new(services::OBJECT_POSES),
            posture_in: InputStats::new(services::HUMAN_POSTURE),
            robot_in: assist_ipc::InputMeter::new(services::ROBOT_STATE),
            iteration_ms: Window::new(2000),
            iterations: 0,
            problems,
            newest_stamp_ns: 0,
            settled: [false; 2],
            projection_failing: false,
            stall_logged: false,
            done: HashSet::new(),
            starts,
            starts_exhausted: false,
            measurement_pending: false,
            opts,
        }
    }

    fn on_objects(&mut self, sub: &TopicSubscriber<ObjectPoses>) {
        let (names, measured, newest) = (&self.names, &mut self.measured, &mut self.newest_stamp_ns);
        let n = receive_checked(
            sub,
            services::OBJECT_POSES,
            &mut self.objects_in.meter,
            &mut self.problems,
            |m| check_object_poses(m, names).map(|poses| Some((poses, m.header.stamp_ns))),
            |(poses, stamp_ns)| {
                for (o, p) in poses {
                    measured.objects[o] = rest_on_table(&p);
                }
                *newest = (*newest).max(stamp_ns);
            },
        );
        if n > 0 {
            self.objects_in.silent = false;
            self.measurement_pending = true;
        }
    }

    fn on_posture(&mut self, sub: &TopicSubscriber<HumanPosture>) {
        let nq = self.scn.world.subject.model.nq();
        let mut postures = Vec::new();
        let n = receive_checked(
            sub,
            services::HUMAN_POSTURE,
            &mut self.posture_in.meter,
            &mut self.problems,
            |m| check_posture(m, nq).map(|q| Some((q, m.header.stamp_ns))),
            |p| postures.push(p),
        );
        for (q, stamp_ns) in postures {
            self.measured.human_q = self.project(q);
            self.newest_stamp_ns = self.newest_stamp_ns.max(stamp_ns);
        }
        if n > 0 {
            self.posture_in.silent = false;
            self.measurement_pending = true;
        }
    }

    fn on_robot(&mut self, sub: &TopicSubscriber<RobotState>) {
        let mut newly_done = Vec::new();
        let (starts, exhausted) = (&mut self.starts, &mut self.starts_exhausted);
        let rejected_before = self.robot_in.rejected;
        receive_checked(
            sub,
            services::ROBOT_STATE,
            &mut self.robot_in,
            &mut self.problems,
            |m| check_robot_state(m).map(Some),
            |(done, rejected)| {
                newly_done.extend(done);
                starts.set_rejected(rejected);
                if *exhausted && !starts.exhausted() {
                    *exhausted = false;
                }
            },
        );
        // A bad RobotState is an error of the robot adapter, not only a rejected input.
        self.problems.errors += self.robot_in.rejected - rejected_before;
        for id in newly_done {
            if self.goal_ids().any(|g| g == id) && self.done.insert(id) {
                self.problems.log(format_args!(
                    "goal {id} executed by the robot; predicting without it from now on"
                ));
                self.measurement_pending = true;
            }
        }
    }

    /// One tick of the anytime loop: the measurements applied (once per tick: the camera and the
    /// simulated robot together send ~50 messages a second, and each application re-evaluates both
    /// problems), iterations, another start if the robot rejected the target, and the prediction
    /// and goals published.
    fn on_tick(&mut self, ports: &Ports) {
        if self.measurement_pending {
            self.measurement_pending = false;
            self.apply_measurement();
        }
        self.run_iterations();
        self.restart_if_rejected();
        let p = self.prediction(ports.prediction.next_seq());
        let g = self.goals(ports.goals.next_seq());
        if let Err(e) = ports.prediction.send(&p).and_then(|_| ports.goals.send(&g)) {
            self.problems.error("publish", e.to_string());
        }
    }
}
