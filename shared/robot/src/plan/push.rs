//! Pushing: the closed gripper's fingertips against the object's back, along the table to the
//! target in 5 cm steps, then back off.

use assist_model::Pose;
use nalgebra::{Point3, Translation3, Vector3};

use super::candidate::Candidate;
use super::{approach_rotation, shifted, Plan, Planner, PlannerData};
use crate::motion::{Contact, MotionKind};
use crate::trajectory::{Axes, Trajectory};

impl Planner {
    pub(super) fn push(
        &self,
        ws: &mut PlannerData,
        c: &Candidate,
        pitch: f64,
        yaw_offset: f64,
    ) -> Result<Plan, String> {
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
}
