//! One arm's attempt at one goal: IK of the waypoints from good seeds, the TCP pose of a
//! configuration, the check of a whole motion against limits and collisions, and the tally of why
//! attempts failed.

use assist_model::{forward_kinematics_subtree, forward_kinematics_with_base, frame_placement, Pose};
use nalgebra::Vector3;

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

/// A motion being checked: the candidate, its contact, the object in the TCP frame while held
/// (`None`: pushed), the TCP where a push starts, where the object is placed, and the motion's
/// number of samples.
struct Motion<'a> {
    c: &'a Candidate<'a>,
    contact: &'a Contact,
    t_tcp_object: Option<Pose>,
    contact_tcp: Option<Pose>,
    placed: &'a Pose,
    n: usize,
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
        // A wrist centre beyond the arm's reach from its shoulder: no configuration gets there
        // (not even within the IK's tolerances, which let the wrist be off by the position
        // tolerance plus the orientation tolerance's arc), and the IK would only find that out
        // after all its iterations.
        let wrist = Planner::wrist_centre(pose);
        let beyond = (wrist - self.shoulders[c.arm.index()]).norm() - self.wrist_reach_m[c.arm.index()];
        if beyond > self.ik.tolerance_m + WRIST_TO_TCP_M * self.ik.tolerance_rad {
            return Err(format!(
                "IK failed at {what} (the wrist {:.0} mm out of reach)",
                beyond * 1e3
            ));
        }
        let posture = self.robot.work_posture;
        let mut work = self.robot.axes(c.arm, &self.robot.home_q);
        work[..7].copy_from_slice(&posture);
        // Seeds: the neighbouring waypoint, then the working posture turned about joint 1 toward the
        // wrist centre (joint 1 sets the plane of shoulder, elbow and wrist), then the working
        // posture itself.
        let toward = self.bases[c.arm.index()].inverse() * wrist;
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
        let model = &self.robot.model;
        // After one full pass for this arm (the rest of the robot as the scene has it), only the
        // arm's subtree moves.
        let _ = if ws.check_arm == Some(c.arm) {
            forward_kinematics_subtree(model, &mut ws.check, &ws.q, self.robot.arm(c.arm).joints[0])
        } else {
            ws.check_arm = Some(c.arm);
            forward_kinematics_with_base(model, &mut ws.check, &self.robot.t_table_robot, &ws.q)
        };
        frame_placement(&self.robot.model, &ws.check, self.robot.arm(c.arm).tcp)
    }

    /// Limits and collisions along the trajectory, sampled every `check_step_s` (every sample is
    /// checked: first around where the plan's last candidate collided, then coarse to fine; the
    /// first collision found is reported, not necessarily the earliest). During contact the object moves with the TCP (rigidly when grasped:
    /// `t_tcp_object`; in the plane when pushed).
    pub(super) fn check_motion(
        &self,
        ws: &mut PlannerData,
        c: &Candidate,
        trajectory: &Trajectory,
        contact: &Contact,
        t_tcp_object: Option<Pose>,
        placed: &Pose,
    ) -> Result<(), String> {
        let n = trajectory.sample_count(usize::MAX, self.config.check_step_s);
        let in_contact = |t: f64| t >= contact.start_s && t <= contact.end_s;
        // A pushed object moves with the TCP from where the TCP first touched it.
        let contact_tcp = (0..n)
            .map(|i| trajectory.sample_time(i, n))
            .find(|&t| in_contact(t))
            .map(|t| self.tcp_pose(ws, c, &trajectory.sample(t).0));
        let m = Motion {
            c,
            contact,
            t_tcp_object,
            contact_tcp,
            placed,
            n,
        };
        // The samples around where the plan's last candidate collided first, before the whole
        // motion is sampled and its limits checked.
        if let Some(f) = ws.collision_hint {
            let hinted = ((f * (n - 1) as f64).round() as usize).min(n - 1);
            for i in hinted.saturating_sub(2)..(hinted + 3).min(n) {
                let t = trajectory.sample_time(i, n);
                self.check_sample(ws, &m, i, t, &trajectory.sample(t).0)?;
            }
        }
        let samples = trajectory.samples(usize::MAX, self.config.check_step_s);
        let lim = &self.robot.arm(c.arm).limits;
        check_limits(&samples, lim, 1e-6).map_err(|v| format!("limit: {v}"))?;
        for i in coarse_to_fine(n) {
            let (t, axes, _) = &samples[i];
            self.check_sample(ws, &m, i, *t, axes)?;
        }
        Ok(())
    }

    /// Collisions of sample `i` (at `t` s, the arm at `axes`) of motion `m`; a collision is
    /// remembered as the plan's collision hint.
    fn check_sample(
        &self,
        ws: &mut PlannerData,
        m: &Motion,
        i: usize,
        t: f64,
        axes: &Axes,
    ) -> Result<(), String> {
        let c = m.c;
        let tcp = self.tcp_pose(ws, c, axes);
        let in_contact = t >= m.contact.start_s && t <= m.contact.end_s;
        let object_pose = in_contact.then(|| match (m.t_tcp_object, m.contact_tcp) {
            (Some(rel), _) => tcp * rel,
            (None, from) => {
                let mv = tcp.translation.vector - from.unwrap_or(tcp).translation.vector;
                shifted(&c.current, Vector3::new(mv.x, mv.y, 0.0))
            }
        });
        let carried = object_pose.map(|p| c.shape.capsule(&p));
        // The moved object is an obstacle for the arm links (not the gripper) while it stands.
        let standing = (!in_contact).then(|| {
            let at = if t < m.contact.start_s {
                c.current
            } else {
                *m.placed
            };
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
        .map_err(|k| {
            ws.collision_hint = Some(i as f64 / (m.n - 1).max(1) as f64);
            format!("collision at {t:.2} s: {} ({:.0} mm)", k.what, k.distance_m * 1e3)
        })
    }
}

/// The indices `0..n`, each once, coarse first: every 8th, then the ones halfway between, then
/// every other, then the rest. A motion that collides usually does so over a stretch of samples:
/// the coarse pass finds it after a fraction of the checks.
fn coarse_to_fine(n: usize) -> impl Iterator<Item = usize> {
    let pass = |start: usize, step: usize| (start..n).step_by(step);
    pass(0, 8).chain(pass(4, 8)).chain(pass(2, 4)).chain(pass(1, 2))
}

#[cfg(test)]
mod tests {
    #[test]
    fn coarse_to_fine_visits_every_index_once() {
        for n in [0, 1, 2, 7, 8, 9, 100, 401] {
            let mut seen: Vec<usize> = super::coarse_to_fine(n).collect();
            assert_eq!(seen.first().copied(), (n > 0).then_some(0));
            seen.sort_unstable();
            assert_eq!(seen, (0..n).collect::<Vec<_>>(), "n = {n}");
        }
    }
}
