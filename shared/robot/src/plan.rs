//! Plans of an intervention: check the goal, choose the arm and the motion (push or pick-and-place),
//! find the grasp, solve IK for every waypoint, time-parameterise, and check the whole motion for
//! collisions and limits.

use assist_model::{forward_kinematics_with_base, frame_placement, rotation_angle_between, Data, Pose};
use nalgebra::{Point3, Rotation3, Translation3, Vector3};

use crate::arm::{Arm, Robot};
use crate::collision::{check_configuration, Moving, Obstacles};
use crate::config::PlannerConfig;
use crate::driver::ArmCommand;
use crate::geometry::{Capsule, TableTop};
use crate::ik::{solve_ik, IkData, IkOptions};
use crate::shapes::ObjectShape;
use crate::trajectory::{check_limits, Axes, Trajectory};

/// Distance from the shoulder (joint 2) to the TCP the arm can reach, m: 0.42 + 0.40 (shoulder to
/// wrist) + 0.126 + 0.13 (wrist to TCP).
pub const REACH_M: f64 = 1.076;

/// Distance from the wrist centre (joint 6) to the TCP along the approach axis, m (0.126 + 0.13).
const WRIST_TO_TCP_M: f64 = 0.256;

/// How the object is moved.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MotionKind {
    /// Pushed along the table with the closed gripper (short moves without turning).
    Push,
    /// Grasped, lifted, carried, placed, released.
    PickAndPlace,
}

/// When the robot holds or pushes the object along the trajectory.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Contact {
    /// Object index.
    pub object: usize,
    /// Grasped (rigidly carried) or pushed (follows the TCP's planar motion).
    pub kind: MotionKind,
    /// Contact starts, s from the trajectory's start.
    pub start_s: f64,
    /// Contact ends (release, or end of the push), s.
    pub end_s: f64,
}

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
    bases: [Pose; 2],
}

/// Reusable workspace of the planner.
#[derive(Debug, Clone)]
pub struct PlannerData {
    ik: IkData,
    check: Data,
    q: Vec<f64>,
}

impl PlannerData {
    /// Allocates the workspace.
    pub fn new(planner: &Planner) -> Self {
        Self {
            ik: IkData::new(&planner.robot),
            check: Data::new(&planner.robot.model),
            q: planner.robot.home_q.clone(),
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
        Self {
            robot,
            config,
            shapes,
            table,
            ik: IkOptions::default(),
            shoulders,
            bases,
        }
    }

    /// Position of the shoulder (joint 2) of `arm`, table frame, m.
    pub fn shoulder(&self, arm: Arm) -> Point3<f64> {
        self.shoulders[arm.index()]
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
        let cfg = &self.config;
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
            let mut failures = Failures::default();
            if push {
                // The fingertips touch the object's back; the gripper may come in up to two yaw
                // steps off the push direction.
                for &pitch in &cfg.approach_pitch_deg {
                    for offset in [0.0, 1.0, -1.0, 2.0, -2.0] {
                        tried += 1;
                        let yaw_offset = offset * cfg.approach_yaw_step_deg.to_radians();
                        match self.push(ws, &c, pitch.to_radians(), yaw_offset) {
                            Ok(mut p) => {
                                p.candidates = tried;
                                return Ok(p);
                            }
                            Err(e) => failures.add(e),
                        }
                    }
                }
            }
            let base_yaw = {
                let v = current * Point3::from(shape.grasp_m) - shoulder;
                v.y.atan2(v.x)
            };
            let step = cfg.approach_yaw_step_deg.to_radians();
            for &pitch in &cfg.approach_pitch_deg {
                for k in 0..=2 * cfg.approach_yaw_steps as i64 {
                    let offset = if k % 2 == 1 { (k + 1) / 2 } else { -(k / 2) };
                    for flip in [false, true] {
                        tried += 1;
                        let yaw = base_yaw + offset as f64 * step;
                        match self.pick_and_place(ws, &c, approach_rotation(yaw, pitch.to_radians(), flip)) {
                            Ok(mut p) => {
                                p.candidates = tried;
                                return Ok(p);
                            }
                            Err(e) => failures.add(e),
                        }
                    }
                }
            }
            why.push(format!("{} arm: {failures}", arm.name()));
        }
        Err(Rejection::OutOfReach(format!(
            "{} candidates, none feasible ({})",
            tried,
            why.join("; ")
        )))
    }
}

/// Why an arm's candidates failed: counts per kind of failure (the message without its numbers),
/// with one full example each.
#[derive(Default)]
struct Failures(Vec<(String, usize, String)>);

impl Failures {
    fn add(&mut self, message: String) {
        let kind: String = message
            .split(" (")
            .next()
            .unwrap_or_default()
            .chars()
            .filter(|c| !c.is_ascii_digit() && *c != '.')
            .collect();
        match self.0.iter_mut().find(|f| f.0 == kind) {
            Some(f) => f.1 += 1,
            None => self.0.push((kind, 1, message)),
        }
    }
}

impl std::fmt::Display for Failures {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let mut v: Vec<_> = self.0.iter().collect();
        v.sort_by_key(|f| std::cmp::Reverse(f.1));
        let parts: Vec<String> = v
            .iter()
            .map(|(_, n, example)| format!("{n}× {example}"))
            .collect();
        write!(f, "{}", parts.join(", "))
    }
}

/// One arm's attempt at one goal.
struct Candidate<'a> {
    scene: &'a PlanningScene<'a>,
    goal: &'a Goal,
    shape: &'a ObjectShape,
    current: Pose,
    obstacles: &'a Obstacles,
    arm: Arm,
}

impl Planner {
    /// IK of `c.arm` to `pose` from `seed` axes (the working posture if `None`); the axes reached.
    fn reach(
        &self,
        ws: &mut PlannerData,
        c: &Candidate,
        pose: &Pose,
        seed: Option<&Axes>,
        what: &str,
    ) -> Result<Axes, String> {
        let posture = self.robot.work_posture;
        let mut work = self.robot.axes(c.arm, &self.robot.home_q);
        work[..7].copy_from_slice(&posture);
        // Seeds: the neighbouring waypoint, then the working posture turned about joint 1 toward the
        // wrist centre (joint 1 sets the plane of shoulder, elbow and wrist), then the working
        // posture itself.
        let wrist = pose.translation.vector - pose.rotation * Vector3::z() * WRIST_TO_TCP_M;
        let toward = self.bases[c.arm.index()].inverse() * Point3::from(wrist);
        let mut turned = work;
        let l = &self.robot.arm(c.arm).limits;
        turned[0] = toward.y.atan2(toward.x).clamp(l.lower[0], l.upper[0]);
        let seeds: Vec<Axes> = match seed {
            Some(s) => vec![*s, turned],
            None => vec![turned, work],
        };
        let mut best = f64::INFINITY;
        for s in seeds {
            ws.q.copy_from_slice(c.scene.robot_q);
            self.robot.set_axes(c.arm, &s, &mut ws.q);
            let r = solve_ik(
                &self.robot,
                c.arm,
                &mut ws.ik,
                pose,
                &posture,
                &self.ik,
                &mut ws.q,
            );
            if r.converged {
                return Ok(self.robot.axes(c.arm, &ws.q));
            }
            best = best.min(r.position_error_m);
        }
        Err(format!("IK failed at {what} ({:.0} mm off)", best * 1e3))
    }

    /// Object target poses to try: the goal itself, or for a symmetric object (whose heading the
    /// goal does not really fix) the goal at the object's current heading turned about its axis —
    /// the place approach from the arm's side and steps around it — nearest turn first: the object
    /// keeps its heading where the arm can place it so (a turn changes nothing for the person, but
    /// it turns the object's tags away from the camera).
    fn place_targets(&self, c: &Candidate, t_tcp_object: &Pose) -> Vec<Pose> {
        if !c.shape.symmetric {
            return vec![c.goal.target];
        }
        let heading = |p: &Pose| {
            let x = p.rotation * Vector3::x();
            x.y.atan2(x.x)
        };
        let kept =
            Rotation3::from_axis_angle(&Vector3::z_axis(), heading(&c.current) - heading(&c.goal.target));
        let target = c.goal.target * kept;
        let rigid = target * t_tcp_object.inverse();
        let a = rigid.rotation * Vector3::z();
        let to = target.translation.vector - self.shoulders[c.arm.index()].coords;
        let turn0 = to.y.atan2(to.x) - a.y.atan2(a.x);
        let step = self.config.approach_yaw_step_deg.to_radians();
        let n = self.config.approach_yaw_steps as i64;
        let wrap =
            |t: f64| (t + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU) - std::f64::consts::PI;
        let mut turns: Vec<f64> = (-n..=n)
            .map(|k| wrap(turn0 + k as f64 * step))
            .chain(std::iter::once(0.0))
            .collect();
        turns.sort_by(|x, y| x.abs().total_cmp(&y.abs()));
        turns.dedup_by(|x, y| (*x - *y).abs() < 1e-9);
        turns
            .into_iter()
            .map(|turn| target * Rotation3::from_axis_angle(&Vector3::z_axis(), turn))
            .collect()
    }

    fn pick_and_place(
        &self,
        ws: &mut PlannerData,
        c: &Candidate,
        r_pick: Rotation3<f64>,
    ) -> Result<Plan, String> {
        let cfg = &self.config;
        let grasp = c.current * Point3::from(c.shape.grasp_m);
        let t_pick = Pose::from_parts(Translation3::from(grasp.coords), r_pick);
        let t_tcp_object = t_pick.inverse() * c.current;
        let pick = self.reach(ws, c, &t_pick, None, "the grasp")?;
        let pre = self.reach(
            ws,
            c,
            &shifted(&t_pick, -(r_pick * Vector3::z()) * cfg.pre_grasp_m),
            Some(&pick),
            "the pre-grasp",
        )?;
        let lim = &self.robot.arm(c.arm).limits;
        let open = lim.upper[7];
        let closed = (c.shape.radius_m - 0.003).clamp(lim.lower[7], open);
        let g = |mut a: Axes, grip: f64| {
            a[7] = grip;
            a
        };
        let start = self.robot.axes(c.arm, c.scene.robot_q);
        let home = self.robot.axes(c.arm, &self.robot.home_q);
        let mut last = String::new();
        // Carry low first; over the other objects (transit height) if that collides.
        for &height in &cfg.carry_heights_m {
            let up = Vector3::z() * height;
            let lift = match self.reach(ws, c, &shifted(&t_pick, up), Some(&pick), "the lift") {
                Ok(l) => l,
                Err(e) => {
                    last = e;
                    continue;
                }
            };
            for target in self.place_targets(c, &t_tcp_object) {
                let t_place = target * t_tcp_object.inverse();
                let placed = (|| {
                    let place = self.reach(ws, c, &t_place, Some(&pick), "the place")?;
                    let above = self.reach(ws, c, &shifted(&t_place, up), Some(&place), "above the place")?;
                    let back = -(t_place.rotation * Vector3::z()) * cfg.pre_grasp_m;
                    let retreat = self.reach(ws, c, &shifted(&t_place, back), Some(&place), "the retreat")?;
                    Ok::<_, String>((place, above, retreat))
                })();
                let (place, above, retreat) = match placed {
                    Ok(v) => v,
                    Err(e) => {
                        last = e;
                        continue;
                    }
                };
                let waypoints = [
                    start,
                    g(pre, open),
                    g(pick, open),
                    g(pick, closed),
                    g(lift, closed),
                    g(above, closed),
                    g(place, closed),
                    g(place, open),
                    g(retreat, open),
                    home,
                ];
                let trajectory = Trajectory::through(&waypoints, lim);
                let contact = Contact {
                    object: c.goal.object,
                    kind: MotionKind::PickAndPlace,
                    start_s: trajectory.segment_start_s(3),
                    end_s: trajectory.segment_start_s(7),
                };
                if let Err(e) = self.check_motion(ws, c, &trajectory, &contact, Some(t_tcp_object), &target) {
                    last = e;
                    continue;
                }
                let t_final = self.tcp_pose(ws, c, &g(place, closed)) * t_tcp_object;
                return Ok(Plan {
                    arm: c.arm,
                    kind: MotionKind::PickAndPlace,
                    trajectory,
                    contact,
                    t_table_object_final: t_final,
                    candidates: 0,
                });
            }
        }
        Err(last)
    }

    fn push(&self, ws: &mut PlannerData, c: &Candidate, pitch: f64, yaw_offset: f64) -> Result<Plan, String> {
        let cfg = &self.config;
        let mut delta = c.goal.target.translation.vector - c.current.translation.vector;
        delta.z = 0.0;
        let dist = delta.norm();
        let d = delta / dist;
        let r = approach_rotation(d.y.atan2(d.x) + yaw_offset, pitch, false);
        let a = r * Vector3::z();
        let axis = c.current * Point3::from(c.shape.grasp_m);
        let t_contact = Pose::from_parts(Translation3::from(axis.coords - d * c.shape.radius_m), r);
        let contact_q = self.reach(ws, c, &t_contact, None, "the push contact")?;
        let pre = self.reach(
            ws,
            c,
            &shifted(&t_contact, -a * cfg.pre_grasp_m),
            Some(&contact_q),
            "before the push",
        )?;
        let steps = (dist / 0.05).ceil().max(1.0) as usize;
        let mut line = Vec::with_capacity(steps);
        let mut seed = contact_q;
        for i in 1..=steps {
            let at = shifted(&t_contact, delta * (i as f64 / steps as f64));
            seed = self.reach(ws, c, &at, Some(&seed), "along the push")?;
            line.push(seed);
        }
        let end = *line.last().unwrap_or(&contact_q);
        let t_end = shifted(&t_contact, delta);
        let retreat = self.reach(
            ws,
            c,
            &shifted(&t_end, -a * cfg.pre_grasp_m),
            Some(&end),
            "the retreat",
        )?;
        let lim = &self.robot.arm(c.arm).limits;
        let closed = |mut q: Axes| {
            q[7] = lim.lower[7];
            q
        };
        let mut waypoints = vec![
            self.robot.axes(c.arm, c.scene.robot_q),
            closed(pre),
            closed(contact_q),
        ];
        waypoints.extend(line.iter().map(|q| closed(*q)));
        waypoints.push(closed(retreat));
        waypoints.push(self.robot.axes(c.arm, &self.robot.home_q));
        let trajectory = Trajectory::through(&waypoints, lim);
        let contact = Contact {
            object: c.goal.object,
            kind: MotionKind::Push,
            start_s: trajectory.segment_start_s(2),
            end_s: trajectory.segment_start_s(2 + steps),
        };
        let moved = self.tcp_pose(ws, c, &end).translation.vector - t_contact.translation.vector;
        let mut t_final = c.current;
        t_final.translation.vector += Vector3::new(moved.x, moved.y, 0.0);
        self.check_motion(ws, c, &trajectory, &contact, None, &t_final)?;
        Ok(Plan {
            arm: c.arm,
            kind: MotionKind::Push,
            trajectory,
            contact,
            t_table_object_final: t_final,
            candidates: 0,
        })
    }

    fn tcp_pose(&self, ws: &mut PlannerData, c: &Candidate, axes: &Axes) -> Pose {
        ws.q.copy_from_slice(c.scene.robot_q);
        self.robot.set_axes(c.arm, axes, &mut ws.q);
        let _ =
            forward_kinematics_with_base(&self.robot.model, &mut ws.check, &self.robot.t_table_robot, &ws.q);
        frame_placement(&self.robot.model, &ws.check, self.robot.arm(c.arm).tcp)
    }

    /// Limits and collisions along the trajectory, sampled every `check_step_s`. During contact the
    /// object moves with the TCP (rigidly when grasped: `t_tcp_object`; in the plane when pushed).
    fn check_motion(
        &self,
        ws: &mut PlannerData,
        c: &Candidate,
        trajectory: &Trajectory,
        contact: &Contact,
        t_tcp_object: Option<Pose>,
        placed: &Pose,
    ) -> Result<(), String> {
        let samples = trajectory.samples(usize::MAX, self.config.check_step_s);
        let lim = &self.robot.arm(c.arm).limits;
        check_limits(&samples, lim, 1e-6).map_err(|v| format!("limit: {v}"))?;
        let mut contact_tcp: Option<Pose> = None;
        for (t, axes, _) in &samples {
            let tcp = self.tcp_pose(ws, c, axes);
            let in_contact = *t >= contact.start_s && *t <= contact.end_s;
            let object_pose = if in_contact {
                Some(match t_tcp_object {
                    Some(rel) => tcp * rel,
                    None => {
                        let from = *contact_tcp.get_or_insert(tcp);
                        let mv = tcp.translation.vector - from.translation.vector;
                        shifted(&c.current, Vector3::new(mv.x, mv.y, 0.0))
                    }
                })
            } else {
                None
            };
            let carried = object_pose.map(|p| c.shape.capsule(&p));
            // The moved object is an obstacle for the arm links (not the gripper) while it stands.
            let standing = (!in_contact).then(|| {
                let at = if *t < contact.start_s { c.current } else { *placed };
                (c.shape.name.as_str(), c.shape.cylinder(&at))
            });
            check_configuration(
                &self.robot,
                &ws.check,
                c.arm,
                Moving {
                    carried: carried.as_ref(),
                    standing: standing.as_ref(),
                },
                &self.table,
                c.obstacles,
                &self.config,
            )
            .map_err(|k| format!("collision at {t:.2} s: {} ({:.0} mm)", k.what, k.distance_m * 1e3))?;
        }
        Ok(())
    }
}
