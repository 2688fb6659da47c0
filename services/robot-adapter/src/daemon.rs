//! `robot-adapter run`: the daemon. Subscribes InterventionGoals, ObjectPoses, Prediction and
//! HumanPosture (the person, for separation monitoring and the watchdog);
//! plans and executes goals through its driver: the simulated robot
//! ([`assist_robot::driver::SimDriver`]) or the arms' ROS 2 controllers
//! ([`assist_ros2::Ros2Driver`], `--driver ros2`: bad feedback is counted in the status);
//! publishes each RobotCommand as it starts, RobotState at `state_rate_hz`, and (simulation) the
//! poses of the objects it moved on ObjectPoses, so that the solver sees the result; halts on the
//! e-stop event service (`assist/estop`: id 1 halt, 2 release; halt wins if both are pending).
//! The e-stop is latched ([`EstopLatch`]): a halt writes the latch, a latch found at start halts,
//! and a release takes effect only once `assistctl estop --release` has removed the latch.
//! Starts and ends of motions go to the journal before they take effect ([`crate::journal`]).
//! Until perception reports an object, the cell's initial pose is assumed (as the solver does).
//! Malformed messages are logged once per kind, counted, and dropped. SIGINT/SIGTERM stop it.
//!
//! One WaitSet: the three subscribers, the e-stop, the status service, the control tick (a
//! timerfd: `tick` while the robot moves, plans or has goals waiting, RobotState's period while it
//! is idle or halted) and the planner thread's outcomes. Plans run on that thread ([`PlannerThread`]): no
//! plan delays the e-stop, the control cycle or the status.

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use anyhow::Result;
use assist_ipc::{
    fired_from, now_ns, receive_checked, DaemonCore, Domain, EstopLatch, EventListener, ExternalFd,
    InputMeter, Ipc, PeriodicTimer, Problems, TopicPublisher, TopicSubscriber,
};
use assist_msgs::services::{self, daemons};
use assist_msgs::{
    robot_mode, HumanPosture, InterventionGoals, ObjectPoses, Prediction, RobotCommand, RobotState,
    MAX_ROBOT_JOINTS,
};
use assist_robot::driver::{Driver, SimDriver};
use assist_robot::{Planner, PlannerConfig};
use assist_wire::{check_goals, check_object_poses, check_posture, check_prediction, check_stamp};
use assist_world::World;
use iceoryx2::prelude::*;

use crate::adapter::Adapter;
use crate::journal::Journal;
use crate::messages::{command_msg, moved_objects_msg, state_msg};
use crate::planner_thread::PlannerThread;

/// Which robot the daemon drives.
#[derive(Debug, Clone, PartialEq)]
pub enum DriverChoice {
    /// The simulated robot (it also moves the simulated objects).
    Sim,
    /// The arms' ROS 2 joint trajectory controllers, configured by this file.
    Ros2(PathBuf),
}

/// Options of the daemon.
#[derive(Debug, Clone)]
pub struct AdapterOptions {
    /// The robot driven.
    pub driver: DriverChoice,
    /// Control tick: the driver is advanced this often.
    pub tick: Duration,
    /// RobotState (and simulated object poses) publication rate, Hz.
    pub state_rate_hz: f64,
    /// Publish the poses of objects the simulated robot moved on ObjectPoses.
    pub publish_object_poses: bool,
    /// The executed-goal journal ([`crate::journal`]); none: a restart forgets what was done.
    pub journal: Option<PathBuf>,
    /// Goals, predictions and object poses acquired longer ago than this (by their stamps) are
    /// refused: stale input means no motion.
    pub max_input_age: Duration,
    /// The watchdog's deadline: a motion is aborted when a control cycle comes this late or the
    /// person's posture gets this old; no motion starts with an older posture.
    pub deadline: Duration,
}

/// The daemon's ports.
struct Ports {
    goals: TopicSubscriber<InterventionGoals>,
    objects: TopicSubscriber<ObjectPoses>,
    prediction: TopicSubscriber<Prediction>,
    posture: TopicSubscriber<HumanPosture>,
    estop: EventListener,
    commands: TopicPublisher<RobotCommand>,
    state: TopicPublisher<RobotState>,
    moved: Option<TopicPublisher<ObjectPoses>>,
}

impl Ports {
    fn new(node: &Node<Ipc>, publish_object_poses: bool) -> Result<Self> {
        Ok(Self {
            goals: TopicSubscriber::new(node, services::INTERVENTION_GOALS)?,
            objects: TopicSubscriber::new(node, services::OBJECT_POSES)?,
            prediction: TopicSubscriber::new(node, services::PREDICTION)?,
            posture: TopicSubscriber::new(node, services::HUMAN_POSTURE)?,
            estop: EventListener::new(node, services::ESTOP)?,
            commands: TopicPublisher::new(node, services::ROBOT_COMMAND)?,
            state: TopicPublisher::new(node, services::ROBOT_STATE)?,
            moved: if publish_object_poses {
                Some(TopicPublisher::new(node, services::OBJECT_POSES)?)
            } else {
                None
            },
        })
    }
}

/// The daemon's state between wake-ups.
struct State {
    adapter: Adapter<Box<dyn Driver>>,
    names: Vec<String>,
    /// The persistent e-stop, and whether it is set.
    latch: EstopLatch,
    latched: bool,
    /// Executed goals in the order they were seen (the journal's first, in id order).
    done: Vec<u64>,
    goals_in: InputMeter,
    objects_in: InputMeter,
    prediction_in: InputMeter,
    posture_in: InputMeter,
    problems: Problems,
    started: Instant,
    next_state: Instant,
    state_period: Duration,
    /// Inputs acquired longer ago are refused, ns.
    max_age_ns: u64,
    /// Control cycles so far (RobotState's source sequence number).
    cycles: u64,
    log: Vec<String>,
}

/// Runs the daemon until SIGINT/SIGTERM: the cell of scenario file `scenario`, the planner
/// configuration `config`.
pub fn run(calibration: &Path, scenario: &Path, config: &Path, opts: AdapterOptions) -> Result<()> {
    let world = World::load(scenario, calibration)?;
    let planner = Planner::from_world(&world, PlannerConfig::from_file(config)?)?;
    let nq = planner.robot.model.nq();
    anyhow::ensure!(
        nq <= MAX_ROBOT_JOINTS,
        "the robot has {nq} joints, RobotState carries {MAX_ROBOT_JOINTS}"
    );
    let core = DaemonCore::new(daemons::ROBOT_ADAPTER)?;
    let mut d = State::new(&world, planner, &opts)?;
    let name = scenario
        .file_stem()
        .map_or_else(String::new, |s| s.to_string_lossy().into_owned());
    d.problems.log(format_args!("scenario {name} (its cell)"));
    let ports = Ports::new(&core.node, opts.publish_object_poses)?;
    let planner_thread = PlannerThread::spawn(d.adapter.planner().clone())?;
    let mut tick = PeriodicTimer::new(opts.tick)?;
    let (tick_fd, planned_fd) = (
        ExternalFd::of(&tick)?,
        ExternalFd::of(planner_thread.wake_source())?,
    );
    let waitset = core.waitset()?;
    let attach = |l| waitset.attach_notification(l);
    let (g_goals, g_objects) = (attach(&ports.goals.listener)?, attach(&ports.objects.listener)?);
    let (g_prediction, g_estop) = (
        attach(&ports.prediction.listener)?,
        attach(&ports.estop.listener)?,
    );
    let g_posture = attach(&ports.posture.listener)?;
    let _status = attach(&core.status.listener)?;
    let g_tick = waitset.attach_notification(&tick_fd)?;
    let g_planned = waitset.attach_notification(&planned_fd)?;
    // What the topics' history holds arrives without a notification: read it once.
    d.on_inputs(&ports, [true; 4]);
    let mut fired = Vec::new();
    while core.wait(&waitset, None, &mut fired)? {
        // The e-stop first (a halt that arrived wins over a start in the same wake-up), then the
        // inputs, then the control tick.
        if fired_from(&fired, &g_estop) {
            d.on_estop(&ports);
        }
        d.on_inputs(
            &ports,
            [&g_posture, &g_objects, &g_prediction, &g_goals].map(|g| fired_from(&fired, g)),
        );
        if fired_from(&fired, &g_planned) {
            d.on_planned(&ports, &planner_thread);
        }
        if fired_from(&fired, &g_tick) && tick.take() > 0 {
            d.on_tick(&ports, &planner_thread);
        }
        let period = d.tick_period(opts.tick);
        if tick.period() != period {
            if let Err(e) = tick.set_period(period) {
                d.problems.error("control tick", e.to_string());
            }
        }
        d.flush_log();
        let served = core.answer_status(&d, |d| &d.problems, State::status);
        d.problems.count("status", served);
    }
    d.problems.log("stopping");
    Ok(())
}

impl State {
    fn new(world: &World, planner: Planner, opts: &AdapterOptions) -> Result<Self> {
        let names = world.object_names();
        let driver: Box<dyn Driver> = match &opts.driver {
            DriverChoice::Sim => Box::new(SimDriver::new(planner.robot.clone(), names.len())),
            DriverChoice::Ros2(path) => {
                let config = assist_ros2::Ros2Config::from_file(path)?;
                Box::new(assist_ros2::Ros2Driver::new(planner.robot.clone(), &config)?)
            }
        };
        let mut adapter = Adapter::new(planner, driver, names.clone(), world.subject.model.clone());
        for (o, p) in world.object_poses().iter().enumerate() {
            adapter.observe_object(o, p);
        }
        adapter.set_deadline(opts.deadline.as_secs_f64());
        let problems = Problems::new(daemons::ROBOT_ADAPTER);
        let mut log = Vec::new();
        if let Some(path) = &opts.journal {
            let opened = Journal::open(path)?;
            for p in &opened.problems {
                problems.log(format_args!("journal: {p}"));
            }
            if !opened.ended.is_empty() {
                problems.log(format_args!(
                    "{} goal(s) already ended (journal {})",
                    opened.ended.len(),
                    path.display()
                ));
            }
            adapter.use_journal(opened, &mut log);
        }
        let latch = EstopLatch::of(&Domain::from_env()?);
        let latched = latch.is_set();
        if latched {
            adapter.halt(&mut log);
            log.push(format!(
                "the e-stop is latched ({}: {}): halted until `assistctl estop --release`",
                latch.path().display(),
                latch.reason().unwrap_or_default()
            ));
        }
        let mut done: Vec<u64> = adapter.executed().iter().copied().collect();
        done.sort_unstable();
        Ok(Self {
            adapter,
            names,
            latch,
            latched,
            done,
            goals_in: InputMeter::new(services::INTERVENTION_GOALS),
            objects_in: InputMeter::new(services::OBJECT_POSES),
            prediction_in: InputMeter::new(services::PREDICTION),
            posture_in: InputMeter::new(services::HUMAN_POSTURE),
            problems,
            started: Instant::now(),
            next_state: Instant::now(),
            state_period: Duration::from_secs_f64(1.0 / opts.state_rate_hz.max(0.1)),
            max_age_ns: opts.max_input_age.as_nanos() as u64,
            cycles: 0,
            log,
        })
    }

    fn now_s(&self) -> f64 {
        self.started.elapsed().as_secs_f64()
    }

    fn on_estop(&mut self, ports: &Ports) {
        let ids = match ports.estop.drain() {
            Ok(ids) => ids,
            Err(e) => {
                // The e-stop cannot be read: halt (a release must be read to take effect).
                self.problems
                    .error("estop", format!("reading the e-stop failed ({e}): halting"));
                self.adapter.halt(&mut self.log);
                return;
            }
        };
        if ids.contains(&services::ESTOP_HALT) {
            self.halt("the e-stop event");
        } else if ids.contains(&services::ESTOP_RELEASE) {
            self.release();
        }
    }

    /// Halts and latches the e-stop (`why` goes to the latch's history).
    fn halt(&mut self, why: &str) {
        self.adapter.halt(&mut self.log);
        self.latched = true;
        if let Err(e) = self
            .latch
            .set(&format!("robot-adapter pid {} ({why})", std::process::id()))
        {
            // Halted all the same; a restart would not know.
            self.problems
                .error("latch", format!("the e-stop latch cannot be written: {e}"));
        }
    }

    /// A release event: effective only when the latch was released on purpose (`assistctl estop
    /// --release` removes it first).
    fn release(&mut self) {
        if self.latch.is_set() {
            self.problems.error(
                "release",
                format!(
                    "e-stop release refused: the latch {} is set (release it with `assistctl estop --release`)",
                    self.latch.path().display()
                ),
            );
            return;
        }
        self.latched = false;
        self.adapter.release(&mut self.log);
        let by = self.latch.last_event().unwrap_or_else(|| "?".into());
        self.log.push(format!("e-stop released ({by})"));
    }

    /// The inputs whose notification fired (HumanPosture, ObjectPoses, Prediction,
    /// InterventionGoals).
    fn on_inputs(&mut self, ports: &Ports, [posture, objects, prediction, goals]: [bool; 4]) {
        if posture {
            self.on_posture(ports);
        }
        if objects {
            self.on_objects(ports);
        }
        if prediction {
            self.on_prediction(ports);
        }
        if goals {
            self.on_goals(ports);
        }
    }

    fn on_objects(&mut self, ports: &Ports) {
        let (own_pid, max_age) = (std::process::id(), self.max_age_ns);
        let (names, adapter) = (&self.names, &mut self.adapter);
        receive_checked(
            &ports.objects,
            services::OBJECT_POSES,
            &mut self.objects_in,
            &mut self.problems,
            // Our own simulated poses come back on the same topic: skipped.
            |m| {
                if m.source_pid == own_pid {
                    return Ok(None);
                }
                check_stamp("ObjectPoses", &m.header, now_ns(), max_age)?;
                check_object_poses(m, names).map(Some)
            },
            |_, poses| poses.iter().for_each(|(o, p)| adapter.observe_object(*o, p)),
        );
    }

    fn on_posture(&mut self, ports: &Ports) {
        let (max_age, now_s) = (self.max_age_ns, self.now_s());
        let (nq, adapter) = (self.adapter.human_nq(), &mut self.adapter);
        receive_checked(
            &ports.posture,
            services::HUMAN_POSTURE,
            &mut self.posture_in,
            &mut self.problems,
            |m| {
                let now = now_ns();
                check_stamp("HumanPosture", &m.header, now, max_age)?;
                let age_s = now.saturating_sub(m.header.stamp_ns) as f64 * 1e-9;
                check_posture(m, nq).map(|q| Some((q, now_s - age_s)))
            },
            |_, (q, acquired_s)| adapter.on_posture(&q, acquired_s),
        );
    }

    fn on_prediction(&mut self, ports: &Ports) {
        let max_age = self.max_age_ns;
        let (nq, adapter) = (self.adapter.human_nq(), &mut self.adapter);
        receive_checked(
            &ports.prediction,
            services::PREDICTION,
            &mut self.prediction_in,
            &mut self.problems,
            |m| {
                check_stamp("Prediction", &m.header, now_ns(), max_age)?;
                check_prediction(m, nq).map(Some)
            },
            // Checked in place, copied once: into the adapter's own prediction.
            |m, ()| adapter.on_prediction(m),
        );
    }

    fn on_goals(&mut self, ports: &Ports) {
        let max_age = self.max_age_ns;
        let now_s = self.now_s();
        let (names, adapter, log) = (&self.names, &mut self.adapter, &mut self.log);
        receive_checked(
            &ports.goals,
            services::INTERVENTION_GOALS,
            &mut self.goals_in,
            &mut self.problems,
            |m| {
                check_stamp("InterventionGoals", &m.header, now_ns(), max_age)?;
                check_goals(m, names).map(Some)
            },
            |_, goals| adapter.on_goals(goals, now_s, log),
        );
    }

    /// The control tick: the driver advanced, the next goal's plan handed to the planner thread,
    /// the executed goals journaled; RobotState and the moved objects at their rate.
    fn on_tick(&mut self, ports: &Ports, planner: &PlannerThread) {
        self.cycles += 1;
        let (ev, job) = self.adapter.step_deferred(self.now_s());
        self.log.extend(ev.log);
        for p in self.adapter.driver.take_problems() {
            self.problems.error("driver", p);
        }
        if let Some(job) = job {
            if let Err(e) = planner.submit(job) {
                // The goal stays "being planned": no motion until a restart.
                self.problems.error("planner", format!("{e:#}: no motion"));
            }
        }
        if self.adapter.executed().len() != self.done.len() {
            self.note_executed();
        }
        if Instant::now() >= self.next_state {
            self.next_state += self.state_period;
            self.publish_state(ports);
        }
    }

    /// The control tick's period: `control` while the robot moves, plans or has goals waiting;
    /// otherwise RobotState's period (nothing to advance: the idle daemon wakes only to publish).
    fn tick_period(&self, control: Duration) -> Duration {
        if self.adapter.busy() {
            control
        } else {
            self.state_period.max(control)
        }
    }

    /// Plans that came back: a started command is published.
    fn on_planned(&mut self, ports: &Ports, planner: &PlannerThread) {
        for outcome in planner.take_outcomes() {
            let ev = self.adapter.on_planned(outcome, self.now_s());
            self.log.extend(ev.log);
            if self.adapter.executed().len() != self.done.len() {
                self.note_executed();
            }
            if let Some((cmd, object, target)) = ev.started {
                let sent = ports
                    .commands
                    .publish(|m| command_msg(m, &cmd, &object, &target, ports.commands.next_seq()));
                self.problems.count("publish", sent);
            }
        }
    }

    /// The goals executed, found met or aborted since the last call, for RobotState.
    fn note_executed(&mut self) {
        let mut new: Vec<u64> = self
            .adapter
            .executed()
            .iter()
            .filter(|id| !self.done.contains(id))
            .copied()
            .collect();
        new.sort_unstable();
        self.done.extend(new);
    }

    fn publish_state(&mut self, ports: &Ports) {
        let (adapter, done, cycles) = (&self.adapter, &self.done, self.cycles);
        let mut sent = ports
            .state
            .publish(|st| state_msg(st, adapter, done, ports.state.next_seq(), cycles));
        if let Some(out) = &ports.moved {
            let moved = self.adapter.moved_objects();
            if !moved.is_empty() {
                let names = &self.names;
                sent = sent.and(out.publish(|m| moved_objects_msg(m, names, &moved, out.next_seq())));
            }
        }
        self.problems.count("publish", sent);
    }

    fn flush_log(&mut self) {
        for line in self.log.drain(..) {
            self.problems.log(line);
        }
        if !self.adapter.last_error.is_empty() {
            self.problems.last_error = std::mem::take(&mut self.adapter.last_error);
        }
    }
}

impl State {
    /// The daemon's part of its status (the skeleton fills pid, uptime, errors and the last
    /// error).
    fn status(&self, st: &mut assist_msgs::DaemonStatus) {
        st.n_inputs = 4;
        st.inputs[0] = self.goals_in.status();
        st.inputs[1] = self.objects_in.status();
        st.inputs[2] = self.prediction_in.status();
        st.inputs[3] = self.posture_in.status();
        st.robot = self.adapter.status_at(self.now_s());
        st.robot.estop_latched = u32::from(self.latched);
        st.degraded = u32::from(st.robot.mode == robot_mode::HALTED);
    }
}
