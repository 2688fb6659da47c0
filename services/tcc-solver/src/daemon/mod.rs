//! `tcc-solver run`: the solver daemon, event-driven. Subscribes ObjectPoses and HumanPosture
//! (each refused when its acquisition stamp is older than `max_input_age` or in the future) and
//! maps them onto keyframe 0 (each measured posture projected onto the sensed keyframe's tasks,
//! one iteration at a time between the solves' iterations, objects resting on the table put on
//! it); a measurement enters both solves (coupled and, for the
//! expected gain, without intervention) before their next iteration. The solves iterate while they
//! need to, within a share of a core (`cpu_share`); Prediction and InterventionGoals, carrying the
//! stamps of the measurements they used, are published as soon as the published solve has iterated
//! on a new measurement, and otherwise whenever they changed, together at most at `max_rate_hz`
//! (`budget`: a change never takes the token a measurement's publication needs). Goals are
//! valid only while those measurements are fresh by their stamps and the
//! solve meets its tolerances. RobotState's executed goals mark interventions done: from then on the
//! published prediction is the no-intervention one (the objects where the robot put them). A
//! converged target that RobotState lists as rejected is not valid, and the coupled solve starts
//! again from the next initial guess (`starts`). An input silent for `max_input_age` (a WaitSet
//! deadline per input topic) is logged. Bad input is logged once per kind, counted and dropped; the
//! loop keeps serving. A scenario that fails to load is reported in the status (degraded, with the
//! error) and tried again every 2 s (`load`). SIGINT/SIGTERM end the loop cleanly.
//!
//! One WaitSet: the three subscribers (the two inputs with their deadlines), the status service,
//! and the next iteration or publication as its timeout; `inputs` holds what is received,
//! `project` the postures' projection, `solve` the solving, `publish` what is published.

mod belief;
mod budget;
mod input_stats;
mod inputs;
mod load;
mod project;
mod publish;
mod solve;
mod starts;
mod switch;

use std::collections::HashSet;
use std::path::Path;
use std::time::{Duration, Instant};

use anyhow::Result;
use assist_ipc::{fired_from, DaemonCore, Ipc, Problems, TopicPublisher, TopicSubscriber};
use assist_msgs::services::{self, daemons};
use assist_msgs::{HumanPosture, InputStamps, InterventionGoals, ObjectPoses, Prediction, RobotState};
use assist_scenario::Scenario;
use assist_stats::Window;
use assist_tcc::solver::TccSolver;
use assist_tcc::state::KeyframeState;
use iceoryx2::prelude::*;

use input_stats::InputStats;
use load::{wait_for_scenario, Loaded};
use project::Projection;
use starts::Starts;
use switch::goal_ids;

/// Iterations allowed for projecting one measured posture onto the sensed keyframe's tasks.
const PROJECTION_ITERATIONS: usize = 40;

/// Options of the daemon.
#[derive(Debug, Clone, Copy)]
pub struct DaemonOptions {
    /// Inputs acquired longer ago than this (by their stamps) are refused, and mark the status
    /// degraded and the goals not valid.
    pub max_input_age: Duration,
    /// Share of a core the iterations may take while a solve needs them (0.05..=1): after each
    /// iteration the loop idles for as long as the rest of the share.
    pub cpu_share: f64,
    /// Every publication of prediction and goals (on a new measurement or a change) within a token
    /// bucket of this rate, Hz, holding two (`budget`).
    pub max_rate_hz: f64,
}

impl Default for DaemonOptions {
    fn default() -> Self {
        Self {
            max_input_age: Duration::from_secs(1),
            cpu_share: 0.8,
            max_rate_hz: 100.0,
        }
    }
}

/// The daemon's state between wake-ups.
struct Daemon {
    /// The scenario solved now: the file's, or its copy weighted or pruned by the branch belief.
    scn: Scenario,
    /// The branch belief of a tree scenario ([`belief`]).
    belief: Option<belief::BeliefTrack>,
    /// Goal id of each intervention of `scn` (from the file's keyframes: stable across prunings).
    goal_ids: Vec<u64>,
    /// The keyframe of each in the file's scenario.
    goal_keyframes: Vec<usize>,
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
    /// The stamps of the newest measurements (carried by what is published).
    inputs: InputStamps,
    /// The prediction or the goals changed since they were last published.
    dirty: bool,
    /// Not before then: the next iteration (the CPU share).
    next_iteration: Instant,
    /// The publication rate limit.
    budget: budget::PublishBudget,
    /// Iterations done, for sharing them between the two solves.
    turns: u64,
    /// Coupled and reference solves have converged at least once.
    settled: [bool; 2],
    /// The measured posture being projected onto the sensed keyframe's tasks ([`project`]).
    projection: Option<Projection>,
    /// The projection takes the next iteration (it and the solves take turns).
    projection_turn: bool,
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
    /// A measurement arrived since the last iteration.
    measurement_pending: bool,
    /// Where the newest measurement stands on its way out (see [`Fresh`]; not [`Daemon::fresh`],
    /// which judges the inputs' age).
    publishing: Fresh,
    opts: DaemonOptions,
}

/// The newest measurement on its way into what is published: a publication that carries the
/// result of the published solve's first iteration on it goes out at once, not at the rate limit
/// (which only paces the publications of iterations between measurements).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Fresh {
    /// Everything measured has been published.
    Published,
    /// Applied to the solves; the published solve has not iterated on it yet.
    Applied,
    /// The published solve iterated on it (or needed no iteration): publish now.
    Solved,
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
    let mut d = Daemon::new(loaded, problems, opts)?;
    let ports = Ports::new(&core.node)?;
    let waitset = core.waitset()?;
    // Each input with a deadline: a topic silent for longer than the allowed age wakes the loop,
    // which logs it (once per silence) and reports the status degraded.
    let g_objects = waitset.attach_deadline(&ports.objects.listener, opts.max_input_age)?;
    let g_posture = waitset.attach_deadline(&ports.posture.listener, opts.max_input_age)?;
    let g_robot = waitset.attach_notification(&ports.robot.listener)?;
    let _status = waitset.attach_notification(&core.status.listener)?;
    // What the topics' history holds arrives without a notification: read it once.
    d.on_objects(&ports.objects);
    d.on_posture(&ports.posture);
    d.on_robot(&ports.robot);
    let mut fired = Vec::new();
    while core.wait(&waitset, d.next_due(), &mut fired)? {
        for id in &fired {
            if id.has_missed_deadline(&g_objects) {
                d.on_silence(true, opts.max_input_age);
            }
            if id.has_missed_deadline(&g_posture) {
                d.on_silence(false, opts.max_input_age);
            }
            if id.has_event_from(&g_objects) {
                d.on_objects(&ports.objects);
            }
            if id.has_event_from(&g_posture) {
                d.on_posture(&ports.posture);
            }
        }
        if fired_from(&fired, &g_robot) {
            d.on_robot(&ports.robot);
        }
        d.advance(&ports);
        let served = core.answer_status(&d, |d| &d.problems, Daemon::status);
        d.problems.count("status", served);
    }
    if let Some(b) = &mut d.belief {
        b.finish(&mut d.problems);
    }
    d.problems
        .log(format_args!("stopping after {} iterations", d.iterations));
    Ok(())
}

impl Daemon {
    fn new(l: Loaded, problems: Problems, opts: DaemonOptions) -> Result<Self> {
        let (goal_ids, goal_keyframes) = goal_ids(&l.scn, &l.scn)?.into_iter().unzip();
        problems.log(format_args!(
            "scenario {} ({} keyframes, {} unknowns)",
            l.scn.spec.name,
            l.coupled.problem().graph.len(),
            l.coupled.problem().layout.n()
        ));
        let starts = Starts::new(&l.scn, &l.coupled, l.initial);
        Ok(Self {
            names: l.scn.world.object_names(),
            goal_ids,
            goal_keyframes,
            belief: l.belief,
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
            inputs: InputStamps::default(),
            dirty: true,
            next_iteration: Instant::now(),
            budget: budget::PublishBudget::new(opts.max_rate_hz, Instant::now()),
            turns: 0,
            settled: [false; 2],
            projection: None,
            projection_turn: true,
            projection_failing: false,
            stall_logged: false,
            done: HashSet::new(),
            starts,
            starts_exhausted: false,
            measurement_pending: false,
            publishing: Fresh::Published,
            opts,
        })
    }

    /// What the loop does after each wake-up: the measurements that arrived enter (both solves,
    /// at once: the next iteration starts from them), one iteration when the CPU share allows (of
    /// a posture's projection or of a solve, taking turns; a measurement that just entered is
    /// iterated on first), another start if the robot rejected the target, and the prediction and
    /// the goals published when they changed and the rate allows.
    fn advance(&mut self, ports: &Ports) {
        let project = self.projection.is_some()
            && !self.measurement_pending
            && (self.projection_turn || !self.working())
            && Instant::now() >= self.next_iteration;
        if project {
            let t = Instant::now();
            self.project_step();
            self.projection_turn = false;
            self.share_cpu(t.elapsed());
        }
        self.follow_belief();
        if self.measurement_pending {
            self.measurement_pending = false;
            self.apply_measurement();
            self.dirty = true;
            self.publishing = Fresh::Applied;
        }
        self.observe_solves();
        if self.working() && Instant::now() >= self.next_iteration {
            let (t, published_iterations) = (Instant::now(), self.iterations);
            self.dirty |= self.iterate_next();
            if self.publishing == Fresh::Applied && self.iterations > published_iterations {
                self.publishing = Fresh::Solved;
            }
            self.projection_turn = true;
            self.share_cpu(t.elapsed());
        }
        self.dirty |= self.restart_if_rejected();
        // Nothing is published before both inputs have been measured: stamps of 0 would say
        // nothing about the data's age.
        if self.publishing == Fresh::Applied && !self.needs(self.published()) {
            self.publishing = Fresh::Solved;
        }
        let measured = self.inputs.objects_stamp_ns > 0 && self.inputs.posture_stamp_ns > 0;
        let now = Instant::now();
        if self.dirty && measured && self.budget.ready_at(self.cause(), now) <= now {
            self.dirty = false;
            self.publishing = Fresh::Published;
            self.budget.take(now);
            self.publish(ports);
        }
    }

    /// What the pending publication is for.
    fn cause(&self) -> budget::Cause {
        if self.publishing == Fresh::Solved {
            budget::Cause::Measurement
        } else {
            budget::Cause::Change
        }
    }

    /// When the loop has something to do without an event: the next iteration while a solve needs
    /// one, the next publication while one is pending; else nothing (it waits for events).
    fn next_due(&self) -> Option<Instant> {
        let iterate = (self.working() || self.projection.is_some()).then_some(self.next_iteration);
        let measured = self.inputs.objects_stamp_ns > 0 && self.inputs.posture_stamp_ns > 0;
        let publish = (self.dirty && measured).then(|| self.budget.ready_at(self.cause(), Instant::now()));
        iterate.into_iter().chain(publish).min()
    }

    /// After an iteration that took `spent`: the next one not before the loop has idled for as
    /// long again as the CPU share leaves to others (at once at a share of 1).
    fn share_cpu(&mut self, spent: Duration) {
        let share = self.opts.cpu_share.clamp(0.05, 1.0);
        self.next_iteration = Instant::now() + spent.mul_f64((1.0 - share) / share);
    }

    /// Inputs acquired longer ago are refused, ns.
    fn max_age_ns(&self) -> u64 {
        self.opts.max_input_age.as_nanos() as u64
    }
}
