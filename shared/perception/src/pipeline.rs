//! One camera frame to object poses in the table frame: detect, estimate every object by joint
//! PnP, place them with the camera's pose (the extrinsic calibration, else the table's tags in this
//! frame), filter over time. No IPC: the marker-detector daemon wires it.

use std::collections::BTreeMap;

use assist_model::Pose;

use crate::apriltag::{Detector, DetectorOptions};
use crate::camera::{GrayImage, Intrinsics};
use crate::error::{PerceptionError, Result};
use crate::objects::{estimate_objects, PoseFilter};
use crate::tags::{TagMap, TABLE};
use crate::tracking::{Tracker, TrackingOptions};

/// One object's filtered pose.
#[derive(Debug, Clone, PartialEq)]
pub struct ObjectObservation {
    /// Object name.
    pub object: String,
    /// `t_table_object`, filtered.
    pub t_table_object: Pose,
    /// Tags that contributed.
    pub tags: usize,
    /// RMS reprojection error, px.
    pub reprojection_px: f64,
}

/// What one frame gave.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct FrameResult {
    /// Objects seen (not the table).
    pub objects: Vec<ObjectObservation>,
    /// Tags detected (every id, in the map or not).
    pub detections: usize,
    /// Their ids and corners (px), for drawing.
    pub tags: Vec<(i32, [[f64; 2]; 4])>,
    /// Detected ids not in the map.
    pub unknown_ids: Vec<i32>,
    /// The camera's pose came from this frame's table tags (there are no extrinsics).
    pub camera_from_table_tags: bool,
    /// Detection time, ms.
    pub detect_ms: f64,
    /// The whole frame was searched (always without tracking).
    pub full_frame: bool,
}

/// The per-camera pipeline.
pub struct Pipeline {
    detector: Detector,
    map: TagMap,
    camera: Intrinsics,
    t_table_camera: Option<Pose>,
    filters: BTreeMap<String, PoseFilter>,
    alpha: f64,
    options: DetectorOptions,
    tracker: Option<Tracker>,
}

impl Pipeline {
    /// A pipeline; `t_table_camera` is the extrinsic calibration (if any), `alpha` the filter weight.
    pub fn new(
        options: &DetectorOptions,
        map: TagMap,
        camera: Intrinsics,
        t_table_camera: Option<Pose>,
        alpha: f64,
    ) -> Self {
        Self {
            detector: Detector::new(options),
            map,
            camera,
            t_table_camera,
            filters: BTreeMap::new(),
            alpha,
            options: *options,
            tracker: None,
        }
    }

    /// Detects by regions around the last tags between full-frame searches (`Some`), or searches
    /// every frame whole (`None`, the default).
    pub fn set_tracking(&mut self, options: Option<TrackingOptions>) {
        let detector = self.options;
        self.tracker = options
            .filter(|o| o.full_frame_every > 1)
            .map(|o| Tracker::new(o, &detector));
    }

    /// The camera intrinsics.
    pub fn camera(&self) -> &Intrinsics {
        &self.camera
    }

    /// Processes one gray frame; a frame of the wrong size is an error (the camera changed).
    pub fn process(&mut self, frame: &GrayImage) -> Result<FrameResult> {
        if frame.width != self.camera.width as usize || frame.height != self.camera.height as usize {
            return Err(PerceptionError::Insufficient(format!(
                "frame of {}×{} px, the intrinsics are for {}×{}",
                frame.width, frame.height, self.camera.width, self.camera.height
            )));
        }
        let t0 = std::time::Instant::now();
        let (dets, full_frame) = match self.tracker.as_mut() {
            Some(t) => {
                let tracked = t.detect(&mut self.detector, frame);
                (tracked.detections, tracked.full_frame)
            }
            None => (self.detector.detect_image(frame), true),
        };
        let detect_ms = t0.elapsed().as_secs_f64() * 1e3;
        let est = estimate_objects(&dets, &self.map, &self.camera)?;
        let from_tags = est.table().map(|t| t.t_camera_object.inverse());
        let mut out = FrameResult {
            detections: dets.len(),
            tags: dets.iter().map(|d| (d.id, d.corners)).collect(),
            unknown_ids: est.unknown_ids.clone(),
            detect_ms,
            full_frame,
            ..FrameResult::default()
        };
        // The calibrated extrinsics when there are any (a frame may show only one table tag, and
        // a single 8 cm tag at 1.2 m placed the camera within 6.9 mm only); else this frame's.
        out.camera_from_table_tags = self.t_table_camera.is_none() && from_tags.is_some();
        let Some(t_table_camera) = self.t_table_camera.or(from_tags) else {
            return Ok(out);
        };
        for o in est.objects.iter().filter(|o| o.object != TABLE) {
            let measured = t_table_camera * o.t_camera_object;
            let alpha = self.alpha;
            let filtered = self
                .filters
                .entry(o.object.clone())
                .or_insert_with(|| PoseFilter::new(alpha, 0.03))
                .update(&measured);
            out.objects.push(ObjectObservation {
                object: o.object.clone(),
                t_table_object: filtered,
                tags: o.tags.len(),
                reprojection_px: o.reprojection_px,
            });
        }
        Ok(out)
    }
}

/// The camera's pose in the table frame from one view of the table's tags (extrinsic calibration).
pub fn table_extrinsics(
    frame: &GrayImage,
    options: &DetectorOptions,
    map: &TagMap,
    camera: &Intrinsics,
) -> Result<(Pose, usize, f64)> {
    let mut detector = Detector::new(options);
    let dets: Vec<_> = detector.detect_image(frame);
    let est = estimate_objects(&dets, map, camera)?;
    let t = est.table().ok_or_else(|| {
        PerceptionError::Insufficient(format!("no table tag among the {} tags detected", dets.len()))
    })?;
    Ok((t.t_camera_object.inverse(), t.tags.len(), t.reprojection_px))
}
