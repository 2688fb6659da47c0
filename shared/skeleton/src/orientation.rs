//! Kinect joint orientations as terms of the fit.
//!
//! Positions leave some rotations of the model unobserved: forearm pronation (elbow, wrist and hand
//! centre are almost collinear), humeral rotation with a straight elbow, head rotation about the
//! neck. The Kinect's absolute joint orientations carry them, but in the SDK's own joint axes
//! (bone along ±x, hinge axes on z, mirrored between the sides: ../shared/reference,
//! human-kinect-reba.md §1.4), not the model's. The constant rotation between a Kinect joint's axes
//! and its model frame is therefore calibrated from the recording: the mean over frames of
//! `R_table_frameᵀ · R_table_kinect` after a position-only fit ([`calibrate`]). The fit then adds,
//! per mapped joint, the rotation error `log(R_target · R_table_frameᵀ)` (world axes, rad) weighted
//! in metres per radian.
//!
//! The calibration takes the mean rotation: a rotation the position fit gets wrong by a constant
//! amount over the whole calibration window stays in the offset; only its variation is corrected.

use assist_model::{frame_placement, Data, FrameId, Model};
use nalgebra::{Quaternion, Rotation3, UnitQuaternion, Vector4};

use crate::joints::joint_index;
use crate::recording::Body;
use crate::retarget::Retargeter;
use crate::SkeletonError;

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
fn usable(q: &Quaternion<f64>) -> bool {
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

/// Bodies the offsets are calibrated on at most (5 s at the Kinect's 30 Hz): the window a live
/// stream would need, and a bound on a replaying daemon's start-up.
pub const CALIBRATION_BODIES: usize = 150;

/// Orientation terms for `retargeter`, their offsets calibrated on the first
/// [`CALIBRATION_BODIES`] of `bodies` that carry orientations (a position-only fit of each,
/// warm-started from the previous); `None` when none does or `weight_m_per_rad` is not positive.
pub fn calibrate(
    retargeter: &Retargeter,
    bodies: &[&Body],
    weight_m_per_rad: f64,
) -> Result<Option<OrientationTerms>, SkeletonError> {
    calibrate_targets(retargeter, bodies, weight_m_per_rad, &ORIENTATION_TARGETS)
}

/// [`calibrate`] for the given (Kinect joint, model frame) terms; bodies with an orientation of
/// these joints that is not a unit quaternion are left out.
pub fn calibrate_targets(
    retargeter: &Retargeter,
    bodies: &[&Body],
    weight_m_per_rad: f64,
    targets: &[(&str, &str)],
) -> Result<Option<OrientationTerms>, SkeletonError> {
    let joints: Vec<usize> = targets
        .iter()
        .map(|(k, _)| joint_index(k).ok_or_else(|| SkeletonError::Model(format!("{k} is not a K4ABT joint"))))
        .collect::<Result<_, _>>()?;
    let with: Vec<&Body> = bodies
        .iter()
        .copied()
        .filter(|b| {
            b.orientations
                .as_ref()
                .is_some_and(|o| joints.iter().all(|&k| usable(&o[k])))
        })
        .take(CALIBRATION_BODIES)
        .collect();
    if weight_m_per_rad <= 0.0 {
        return Ok(None);
    }
    let Some(first) = with.first() else {
        return Ok(None);
    };
    let model = retargeter.model();
    let frames = targets
        .iter()
        .map(|(_, f)| model.frame_id(f).map_err(|e| SkeletonError::Model(e.to_string())))
        .collect::<Result<Vec<_>, _>>()?;
    let kinect = joints;
    let r_table_camera = UnitQuaternion::from_rotation_matrix(&retargeter.t_table_camera.rotation);
    let mut sums = vec![Vector4::zeros(); frames.len()];
    let mut references: Vec<Option<Vector4<f64>>> = vec![None; frames.len()];
    let mut data = Data::new(model);
    let mut q = retargeter.initial_guess(first);
    for body in &with {
        retargeter.fit_positions(body, &mut q, &mut data)?;
        let o = body.orientations.as_ref().expect("filtered");
        for (i, (&f, &k)) in frames.iter().zip(&kinect).enumerate() {
            let r_table_frame =
                UnitQuaternion::from_rotation_matrix(&frame_placement(model, &data, f).rotation);
            let sample = r_table_frame.inverse() * r_table_camera * UnitQuaternion::from_quaternion(o[k]);
            let mut v = sample.quaternion().coords;
            // q and −q are one rotation: align every sample with the first before summing.
            let reference = *references[i].get_or_insert(v);
            if v.dot(&reference) < 0.0 {
                v = -v;
            }
            sums[i] += v;
        }
    }
    let r_frame_kinect = sums
        .into_iter()
        .map(|s| UnitQuaternion::from_quaternion(Quaternion::from(s)))
        .collect();
    Ok(Some(OrientationTerms {
        frames,
        kinect,
        r_frame_kinect,
        weight_m_per_rad,
    }))
}

/// The calibration window of a live stream: the first [`CALIBRATION_BODIES`] bodies with
/// orientations are kept, and once there are that many the retargeter gets its orientation terms
/// (until then it fits positions only).
#[derive(Debug, Clone)]
pub struct LiveCalibration {
    bodies: Vec<Body>,
    weight_m_per_rad: f64,
    done: bool,
}

impl LiveCalibration {
    /// A window for terms of weight `weight_m_per_rad` (not positive: never calibrates).
    pub fn new(weight_m_per_rad: f64) -> Self {
        Self {
            bodies: Vec::new(),
            weight_m_per_rad,
            done: weight_m_per_rad <= 0.0,
        }
    }

    /// Adds a live body; on the [`CALIBRATION_BODIES`]-th with usable orientations, calibrates and
    /// sets `retargeter`'s terms (once: after a failed attempt it stays on positions). Returns
    /// whether it calibrated now.
    pub fn push(&mut self, retargeter: &mut Retargeter, body: &Body) -> Result<bool, SkeletonError> {
        let used = ORIENTATION_TARGETS.map(|(k, _)| joint_index(k).expect("a K4ABT joint name"));
        let ok = body
            .orientations
            .as_ref()
            .is_some_and(|o| used.iter().all(|&k| usable(&o[k])));
        if self.done || !ok {
            return Ok(false);
        }
        self.bodies.push(body.clone());
        if self.bodies.len() < CALIBRATION_BODIES {
            return Ok(false);
        }
        // One attempt: a failed calibration leaves the fit on positions (the error goes to the caller).
        self.done = true;
        let bodies = std::mem::take(&mut self.bodies);
        let refs: Vec<&Body> = bodies.iter().collect();
        retargeter.set_orientations(calibrate(retargeter, &refs, self.weight_m_per_rad)?);
        Ok(true)
    }
}
