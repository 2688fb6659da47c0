//! One arm's attempt at one goal: IK of the waypoints from good seeds, the TCP pose of a
//! configuration, the check of a whole motion against limits and collisions, and the tally of why
//! attempts failed.

use assist_model::{forward_kinematics_with_base, frame_placement, Pose};
use nalgebra::{Point3, Vector3};

use super::{shifted, Goal, Planner, PlannerData, PlanningScene, WRIST_TO_TCP_M};
use crate::arm::Arm;
use crate::collision::{check_configuration, Moving, Obstacles};
use crate::ik::solve_ik;
use crate::motion::Contact;
use crate::shapes::ObjectShape;
use crate::trajectory::{check_limits, Axes, Trajectory};

/// Why an arm's candidates failed: counts per kind of failure (the message without its numbers),
/// with one full example each.
#[derive(Default)]
pub(super) struct Failures(Vec<(String, usize, String)>);

impl Failures {
    pub(super) fn add(&mut self, message: String) {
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
pub(super) struct Candidate<'a> {
    pub(super) scene: &'a PlanningScene<'a>,
    pub(super) goal: &'a Goal,
    pub(super) shape: &'a ObjectShape,
    pub(super) current: Pose,
    pub(super) obstacles: &'a Obstacles,
    pub(super) arm: Arm,
}

impl Planner {
    /// IK of `c.arm` to `pose` from `seed` axes (the working posture if `None`); the axes reached.
    pub(super) fn reach(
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

    pub(super) fn tcp_pose(&self, ws: &mut PlannerData, c: &Candidate, axes: &Axes) -> Pose {
        ws.q.copy_from_slice(c.scene.robot_q);
        self.robot.set_axes(c.arm, axes, &mut ws.q);
        let _ =
            forward_kinematics_with_base(&self.robot.model, &mut ws.check, &self.robot.t_table_robot, &ws.q);
        frame_placement(&self.robot.model, &ws.check, self.robot.arm(c.arm).tcp)
    }

    /// Limits and collisions along the trajectory, sampled every `check_step_s`. During contact the
    /// object moves with the TCP (rigidly when grasped: `t_tcp_object`; in the plane when pushed).
    pub(super) fn check_motion(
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
