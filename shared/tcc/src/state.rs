//! The configuration of every keyframe, and its update on the manifold.

use assist_model::Pose;
use nalgebra::{Rotation3, Translation3, Vector3};

use crate::layout::VariableLayout;
use assist_world::Body;

/// One keyframe's configuration.
#[derive(Debug, Clone, PartialEq)]
pub struct KeyframeState {
    /// Human configuration (rad / m, floating base first).
    pub human_q: Vec<f64>,
    /// Robot configuration (rad / m).
    pub robot_q: Vec<f64>,
    /// Object poses in the table frame, `t_table_object`.
    pub objects: Vec<Pose>,
}

impl KeyframeState {
    /// Copies `other` into `self` without allocating (same sizes required; derived `clone_from`
    /// would reallocate).
    pub fn copy_from(&mut self, other: &KeyframeState) {
        self.human_q.copy_from_slice(&other.human_q);
        self.robot_q.copy_from_slice(&other.robot_q);
        self.objects.copy_from_slice(&other.objects);
    }
}

/// Applies a step `dx` (one entry per column of `layout`) to the states: joints additively, objects as
/// `p ← p + δp`, `R ← exp(δθ)·R`.
pub fn apply_step(states: &mut [KeyframeState], layout: &VariableLayout, dx: &[f64]) {
    let mut c = 0;
    while c < layout.n() {
        let col = layout.columns[c];
        let st = &mut states[col.keyframe];
        match col.body {
            Body::Human => {
                st.human_q[col.dim] += dx[c];
                c += 1;
            }
            Body::Robot => {
                st.robot_q[col.dim] += dx[c];
                c += 1;
            }
            Body::Object(o) => {
                debug_assert_eq!(col.dim, 0, "object columns come in groups of 6");
                let pose = &mut st.objects[o];
                let dp = Vector3::new(dx[c], dx[c + 1], dx[c + 2]);
                let dtheta = Vector3::new(dx[c + 3], dx[c + 4], dx[c + 5]);
                *pose = Pose::from_parts(
                    Translation3::from(pose.translation.vector + dp),
                    Rotation3::new(dtheta) * pose.rotation,
                );
                c += 6;
            }
        }
    }
}
