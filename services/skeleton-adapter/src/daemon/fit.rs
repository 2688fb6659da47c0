//! The daemon's fit of each Kinect frame: the tracked body (or the one nearest the table),
//! retargeted with a warm start onto the subject's model, its residual per joint, and the REBA
//! score of the fitted posture.

use std::path::Path;

use anyhow::{bail, Result};
use assist_ergonomics::reba::RebaConfig;
use assist_ergonomics::reba_angles::{reba_score, PostureContext};
use assist_ipc::Problems;
use assist_model::human::profile::SubjectProfile;
use assist_model::{update_frame_placements, Data};
use assist_msgs::{KINECT_JOINTS, MAX_HUMAN_JOINTS};
use assist_skeleton::calibration::{calibrate, LiveCalibration, CALIBRATION_BODIES};
use assist_skeleton::camera::KinectCalibration;
use assist_skeleton::recording::{Frame, Recording};
use assist_skeleton::retarget::{fitted_subject_model, Retargeter};
use nalgebra::{Point3, Vector3};

/// The newest fit.
#[derive(Debug, Clone)]
pub(super) struct Fitted {
    /// Configuration, model order (m, rad).
    pub q: Vec<f64>,
    /// Residual per Kinect joint, m (0 where not fitted).
    pub residual_m: [f32; KINECT_JOINTS],
    /// When its Kinect frame was acquired (the device's time on the host's clock), ns since the
    /// Unix epoch; a repeated publication of the fit keeps it.
    pub stamp_ns: u64,
    /// The Kinect frame's sequence number.
    pub source_seq: u64,
}

/// Retargets frames onto the subject.
pub(super) struct Fitter {
    retargeter: Retargeter,
    live_calibration: LiveCalibration,
    data: Data,
    /// The table's origin in the depth-camera frame (the body nearest it is the person).
    table_in_camera: Vector3<f64>,
    left_arm_supported: bool,
    track: Option<u32>,
    /// The newest fit.
    pub fitted: Option<Fitted>,
    /// REBA score of the newest fit (0 before the first).
    pub reba: f64,
}

impl Fitter {
    /// The fitter of subject profile `subject` (relative to `calibration`, with `kinect.toml`);
    /// segments scaled and orientation offsets calibrated on `recording` when replaying one, or
    /// on a live stream's first [`CALIBRATION_BODIES`] bodies (`orientation_weight` m per rad;
    /// positions only until then; live input keeps the profile's stature).
    pub fn new(
        calibration: &Path,
        subject: &Path,
        recording: Option<&Recording>,
        orientation_weight: f64,
        problems: &Problems,
    ) -> Result<Self> {
        let profile = SubjectProfile::from_file(calibration.join(subject))?;
        let cam = KinectCalibration::load(calibration.join("kinect.toml"))?;
        let bodies: Vec<_> = recording
            .iter()
            .flat_map(|rec| rec.frames.iter().filter_map(|f| f.bodies.first()))
            .collect();
        let fitted = fitted_subject_model(&profile, &bodies, &subject.display().to_string())?;
        let (model, stature_m) = (fitted.model, fitted.stature_m);
        let nq = model.nq();
        if nq > MAX_HUMAN_JOINTS {
            bail!("the model has {nq} joints, HumanPosture carries {MAX_HUMAN_JOINTS}");
        }
        let mut retargeter = Retargeter::new(model, cam.t_table_camera())?;
        retargeter.set_orientations(calibrate(&retargeter, &bodies, orientation_weight)?);
        let live_weight = if recording.is_none() {
            orientation_weight
        } else {
            0.0
        };
        problems.log(format_args!(
            "subject stature {stature_m:.3} m, {} orientation terms",
            retargeter.orientations().map_or(0, |t| t.len())
        ));
        Ok(Self {
            data: Data::new(retargeter.model()),
            retargeter,
            live_calibration: LiveCalibration::new(live_weight),
            table_in_camera: (cam.t_table_camera().inverse() * Point3::origin()).coords,
            left_arm_supported: profile.cane.is_some(),
            track: None,
            fitted: None,
            reba: 0.0,
        })
    }

    /// Fits the tracked body of `frame` (if it is still there; else the body nearest the table),
    /// acquired at `stamp_ns` as the source's frame `source_seq`, warm-started from the last fit;
    /// true if a fit was made.
    pub fn fit(&mut self, frame: &Frame, stamp_ns: u64, source_seq: u64, problems: &mut Problems) -> bool {
        let Some(body) = Recording::select(frame, self.track, Some(&self.table_in_camera)) else {
            return false;
        };
        self.track = Some(body.id);
        match self.live_calibration.push(&mut self.retargeter, body) {
            Ok(true) => problems.log(format_args!(
                "{} orientation terms calibrated on the first {CALIBRATION_BODIES} live bodies",
                self.retargeter.orientations().map_or(0, |t| t.len())
            )),
            Ok(false) => {}
            Err(e) => problems.error("orientation calibration", format!("orientation calibration: {e}")),
        }
        let (mut q, previous) = match self.fitted.take() {
            Some(f) => (f.q, Some((f.stamp_ns, f.source_seq, f.residual_m))),
            None => (self.retargeter.initial_guess(body), None),
        };
        let fit = self.retargeter.fit(body, &mut q, &mut self.data);
        let (ok, (stamp_ns, source_seq, residual_m)) = match fit {
            Ok(fit) => {
                let mut residual_m = [0f32; KINECT_JOINTS];
                for (r, v) in residual_m.iter_mut().zip(fit.residual_m) {
                    *r = if v.is_finite() { v as f32 } else { 0.0 };
                }
                self.score_reba();
                (true, (stamp_ns, source_seq, residual_m))
            }
            Err(e) => {
                problems.error("fit", e.to_string());
                // Not a new measurement: the previous stamp and residual stay.
                (false, previous.unwrap_or((0, 0, [0.0; KINECT_JOINTS])))
            }
        };
        self.fitted = Some(Fitted {
            q,
            residual_m,
            stamp_ns,
            source_seq,
        });
        ok
    }

    fn score_reba(&mut self) {
        update_frame_placements(self.retargeter.model(), &mut self.data);
        let ctx = PostureContext {
            left_arm_supported: self.left_arm_supported,
            ..PostureContext::default()
        };
        if let Ok(r) = reba_score(self.retargeter.model(), &self.data, &ctx, &RebaConfig::default()) {
            self.reba = f64::from(r.reba);
        }
    }
}
