//! Object poses from detections: all corners of all tags of one object in one PnP (OpenCV, with the
//! lens distortion), the table's tags giving the camera's pose, and a temporal filter.

use std::collections::BTreeMap;

use assist_model::Pose;
use nalgebra::{Matrix3, Rotation3, Translation3, UnitQuaternion, Vector3};
use opencv::core::{Mat, Point2f, Point3f, Vector};
use opencv::prelude::*;

use crate::apriltag::Detection;
use crate::camera::Intrinsics;
use crate::error::{CvContext, Result};
use crate::tags::{TagMap, TABLE};

/// One object's pose in the camera frame from one frame's detections.
#[derive(Debug, Clone, PartialEq)]
pub struct ObjectEstimate {
    /// Object name (`table` for the table).
    pub object: String,
    /// `t_camera_object`.
    pub t_camera_object: Pose,
    /// Tags used.
    pub tags: Vec<i32>,
    /// RMS reprojection error of the corners, px.
    pub reprojection_px: f64,
}

/// What [`estimate_objects`] found in one frame.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct FrameEstimate {
    /// Every object seen (the table included), camera frame.
    pub objects: Vec<ObjectEstimate>,
    /// Detected ids that are not in the map.
    pub unknown_ids: Vec<i32>,
}

impl FrameEstimate {
    /// The table's estimate, if its tags were seen.
    pub fn table(&self) -> Option<&ObjectEstimate> {
        self.objects.iter().find(|o| o.object == TABLE)
    }
}

fn pose_from_rt(rvec: &Mat, tvec: &Mat) -> Result<Pose> {
    let mut r = Mat::default();
    opencv::calib3d::rodrigues(rvec, &mut r, &mut opencv::core::no_array()).cv("Rodrigues")?;
    let mut m = Matrix3::zeros();
    for i in 0..3 {
        for j in 0..3 {
            m[(i, j)] = *r.at_2d::<f64>(i as i32, j as i32).cv("R")?;
        }
    }
    let t = |i: i32| tvec.at::<f64>(i).copied().cv("t");
    Ok(Pose::from_parts(
        Translation3::new(t(0)?, t(1)?, t(2)?),
        Rotation3::from_matrix_unchecked(m),
    ))
}

/// One object's corners: object frame, image, and the tags they come from.
type Correspondences = (Vector<Point3f>, Vector<Point2f>, Vec<i32>);

/// Groups the detections by object and solves one PnP per object (SQPnP, then Levenberg–Marquardt
/// refinement), with the camera's distortion.
pub fn estimate_objects(
    detections: &[Detection],
    map: &TagMap,
    camera: &Intrinsics,
) -> Result<FrameEstimate> {
    let mut groups: BTreeMap<String, Correspondences> = BTreeMap::new();
    let mut unknown_ids = Vec::new();
    for d in detections {
        let Some(tag) = map.tags.get(&d.id) else {
            unknown_ids.push(d.id);
            continue;
        };
        let g = groups.entry(tag.object.clone()).or_default();
        for (p3, p2) in tag.corners_in_object().iter().zip(&d.corners) {
            g.0.push(Point3f::new(p3.x as f32, p3.y as f32, p3.z as f32));
            g.1.push(Point2f::new(p2[0] as f32, p2[1] as f32));
        }
        g.2.push(d.id);
    }
    let k = camera.camera_matrix()?;
    let dist = camera.distortion_mat()?;
    let mut objects = Vec::new();
    for (object, (p3, p2, tags)) in groups {
        let mut rvec = Mat::default();
        let mut tvec = Mat::default();
        // One tag: its corners are coplanar (IPPE); several: SQPnP (global, any layout).
        let method = if tags.len() == 1 {
            opencv::calib3d::SOLVEPNP_IPPE
        } else {
            opencv::calib3d::SOLVEPNP_SQPNP
        };
        if !opencv::calib3d::solve_pnp(&p3, &p2, &k, &dist, &mut rvec, &mut tvec, false, method)
            .cv("solvePnP")?
        {
            continue;
        }
        opencv::calib3d::solve_pnp_refine_lm(
            &p3,
            &p2,
            &k,
            &dist,
            &mut rvec,
            &mut tvec,
            opencv::core::TermCriteria::new(3, 20, f64::EPSILON).cv("criteria")?,
        )
        .cv("solvePnPRefineLM")?;
        let mut projected = Vector::<Point2f>::new();
        opencv::calib3d::project_points(
            &p3,
            &rvec,
            &tvec,
            &k,
            &dist,
            &mut projected,
            &mut opencv::core::no_array(),
            0.0,
        )
        .cv("projectPoints")?;
        let sq: f64 = projected
            .iter()
            .zip(p2.iter())
            .map(|(a, b)| f64::from((a.x - b.x).powi(2) + (a.y - b.y).powi(2)))
            .sum();
        objects.push(ObjectEstimate {
            object,
            t_camera_object: pose_from_rt(&rvec, &tvec)?,
            reprojection_px: (sq / p2.len() as f64).sqrt(),
            tags,
        });
    }
    Ok(FrameEstimate { objects, unknown_ids })
}

/// Exponential smoothing of one object's pose (position and rotation), reset when the object jumps.
#[derive(Debug, Clone, PartialEq)]
pub struct PoseFilter {
    /// Weight of a new measurement, (0, 1] (1 = no filtering).
    pub alpha: f64,
    /// A measurement this far from the filtered pose (m) replaces it: the object was moved.
    pub reset_m: f64,
    state: Option<Pose>,
}

impl PoseFilter {
    /// A filter with weight `alpha` and reset distance `reset_m`.
    pub fn new(alpha: f64, reset_m: f64) -> Self {
        Self {
            alpha: alpha.clamp(1e-3, 1.0),
            reset_m,
            state: None,
        }
    }

    /// Adds a measurement and returns the filtered pose.
    pub fn update(&mut self, measured: &Pose) -> Pose {
        let next = match self.state {
            Some(s) if (s.translation.vector - measured.translation.vector).norm() < self.reset_m => {
                let t: Vector3<f64> = s
                    .translation
                    .vector
                    .lerp(&measured.translation.vector, self.alpha);
                let qs = UnitQuaternion::from_rotation_matrix(&s.rotation);
                let qm = UnitQuaternion::from_rotation_matrix(&measured.rotation);
                let q = qs.slerp(&qm, self.alpha);
                Pose::from_parts(Translation3::from(t), q.to_rotation_matrix())
            }
            _ => *measured,
        };
        self.state = Some(next);
        next
    }
}
