//! The calibration of the orientation terms ([`crate::orientation`]): the constant rotation between
//! each Kinect joint's axes and its model frame, as the mean over bodies of
//! `R_table_frameᵀ · R_table_kinect` after a position-only fit; from a recording ([`calibrate`]) or
//! from a live stream's first bodies ([`LiveCalibration`]).

use assist_model::{frame_placement, Data};
use nalgebra::{Quaternion, UnitQuaternion, Vector4};

use crate::joints::joint_index;
use crate::orientation::{usable, OrientationTerms, ORIENTATION_TARGETS};
use crate::recording::Body;
use crate::retarget::Retargeter;
use crate::SkeletonError;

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

/// Bone lengths within this factor of the subject's (either way) make a body plausible.
pub const PLAUSIBLE_BONE_RATIO: f64 = 1.25;

/// A body the calibration may learn from: every scale segment's length within
/// [`PLAUSIBLE_BONE_RATIO`] of the subject model's, and no joint of low confidence (a stray or
/// mis-tracked stream would poison the orientation offsets for the whole session).
pub fn plausible(model: &assist_model::Model, body: &Body) -> bool {
    let confident = crate::retarget::used_joints(body).iter().all(|&u| u > 0.0);
    let lengths_ok = crate::retarget::segment_ratios(model, &[body]).is_ok_and(|r| {
        r.iter()
            .all(|x| x.is_finite() && (1.0 / PLAUSIBLE_BONE_RATIO..=PLAUSIBLE_BONE_RATIO).contains(x))
    });
    confident && lengths_ok
}

/// The calibration window of a live stream: the first [`CALIBRATION_BODIES`] plausible bodies with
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
            .is_some_and(|o| used.iter().all(|&k| usable(&o[k])))
            && plausible(retargeter.model(), body);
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
