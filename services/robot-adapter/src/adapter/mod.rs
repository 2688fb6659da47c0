//! The adapter's logic without IPC: which goals to execute, in which order, and what happens to
//! each. One motion runs at a time (the planner checks the moving arm against the other one
//! standing still).
//!
//! A valid goal is queued unless its id was already executed (or found already satisfied), it is
//! being executed, or it was rejected for the same target ([`same_target`]) in the same world (no
//! object moved since by [`SAME_TARGET_M`] or more); such rejected targets are listed in
//! RobotState, for the solver to look for another intervention. A newer goal
//! for an object replaces the queued one (preemption) until it starts; a started motion is never
//! interrupted except by the e-stop. Queued goals the solver stops sending expire after
//! [`GOAL_EXPIRY_S`]. A goal is planned as a [`PlanJob`] (`planning`): in [`Adapter::step`] itself,
//! or on a planner thread ([`Adapter::step_deferred`], [`Adapter::on_planned`]) so that no plan
//! delays the control cycle or the e-stop.

mod planning;

use std::collections::{HashSet, VecDeque};

use assist_model::{Data, Model, Pose};
use assist_msgs::{motion, robot_mode, Prediction, RobotAdapterStatus, MAX_REJECTED_GOALS, SAME_TARGET_M};
use assist_robot::driver::{Driver, DriverMode};
use assist_robot::{Arm, ArmCommand, MotionKind, Planner, PlannerData};
use assist_stats::Window;
use assist_wire::{same_target, CheckedGoal};
pub use planning::{PlanJob, PlanOutcome};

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
    active: Option<(u64, usize)>,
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

    /// Marks goals as executed (read back from the journal after a restart).
    pub fn mark_executed(&mut self, ids: impl IntoIterator<Item = u64>) {
        self.executed.extend(ids);
    }

    /// An adapter for the scenario's `names`d objects and its human `model`.
    pub fn new(planner: Planner, driver: D, names: Vec<String>, human: Model) -> Self {
        let ws = PlannerData::new(&planner);
        let n = names.len();
        Self {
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
            if self.executed.contains(&g.id) || self.active.is_some_and(|(id, _)| id == g.id) {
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
        if let Some((id, _)) = self.active.take() {
            self.counters.aborted += 1;
            log.push(format!("e-stop: goal {id} aborted"));
        } else {
            log.push("e-stop: halted".into());
        }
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
        let st = self.driver.update(now_s);
        if let Some(id) = st.finished {
            self.counters.completed += 1;
            self.executed.insert(id);
            self.active = None;
            ev.log.push(format!("goal {id} done"));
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
        let job = self.queue.front().cloned().and_then(|next| self.prepare(next));
        (ev, job)
    }

    /// Counters and state for the status.
    pub fn status(&self) -> RobotAdapterStatus {
        let mut s = self.counters;
        s.mode = if self.halted {
            robot_mode::HALTED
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
