//! The immutable kinematic/dynamic model: a tree of one-degree-of-freedom joints, the bodies they
//! move and named frames (Pinocchio's `Model`, restricted to 1-DoF joints).

use nalgebra::Vector3;

use crate::error::{ModelError, Result};
use crate::spatial::{Inertia, Pose};

/// Index of a joint, equal to its index in the configuration vector q.
pub type JointId = usize;
/// Index of a frame in `Model::frames`.
pub type FrameId = usize;

/// How a joint moves its child relative to its parent.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JointKind {
    /// Rotation by q (rad) about the joint axis.
    Revolute,
    /// Translation by q (m) along the joint axis.
    Prismatic,
}

/// Position, velocity and effort limits of a joint (rad or m; rad/s or m/s; N·m or N).
/// Unlimited directions are ±infinity.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointLimits {
    /// Lower position limit.
    pub lower: f64,
    /// Upper position limit.
    pub upper: f64,
    /// Maximum speed (absolute).
    pub velocity: f64,
    /// Maximum effort (absolute); for a human joint, its torque capacity.
    pub effort: f64,
}

impl JointLimits {
    /// Limits that never bind.
    pub fn unlimited() -> Self {
        Self {
            lower: f64::NEG_INFINITY,
            upper: f64::INFINITY,
            velocity: f64::INFINITY,
            effort: f64::INFINITY,
        }
    }

    /// Width of the position range, infinite if unlimited.
    pub fn range(&self) -> f64 {
        self.upper - self.lower
    }
}

/// One degree of freedom and the body it moves.
#[derive(Debug, Clone)]
pub struct Joint {
    /// Name as in the URDF (floating-base joints: `base_px` .. `base_rx`).
    pub name: String,
    /// Revolute or prismatic.
    pub kind: JointKind,
    /// Parent joint, `None` if the joint hangs from the model's root (world or fixed root body).
    pub parent: Option<JointId>,
    /// Placement of this joint's frame in its parent joint's frame (or the root frame) at q = 0.
    pub t_parent_joint: Pose,
    /// Unit axis in this joint's frame.
    pub axis: Vector3<f64>,
    /// Limits.
    pub limits: JointLimits,
    /// The lumped body this joint moves (its child link and every link fixed to it), in the joint frame.
    pub body: Inertia,
    /// One past the last joint of this joint's subtree: joints `id..subtree_end` are its descendants
    /// (joints are stored in depth-first pre-order).
    pub subtree_end: JointId,
    /// True for the six joints of a floating base.
    pub is_floating_base: bool,
}

/// What a frame marks.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FrameKind {
    /// A URDF link.
    Link,
    /// A moving URDF joint (placed after its motion, like Pinocchio's JOINT frames).
    Joint,
    /// A fixed URDF joint.
    FixedJoint,
}

/// A named frame rigidly attached to a joint's body (or to the root).
#[derive(Debug, Clone)]
pub struct Frame {
    /// Name of the URDF link or joint.
    pub name: String,
    /// Link, joint or fixed joint.
    pub kind: FrameKind,
    /// The joint whose body carries the frame, `None` for the root body.
    pub parent: Option<JointId>,
    /// Placement of the frame in the parent joint's frame.
    pub t_joint_frame: Pose,
}

/// An immutable rigid-body tree with 1-DoF joints. Every algorithm takes `&Model` and a mutable
/// [`crate::Data`] workspace.
#[derive(Debug, Clone)]
pub struct Model {
    /// Name of the model (URDF robot name).
    pub name: String,
    /// Joints in depth-first pre-order; `joints[i]` is q\[i\]. Parents come before children.
    pub joints: Vec<Joint>,
    /// Every link, moving joint and fixed joint of the URDF as a frame.
    pub frames: Vec<Frame>,
    /// Name of the root link.
    pub root_link: String,
    /// Bodies fixed to the root (not moved by any joint), in the root frame.
    pub root_body: Inertia,
    /// Gravity acceleration in the world frame, m/s² (default (0, 0, −9.81)).
    pub gravity_mps2: Vector3<f64>,
}

impl Model {
    /// Number of degrees of freedom (length of q and of every Jacobian row).
    pub fn nq(&self) -> usize {
        self.joints.len()
    }

    /// Total mass in kg, including the root body.
    pub fn total_mass_kg(&self) -> f64 {
        self.root_body.mass_kg + self.joints.iter().map(|j| j.body.mass_kg).sum::<f64>()
    }

    /// The joint with this name.
    pub fn joint_id(&self, name: &str) -> Result<JointId> {
        self.joints
            .iter()
            .position(|j| j.name == name)
            .ok_or_else(|| self.unknown("joint", name))
    }

    /// The frame with this name (links first, then joints, if both share a name).
    pub fn frame_id(&self, name: &str) -> Result<FrameId> {
        self.frames
            .iter()
            .position(|f| f.name == name && f.kind == FrameKind::Link)
            .or_else(|| self.frames.iter().position(|f| f.name == name))
            .ok_or_else(|| self.unknown("frame", name))
    }

    /// True if joint `ancestor` is `joint` or lies on its path to the root.
    #[inline]
    pub fn is_ancestor_or_self(&self, ancestor: JointId, joint: JointId) -> bool {
        ancestor <= joint && joint < self.joints[ancestor].subtree_end
    }

    /// Configuration with every joint at 0 clamped into its limits.
    pub fn neutral_configuration(&self) -> Vec<f64> {
        self.joints
            .iter()
            .map(|j| 0.0f64.clamp(j.limits.lower, j.limits.upper))
            .collect()
    }

    /// A configuration drawn uniformly within the limits, from a source of uniform numbers in [0, 1).
    /// Unlimited revolute joints draw from [−π, π), unlimited prismatic ones from [−1, 1) m.
    pub fn random_configuration(&self, mut uniform01: impl FnMut() -> f64) -> Vec<f64> {
        self.joints
            .iter()
            .map(|j| {
                let (lo, hi) = if j.limits.range().is_finite() {
                    (j.limits.lower, j.limits.upper)
                } else if j.kind == JointKind::Revolute {
                    (-std::f64::consts::PI, std::f64::consts::PI)
                } else {
                    (-1.0, 1.0)
                };
                lo + (hi - lo) * uniform01()
            })
            .collect()
    }

    /// Checks the length and finiteness of a configuration.
    pub fn check_configuration(&self, q: &[f64]) -> Result<()> {
        if q.len() != self.nq() {
            return Err(ModelError::DimensionMismatch {
                model: self.name.clone(),
                expected: self.nq(),
                got: q.len(),
            });
        }
        if let Some(index) = q.iter().position(|v| !v.is_finite()) {
            return Err(ModelError::NonFiniteConfiguration {
                index,
                joint: self.joints[index].name.clone(),
                value: q[index],
            });
        }
        Ok(())
    }

    fn unknown(&self, kind: &'static str, name: &str) -> ModelError {
        ModelError::UnknownName {
            model: self.name.clone(),
            kind,
            name: name.to_owned(),
        }
    }
}
