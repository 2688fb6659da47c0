//! Plans of an intervention: check the goal, choose the arm and the motion (push or pick-and-place),
//! find the grasp, solve IK for every waypoint, time-parameterise, and check the whole motion for
//! collisions and limits.
//!
//! - this module: the goal, the world at planning time, the plan, the planner and its checks;
//! - `candidate`: one arm's attempt (IK of the waypoints, the motion check), and why attempts failed;
//! - `pick_and_place` and `push`: the two motions.

mod candidate;
mod pick_and_place;
mod push;

use assist_model::{forward_kinematics_with_base, frame_placement, rotation_angle_between, Data, Pose};
use nalgebra::{Point3, Rotation3, Translation3, Vector3};

use crate::arm::{Arm, Robot};
use crate::collision::Obstacles;
use crate::config::PlannerConfig;
use crate::geometry::{Capsule, TableTop};
use crate::ik::{IkData, IkOptions};
use crate::motion::{ArmCommand, Contact, MotionKind};
use crate::shapes::ObjectShape;
use crate::trajectory::Trajectory;
use candidate::{Candidate, Failures};

/// Distance from the shoulder (joint 2) to the TCP the arm can reach, m: 0.42 + 0.40 (shoulder to
/// wrist) + 0.126 + 0.13 (wrist to TCP).
pub const REACH_M: f64 = 1.076;

/// Distance from the wrist centre (joint 6) to the TCP along the approach axis, m (0.126 + 0.13).
pub const WRIST_TO_TCP_M: f64 = 0.256;

/// What the robot must do.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Goal {
    /// Object index (scenario order).
    pub object: usize,
    /// Where the object must stand, `t_table_object`.
    pub target: Pose,
    /// The arm the solver assumed, tried first.
    pub preferred_arm: Option<Arm>,
}

/// The world at planning time (table frame).
#[derive(Debug, Clone, Copy)]
pub struct PlanningScene<'a> {
    /// The robot's configuration now, model order.
    pub robot_q: &'a [f64],
    /// Every object's pose now (scenario order).
    pub objects: &'a [Pose],
    /// The person now (sensed posture).
    pub person: &'a [Capsule],
    /// The person at the predicted keyframes before the intervention's keyframe.
    pub predicted_person: &'a [Capsule],
    /// Arms that are busy and must not be used.
    pub busy: [bool; 2],
}

/// A planned motion.
#[derive(Debug, Clone, PartialEq)]
pub struct Plan {
    /// The arm that moves.
    pub arm: Arm,
    /// Push or pick-and-place.
    pub kind: MotionKind,
    /// Its trajectory (7 joints and the gripper), from the current configuration back to rest.
    pub trajectory: Trajectory,
    /// When it touches the object.
    pub contact: Contact,
    /// Where the object ends up if the trajectory is executed exactly.
    pub t_table_object_final: Pose,
    /// Candidates tried (grasps × arms).
    pub candidates: usize,
}

impl Plan {
    /// The command for a driver: at most `max_points` uniform samples of the trajectory, at least
    /// `min_dt_s` apart, with the planned contact.
    pub fn command(&self, goal_id: u64, max_points: usize, min_dt_s: f64) -> ArmCommand {
        ArmCommand {
            goal_id,
            arm: self.arm,
            points: self.trajectory.samples(max_points, min_dt_s),
            contact: Some(self.contact),
        }
    }
}

/// Why a goal was not planned.
#[derive(Debug, Clone, PartialEq)]
pub enum Rejection {
    /// The goal names an object the planner does not know.
    UnknownObject(usize),
    /// The target is not on the table top.
    OffTable(String),
    /// The target or the current pose is not upright.
    NotUpright(String),
    /// The object is already within tolerance of the target.
    AlreadyThere,
    /// No arm reaches, or every reaching motion collides.
    OutOfReach(String),
}

impl std::fmt::Display for Rejection {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Rejection::UnknownObject(o) => write!(f, "unknown object index {o}"),
            Rejection::OffTable(s) => write!(f, "target off the table: {s}"),
            Rejection::NotUpright(s) => write!(f, "not upright: {s}"),
            Rejection::AlreadyThere => write!(f, "the object is already at the target"),
            Rejection::OutOfReach(s) => write!(f, "out of reach: {s}"),
        }
    }
}

/// The immutable planner.
#[derive(Debug, Clone)]
pub struct Planner {
    /// The robot.
    pub robot: Robot,
    /// Parameters.
    pub config: PlannerConfig,
    /// Object shapes (scenario order).
    pub shapes: Vec<ObjectShape>,
    /// The table top.
    pub table: TableTop,
    /// IK options.
    pub ik: IkOptions,
    shoulders: [Point3<f64>; 2],
    /// Per arm, the farthest its wrist centre (joint 6) can be from its shoulder (joint 2), m: the
    /// sum of the joint offsets between them (triangle inequality; 0.82 m for the iiwa 14).
    wrist_reach_m: [f64; 2],
    bases: [Pose; 2],
}

/// Reusable workspace of the planner.
#[derive(Debug, Clone)]
pub struct PlannerData {
    ik: IkData,
    check: Data,
    q: Vec<f64>,
    /// Where in its motion (fraction of the duration) the last candidate of this plan collided:
    /// the next candidate's check starts there (candidates of one goal tend to collide at the
    /// same phase, with the same obstacle). It orders the checks only; every sample is checked.
    collision_hint: Option<f64>,
    /// The arm whose subtree alone `check` updates: `check` holds the rest of the robot as this
    /// plan's scene has it (`None`: not yet, the next placement is a full pass).
    check_arm: Option<Arm>,
}

impl PlannerData {
    /// Allocates the workspace.
    pub fn new(planner: &Planner) -> Self {
        Self {
            ik: IkData::new(&planner.robot),
            check: Data::new(&planner.robot.model),
            q: planner.robot.home_q.clone(),
            collision_hint: None,
            check_arm: None,
        }
    }
}

/// TCP orientation for approach yaw `yaw` and pitch `pitch` below the horizontal: z (approach)
/// = (cos yaw cos pitch, sin yaw cos pitch, −sin pitch), y (closing) horizontal, x = y × z.
pub fn approach_rotation(yaw: f64, pitch: f64, flip: bool) -> Rotation3<f64> {
    let z = Vector3::new(yaw.cos() * pitch.cos(), yaw.sin() * pitch.cos(), -pitch.sin());
    let s = if flip { -1.0 } else { 1.0 };
    let y = Vector3::new(-yaw.sin(), yaw.cos(), 0.0) * s;
    Rotation3::from_basis_unchecked(&[y.cross(&z), y, z])
}

fn shifted(t: &Pose, by: Vector3<f64>) -> Pose {
    Pose::from_parts(Translation3::from(t.translation.vector + by), t.rotation)
}

/// Angle between the z axes of two poses, rad.
fn tilt(a: &Pose, b: &Pose) -> f64 {
    (a.rotation * Vector3::z()).angle(&(b.rotation * Vector3::z()))
}

impl Planner {
    /// A planner for `robot` among `shapes` on `table`.
    pub fn new(robot: Robot, config: PlannerConfig, shapes: Vec<ObjectShape>, table: TableTop) -> Self {
        let mut data = Data::new(&robot.model);
        // The home configuration was checked by `Robot::new`.
        let _ = forward_kinematics_with_base(&robot.model, &mut data, &robot.t_table_robot, &robot.home_q);
        let shoulders =
            Arm::BOTH.map(|a| Point3::from(data.t_world_joint[robot.arm(a).joints[1]].translation.vector));
        let bases = Arm::BOTH.map(|a| frame_placement(&robot.model, &data, robot.arm(a).base));
        let wrist_reach_m = Arm::BOTH.map(|a| {
            robot.arm(a).joints[2..6]
                .iter()
                .map(|&j| robot.model.joints[j].t_parent_joint.translation.vector.norm())
                .sum()
        });
        Self {
            robot,
            config,
            shapes,
            table,
            ik: IkOptions::default(),
            shoulders,
            wrist_reach_m,
            bases,
        }
    }

    /// Position of the shoulder (joint 2) of `arm`, table frame, m.
    pub fn shoulder(&self, arm: Arm) -> Point3<f64> {
        self.shoulders[arm.index()]
    }

    /// The farthest the wrist centre (joint 6) of `arm` can be from its shoulder, m.
    pub fn wrist_reach_m(&self, arm: Arm) -> f64 {
        self.wrist_reach_m[arm.index()]
    }

    /// The wrist centre (joint 6) of a TCP at `t_table_tcp`, table frame, m: [`WRIST_TO_TCP_M`]
    /// behind the TCP along its approach axis.
    pub fn wrist_centre(t_table_tcp: &Pose) -> Point3<f64> {
        Point3::from(t_table_tcp.translation.vector - t_table_tcp.rotation * Vector3::z() * WRIST_TO_TCP_M)
    }

    /// Orientation error of `pose` against `target` for `shape`, rad: the full angle, or for a
    /// symmetric object the tilt between their axes (a turn about the axis changes nothing).
    pub fn angle_error(&self, shape: &ObjectShape, pose: &Pose, target: &Pose) -> f64 {
        if shape.symmetric {
            tilt(pose, target)
        } else {
            rotation_angle_between(&pose.rotation, &target.rotation)
        }
    }

    /// True if `pose` of an object of `shape` is within the goal tolerances of `target`.
    pub fn reached(&self, shape: &ObjectShape, pose: &Pose, target: &Pose) -> bool {
        (pose.translation.vector - target.translation.vector).norm() <= self.config.goal_position_tolerance_m
            && self.angle_error(shape, pose, target) <= self.config.goal_angle_tolerance_rad()
    }

    /// Checks that `target` stands upright on the table top, inside its edges.
    pub fn check_target(&self, shape: &ObjectShape, target: &Pose) -> Result<(), Rejection> {
        let p = target.translation.vector;
        let (mx, my) = (
            self.table.half_x_m - shape.radius_m - self.config.table_edge_margin_m,
            self.table.half_y_m - shape.radius_m - self.config.table_edge_margin_m,
        );
        if !(p.x.abs() <= mx && p.y.abs() <= my) {
            return Err(Rejection::OffTable(format!(
                "{} at ({:.3}, {:.3}) m, the usable top is |x| ≤ {mx:.3}, |y| ≤ {my:.3}",
                shape.name, p.x, p.y
            )));
        }
        if p.z.abs() > self.config.goal_position_tolerance_m {
            return Err(Rejection::OffTable(format!(
                "{} bottom at z = {:.3} m, not on the top (z = 0)",
                shape.name, p.z
            )));
        }
        let t = tilt(target, &Pose::identity());
        if t > self.config.goal_angle_tolerance_rad() {
            return Err(Rejection::NotUpright(format!(
                "target of {} tilted {:.1}°",
                shape.name,
                t.to_degrees()
            )));
        }
        Ok(())
    }

    /// Plans the motion that brings `goal.object` to `goal.target`.
    pub fn plan(&self, ws: &mut PlannerData, scene: &PlanningScene, goal: &Goal) -> Result<Plan, Rejection> {
        let shape = self
            .shapes
            .get(goal.object)
            .ok_or(Rejection::UnknownObject(goal.object))?;
        let current = *scene
            .objects
            .get(goal.object)
            .ok_or(Rejection::UnknownObject(goal.object))?;
        self.check_target(shape, &goal.target)?;
        // The order of the checks depends on this plan's candidates only; the robot's other joints
        // are this scene's.
        ws.collision_hint = None;
        ws.check_arm = None;
        let t = tilt(&current, &Pose::identity());
        if t > self.config.goal_angle_tolerance_rad() {
            return Err(Rejection::NotUpright(format!(
                "{} stands tilted {:.1}° now",
                shape.name,
                t.to_degrees()
            )));
        }
        if self.reached(shape, &current, &goal.target) {
            return Err(Rejection::AlreadyThere);
        }
        let obstacles = Obstacles::new(
            self.shapes
                .iter()
                .zip(scene.objects)
                .enumerate()
                .filter(|(i, _)| *i != goal.object)
                .map(|(_, (s, p))| (s.name.clone(), s.cylinder(p)))
                .collect(),
            scene.person.to_vec(),
            scene.predicted_person.to_vec(),
        );
        let preferred = goal.preferred_arm.unwrap_or(Arm::Right);
        let delta = goal.target.translation.vector - current.translation.vector;
        let turn = self.angle_error(shape, &current, &goal.target);
        let push = turn <= self.config.goal_angle_tolerance_rad() && delta.norm() <= self.config.push_max_m;
        let mut tried = 0;
        let mut why = Vec::new();
        for arm in [preferred, preferred.other()] {
            if scene.busy[arm.index()] {
                why.push(format!("{} arm busy", arm.name()));
                continue;
            }
            let shoulder = self.shoulders[arm.index()];
            let far = [current, goal.target]
                .iter()
                .map(|p| (p * Point3::from(shape.grasp_m) - shoulder).norm())
                .fold(0.0, f64::max);
            if far > REACH_M {
                why.push(format!(
                    "{} arm: {:.2} m from its shoulder, reach {REACH_M} m",
                    arm.name(),
                    far
                ));
                continue;
            }
            let c = Candidate {
                scene,
                goal,
                shape,
                current,
                obstacles: &obstacles,
                arm,
            };
            match self.plan_with(ws, &c, push, &mut tried) {
                Ok(p) => return Ok(p),
                Err(failures) => why.push(format!("{} arm: {failures}", arm.name())),
            }
        }
        Err(Rejection::OutOfReach(format!(
            "{} candidates, none feasible ({})",
            tried,
            why.join("; ")
        )))
    }

    /// The candidates of one arm, counted in `tried`: pushes first when `push` (the fingertips at
    /// the object's back, the gripper up to two yaw steps off the push direction), then grasps at
    /// every approach pitch, yaw step and finger orientation; the first feasible one's plan.
    fn plan_with(
        &self,
        ws: &mut PlannerData,
        c: &Candidate,
        push: bool,
        tried: &mut usize,
    ) -> Result<Plan, Failures> {
        let cfg = &self.config;
        let mut failures = Failures::default();
        if push {
            // The fingertips touch the object's back; the gripper may come in up to two yaw
            // steps off the push direction.
            for &pitch in &cfg.approach_pitch_deg {
                for offset in [0.0, 1.0, -1.0, 2.0, -2.0] {
                    *tried += 1;
                    let yaw_offset = offset * cfg.approach_yaw_step_deg.to_radians();
                    match self.push(ws, c, pitch.to_radians(), yaw_offset) {
                        Ok(mut p) => {
                            p.candidates = *tried;
                            return Ok(p);
                        }
                        Err(e) => failures.add(e),
                    }
                }
            }
        }
        let base_yaw = {
            let v = c.current * Point3::from(c.shape.grasp_m) - self.shoulders[c.arm.index()];
            v.y.atan2(v.x)
        };
        let step = cfg.approach_yaw_step_deg.to_radians();
        for &pitch in &cfg.approach_pitch_deg {
            for k in 0..=2 * cfg.approach_yaw_steps as i64 {
                let offset = if k % 2 == 1 { (k + 1) / 2 } else { -(k / 2) };
                for flip in [false, true] {
                    *tried += 1;
                    let yaw = base_yaw + offset as f64 * step;
                    match self.pick_and_place(ws, c, approach_rotation(yaw, pitch.to_radians(), flip)) {
                        Ok(mut p) => {
                            p.candidates = *tried;
                            return Ok(p);
                        }
                        Err(e) => failures.add(e),
                    }
                }
            }
        }
        Err(failures)
    }
}
