//! The mutable workspace of the algorithms (Pinocchio's `Data`): allocated once per model, reused
//! for every call, so that no algorithm allocates.

use nalgebra::{Matrix6xX, Vector3};

use crate::model::Model;
use crate::spatial::Pose;

/// Results and scratch space of the kinematic algorithms for one [`Model`].
/// Fields are valid after the algorithm that fills them (documented per field).
#[derive(Debug, Clone)]
pub struct Data {
    /// Pose of the root link in the world, set by [`crate::forward_kinematics_with_base`].
    pub t_world_root: Pose,
    /// World pose of each joint frame after its motion (`forward_kinematics`).
    pub t_world_joint: Vec<Pose>,
    /// Each joint's unit axis in world coordinates (`forward_kinematics`).
    pub axis_world: Vec<Vector3<f64>>,
    /// World pose of each frame (`update_frame_placements`).
    pub t_world_frame: Vec<Pose>,
    /// Mass of each joint's subtree, kg (`center_of_mass`).
    pub subtree_mass_kg: Vec<f64>,
    /// Σ mᵢ·cᵢ over each joint's subtree, world coordinates, kg·m (`center_of_mass`).
    pub subtree_moment_kgm: Vec<Vector3<f64>>,
    /// Whole-body centre of mass in the world, m (`center_of_mass`).
    pub com_world_m: Vector3<f64>,
    /// Scratch 6×nq Jacobian for callers that need one.
    pub jacobian_scratch: Matrix6xX<f64>,
}

impl Data {
    /// Allocates the workspace for `model`.
    pub fn new(model: &Model) -> Self {
        let n = model.nq();
        Self {
            t_world_root: Pose::identity(),
            t_world_joint: vec![Pose::identity(); n],
            axis_world: vec![Vector3::zeros(); n],
            t_world_frame: vec![Pose::identity(); model.frames.len()],
            subtree_mass_kg: vec![0.0; n],
            subtree_moment_kgm: vec![Vector3::zeros(); n],
            com_world_m: Vector3::zeros(),
            jacobian_scratch: Matrix6xX::zeros(n),
        }
    }
}
