//! Rigid-body models for the assistive-robot TCC service.
//!
//! An immutable [`Model`] (built from URDF with urdf-rs) and a reusable [`Data`] workspace, as in
//! Pinocchio: [`forward_kinematics`], frame placements, world-aligned frame and point Jacobians,
//! centre of mass and its Jacobian, gravity torques and static torques for external wrenches. None
//! of the per-call algorithms allocate.
//!
//! Conventions: SI units; `t_a_b` maps frame-b coordinates into frame a; the world is the table
//! frame (origin on the table top, z up); Jacobian rows are `[v; ω]` in world axes.

mod com;
mod data;
mod error;
pub mod human;
mod jacobian;
mod kinematics;
mod model;
mod spatial;
mod statics;
mod statics_derivatives;
mod urdf;

pub use com::{center_of_mass, center_of_mass_jacobian};
pub use data::Data;
pub use error::{ModelError, Result};
pub use jacobian::{frame_jacobian, point_jacobian};
pub use kinematics::{
    forward_kinematics, forward_kinematics_subtree, forward_kinematics_with_base, frame_placement,
    point_in_world, stick_figure, update_frame_placements,
};
pub use model::{Frame, FrameId, FrameKind, Joint, JointId, JointKind, JointLimits, Model};
pub use spatial::{
    heading_rad, pose_from_xyz_rpy, rotation_about, rotation_angle_between, Inertia, Pose, Wrench,
};
pub use statics::{add_wrench_torques, gravity_torques, static_torques};
pub use statics_derivatives::{
    add_wrench_torque_derivatives, gravity_torque_derivatives, static_torque_derivatives,
};
pub use urdf::{load_urdf_file, load_urdf_str, root_collision_cylinder, RootJoint, FLOATING_BASE_JOINTS};
