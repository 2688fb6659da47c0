//! Pick-and-place: grasp the object where it stands, lift, carry (low, or over the other objects),
//! place it at the target (a symmetric object at the heading the arm can place it at), release,
//! retreat.

use assist_model::{heading_rad, Pose};
use nalgebra::{Point3, Rotation3, Translation3, Vector3};

use super::candidate::Candidate;
use super::{shifted, Plan, Planner, PlannerData};
use crate::motion::{Contact, MotionKind};
use crate::trajectory::{Axes, Trajectory};

impl Planner {
    /// Object target poses to try: the goal itself, or for a symmetric object (whose heading the
    /// goal does not really fix) the goal at the object's current heading turned about its axis —
    /// the place approach from the arm's side and steps around it — nearest turn first: the object
    /// keeps its heading where the arm can place it so (a turn changes nothing for the person, but
    /// it turns the object's tags away from the camera).
    fn place_targets(&self, c: &Candidate, t_tcp_object: &Pose) -> Vec<Pose> {
        if !c.shape.symmetric {
            return vec![c.goal.target];
        }
        let heading = |p: &Pose| heading_rad(&p.rotation);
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

    /// The pick-and-place with the grasp orientation `r_pick`, carried at the first height of the
    /// configuration that works.
    pub(super) fn pick_and_place(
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
        let mut last = String::new();
        let targets = self.place_targets(c, &t_tcp_object);
        // The place and the retreat do not depend on the carry height: solved once per target.
        let mut ends: Vec<PlaceEnds> = vec![PlaceEnds::default(); targets.len()];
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
            let grasped = Grasped {
                t_tcp_object,
                pre,
                pick,
                lift,
            };
            for (target, ends) in targets.iter().zip(&mut ends) {
                match self.place(ws, c, &grasped, target, up, ends) {
                    Ok(plan) => return Ok(plan),
                    Err(e) => last = e,
                }
            }
        }
        Err(last)
    }

    /// The whole motion with the object placed at `target` (`up`: the carry height above the
    /// place), checked; `ends` holds the IK of the place and the retreat once solved (the same for
    /// every carry height).
    fn place(
        &self,
        ws: &mut PlannerData,
        c: &Candidate,
        g: &Grasped,
        target: &Pose,
        up: Vector3<f64>,
        ends: &mut PlaceEnds,
    ) -> Result<Plan, String> {
        let cfg = &self.config;
        let t_place = target * g.t_tcp_object.inverse();
        let place = ends
            .place
            .get_or_insert_with(|| self.reach(ws, c, &t_place, Some(&g.pick), "the place"))
            .clone()?;
        let above = self.reach(ws, c, &shifted(&t_place, up), Some(&place), "above the place")?;
        let back = -(t_place.rotation * Vector3::z()) * cfg.pre_grasp_m;
        let retreat = ends
            .retreat
            .get_or_insert_with(|| self.reach(ws, c, &shifted(&t_place, back), Some(&place), "the retreat"))
            .clone()?;
        let lim = &self.robot.arm(c.arm).limits;
        let open = lim.upper[7];
        let closed = (c.shape.radius_m - 0.003).clamp(lim.lower[7], open);
        let grip = |mut a: Axes, grip: f64| {
            a[7] = grip;
            a
        };
        let waypoints = [
            self.robot.axes(c.arm, c.scene.robot_q),
            grip(g.pre, open),
            grip(g.pick, open),
            grip(g.pick, closed),
            grip(g.lift, closed),
            grip(above, closed),
            grip(place, closed),
            grip(place, open),
            grip(retreat, open),
            self.robot.axes(c.arm, &self.robot.home_q),
        ];
        let trajectory = Trajectory::through(&waypoints, lim);
        let contact = Contact {
            object: c.goal.object,
            kind: MotionKind::PickAndPlace,
            start_s: trajectory.segment_start_s(3),
            end_s: trajectory.segment_start_s(7),
        };
        self.check_motion(ws, c, &trajectory, &contact, Some(g.t_tcp_object), target)?;
        let t_final = self.tcp_pose(ws, c, &grip(place, closed)) * g.t_tcp_object;
        Ok(Plan {
            arm: c.arm,
            kind: MotionKind::PickAndPlace,
            trajectory,
            contact,
            t_table_object_final: t_final,
            candidates: 0,
        })
    }
}

/// The grasp of a pick-and-place: the object held by the TCP, and the arm's axes before, at and
/// above the grasp.
struct Grasped {
    /// The object in the TCP frame while it is held.
    t_tcp_object: Pose,
    /// Axes at the pre-grasp, the grasp and the lift.
    pre: Axes,
    pick: Axes,
    lift: Axes,
}

/// The IK of a place target's place and retreat, once solved (seeded from the grasp and the place:
/// the same at every carry height).
#[derive(Clone, Default)]
struct PlaceEnds {
    place: Option<Result<Axes, String>>,
    retreat: Option<Result<Axes, String>>,
}
