//! The interface to an arm controller, and the simulated robot behind it.
//!
//! # Writing a driver for a real robot
//! The adapter plans one motion at a time and hands it over as an [`ArmCommand`]: uniformly timed
//! points (time from start s, 7 joint positions rad, the gripper's finger position m, and their
//! velocities), already checked against every position, speed and acceleration limit. A driver:
//! - [`Driver::start`]s a command only when it is idle and the command's first point matches the
//!   arm's measured positions (within [`START_TOLERANCE`]); it interpolates between points (cubic
//!   Hermite on positions and velocities is exact enough at ≤ 20 ms spacing) and streams setpoints
//!   to the controller (e.g. KUKA FRI at 1 kHz, or a ROS 2 `FollowJointTrajectory` action);
//! - reports measured positions on every [`Driver::update`] and when the command has finished;
//! - [`Driver::halt`]s at once on an e-stop (controlled stop of category 1 on a real arm) and
//!   refuses commands until [`Driver::release`];
//! - ignores [`ArmCommand::contact`], which only the simulator needs (a real arm moves real objects);
//! - reports its start tolerance (a real measurement jitters), its setpoints
//!   ([`Driver::commanded_positions`]) and the speed scale it applies, a fault that stopped the arm
//!   ([`Driver::fault`]) and the bad input it refused ([`Driver::take_problems`]).
//!
//! `assist_ros2::Ros2Driver` (`shared/ros2`) is the driver for ROS 2 joint trajectory controllers.

use assist_model::{forward_kinematics_with_base, frame_placement, Data, Pose};
use assist_world::on_table_top;
use nalgebra::Vector3;

use crate::arm::{Arm, Robot, AXES};
use crate::motion::{ArmCommand, MotionKind};
use crate::trajectory::Axes;

/// Largest difference between a command's first point and the measured positions, rad or m.
pub const START_TOLERANCE: f64 = 1e-3;

/// What a driver is doing.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DriverMode {
    /// No motion.
    Idle,
    /// Executing a command.
    Executing,
    /// Halted by the e-stop.
    Halted,
    /// The controller reported a fault.
    Fault,
}

impl DriverMode {
    /// The code in `RobotState::mode` (0 idle, 1 executing, 2 halted, 3 fault).
    pub fn code(self) -> u32 {
        match self {
            DriverMode::Idle => 0,
            DriverMode::Executing => 1,
            DriverMode::Halted => 2,
            DriverMode::Fault => 3,
        }
    }
}

/// The result of one [`Driver::update`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DriverStatus {
    /// Mode after the update.
    pub mode: DriverMode,
    /// Goal of the command being executed (0 if none).
    pub goal_id: u64,
    /// The goal whose command finished during this update, if any.
    pub finished: Option<u64>,
}

/// An arm controller.
pub trait Driver {
    /// Measured configuration of the whole robot, model order (rad, m).
    fn joint_positions(&self) -> &[f64];
    /// Starts `command`; an error says why it was refused (busy, halted, wrong start).
    fn start(&mut self, command: ArmCommand, now_s: f64) -> Result<(), String>;
    /// Advances to time `now_s` (s, any monotonic clock) and reports.
    fn update(&mut self, now_s: f64) -> DriverStatus;
    /// Stops all motion at once and drops the command.
    fn halt(&mut self);
    /// Leaves the halted state; motion resumes only with a new command.
    fn release(&mut self);
    /// Stops the motion (controlled stop) and drops the command, staying ready for a new one
    /// (a motion the adapter gave up: watchdog, separation).
    fn abort(&mut self) {
        self.halt();
        self.release();
    }
    /// Scales the speed along the running command's path, 0 (hold still) to 1 (as planned); the
    /// path does not change (a real arm: the controller's speed override). Held until changed.
    fn set_speed_scale(&mut self, scale: f64);
    /// The configuration the driver commands now, model order (rad, m): the setpoints along the
    /// running command (they follow the speed scale at once; a real arm's measurement lags
    /// them). Without a command, or in the simulator, the measured one.
    fn commanded_positions(&self) -> &[f64] {
        self.joint_positions()
    }
    /// The speed scale the setpoints move at now (the last one set, unless the driver applies
    /// changes later, e.g. only when they are large enough to re-send the motion).
    fn applied_speed_scale(&self) -> f64;
    /// Largest difference between a command's first point and the measured positions it accepts
    /// (rad or m): a plan made from positions that moved less than half of it still starts.
    fn start_tolerance(&self) -> f64 {
        START_TOLERANCE
    }
    /// Why the driver is in [`DriverMode::Fault`] (the controller did not follow, feedback
    /// stopped); it has stopped the arm. Cleared by [`Driver::release`].
    fn fault(&self) -> Option<&str> {
        None
    }
    /// Bad input the driver received since the last call (one line each), for the status.
    fn take_problems(&mut self) -> Vec<String> {
        Vec::new()
    }
    /// Tells the driver where an object is (perception). Real drivers ignore it.
    fn observe_object(&mut self, _object: usize, _t_table_object: &Pose) {}
    /// Objects the driver itself has moved, with their poses (simulation only; real drivers: none).
    fn moved_objects(&self) -> Vec<(usize, Pose)> {
        Vec::new()
    }
}

/// A boxed driver is a driver (the daemon picks the simulated or a real one at start).
impl<D: Driver + ?Sized> Driver for Box<D> {
    fn joint_positions(&self) -> &[f64] {
        (**self).joint_positions()
    }
    fn start(&mut self, command: ArmCommand, now_s: f64) -> Result<(), String> {
        (**self).start(command, now_s)
    }
    fn update(&mut self, now_s: f64) -> DriverStatus {
        (**self).update(now_s)
    }
    fn halt(&mut self) {
        (**self).halt();
    }
    fn release(&mut self) {
        (**self).release();
    }
    fn abort(&mut self) {
        (**self).abort();
    }
    fn set_speed_scale(&mut self, scale: f64) {
        (**self).set_speed_scale(scale);
    }
    fn commanded_positions(&self) -> &[f64] {
        (**self).commanded_positions()
    }
    fn applied_speed_scale(&self) -> f64 {
        (**self).applied_speed_scale()
    }
    fn start_tolerance(&self) -> f64 {
        (**self).start_tolerance()
    }
    fn fault(&self) -> Option<&str> {
        (**self).fault()
    }
    fn take_problems(&mut self) -> Vec<String> {
        (**self).take_problems()
    }
    fn observe_object(&mut self, object: usize, t_table_object: &Pose) {
        (**self).observe_object(object, t_table_object);
    }
    fn moved_objects(&self) -> Vec<(usize, Pose)> {
        (**self).moved_objects()
    }
}

/// How the simulator holds an object.
#[derive(Debug, Clone, Copy)]
enum Hold {
    /// Rigidly: the object's pose in the TCP frame.
    Grasp(Pose),
    /// Pushed: TCP and object poses when contact began.
    Push { tcp: Pose, object: Pose },
}

/// The simulated robot: executes commands in (simulated) real time, carries grasped objects
/// rigidly, moves pushed ones with the TCP's planar motion, and lets released objects settle
/// upright on the table top (z = 0).
#[derive(Debug, Clone)]
pub struct SimDriver {
    robot: Robot,
    data: Data,
    q: Vec<f64>,
    mode: DriverMode,
    /// The command, its time along the path (s) and the wall time of the last update (s).
    active: Option<(ArmCommand, f64, f64)>,
    /// Speed along the path, 0..=1.
    speed_scale: f64,
    hold: Option<Hold>,
    objects: Vec<Option<Pose>>,
    moved: Vec<bool>,
}

impl SimDriver {
    /// A simulated robot at its home configuration.
    pub fn new(robot: Robot, n_objects: usize) -> Self {
        let q = robot.home_q.clone();
        Self {
            data: Data::new(&robot.model),
            robot,
            q,
            mode: DriverMode::Idle,
            active: None,
            speed_scale: 1.0,
            hold: None,
            objects: vec![None; n_objects],
            moved: vec![false; n_objects],
        }
    }

    fn tcp(&mut self, arm: Arm) -> Pose {
        let _ = forward_kinematics_with_base(
            &self.robot.model,
            &mut self.data,
            &self.robot.t_table_robot,
            &self.q,
        );
        frame_placement(&self.robot.model, &self.data, self.robot.arm(arm).tcp)
    }
}

/// Cubic Hermite interpolation of a command's points (time from start s, positions, velocities)
/// at time `t` s; before the first point its positions, after the last the last's.
pub fn interpolate(points: &[(f64, Axes, Axes)], t: f64) -> Axes {
    let last = points.len() - 1;
    if t <= points[0].0 {
        return points[0].1;
    }
    if t >= points[last].0 {
        return points[last].1;
    }
    let i = points.partition_point(|p| p.0 <= t) - 1;
    let (t0, p0, v0) = &points[i];
    let (t1, p1, v1) = &points[i + 1];
    let h = t1 - t0;
    let s = (t - t0) / h;
    let (h00, h10, h01, h11) = (
        2.0 * s.powi(3) - 3.0 * s * s + 1.0,
        s.powi(3) - 2.0 * s * s + s,
        -2.0 * s.powi(3) + 3.0 * s * s,
        s.powi(3) - s * s,
    );
    std::array::from_fn(|k| h00 * p0[k] + h10 * h * v0[k] + h01 * p1[k] + h11 * h * v1[k])
}

impl Driver for SimDriver {
    fn joint_positions(&self) -> &[f64] {
        &self.q
    }

    fn start(&mut self, command: ArmCommand, now_s: f64) -> Result<(), String> {
        match self.mode {
            DriverMode::Halted => return Err("halted by the e-stop".into()),
            DriverMode::Executing => return Err("busy with another command".into()),
            DriverMode::Fault => return Err("in fault".into()),
            DriverMode::Idle => {}
        }
        let Some(first) = command.points.first() else {
            return Err("the command has no points".into());
        };
        let now = self.robot.axes(command.arm, &self.q);
        if let Some(k) = (0..AXES).find(|&k| (first.1[k] - now[k]).abs() > START_TOLERANCE) {
            return Err(format!(
                "the command starts at {:.4} on axis {k}, the arm is at {:.4}",
                first.1[k], now[k]
            ));
        }
        self.active = Some((command, 0.0, now_s));
        self.mode = DriverMode::Executing;
        Ok(())
    }

    fn update(&mut self, now_s: f64) -> DriverStatus {
        let Some((cmd, path_s, last_s)) = self.active.take() else {
            return DriverStatus {
                mode: self.mode,
                goal_id: 0,
                finished: None,
            };
        };
        let t = path_s + self.speed_scale * (now_s - last_s).max(0.0);
        let axes = interpolate(&cmd.points, t);
        let mut q = std::mem::take(&mut self.q);
        self.robot.set_axes(cmd.arm, &axes, &mut q);
        self.q = q;
        if let Some(c) = cmd.contact {
            let tcp = self.tcp(cmd.arm);
            let inside = t >= c.start_s && t <= c.end_s;
            if let Some(object) = self.objects.get(c.object).copied().flatten() {
                if inside && self.hold.is_none() {
                    self.hold = Some(match c.kind {
                        MotionKind::PickAndPlace => Hold::Grasp(tcp.inverse() * object),
                        MotionKind::Push => Hold::Push { tcp, object },
                    });
                }
                match self.hold {
                    Some(Hold::Grasp(rel)) => self.objects[c.object] = Some(tcp * rel),
                    Some(Hold::Push { tcp: from, object }) => {
                        let mv = tcp.translation.vector - from.translation.vector;
                        let mut p = object;
                        p.translation.vector += Vector3::new(mv.x, mv.y, 0.0);
                        self.objects[c.object] = Some(p);
                    }
                    None => {}
                }
                if self.hold.is_some() {
                    self.moved[c.object] = true;
                }
                if t > c.end_s && self.hold.take().is_some() {
                    self.objects[c.object] = self.objects[c.object].map(|p| on_table_top(&p));
                }
            }
        }
        let done = t >= cmd.points.last().map_or(0.0, |p| p.0);
        let goal_id = cmd.goal_id;
        if done {
            self.mode = DriverMode::Idle;
            self.hold = None;
        } else {
            self.active = Some((cmd, t, now_s));
        }
        DriverStatus {
            mode: self.mode,
            goal_id: if done { 0 } else { goal_id },
            finished: done.then_some(goal_id),
        }
    }

    fn halt(&mut self) {
        self.active = None;
        self.hold = None;
        self.mode = DriverMode::Halted;
    }

    fn release(&mut self) {
        if self.mode == DriverMode::Halted {
            self.mode = DriverMode::Idle;
        }
    }

    fn set_speed_scale(&mut self, scale: f64) {
        self.speed_scale = if scale.is_finite() {
            scale.clamp(0.0, 1.0)
        } else {
            0.0
        };
    }

    fn applied_speed_scale(&self) -> f64 {
        self.speed_scale
    }

    fn observe_object(&mut self, object: usize, t_table_object: &Pose) {
        // Perception of an object the simulator holds or has moved does not override it.
        if let Some(slot) = self.objects.get_mut(object) {
            if !self.moved[object] || slot.is_none() {
                *slot = Some(*t_table_object);
            }
        }
    }

    fn moved_objects(&self) -> Vec<(usize, Pose)> {
        self.objects
            .iter()
            .enumerate()
            .filter(|(i, _)| self.moved[*i])
            .filter_map(|(i, p)| p.map(|p| (i, p)))
            .collect()
    }
}
