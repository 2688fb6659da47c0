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
//! [`GOAL_EXPIRY_S`].

use std::collections::{HashSet, VecDeque};

use assist_model::{heading_rad, Data, Model, Pose};
use assist_msgs::{
    motion, robot_mode, Prediction, RobotAdapterStatus, MAX_REJECTED_GOALS, MAX_TRAJECTORY_POINTS,
    SAME_TARGET_M,
};
use assist_robot::collision::human_capsules;
use assist_robot::driver::{Driver, DriverMode};
use assist_robot::geometry::Capsule;
use assist_robot::trajectory::check_limits;
use assist_robot::{Arm, ArmCommand, Goal, MotionKind, Plan, Planner, PlannerData, PlanningScene, Rejection};
use assist_stats::Window;
use assist_wire::{same_target, CheckedGoal};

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

    /// The person's capsules now (keyframe 0) and at the predicted keyframes before `before`
    /// (the ancestors of the intervention keyframe other than keyframe 0).
    fn person(&mut self, before: &str) -> (Vec<Capsule>, Vec<Capsule>) {
        let (mut now, mut later) = (Vec::new(), Vec::new());
        let Some(p) = &self.prediction else {
            return (now, later);
        };
        let kfs = &p.keyframes[..p.n_keyframes as usize];
        let nq = self.human.nq();
        let parent = |i: usize| (kfs[i].parent != u32::MAX).then_some(kfs[i].parent as usize);
        let mut chain = Vec::new();
        let mut k = kfs
            .iter()
            .position(|k| k.name.as_str() == Some(before))
            .and_then(parent);
        while let Some(i) = k {
            chain.push(i);
            k = parent(i);
        }
        let cfg = &self.planner.config;
        if let Some(k0) = kfs.first() {
            human_capsules(
                &self.human,
                &mut self.human_data,
                &k0.human_q[..nq],
                |j| cfg.human_radius(j),
                &mut now,
            );
        }
        for i in chain.into_iter().filter(|&i| i != 0) {
            human_capsules(
                &self.human,
                &mut self.human_data,
                &kfs[i].human_q[..nq],
                |j| cfg.human_radius(j),
                &mut later,
            );
        }
        (now, later)
    }

    /// Advances the driver to `now_s`, drops expired goals, and starts the next goal if the robot
    /// is free.
    pub fn step(&mut self, now_s: f64) -> StepEvents {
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
        if self.halted || self.active.is_some() || st.mode != DriverMode::Idle {
            return ev;
        }
        if let Some(next) = self.queue.front().cloned() {
            self.start_next(next, now_s, &mut ev);
        }
        ev
    }

    /// Plans the goal at the queue's front and hands its command to the driver, once the object's
    /// pose and a prediction of the person are known.
    fn start_next(&mut self, next: Queued, now_s: f64, ev: &mut StepEvents) {
        let Some(current) = self.object_pose(next.object) else {
            self.last_error = format!(
                "goal {}: waiting for a pose of {}",
                next.id, self.names[next.object]
            );
            return;
        };
        if self.prediction.is_none() {
            self.last_error = format!("goal {}: waiting for a prediction of the person", next.id);
            return;
        }
        self.queue.pop_front();
        let Some(plan) = self.plan(&next, current, ev) else {
            return;
        };
        let cmd = plan.command(next.id, MAX_TRAJECTORY_POINTS, COMMAND_DT_S);
        // Every command is checked against the limits before it reaches the driver.
        if let Err(v) = check_limits(&cmd.points, &self.planner.robot.arm(plan.arm).limits, 1e-6) {
            self.counters.rejected += 1;
            self.remember_rejection(next.id, next.object, next.target);
            self.last_error = format!("goal {}: command refused: {v}", next.id);
            ev.log.push(self.last_error.clone());
            return;
        }
        match self.driver.start(cmd.clone(), now_s) {
            Ok(()) => {
                self.active = Some((next.id, next.object));
                ev.log.push(self.started_line(&next, &plan));
                ev.started = Some((cmd, self.names[next.object].clone(), plan.t_table_object_final));
            }
            Err(e) => {
                // Not the goal's fault: keep it for the next step.
                self.last_error = format!("goal {}: the driver refused the command: {e}", next.id);
                self.queue.push_front(next);
            }
        }
    }

    /// Plans `next` with its object at `current`; a goal already met is marked executed, a goal
    /// the planner rejects is remembered with its reason (`None` for both).
    fn plan(&mut self, next: &Queued, current: Pose, ev: &mut StepEvents) -> Option<Plan> {
        let (person, predicted_person) = self.person(&next.before_keyframe);
        let mut objects: Vec<Pose> = (0..self.names.len())
            .map(|o| self.object_pose(o).unwrap_or_else(Pose::identity))
            .collect();
        objects[next.object] = current;
        let robot_q = self.driver.joint_positions().to_vec();
        let scene = PlanningScene {
            robot_q: &robot_q,
            objects: &objects,
            person: &person,
            predicted_person: &predicted_person,
            busy: [false, false],
        };
        let goal = Goal {
            object: next.object,
            target: next.target,
            preferred_arm: Some(next.arm),
        };
        let t0 = std::time::Instant::now();
        let planned = self.planner.plan(&mut self.ws, &scene, &goal);
        self.plan_ms.push(t0.elapsed().as_secs_f64() * 1e3);
        match planned {
            Ok(p) => Some(p),
            Err(Rejection::AlreadyThere) => {
                self.counters.satisfied += 1;
                self.executed.insert(next.id);
                ev.log.push(format!(
                    "goal {}: {} already at the target",
                    next.id, self.names[next.object]
                ));
                None
            }
            Err(r) => {
                self.counters.rejected += 1;
                self.remember_rejection(next.id, next.object, next.target);
                let (c, t) = (current.translation.vector, next.target.translation.vector);
                let msg = format!(
                    "goal {} ({} from ({:.3}, {:.3}) to ({:.3}, {:.3}, {:.3}) m): rejected: {r}",
                    next.id, self.names[next.object], c.x, c.y, t.x, t.y, t.z
                );
                ev.log.push(msg.clone());
                self.last_error = msg;
                None
            }
        }
    }

    /// The log line of a started motion.
    fn started_line(&self, next: &Queued, plan: &Plan) -> String {
        let heading = |p: &Pose| heading_rad(&p.rotation).to_degrees();
        format!(
            "goal {}: {} {} with the {} arm, {:.1} s, planned in {:.1} ms ({} candidates); to ({:.3}, \
             {:.3}) m, heading {:.0}° (asked {:.0}°)",
            next.id,
            match plan.kind {
                MotionKind::Push => "pushing",
                MotionKind::PickAndPlace => "picking and placing",
            },
            self.names[next.object],
            plan.arm.name(),
            plan.trajectory.duration_s(),
            self.plan_ms.last().unwrap_or(0.0),
            plan.candidates,
            plan.t_table_object_final.translation.x,
            plan.t_table_object_final.translation.y,
            heading(&plan.t_table_object_final),
            heading(&next.target)
        )
    }

    /// Counters and state for the status.
    pub fn status(&self) -> RobotAdapterStatus {
        let mut s = self.counters;
        s.mode = if self.halted {
            robot_mode::HALTED
        } else if self.active.is_some() {
            robot_mode::EXECUTING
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
