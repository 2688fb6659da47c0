//! Centre of mass and its Jacobian.

use nalgebra::{Matrix3xX, Point3, Vector3};

use crate::data::Data;
use crate::model::{JointKind, Model};

/// Subtree masses and first moments, and the whole-body centre of mass (world, m).
/// Fills `subtree_mass_kg`, `subtree_moment_kgm`, `com_world_m`. Call after forward kinematics.
pub fn center_of_mass(model: &Model, data: &mut Data) -> Vector3<f64> {
    for (id, joint) in model.joints.iter().enumerate() {
        let c = data.t_world_joint[id] * Point3::from(joint.body.com_m);
        data.subtree_mass_kg[id] = joint.body.mass_kg;
        data.subtree_moment_kgm[id] = c.coords * joint.body.mass_kg;
    }
    for id in (0..model.nq()).rev() {
        if let Some(p) = model.joints[id].parent {
            let (m, h) = (data.subtree_mass_kg[id], data.subtree_moment_kgm[id]);
            data.subtree_mass_kg[p] += m;
            data.subtree_moment_kgm[p] += h;
        }
    }
    let root_c = data.t_world_root * Point3::from(model.root_body.com_m);
    let mut mass = model.root_body.mass_kg;
    let mut moment = root_c.coords * mass;
    for (id, joint) in model.joints.iter().enumerate() {
        if joint.parent.is_none() {
            mass += data.subtree_mass_kg[id];
            moment += data.subtree_moment_kgm[id];
        }
    }
    data.com_world_m = if mass > 0.0 { moment / mass } else { root_c.coords };
    data.com_world_m
}

/// Jacobian of the whole-body centre of mass (3×nq, world axes, m per unit q).
/// Call after [`center_of_mass`].
pub fn center_of_mass_jacobian(model: &Model, data: &Data, jacobian: &mut Matrix3xX<f64>) {
    assert_eq!(
        jacobian.ncols(),
        model.nq(),
        "CoM Jacobian has the wrong number of columns"
    );
    let total = model.total_mass_kg();
    for (id, joint) in model.joints.iter().enumerate() {
        let a = data.axis_world[id];
        let m = data.subtree_mass_kg[id];
        let col = match joint.kind {
            JointKind::Revolute => {
                a.cross(&(data.subtree_moment_kgm[id] - data.t_world_joint[id].translation.vector * m))
            }
            JointKind::Prismatic => a * m,
        };
        jacobian.set_column(id, &(col / total));
    }
}
