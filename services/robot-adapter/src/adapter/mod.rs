//! The adapter's logic without IPC: which goals to execute, in which order, and what happens to
//! each. One motion runs at a time (the planner checks the moving arm against the other one
//! standing still).
//!
//! A valid goal is queued unless its id was already executed (or found already satisfied), it is
//! being executed, or it was rejected for the same target ([`same_target`]) in the same world (no
//! object moved since by [`SAME_TARGET_M`] or more); such rejected targets are listed in
//! RobotState, for the solver to look for another intervention. A newer goal
//! for an object replaces the queued one (preemption) until it starts; a started motion is never
//! interrupted except by the e-stop, the watchdog and separation monitoring ([`monitor`]), and a
//! motion stopped before its end is aborted for good: every goal whose motion started is never
//! executed again (the [`Journal`] keeps this across restarts). No motion starts while the person
//! is unknown. Queued goals the solver stops sending expire after
//! [`GOAL_EXPIRY_S`]. A goal is planned as a [`PlanJob`] (`planning`): in [`Adapter::step`] itself,
//! or on a planner thread ([`Adapter::step_deferred`], [`Adapter::on_planned`]) so that no plan
//! delays the control cycle or the e-stop.

mod monitor;
mod planning;

use std::collections::{HashSet, VecDeque};

use assist_model::{Data, Model, Pose};
use assist_msgs::{motion, robot_mode, Prediction, RobotAdapterStatus, MAX_REJECTED_GOALS, SAME_TARGET_M};
use assist_robot::driver::{Driver, DriverMode};
use assist_robot::{Arm, ArmCommand, MotionKind, Planner, PlannerData};
use assist_stats::Window;
use assist_wire::{same_target, CheckedGoal};
pub use monitor::DEFAULT_DEADLINE_S;
pub use planning::{PlanJob, PlanOutcome};

use crate::journal::{Ending, Journal, Opened};

/// Rejections remembered (the oldest are forgotten first).
const REMEMBERED_REJECTIONS: usize = 64;
/// Queued goals not refreshed by the solver for this long are dropped, s.
pub const GOAL_EXPIRY_S: f64 = 2.0;
/// Command points are at least this far apart, s.
pub const COMMAND_DT_S: f64 = 0.02;

/// A goal's target the planner rejected, and where the objects were then.
#[derive(Debug, Clone)]
struct Rejected {
    id: u64,
    object: usize,
    target: Pose,
    world: Vec<Option<Pose>>,
}

#[derive(Debug, Clone)]
struct Queued {
    id: u64,
    object: usize,
    target: Pose,
    before_keyframe: String,
    arm: Arm,
    refreshed_s: f64,
}

/// What one [`Adapter::step`] did that the daemon must tell the world.
#[derive(Debug, Default)]
pub struct StepEvents {
    /// A command started (publish it): the command, the object's name and its planned final pose.
    pub started: Option<(ArmCommand, String, Pose)>,
    /// Log lines (first occurrence of each kind of problem, starts and ends of motions).
    pub log: Vec<String>,
}

/// The adapter: planner, driver, goal bookkeeping and counters.
pub struct Adapter<D: Driver> {
    planner: Planner,
    ws: PlannerData,
    /// The robot (simulated or real).
    pub driver: D,
    names: Vec<String>,
    human: Model,
    human_data: Data,
    objects: Vec<Option<Pose>>,
    prediction: Option<Box<Prediction>>,
    queue: VecDeque<Queued>,
    /// The goal being planned (its job's outcome is taken only while it is).
    planning: Option<planning::Planning>,
    /// Jobs handed out so far.
    jobs: u64,
    /// The running motion: goal id, object, arm.
    active: Option<(u64, usize, Arm)>,
    /// The person, the watchdog and separation monitoring.
    monitor: monitor::Monitor,
    /// Where starts and ends of motions are recorded before they take effect.
    journal: Option<Journal>,
    executed: HashSet<u64>,
    /// Rejected targets, oldest first.
    rejected: VecDeque<Rejected>,
    halted: bool,
    counters: RobotAdapterStatus,
    plan_ms: Window,
    /// The last rejection or error, for the status.
    pub last_error: String,
}

impl<D: Driver> Adapter<D> {
    /// Ids of the goals executed (or found already met): never executed again.
    pub fn executed(&self) -> &HashSet<u64> {
        &self.executed
    }

    /// Records starts and ends of motions in `opened` from now on; its ended goals are never
    /// executed again, and the object of a motion interrupted by a restart is forgotten until
    /// perception reports it again.
    pub fn use_journal(&mut self, opened: Opened, log: &mut Vec<String>) {
        self.executed.extend(opened.ended.iter().copied());
        for i in &opened.interrupted {
            self.counters.aborted += 1;
            let object = self.names.iter().position(|n| *n == i.object);
            if let Some(o) = object {
                self.objects[o] = None;
            }
            self.last_error = format!(
                "goal {} ({}) was started before a restart and never ended: aborted, not run again; waiting for a new pose of {}",
                i.id, i.object, i.object
            );
            log.push(self.last_error.clone());
        }
        self.journal = Some(opened.journal);
    }

    /// Records how goal `id` ended; a journal that cannot be written is reported.
    fn journal_end(&mut self, id: u64, ending: &Ending) {
        if let Some(j) = self.journal.as_mut() {
            if let Err(e) = j.end(id, ending) {
                self.last_error = format!("journal: {e:#}");
            }
        }
    }

    /// An adapter for the scenario's `names`d objects and its human `model`.
    pub fn new(planner: Planner, driver: D, names: Vec<String>, human: Model) -> Self {
        let ws = PlannerData::new(&planner);
        let n = names.len();
        let monitor = monitor::Monitor::new(Data::new(&planner.robot.model), Data::new(&human));
        Self {
            monitor,
            journal: None,
            ws,
            planner,
            driver,
            names,
            human_data: Data::new(&human),
            human,
            objects: vec![None; n],
            prediction: None,
            queue: VecDeque::new(),
            planning: None,
            jobs: 0,
            active: None,
            executed: HashSet::new(),
            rejected: VecDeque::new(),
            halted: false,
            counters: RobotAdapterStatus::default(),
            plan_ms: Window::new(200),
            last_error: String::new(),
        }
    }

    /// The planner.
    pub fn planner(&self) -> &Planner {
        &self.planner
    }

    /// Object names, scenario order.
    pub fn names(&self) -> &[String] {
        &self.names
    }

    /// A perceived object pose (table frame).
    pub fn observe_object(&mut self, object: usize, pose: &Pose) {
        if let Some(slot) = self.objects.get_mut(object) {
            *slot = Some(*pose);
        }
        self.driver.observe_object(object, pose);
    }

    /// Where the adapter believes `object` is: the driver's own pose if it moved it, else perception.
    fn object_pose(&self, object: usize) -> Option<Pose> {
        self.driver
            .moved_objects()
            .into_iter()
            .find(|(o, _)| *o == object)
            .map(|(_, p)| p)
            .or(self.objects[object])
    }

    /// The human model's joint count (a prediction must carry as many).
    pub fn human_nq(&self) -> usize {
        self.human.nq()
    }

    /// A new prediction from the solver (the person's keyframes), already checked
    /// (`assist_wire::check_prediction`).
    pub fn on_prediction(&mut self, prediction: &Prediction) {
        match &mut self.prediction {
            Some(p) => **p = *prediction,
            None => self.prediction = Some(Box::new(*prediction)),
        }
    }

    /// New goals from the solver (checked: `assist_wire::check_goals` with [`Self::names`]),
    /// received at `now_s`.
    pub fn on_goals(&mut self, goals: Vec<CheckedGoal>, now_s: f64, log: &mut Vec<String>) {
        // One goal per object and message: the first (a tree's branches may list the same object
        // more than once; when their targets differ, the robot cannot serve both).
        let mut seen = HashSet::new();
        for g in goals.into_iter().filter(|g| g.valid && seen.insert(g.object)) {
            if self.executed.contains(&g.id) || self.active.is_some_and(|(id, ..)| id == g.id) {
                continue;
            }
            // The goal being planned, re-sent unchanged: nothing to do (a changed target queues
            // the goal again, and the plan under way is dropped when it comes back).
            if let Some(p) = &self.planning {
                if p.next.id == g.id && same_target(&p.next.target, &g.target, self.heading_free(g.object)) {
                    continue;
                }
            }
            if self.is_rejected(g.id, &g.target) {
                continue;
            }
            let q = Queued {
                id: g.id,
                object: g.object,
                target: g.target,
                before_keyframe: g.before_keyframe,
                arm: Arm::from_index(g.arm).unwrap_or(Arm::Right),
                refreshed_s: now_s,
            };
            match self.queue.iter_mut().find(|x| x.object == g.object) {
                Some(x) => {
                    if x.id != q.id {
                        self.counters.preempted += 1;
                        log.push(format!(
                            "goal {} preempted by goal {} for {}",
                            x.id, q.id, self.names[q.object]
                        ));
                    }
                    *x = q;
                }
                None => self.queue.push_back(q),
            }
        }
    }

    /// True if goal `id` was rejected for `target` and no object has moved since.
    fn is_rejected(&self, id: u64, target: &Pose) -> bool {
        self.rejected.iter().any(|r| {
            r.id == id
                && same_target(&r.target, target, self.heading_free(r.object))
                && !self.world_changed(&r.world)
        })
    }

    /// The object is symmetric about its vertical axis: the planner places it at any heading.
    fn heading_free(&self, object: usize) -> bool {
        self.planner.shapes[object].symmetric
    }

    fn remember_rejection(&mut self, id: u64, object: usize, target: Pose) {
        let world = self.world();
        self.rejected.push_back(Rejected {
            id,
            object,
            target,
            world,
        });
        if self.rejected.len() > REMEMBERED_REJECTIONS {
            self.rejected.pop_front();
        }
    }

    /// The targets rejected in the world as it is now (the newest [`MAX_REJECTED_GOALS`], oldest
    /// first): goal id, `t_table_object`, and whether the rejection holds for every heading (a
    /// symmetric object).
    pub fn rejected_targets(&self) -> Vec<(u64, Pose, bool)> {
        let now: Vec<(u64, Pose, bool)> = self
            .rejected
            .iter()
            .filter(|r| !self.world_changed(&r.world))
            .map(|r| (r.id, r.target, self.heading_free(r.object)))
            .collect();
        now[now.len().saturating_sub(MAX_REJECTED_GOALS)..].to_vec()
    }

    /// Object poses now, for remembering the world a goal was rejected in.
    fn world(&self) -> Vec<Option<Pose>> {
        (0..self.names.len()).map(|o| self.object_pose(o)).collect()
    }

    /// True if an object moved by [`SAME_TARGET_M`] or more since `then` (a rejected goal may be
    /// feasible now).
    fn world_changed(&self, then: &[Option<Pose>]) -> bool {
        self.world()
            .iter()
            .zip(then)
            .any(|(now, then)| match (now, then) {
                (Some(a), Some(b)) => (a.translation.vector - b.translation.vector).norm() >= SAME_TARGET_M,
                (a, b) => a.is_some() != b.is_some(),
            })
    }

    /// E-stop: halt at once; the running command is dropped (counted as aborted).
    pub fn halt(&mut self, log: &mut Vec<String>) {
        self.driver.halt();
        self.halted = true;
        // A plan under way is dropped when it comes back; its goal is planned again after the
        // release, from where the robot stands then.
        if let Some(p) = self.planning.take() {
            log.push(format!(
                "e-stop: the plan of goal {} under way is dropped",
                p.next.id
            ));
            self.queue.push_front(p.next);
        }
        if let Some((id, ..)) = self.active.take() {
            self.ended_early(id, "e-stop".into(), log);
        } else {
            log.push("e-stop: halted".into());
        }
    }

    /// A motion given up before its end (watchdog, separation): the arm stops, the goal is aborted
    /// for good.
    fn abort(&mut self, why: String, log: &mut Vec<String>) {
        self.driver.abort();
        if let Some((id, ..)) = self.active.take() {
            self.ended_early(id, why, log);
        }
    }

    /// Books goal `id`'s motion as aborted for `why`: never executed again.
    fn ended_early(&mut self, id: u64, why: String, log: &mut Vec<String>) {
        self.counters.aborted += 1;
        self.executed.insert(id);
        self.journal_end(id, &Ending::Aborted(why.clone()));
        self.motion_ended();
        self.last_error = format!("goal {id} aborted: {why}");
        log.push(self.last_error.clone());
    }

    /// Releases the e-stop; queued goals are planned again from where the robot stands.
    pub fn release(&mut self, log: &mut Vec<String>) {
        self.driver.release();
        self.halted = false;
        log.push("e-stop released".into());
    }

    /// Advances the driver to `now_s`, drops expired goals, and plans and starts the next goal if
    /// the robot is free (the plan computed here, in the caller's thread: tests and benches).
    pub fn step(&mut self, now_s: f64) -> StepEvents {
        let (mut ev, job) = self.step_deferred(now_s);
        if let Some(job) = job {
            let outcome = job.plan(&self.planner, &mut self.ws);
            let planned = self.on_planned(outcome, now_s);
            ev.log.extend(planned.log);
            ev.started = planned.started;
        }
        ev
    }

    /// As [`Self::step`], but the next goal's plan is handed out as a job (for a planner thread,
    /// so that no plan delays the control cycle or the e-stop); its outcome goes to
    /// [`Self::on_planned`]. One goal is planned at a time.
    pub fn step_deferred(&mut self, now_s: f64) -> (StepEvents, Option<PlanJob>) {
        let mut ev = StepEvents::default();
        if let Some(why) = self.watchdog(now_s) {
            self.monitor.trips += 1;
            self.abort(why, &mut ev.log);
        }
        let st = self.driver.update(now_s);
        if st.mode == DriverMode::Fault {
            if let Some((id, ..)) = self.active.take() {
                // The driver has stopped the arm; the goal is not tried again.
                let why = format!("controller fault: {}", self.driver.fault().unwrap_or("?"));
                self.ended_early(id, why, &mut ev.log);
            }
        }
        if let Some(id) = st.finished {
            self.counters.completed += 1;
            self.executed.insert(id);
            self.active = None;
            self.journal_end(id, &Ending::Completed);
            self.motion_ended();
            ev.log.push(format!("goal {id} done"));
        }
        if let Some((_, _, arm)) = self.active {
            if let Some(why) = self.monitor_separation(arm, now_s) {
                self.abort(why, &mut ev.log);
            }
        }
        let before = self.queue.len();
        self.queue.retain(|q| now_s - q.refreshed_s <= GOAL_EXPIRY_S);
        if self.queue.len() < before {
            ev.log
                .push(format!("{} queued goal(s) expired", before - self.queue.len()));
        }
        let busy = self.halted || self.active.is_some() || self.planning.is_some();
        if busy || st.mode != DriverMode::Idle {
            return (ev, None);
        }
        let job = self
            .queue
            .front()
            .cloned()
            .and_then(|next| self.prepare(next, now_s));
        (ev, job)
    }

    /// Whether the robot moves, plans or has goals waiting (not while halted): the control
    /// cycle has work.
    pub fn busy(&self) -> bool {
        !self.halted && (self.active.is_some() || self.planning.is_some() || !self.queue.is_empty())
    }

    /// Counters and state for the status.
    pub fn status(&self) -> RobotAdapterStatus {
        let mut s = self.counters;
        s.mode = if self.halted {
            robot_mode::HALTED
        } else if self.driver.fault().is_some() {
            robot_mode::FAULT
        } else if self.active.is_some() {
            robot_mode::EXECUTING
        } else if self.planning.is_some() {
            robot_mode::PLANNING
        } else {
            robot_mode::IDLE
        };
        s.queued = self.queue.len() as u32;
        s.active_goal = self.active.map_or(0, |a| a.0);
        [s.plan_ms_p50, s.plan_ms_max] = self.plan_ms.percentiles([0.5, 1.0]);
        let m = &self.monitor;
        (s.watchdog_trips, s.separation_stops) = (m.trips, m.stops);
        s.separation_m = m.separation_m.unwrap_or(f64::NAN);
        s.separation_min_m = m.separation_min_m.unwrap_or(f64::NAN);
        s.arm_full_speed_mps = m.full_speed_mps.unwrap_or(f64::NAN);
        s.speed_scale = m.speed_scale;
        s
    }

    /// The counters and state as [`Self::status`], with `person_unknown` judged at `now_s`.
    pub fn status_at(&self, now_s: f64) -> RobotAdapterStatus {
        let mut s = self.status();
        s.person_unknown = u32::from(self.person_unknown(now_s).is_some());
        s
    }

    /// The robot's measured configuration, model order.
    pub fn driver_positions(&self) -> &[f64] {
        self.driver.joint_positions()
    }

    /// The objects the driver has moved, with their poses.
    pub fn moved_objects(&self) -> Vec<(usize, Pose)> {
        self.driver.moved_objects()
    }
}

/// The message code of a motion kind.
pub fn motion_code(kind: MotionKind) -> u32 {
    match kind {
        MotionKind::Push => motion::PUSH,
        MotionKind::PickAndPlace => motion::PICK_AND_PLACE,
    }
}
