//! Per-keyframe kinematics of every body, and the world pose and twist Jacobian of any site.

use assist_model::{
    center_of_mass, center_of_mass_jacobian, forward_kinematics, forward_kinematics_with_base,
    frame_placement, point_jacobian, Data, Pose,
};
use nalgebra::{Matrix3, Matrix3xX, Matrix6xX, Point3, Vector3};

use crate::graph::KeyframeId;
use crate::site::Site;
use crate::state::KeyframeState;
use assist_world::{Body, World};

/// Kinematics of one keyframe.
#[derive(Debug, Clone)]
pub struct KeyframeKinematics {
    /// Human FK, centre of mass filled.
    pub human: Data,
    /// Human CoM Jacobian (3 × nq).
    pub human_com_jacobian: Matrix3xX<f64>,
    /// Robot FK (base at `World::t_table_robot`).
    pub robot: Data,
    /// Object FK (root at the object's pose).
    pub objects: Vec<Data>,
}

/// Kinematics of all keyframes, and scratch Jacobians.
#[derive(Debug, Clone)]
pub struct KinematicsCache {
    /// Per keyframe.
    pub keyframes: Vec<KeyframeKinematics>,
}

impl KinematicsCache {
    /// Allocates for `n_keyframes` keyframes.
    pub fn new(world: &World, n_keyframes: usize) -> Self {
        let one = KeyframeKinematics {
            human: Data::new(&world.subject.model),
            human_com_jacobian: Matrix3xX::zeros(world.subject.model.nq()),
            robot: Data::new(&world.robot),
            objects: world.objects.iter().map(|o| Data::new(&o.model)).collect(),
        };
        Self {
            keyframes: vec![one; n_keyframes],
        }
    }

    /// Recomputes every keyframe from its state.
    pub fn update(&mut self, world: &World, states: &[KeyframeState]) -> assist_model::Result<()> {
        for (kin, st) in self.keyframes.iter_mut().zip(states) {
            let human = &world.subject.model;
            forward_kinematics(human, &mut kin.human, &st.human_q)?;
            center_of_mass(human, &mut kin.human);
            center_of_mass_jacobian(human, &kin.human, &mut kin.human_com_jacobian);
            forward_kinematics_with_base(&world.robot, &mut kin.robot, &world.t_table_robot, &st.robot_q)?;
            for ((o, d), pose) in world.objects.iter().zip(&mut kin.objects).zip(&st.objects) {
                forward_kinematics_with_base(&o.model, d, pose, &[])?;
            }
        }
        Ok(())
    }

    fn data(&self, kf: KeyframeId, body: Body) -> &Data {
        let k = &self.keyframes[kf];
        match body {
            Body::Human => &k.human,
            Body::Robot => &k.robot,
            Body::Object(o) => &k.objects[o],
        }
    }

    /// World position (m) and orientation of a site. The centre of mass has the identity orientation.
    pub fn site_pose(&self, world: &World, kf: KeyframeId, site: &Site) -> (Vector3<f64>, Matrix3<f64>) {
        match site {
            Site::World => (Vector3::zeros(), Matrix3::identity()),
            Site::HumanCom => (self.keyframes[kf].human.com_world_m, Matrix3::identity()),
            Site::Frame {
                body,
                frame,
                offset_m,
            } => {
                let t: Pose = frame_placement(world.model(*body), self.data(kf, *body), *frame);
                ((t * Point3::from(*offset_m)).coords, *t.rotation.matrix())
            }
        }
    }

    /// Twist Jacobian `[v; ω]` (world axes) of a site with respect to its body's dimensions, into
    /// `out` (6 × body dims; objects: 6 × 6 over `[δp; δθ]`). Returns the body, or `None` for the world.
    /// The centre of mass fills only the linear rows.
    pub fn site_jacobian(
        &self,
        world: &World,
        kf: KeyframeId,
        site: &Site,
        out: &mut Matrix6xX<f64>,
    ) -> Option<Body> {
        match site {
            Site::World => None,
            Site::HumanCom => {
                out.fill(0.0);
                out.fixed_rows_mut::<3>(0)
                    .copy_from(&self.keyframes[kf].human_com_jacobian);
                Some(Body::Human)
            }
            Site::Frame { body, frame, .. } => {
                let (p, _) = self.site_pose(world, kf, site);
                match body {
                    Body::Object(o) => {
                        let r = p - self.keyframes[kf].objects[*o].t_world_root.translation.vector;
                        out.fill(0.0);
                        for i in 0..6 {
                            out[(i, i)] = 1.0;
                        }
                        // v = δp + δθ × r = δp − [r]× δθ
                        out.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-r.cross_matrix()));
                    }
                    _ => {
                        let model = world.model(*body);
                        point_jacobian(
                            model,
                            self.data(kf, *body),
                            model.frames[*frame].parent,
                            &Point3::from(p),
                            out,
                        );
                    }
                }
                Some(*body)
            }
        }
    }

    /// Configuration-space value of a joint.
    pub fn joint_value(states: &[KeyframeState], kf: KeyframeId, body: Body, joint: usize) -> f64 {
        match body {
            Body::Human => states[kf].human_q[joint],
            Body::Robot => states[kf].robot_q[joint],
            Body::Object(_) => unreachable!("objects have no joints"),
        }
    }
}
