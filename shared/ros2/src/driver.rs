//! [`Ros2Driver`]: the robot adapter's [`Driver`] for arms under ROS 2 joint trajectory
//! controllers (ros2_control's `joint_trajectory_controller`, e.g. the KUKA LBR stack).
//!
//! - A command goes out as one `trajectory_msgs/JointTrajectory` per arm (and one to the gripper's
//!   controller), stamped zero (start on arrival), its points after the start as planned. It
//!   starts only from fresh feedback (a JointState younger than `feedback_timeout_s`) within
//!   `start_tolerance_rad` of the command's first point.
//! - `sensor_msgs/JointState` is the feedback and the robot's measured configuration; joint names
//!   are learned from it ([`crate::arm_link`]).
//! - The controller does not follow when, during a motion, a joint is more than
//!   `tracking_error_rad` from the commanded path over its last `feedback_latency_s`, the feedback
//!   is older than `feedback_timeout_s`, or the arm is not within `goal_tolerance_rad` of the end
//!   `settle_timeout_s` after it: the arm is stopped and the driver enters
//!   [`DriverMode::Fault`] (the adapter aborts the goal for good), refusing commands until
//!   [`Driver::release`] (the operator's e-stop release).
//! - A stop (e-stop, abort, speed scale 0) sends each arm one point where a linear deceleration
//!   from its speed ends, `stop_time_s` ahead; this is not a safety-rated stop (the robot's own
//!   e-stop circuit is). A speed-scale change re-times the rest of the motion and sends it again.
//! - The gripper is not checked for tracking: fingers stop at the object they grasp.

use std::time::{Duration, Instant};

use anyhow::Result;
use assist_robot::arm::{Arm, AXES};
use assist_robot::driver::{interpolate, Driver, DriverMode, DriverStatus};
use assist_robot::{ArmCommand, Robot};

use crate::arm_link::{ArmLink, Measured};
use crate::config::{FollowConfig, Ros2Config};
use crate::node::Ros2Node;
use ros2_client::dds::rustdds::mio1;

/// A trajectory point: time s, axes, axis velocities.
type Point = (f64, [f64; AXES], [f64; AXES]);

/// The motion being executed.
struct Active {
    cmd: ArmCommand,
    /// Time along the path, s (advances with the speed scale).
    path_s: f64,
    /// The driver's clock at the last update, s.
    last_s: f64,
    /// The speed scale the controller's trajectory was timed with, and when it was sent (driver
    /// clock, s).
    sent_scale: f64,
    sent_at_s: f64,
    /// Positions the arm may also be at until a time on the driver's clock (s), whatever the
    /// path says: where it was when a re-timed rest was sent (the controller splines from there),
    /// and the stop point while held at speed 0.
    transition: Vec<([f64; AXES], f64)>,
}

/// The driver (see the module documentation).
pub struct Ros2Driver {
    robot: Robot,
    follow: FollowConfig,
    links: [Option<ArmLink>; 2],
    /// Measured configuration, model order (rad, m); home until the first feedback.
    q: Vec<f64>,
    /// `q` with the active arm at its setpoint along the command.
    q_commanded: Vec<f64>,
    mode: DriverMode,
    fault: Option<String>,
    active: Option<Active>,
    speed_scale: f64,
    problems: Vec<String>,
    /// Ready while a JointState waits to be taken: a mio poll the links' subscriptions are
    /// registered with ([`Self::wait_feedback`]).
    feedback: mio1::Poll,
    events: mio1::Events,
    // Dropped after the links: their readers and writers belong to its participant.
    node: Ros2Node,
}

impl Ros2Driver {
    /// Joins the DDS domain of `config` and opens every configured arm's topics.
    pub fn new(robot: Robot, config: &Ros2Config) -> Result<Self> {
        let mut node = Ros2Node::new(&config.dds)?;
        let mut links: [Option<ArmLink>; 2] = [None, None];
        for topics in &config.arm {
            let arm = if topics.arm == "left" {
                Arm::Left
            } else {
                Arm::Right
            };
            links[arm.index()] = Some(ArmLink::open(&mut node, topics)?);
        }
        let feedback = mio1::Poll::new()?;
        for link in links.iter_mut().flatten() {
            link.register(feedback.registry())?;
        }
        Ok(Self {
            q: robot.home_q.clone(),
            q_commanded: robot.home_q.clone(),
            robot,
            follow: config.follow.clone(),
            links,
            mode: DriverMode::Idle,
            fault: None,
            active: None,
            speed_scale: 1.0,
            problems: Vec::new(),
            feedback,
            events: mio1::Events::with_capacity(4),
            node,
        })
    }

    /// Blocks until a JointState has arrived since the last take, at most `timeout`; whether one
    /// has. The next [`Driver::update`] takes it.
    pub fn wait_feedback(&mut self, timeout: Duration) -> bool {
        self.feedback.poll(&mut self.events, Some(timeout)).is_ok() && !self.events.is_empty()
    }

    /// Whether a command for `arm` could start at `now_s`: fresh feedback with the joints' names
    /// learned and every controller's subscription matched (else why not).
    pub fn ready(&mut self, arm: Arm, now_s: f64) -> Result<(), String> {
        let now_s = self.poll(now_s);
        self.fresh(arm, now_s)?;
        self.link(arm)?.matched(&self.node).map_err(|e| format!("{e:#}"))
    }

    /// Takes the feedback that arrived; the measured arms' joints go into `q`. Returns the time
    /// after it (a take can be delayed, and `now_s` was read before): `now_s` plus what it took.
    fn poll(&mut self, now_s: f64) -> f64 {
        let began = Instant::now();
        // Clears the descriptor's readiness; the JointStates are then taken until none is left.
        let _ = self.feedback.poll(&mut self.events, Some(Duration::ZERO));
        let clock = || now_s + began.elapsed().as_secs_f64();
        for arm in Arm::BOTH {
            let Some(link) = self.links[arm.index()].as_mut() else {
                continue;
            };
            link.poll(clock, &mut self.problems);
            let gripper = self.robot.axes(arm, &self.q)[7];
            if let Some(m) = link.measured(gripper) {
                self.robot.set_axes(arm, &m.axes, &mut self.q);
            }
        }
        if self.active.is_none() {
            self.q_commanded.copy_from_slice(&self.q);
        }
        clock()
    }

    /// The fresh measurement of `arm` at `now_s`, or why there is none.
    fn fresh(&self, arm: Arm, now_s: f64) -> std::result::Result<Measured, String> {
        let link = self.links[arm.index()].as_ref().ok_or_else(|| {
            format!(
                "the {} arm has no controller in the ROS 2 configuration",
                arm.name()
            )
        })?;
        let gripper = self.robot.axes(arm, &self.q)[7];
        match link.measured(gripper) {
            Some(m) if now_s - m.arrived_s <= self.follow.feedback_timeout_s => Ok(m),
            Some(m) => Err(format!(
                "no JointState on {} for {:.0} ms (timeout {:.0} ms)",
                link.state_topic(),
                (now_s - m.arrived_s) * 1e3,
                self.follow.feedback_timeout_s * 1e3
            )),
            None => Err(format!("no JointState on {} yet", link.state_topic())),
        }
    }

    /// Sends the rest of the active motion from its path time, timed for the speed scale (scale 0:
    /// a stop); the arm's way from where it is to the new motion becomes part of what it may do.
    fn send_rest(&mut self) -> Result<(), String> {
        let Some(a) = self.active.as_ref() else {
            return Ok(());
        };
        let (arm, path_s, now_s, was, scale) =
            (a.cmd.arm, a.path_s, a.last_s, a.sent_scale, self.speed_scale);
        let gripper = self.robot.axes(arm, &self.q)[7];
        let from = self.links[arm.index()]
            .as_ref()
            .and_then(|l| l.measured(gripper))
            .map(|m| m.axes);
        let latency_s = self.follow.feedback_latency_s;
        let mut allowed = Vec::new();
        if scale <= 0.0 {
            let (p, v) = path_state(&a.cmd.points, path_s);
            let stop = self.send_stop(arm, p, v.map(|x| x * was))?;
            allowed.push((stop, f64::INFINITY));
            allowed.extend(from.map(|f| (f, now_s + self.follow.stop_time_s + latency_s)));
        } else {
            let points = self.rest_points(arm, &a.cmd.points, path_s, scale, from);
            if path_s > 0.0 {
                // The controller splines from where the arm is to the first point.
                let until = now_s + points[0].0 + latency_s;
                allowed.extend(from.map(|f| (f, until)));
                allowed.push((points[0].1, until));
            }
            self.link(arm)?
                .send(&self.node, &points)
                .map_err(|e| format!("{e:#}"))?;
        }
        let settle_s = allowed
            .iter()
            .map(|x| x.1)
            .filter(|t| t.is_finite())
            .fold(now_s + latency_s, f64::max);
        if let Some(a) = self.active.as_mut() {
            a.sent_scale = scale;
            a.sent_at_s = now_s;
            // What an earlier stop held is left once the arm is on its new way.
            a.transition
                .iter_mut()
                .for_each(|(_, until)| *until = until.min(settle_s));
            a.transition.extend(allowed);
        }
        Ok(())
    }

    /// The points of `points` after path time `path_s`, re-timed for speed `scale` (time from now,
    /// s). Sent again (`path_s` > 0), the first is at least a feedback latency ahead and far
    /// enough from the arm's measurement `from` for the planning speeds (the points before it
    /// are dropped: the arm joins the path there).
    fn rest_points(
        &self,
        arm: Arm,
        points: &[Point],
        path_s: f64,
        scale: f64,
        from: Option<[f64; AXES]>,
    ) -> Vec<Point> {
        let lead_s = if path_s > 0.0 {
            self.follow.feedback_latency_s
        } else {
            0.0
        };
        let last = points[points.len() - 1].1;
        let mut rest: Vec<_> = points
            .iter()
            .map(|(t, p, v)| ((t - path_s) / scale, *p, v.map(|x| x * scale)))
            .filter(|p| p.0 > lead_s.max(1e-6))
            .collect();
        if rest.is_empty() {
            rest.push((lead_s.max(1e-3), last, [0.0; AXES]));
        }
        let (Some(from), true) = (from, path_s > 0.0) else {
            return rest;
        };
        let limits = &self.robot.arm(arm).limits;
        let needed_s = |p: &[f64; AXES]| {
            (0..7)
                .map(|k| (p[k] - from[k]).abs() / limits.velocity[k])
                .fold(0.0, f64::max)
        };
        match rest.iter().position(|(t, p, _)| *t >= needed_s(p)) {
            Some(i) => {
                rest.drain(..i);
                rest
            }
            None => vec![(needed_s(&last).max(lead_s), last, [0.0; AXES])],
        }
    }

    fn link(&self, arm: Arm) -> Result<&ArmLink, String> {
        self.links[arm.index()]
            .as_ref()
            .ok_or_else(|| format!("the {} arm has no controller", arm.name()))
    }

    /// Sends one point where decelerating linearly from `velocity` at `position` ends; returns it.
    fn send_stop(
        &self,
        arm: Arm,
        position: [f64; AXES],
        velocity: [f64; AXES],
    ) -> Result<[f64; AXES], String> {
        let t = self.follow.stop_time_s;
        let limits = &self.robot.arm(arm).limits;
        let stop: [f64; AXES] = std::array::from_fn(|k| {
            (position[k] + 0.5 * t * velocity[k]).clamp(limits.lower[k], limits.upper[k])
        });
        self.link(arm)?
            .send(&self.node, &[(t, stop, [0.0; AXES])])
            .map_err(|e| format!("{e:#}"))?;
        Ok(stop)
    }

    /// Stops every arm: the active one from its commanded path, the others from their measurement.
    fn stop_all(&mut self) {
        let active = self.active.take();
        for arm in Arm::BOTH {
            let Some(link) = self.links[arm.index()].as_ref() else {
                continue;
            };
            let from_path = active.as_ref().filter(|a| a.cmd.arm == arm).map(|a| {
                let (p, v) = path_state(&a.cmd.points, a.path_s);
                (p, v.map(|x| x * a.sent_scale))
            });
            let gripper = self.robot.axes(arm, &self.q)[7];
            let (p, v) = match (from_path, link.measured(gripper)) {
                (Some(pv), _) => pv,
                (None, Some(m)) => {
                    let mut v = [0.0; AXES];
                    v[..7].copy_from_slice(&m.velocity);
                    (m.axes, v)
                }
                // Never measured: nothing was commanded either.
                (None, None) => continue,
            };
            if let Err(e) = self.send_stop(arm, p, v) {
                self.problems
                    .push(format!("stopping the {} arm: {e}", arm.name()));
            }
        }
    }

    /// Stops and enters the fault `why`.
    fn enter_fault(&mut self, why: String) -> DriverStatus {
        self.stop_all();
        self.problems.push(format!("controller fault: {why}"));
        self.fault = Some(why);
        self.mode = DriverMode::Fault;
        DriverStatus {
            mode: self.mode,
            goal_id: 0,
            finished: None,
        }
    }

    /// The check of the active motion against the fresh measurement `m`: the reason it does not
    /// follow, or whether it is done.
    fn follows(&self, a: &Active, m: &Measured, now_wall_end_s: Option<f64>) -> Result<bool, String> {
        let f = &self.follow;
        let names = self.link(a.cmd.arm)?.joint_names().cloned().unwrap_or_default();
        let end = a.cmd.points.last().map_or(0.0, |p| p.0);
        // The path over the feedback's latency, sampled: the joint must be inside its span.
        let samples: Vec<[f64; AXES]> = (0..=4)
            .map(|i| {
                interpolate(
                    &a.cmd.points,
                    a.path_s - f.feedback_latency_s * f64::from(i) / 4.0,
                )
            })
            .collect();
        let held = a
            .transition
            .iter()
            .filter(|(_, until)| a.last_s <= *until)
            .map(|(p, _)| p);
        let allowed: Vec<&[f64; AXES]> = samples.iter().chain(held).collect();
        for k in 0..7 {
            let lo = allowed.iter().map(|s| s[k]).fold(f64::INFINITY, f64::min);
            let hi = allowed.iter().map(|s| s[k]).fold(f64::NEG_INFINITY, f64::max);
            let err = (lo - m.axes[k]).max(m.axes[k] - hi).max(0.0);
            if err > f.tracking_error_rad {
                return Err(format!(
                    "joint {} is {err:.3} rad off the commanded path {:.2} s into it (at {:.3} rad, the path allows {lo:.3}..{hi:.3}; bound {:.3} rad, feedback {:.0} ms old, speed {:.2}): the controller does not follow",
                    names[k],
                    a.path_s,
                    m.axes[k],
                    f.tracking_error_rad,
                    (a.last_s - m.arrived_s) * 1e3,
                    a.sent_scale
                ));
            }
        }
        if a.path_s < end {
            return Ok(false);
        }
        let last = &a.cmd.points[a.cmd.points.len() - 1].1;
        let off = (0..7).map(|k| (last[k] - m.axes[k]).abs()).fold(0.0, f64::max);
        if off <= f.goal_tolerance_rad {
            return Ok(true);
        }
        match now_wall_end_s {
            Some(late) if late > f.settle_timeout_s => Err(format!(
                "{off:.4} rad from the final point {late:.2} s after the planned end (tolerance {:.4} rad)",
                f.goal_tolerance_rad
            )),
            _ => Ok(false),
        }
    }
}

/// Positions and velocities of the path at time `t` s (velocities by central difference).
fn path_state(points: &[(f64, [f64; AXES], [f64; AXES])], t: f64) -> ([f64; AXES], [f64; AXES]) {
    let h = 1e-3;
    let (a, b) = (interpolate(points, t - h), interpolate(points, t + h));
    (
        interpolate(points, t),
        std::array::from_fn(|k| (b[k] - a[k]) / (2.0 * h)),
    )
}

impl Driver for Ros2Driver {
    fn joint_positions(&self) -> &[f64] {
        &self.q
    }

    fn start(&mut self, command: ArmCommand, now_s: f64) -> std::result::Result<(), String> {
        match self.mode {
            DriverMode::Halted => return Err("halted by the e-stop".into()),
            DriverMode::Executing => return Err("busy with another command".into()),
            DriverMode::Fault => return Err(format!("in fault: {}", self.fault.as_deref().unwrap_or("?"))),
            DriverMode::Idle => {}
        }
        let now_s = self.poll(now_s);
        let arm = command.arm;
        let m = self.fresh(arm, now_s)?;
        let Some(first) = command.points.first() else {
            return Err("the command has no points".into());
        };
        let names = self.link(arm)?.joint_names().cloned().unwrap_or_default();
        if let Some(k) = (0..7).find(|&k| (first.1[k] - m.axes[k]).abs() > self.follow.start_tolerance_rad) {
            return Err(format!(
                "the command starts joint {} at {:.4} rad, the arm is at {:.4}",
                names[k], first.1[k], m.axes[k]
            ));
        }
        let gripper_moves = command.points.iter().any(|p| (p.1[7] - first.1[7]).abs() > 1e-4);
        if gripper_moves && !self.link(arm)?.has_gripper() {
            return Err(format!(
                "the command moves the {} gripper, which has no controller",
                arm.name()
            ));
        }
        self.active = Some(Active {
            cmd: command,
            path_s: 0.0,
            last_s: now_s,
            sent_scale: self.speed_scale,
            sent_at_s: now_s,
            transition: Vec::new(),
        });
        if let Err(e) = self.send_rest() {
            self.active = None;
            return Err(e);
        }
        self.mode = DriverMode::Executing;
        Ok(())
    }

    fn update(&mut self, now_s: f64) -> DriverStatus {
        let now_s = self.poll(now_s);
        let Some(mut a) = self.active.take() else {
            return DriverStatus {
                mode: self.mode,
                goal_id: 0,
                finished: None,
            };
        };
        // The path runs at the speed the controller was sent (a smaller change is not re-sent).
        a.path_s += a.sent_scale * (now_s - a.last_s).max(0.0);
        a.last_s = now_s;
        a.transition.retain(|(_, until)| *until >= now_s);
        self.q_commanded.copy_from_slice(&self.q);
        let setpoint = interpolate(&a.cmd.points, a.path_s);
        self.robot.set_axes(a.cmd.arm, &setpoint, &mut self.q_commanded);
        let goal_id = a.cmd.goal_id;
        let end = a.cmd.points.last().map_or(0.0, |p| p.0);
        let m = match self.fresh(a.cmd.arm, now_s) {
            Ok(m) => m,
            Err(why) => {
                self.active = Some(a);
                return self.enter_fault(why);
            }
        };
        // Past the end, the path time is wall time since the end at full speed.
        let late = (a.path_s > end).then_some(a.path_s - end);
        let verdict = self.follows(&a, &m, late);
        // Slower (and a stop) at once; faster only once the last re-send has had its time.
        let change = self.speed_scale - a.sent_scale;
        let rescale = ((self.speed_scale <= 0.0) != (a.sent_scale <= 0.0))
            || change < -self.follow.rescale_step
            || (change > self.follow.rescale_step && now_s - a.sent_at_s >= self.follow.faster_after_s);
        self.active = Some(a);
        match verdict {
            Err(why) => self.enter_fault(why),
            Ok(true) => {
                self.active = None;
                self.mode = DriverMode::Idle;
                DriverStatus {
                    mode: self.mode,
                    goal_id: 0,
                    finished: Some(goal_id),
                }
            }
            Ok(false) => {
                if rescale && end > 0.0 {
                    if let Err(e) = self.send_rest() {
                        return self.enter_fault(e);
                    }
                }
                DriverStatus {
                    mode: self.mode,
                    goal_id,
                    finished: None,
                }
            }
        }
    }

    fn halt(&mut self) {
        self.stop_all();
        self.mode = DriverMode::Halted;
    }

    fn abort(&mut self) {
        self.stop_all();
        if self.mode != DriverMode::Fault {
            self.mode = DriverMode::Idle;
        }
    }

    fn release(&mut self) {
        if matches!(self.mode, DriverMode::Halted | DriverMode::Fault) {
            self.mode = DriverMode::Idle;
            self.fault = None;
        }
    }

    fn set_speed_scale(&mut self, scale: f64) {
        self.speed_scale = if scale.is_finite() {
            scale.clamp(0.0, 1.0)
        } else {
            0.0
        };
    }

    fn commanded_positions(&self) -> &[f64] {
        &self.q_commanded
    }

    fn applied_speed_scale(&self) -> f64 {
        self.active.as_ref().map_or(self.speed_scale, |a| a.sent_scale)
    }

    fn start_tolerance(&self) -> f64 {
        self.follow.start_tolerance_rad
    }

    fn fault(&self) -> Option<&str> {
        self.fault.as_deref()
    }

    fn take_problems(&mut self) -> Vec<String> {
        std::mem::take(&mut self.problems)
    }
}
