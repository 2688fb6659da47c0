//! The calibration of the orientation terms ([`crate::orientation`]): the constant rotation between
//! each Kinect joint's axes and its model frame, as the mean over bodies of
//! `R_table_frameᵀ · R_table_kinect` after a position-only fit; from a recording ([`calibrate`]) or
//! from a live stream's first bodies ([`LiveCalibration`]).

use assist_model::{frame_placement, Data, FrameId};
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
    let joints = kinect_joints(targets)?;
    let with: Vec<&Body> = bodies
        .iter()
        .copied()
        .filter(|b| has_orientations(b, &joints))
        .take(CALIBRATION_BODIES)
        .collect();
    if weight_m_per_rad <= 0.0 {
        return Ok(None);
    }
    let Some(first) = with.first() else {
        return Ok(None);
    };
    let mut acc = OrientationSums::new(retargeter, first, targets)?;
    for body in &with {
        acc.add(retargeter, body)?;
    }
    Ok(Some(acc.finish(weight_m_per_rad)))
}

/// The K4ABT joint index of each term's Kinect joint.
fn kinect_joints(targets: &[(&str, &str)]) -> Result<Vec<usize>, SkeletonError> {
    targets
        .iter()
        .map(|(k, _)| joint_index(k).ok_or_else(|| SkeletonError::Model(format!("{k} is not a K4ABT joint"))))
        .collect()
}

/// `body` carries a unit quaternion for each of `joints`.
fn has_orientations(body: &Body, joints: &[usize]) -> bool {
    body.orientations
        .as_ref()
        .is_some_and(|o| joints.iter().all(|&k| usable(&o[k])))
}

/// The running sums of a calibration: per term the sum of `R_table_frameᵀ · R_table_kinect` (as
/// quaternions aligned with the first sample) over the bodies added, each after a position-only
/// fit warm-started from the previous one. One body per [`Self::add`], so a live stream spreads
/// the work over its frames (a batch of 150 fits stalled the skeleton adapter for ~0.3 s).
#[derive(Debug, Clone)]
struct OrientationSums {
    frames: Vec<FrameId>,
    kinect: Vec<usize>,
    sums: Vec<Vector4<f64>>,
    references: Vec<Option<Vector4<f64>>>,
    data: Data,
    q: Vec<f64>,
    added: usize,
}

impl OrientationSums {
    /// Empty sums for `targets`, the first fit starting from `first`'s initial guess.
    fn new(retargeter: &Retargeter, first: &Body, targets: &[(&str, &str)]) -> Result<Self, SkeletonError> {
        let model = retargeter.model();
        let frames = targets
            .iter()
            .map(|(_, f)| model.frame_id(f).map_err(|e| SkeletonError::Model(e.to_string())))
            .collect::<Result<Vec<_>, _>>()?;
        Ok(Self {
            sums: vec![Vector4::zeros(); frames.len()],
            references: vec![None; frames.len()],
            kinect: kinect_joints(targets)?,
            frames,
            data: Data::new(model),
            q: retargeter.initial_guess(first),
            added: 0,
        })
    }

    /// Fits `body` (positions only; it must carry the terms' orientations) and adds its samples.
    fn add(&mut self, retargeter: &Retargeter, body: &Body) -> Result<(), SkeletonError> {
        retargeter.fit_positions(body, &mut self.q, &mut self.data)?;
        let model = retargeter.model();
        let r_table_camera = UnitQuaternion::from_rotation_matrix(&retargeter.t_table_camera.rotation);
        let o = body.orientations.as_ref().expect("checked by the caller");
        for (i, (&f, &k)) in self.frames.iter().zip(&self.kinect).enumerate() {
            let r_table_frame =
                UnitQuaternion::from_rotation_matrix(&frame_placement(model, &self.data, f).rotation);
            let sample = r_table_frame.inverse() * r_table_camera * UnitQuaternion::from_quaternion(o[k]);
            let mut v = sample.quaternion().coords;
            // q and −q are one rotation: align every sample with the first before summing.
            let reference = *self.references[i].get_or_insert(v);
            if v.dot(&reference) < 0.0 {
                v = -v;
            }
            self.sums[i] += v;
        }
        self.added += 1;
        Ok(())
    }

    /// The terms: each offset the normalised sum, of weight `weight_m_per_rad`.
    fn finish(self, weight_m_per_rad: f64) -> OrientationTerms {
        OrientationTerms {
            r_frame_kinect: self
                .sums
                .into_iter()
                .map(|s| UnitQuaternion::from_quaternion(Quaternion::from(s)))
                .collect(),
            frames: self.frames,
            kinect: self.kinect,
            weight_m_per_rad,
        }
    }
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
/// orientations are fitted and summed one per [`Self::push`], and once there are that many the
/// retargeter gets its orientation terms (until then it fits positions only). The result is
/// [`calibrate`]'s on the same bodies.
#[derive(Debug, Clone)]
pub struct LiveCalibration {
    sums: Option<OrientationSums>,
    weight_m_per_rad: f64,
    done: bool,
}

impl LiveCalibration {
    /// A window for terms of weight `weight_m_per_rad` (not positive: never calibrates).
    pub fn new(weight_m_per_rad: f64) -> Self {
        Self {
            sums: None,
            weight_m_per_rad,
            done: weight_m_per_rad <= 0.0,
        }
    }

    /// Adds a live body (one position-only fit); on the [`CALIBRATION_BODIES`]-th with usable
    /// orientations, sets `retargeter`'s terms (once: after a failed fit it stays on positions).
    /// Returns whether it calibrated now.
    pub fn push(&mut self, retargeter: &mut Retargeter, body: &Body) -> Result<bool, SkeletonError> {
        let used = kinect_joints(&ORIENTATION_TARGETS)?;
        if self.done || !has_orientations(body, &used) || !plausible(retargeter.model(), body) {
            return Ok(false);
        }
        let added = match self.sums.take() {
            Some(s) => Ok(s),
            None => OrientationSums::new(retargeter, body, &ORIENTATION_TARGETS),
        }
        .and_then(|mut s| s.add(retargeter, body).map(|()| s));
        let sums = match added {
            Ok(s) if s.added < CALIBRATION_BODIES => {
                self.sums = Some(s);
                return Ok(false);
            }
            Ok(s) => s,
            Err(e) => {
                // One attempt: a failed fit leaves the fit on positions (the error goes to the caller).
                self.done = true;
                return Err(e);
            }
        };
        self.done = true;
        retargeter.set_orientations(Some(sums.finish(self.weight_m_per_rad)));
        Ok(true)
    }
}
