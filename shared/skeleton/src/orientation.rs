//! Kinect joint orientations as terms of the fit.
//!
//! Positions leave some rotations of the model unobserved: forearm pronation (elbow, wrist and hand
//! centre are almost collinear), humeral rotation with a straight elbow, head rotation about the
//! neck. The Kinect's absolute joint orientations carry them, but in the SDK's own joint axes
//! (bone along ±x, hinge axes on z, mirrored between the sides: ../shared/reference,
//! human-kinect-reba.md §1.4), not the model's. The constant rotation between a Kinect joint's axes
//! and its model frame is therefore calibrated from the recording: the mean over frames of
//! `R_table_frameᵀ · R_table_kinect` after a position-only fit ([`crate::calibration`]). The fit then adds,
//! per mapped joint, the rotation error `log(R_target · R_table_frameᵀ)` (world axes, rad) weighted
//! in metres per radian.
//!
//! The calibration takes the mean rotation: a rotation the position fit gets wrong by a constant
//! amount over the whole calibration window stays in the offset; only its variation is corrected.

use assist_model::{frame_placement, Data, FrameId, Model};
use nalgebra::{Quaternion, Rotation3, UnitQuaternion};

use crate::recording::Body;

/// Kinect joint → model frame whose orientation it measures. Leaf joints (hand tips, thumbs, face
/// points) copy a parent's orientation in the SDK and carry no information. HEAD is left out: on the
/// real excerpt its orientation makes the fitted neck rotation jump several degrees per frame
/// (a tenth of a degree without): noise rather than motion ([`HEAD_TARGET`], `tests/orientation.rs`).
pub const ORIENTATION_TARGETS: [(&str, &str); 14] = [
    ("PELVIS", "pelvis"),
    ("SPINE_CHEST", "thorax"),
    ("SHOULDER_LEFT", "l_upper_arm"),
    ("ELBOW_LEFT", "l_forearm"),
    ("WRIST_LEFT", "l_hand"),
    ("SHOULDER_RIGHT", "r_upper_arm"),
    ("ELBOW_RIGHT", "r_forearm"),
    ("WRIST_RIGHT", "r_hand"),
    ("HIP_LEFT", "l_thigh"),
    ("KNEE_LEFT", "l_shank"),
    ("ANKLE_LEFT", "l_foot"),
    ("HIP_RIGHT", "r_thigh"),
    ("KNEE_RIGHT", "r_shank"),
    ("ANKLE_RIGHT", "r_foot"),
];

/// The head's Kinect orientation and its model frame: left out of [`ORIENTATION_TARGETS`] (see
/// there), kept to measure why (`tests/orientation.rs`).
pub const HEAD_TARGET: (&str, &str) = ("HEAD", "head_com");

/// Whether a measured orientation can be used: finite and of unit norm within 1 % (a zero or NaN
/// quaternion from a tracker glitch is not a rotation).
pub(crate) fn usable(q: &Quaternion<f64>) -> bool {
    let norm = q.norm();
    norm.is_finite() && (norm - 1.0).abs() < 0.01
}

/// Default weight of an orientation error, m per rad: 1° of error costs as much as ~0.9 mm of a
/// position error of weight 1.
pub const DEFAULT_WEIGHT_M_PER_RAD: f64 = 0.05;

/// The calibrated orientation terms of a fit.
#[derive(Debug, Clone, PartialEq)]
pub struct OrientationTerms {
    /// Model frame per term.
    pub(crate) frames: Vec<FrameId>,
    /// Kinect joint index per term.
    pub(crate) kinect: Vec<usize>,
    /// Per term, the Kinect joint's axes in the model frame (`R_frame_kinect`).
    pub(crate) r_frame_kinect: Vec<UnitQuaternion<f64>>,
    /// Weight of a term's rotation error, m per rad.
    pub weight_m_per_rad: f64,
}

impl OrientationTerms {
    /// Number of terms.
    pub fn len(&self) -> usize {
        self.frames.len()
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.frames.is_empty()
    }

    /// Kinect joint index per term (the order of [`crate::retarget::Fit::orientation_residual_rad`]).
    pub fn kinect_joints(&self) -> &[usize] {
        &self.kinect
    }

    /// The rotation each term's model frame should have in the table frame for `body` (its Kinect
    /// orientation brought to the model frame's axes), or `None` without orientations or when one
    /// of the terms' orientations is not a unit quaternion (the frame is then fitted on positions).
    pub fn targets(&self, body: &Body, r_table_camera: &Rotation3<f64>) -> Option<Vec<UnitQuaternion<f64>>> {
        let o = body.orientations.as_ref()?;
        if !self.kinect.iter().all(|&k| usable(&o[k])) {
            return None;
        }
        let r_table_camera = UnitQuaternion::from_rotation_matrix(r_table_camera);
        Some(
            self.kinect
                .iter()
                .zip(&self.r_frame_kinect)
                .map(|(&k, off)| r_table_camera * UnitQuaternion::from_quaternion(o[k]) * off.inverse())
                .collect(),
        )
    }

    /// Rotation error per term at the current kinematics (`log(R_target · R_table_frameᵀ)`, world
    /// axes, rad), written into `out`.
    pub(crate) fn errors(
        &self,
        model: &Model,
        data: &Data,
        targets: &[UnitQuaternion<f64>],
        out: &mut [nalgebra::Vector3<f64>],
    ) {
        for ((e, &f), target) in out.iter_mut().zip(&self.frames).zip(targets) {
            *e = rotation_error(target, &frame_placement(model, data, f).rotation);
        }
    }
}

/// `log(R_target · R_frameᵀ)`: the rotation (world axes, rad) that takes the frame to the target.
pub(crate) fn rotation_error(
    target: &UnitQuaternion<f64>,
    r_frame: &Rotation3<f64>,
) -> nalgebra::Vector3<f64> {
    (target * UnitQuaternion::from_rotation_matrix(r_frame).inverse()).scaled_axis()
}
