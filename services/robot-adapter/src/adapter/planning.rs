//! Planning a queued goal: the job (the goal and its own copy of the world it is planned in, table
//! frame), computed by [`Adapter::step`] itself or on a planner thread, and what its outcome does:
//! the command checked against the limits and started, the goal found already met, or the target
//! rejected with its reason. An outcome counts only for the goal still being planned: one that
//! comes back after the e-stop, after a newer goal for the object, or after the robot moved is
//! dropped (its goal is planned again).

use std::time::Instant;

use assist_model::{heading_rad, Pose};
use assist_msgs::MAX_TRAJECTORY_POINTS;
use assist_robot::collision::human_capsules;
use assist_robot::driver::Driver;
use assist_robot::geometry::Capsule;
use assist_robot::trajectory::check_limits;
use assist_robot::{Goal, MotionKind, Plan, Planner, PlannerData, PlanningScene, Rejection};

use super::{Adapter, Queued, StepEvents, COMMAND_DT_S};

/// A plan to compute: a goal and the world it is planned in, as the adapter saw it when it took
/// the goal off its queue.
#[derive(Debug, Clone)]
pub struct PlanJob {
    /// The job's number (its outcome carries it back).
    pub job: u64,
    /// The goal's id.
    pub goal_id: u64,
    goal: Goal,
    /// The robot's configuration, model order.
    robot_q: Vec<f64>,
    /// Every object's pose (scenario order), `t_table_object`.
    objects: Vec<Pose>,
    /// The person now and at the predicted keyframes before the goal's keyframe.
    person: Vec<Capsule>,
    predicted_person: Vec<Capsule>,
}

/// What planning a [`PlanJob`] gave.
#[derive(Debug, Clone)]
pub struct PlanOutcome {
    /// The job's number.
    pub job: u64,
    /// The plan, or why there is none.
    pub result: Result<Plan, Rejection>,
    /// Time the planner took, ms.
    pub plan_ms: f64,
}

impl PlanJob {
    /// Plans the job with `planner` in workspace `ws`, timed.
    pub fn plan(&self, planner: &Planner, ws: &mut PlannerData) -> PlanOutcome {
        let scene = PlanningScene {
            robot_q: &self.robot_q,
            objects: &self.objects,
            person: &self.person,
            predicted_person: &self.predicted_person,
            busy: [false, false],
        };
        let t0 = Instant::now();
        let result = planner.plan(ws, &scene, &self.goal);
        PlanOutcome {
            job: self.job,
            result,
            plan_ms: t0.elapsed().as_secs_f64() * 1e3,
        }
    }
}

/// The goal being planned: its job's number, the goal, and the world the job saw.
#[derive(Debug, Clone)]
pub(super) struct Planning {
    pub(super) job: u64,
    pub(super) next: Queued,
    /// The object's pose then.
    current: Pose,
    /// The robot's configuration then.
    robot_q: Vec<f64>,
}

impl<D: Driver> Adapter<D> {
    /// The job of `next` (the queue's front) at `now_s`, once its object's pose and the person
    /// (a fresh posture and a prediction) are known: the goal leaves the queue and is being
    /// planned.
    pub(super) fn prepare(&mut self, next: Queued, now_s: f64) -> Option<PlanJob> {
        let Some(current) = self.object_pose(next.object) else {
            self.last_error = format!(
                "goal {}: waiting for a pose of {}",
                next.id, self.names[next.object]
            );
            return None;
        };
        if let Some(why) = self.person_unknown(now_s) {
            self.last_error = format!("goal {}: the person is unknown ({why}): no motion", next.id);
            return None;
        }
        self.queue.pop_front();
        let (person, predicted_person) = self.person(&next.before_keyframe);
        let mut objects: Vec<Pose> = (0..self.names.len())
            .map(|o| self.object_pose(o).unwrap_or_else(Pose::identity))
            .collect();
        objects[next.object] = current;
        self.jobs += 1;
        let job = PlanJob {
            job: self.jobs,
            goal_id: next.id,
            goal: Goal {
                object: next.object,
                target: next.target,
                preferred_arm: Some(next.arm),
            },
            robot_q: self.driver.joint_positions().to_vec(),
            objects,
            person,
            predicted_person,
        };
        self.planning = Some(Planning {
            job: job.job,
            next,
            current,
            robot_q: job.robot_q.clone(),
        });
        Some(job)
    }

    /// The outcome of a job, at `now_s`: for the goal still being planned, its command starts
    /// (after the limit check), or the goal is found met or rejected; any other outcome is dropped.
    /// A plan of a world that changed meanwhile (a newer goal for the object, the robot moved) is
    /// dropped and its goal planned again.
    pub fn on_planned(&mut self, outcome: PlanOutcome, now_s: f64) -> StepEvents {
        let mut ev = StepEvents::default();
        if self.planning.as_ref().is_none_or(|p| p.job != outcome.job) {
            ev.log
                .push(format!("plan {} dropped: no longer wanted (e-stop)", outcome.job));
            return ev;
        }
        let Some(p) = self.planning.take() else {
            return ev;
        };
        if self.halted {
            // Not reached (the e-stop drops the plan under way): never start a motion halted.
            self.queue.push_front(p.next);
            return ev;
        }
        self.plan_ms.push(outcome.plan_ms);
        let next = p.next;
        if self.queue.iter().any(|q| q.object == next.object) {
            self.counters.preempted += 1;
            ev.log.push(format!(
                "goal {}: plan dropped, a newer goal for {} came while planning",
                next.id, self.names[next.object]
            ));
            return ev;
        }
        // A real arm's measurement jitters: "moved" is more than half the start tolerance.
        let still = 0.5 * self.driver.start_tolerance();
        let moved = self
            .driver
            .joint_positions()
            .iter()
            .zip(&p.robot_q)
            .any(|(a, b)| (a - b).abs() > still);
        if moved {
            ev.log.push(format!(
                "goal {}: plan dropped, the robot moved while planning",
                next.id
            ));
            self.queue.push_front(next);
            return ev;
        }
        match outcome.result {
            Ok(plan) => self.start(next, &plan, now_s, &mut ev),
            Err(r) => self.not_planned(&next, &p.current, r, &mut ev),
        }
        ev
    }

    /// Checks `plan`'s command against the limits and the person, journals its start and hands it
    /// to the driver.
    fn start(&mut self, next: Queued, plan: &Plan, now_s: f64, ev: &mut StepEvents) {
        if let Some(why) = self.person_unknown(now_s) {
            self.last_error = format!("goal {}: the person is unknown ({why}): no motion", next.id);
            self.queue.push_front(next);
            return;
        }
        let cmd = plan.command(next.id, MAX_TRAJECTORY_POINTS, COMMAND_DT_S);
        // Every command is checked against the limits before it reaches the driver.
        if let Err(v) = check_limits(&cmd.points, &self.planner.robot.arm(plan.arm).limits, 1e-6) {
            self.counters.rejected += 1;
            self.remember_rejection(next.id, next.object, next.target);
            self.last_error = format!("goal {}: command refused: {v}", next.id);
            ev.log.push(self.last_error.clone());
            return;
        }
        if let Err(e) = self.journal_start(&next, plan, cmd.points.len()) {
            // Never a motion that a restart could repeat.
            self.ended_early(
                next.id,
                format!("its start could not be journaled: {e:#}"),
                &mut ev.log,
            );
            return;
        }
        match self.driver.start(cmd.clone(), now_s) {
            Ok(()) => {
                self.active = Some((next.id, next.object, plan.arm));
                ev.log.push(self.started_line(&next, plan));
                ev.started = Some((cmd, self.names[next.object].clone(), plan.t_table_object_final));
            }
            Err(e) => {
                // Not the goal's fault: keep it for the next step (nothing moved).
                self.last_error = format!("goal {}: the driver refused the command: {e}", next.id);
                if let Some(j) = self.journal.as_mut() {
                    if let Err(e) = j.not_started(next.id, &self.last_error) {
                        self.ended_early(next.id, format!("journal: {e:#}"), &mut ev.log);
                        return;
                    }
                }
                self.queue.push_front(next);
            }
        }
    }

    /// A goal without a plan (its object was at `current`): already met (marked executed), or
    /// rejected (remembered with its reason).
    fn not_planned(&mut self, next: &Queued, current: &Pose, why: Rejection, ev: &mut StepEvents) {
        if why == Rejection::AlreadyThere {
            self.counters.satisfied += 1;
            self.executed.insert(next.id);
            self.journal_end(next.id, &crate::journal::Ending::Satisfied);
            ev.log.push(format!(
                "goal {}: {} already at the target",
                next.id, self.names[next.object]
            ));
            return;
        }
        self.counters.rejected += 1;
        self.remember_rejection(next.id, next.object, next.target);
        let (c, t) = (current.translation.vector, next.target.translation.vector);
        let msg = format!(
            "goal {} ({} from ({:.3}, {:.3}) to ({:.3}, {:.3}, {:.3}) m): rejected: {why}",
            next.id, self.names[next.object], c.x, c.y, t.x, t.y, t.z
        );
        ev.log.push(msg.clone());
        self.last_error = msg;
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
        let mut capsules = |q: &[f64], into: &mut Vec<Capsule>| {
            human_capsules(
                &self.human,
                &mut self.human_data,
                q,
                |j| cfg.human_radius(j),
                into,
            )
        };
        if let Some(k0) = kfs.first() {
            capsules(&k0.human_q[..nq], &mut now);
        }
        for i in chain.into_iter().filter(|&i| i != 0) {
            capsules(&kfs[i].human_q[..nq], &mut later);
        }
        (now, later)
    }

    /// Records the start of `next`'s motion (its plan's `points` command points) in the journal.
    fn journal_start(&mut self, next: &Queued, plan: &Plan, points: usize) -> anyhow::Result<()> {
        match self.journal.as_mut() {
            Some(j) => j.start(
                next.id,
                &self.names[next.object],
                &next.target,
                plan.arm.name(),
                points,
            ),
            None => Ok(()),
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
}
