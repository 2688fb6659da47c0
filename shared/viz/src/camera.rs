//! The scene camera in the view: its frame `camera` (optical: x right, y down, z forward, as
//! OpenCV's and Foxglove's camera frames) at the calibrated `t_table_camera`, its calibration
//! (`foxglove.CameraCalibration`, plumb-bob distortion), and each shared frame
//! (`assist/camera_image`) as a `foxglove.CompressedImage` with its tags as `ImageAnnotations`
//! (a line loop through the four corners and the id), all with the frame's stamp.

use std::path::Path;

use anyhow::{bail, Context, Result};
use assist_model::Pose;
use assist_msgs::{CameraImage, MAX_IMAGE_TAGS, MAX_JPEG_BYTES, SCHEMA_VERSION};
use assist_perception::camera::Intrinsics;
use assist_perception::recording::read_pose_toml;
use foxglove::messages::{
    points_annotation, CameraCalibration, CompressedImage, FrameTransform, ImageAnnotations, Point2,
    PointsAnnotation, TextAnnotation, Timestamp,
};

use crate::convert::{color, quaternion, timestamp, vector, MOVED};
use crate::frames::ROOT_FRAME;

/// The camera's frame.
pub const CAMERA_FRAME: &str = "camera";

/// The calibrated scene camera.
#[derive(Debug, Clone)]
pub struct CameraModel {
    /// Its intrinsics (`calibration/camera.yml`).
    pub intrinsics: Intrinsics,
    /// Its pose in the table frame (`calibration/camera_extrinsics.toml`).
    pub t_table_camera: Pose,
}

impl CameraModel {
    /// The camera of `calibration` (`camera.yml`, `camera_extrinsics.toml`); `None` when either
    /// file is absent (a cell without a calibrated camera), an error when one does not read.
    pub fn load(calibration: &Path) -> Result<Option<Self>> {
        let (k, e) = (
            calibration.join("camera.yml"),
            calibration.join("camera_extrinsics.toml"),
        );
        if !k.exists() || !e.exists() {
            return Ok(None);
        }
        Ok(Some(Self {
            intrinsics: Intrinsics::load(&k).with_context(|| format!("camera intrinsics {}", k.display()))?,
            t_table_camera: read_pose_toml(&e)
                .with_context(|| format!("camera extrinsics {}", e.display()))?,
        }))
    }

    /// The calibration message (K row-major, px; D = k1 k2 p1 p2 k3).
    pub fn calibration(&self, stamp: Timestamp) -> CameraCalibration {
        let c = &self.intrinsics;
        CameraCalibration {
            timestamp: Some(stamp),
            frame_id: CAMERA_FRAME.to_owned(),
            width: c.width,
            height: c.height,
            distortion_model: "plumb_bob".to_owned(),
            d: c.distortion.to_vec(),
            k: vec![c.fx, 0.0, c.cx, 0.0, c.fy, c.cy, 0.0, 0.0, 1.0],
            r: vec![1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0],
            p: vec![c.fx, 0.0, c.cx, 0.0, 0.0, c.fy, c.cy, 0.0, 0.0, 0.0, 1.0, 0.0],
        }
    }

    /// The camera's frame in the table frame.
    pub fn transform(&self, stamp: Timestamp) -> FrameTransform {
        FrameTransform {
            timestamp: Some(stamp),
            parent_frame_id: ROOT_FRAME.to_owned(),
            child_frame_id: CAMERA_FRAME.to_owned(),
            translation: Some(vector(&self.t_table_camera.translation.vector)),
            rotation: Some(quaternion(&self.t_table_camera)),
        }
    }
}

/// The image and its tags of a shared frame, checked: schema version, JPEG length and magic,
/// tag count, finite corners.
pub fn image(msg: &CameraImage) -> Result<(CompressedImage, ImageAnnotations)> {
    let seq = msg.header.seq;
    if msg.header.schema_version != SCHEMA_VERSION {
        bail!(
            "CameraImage seq {seq}: schema version {} (expected {SCHEMA_VERSION})",
            msg.header.schema_version
        );
    }
    let (n, n_tags) = (msg.jpeg_len as usize, msg.n_tags as usize);
    if !(4..=MAX_JPEG_BYTES).contains(&n) || msg.jpeg[..2] != [0xFF, 0xD8] {
        bail!("CameraImage seq {seq}: {n} bytes that are not a JPEG (at most {MAX_JPEG_BYTES})");
    }
    if n_tags > MAX_IMAGE_TAGS {
        bail!("CameraImage seq {seq}: {n_tags} tags (at most {MAX_IMAGE_TAGS})");
    }
    let tags = &msg.tags[..n_tags];
    if tags
        .iter()
        .any(|t| t.corners_px.iter().flatten().any(|v| !v.is_finite()))
    {
        bail!("CameraImage seq {seq}: a tag corner is NaN or infinite");
    }
    let stamp = timestamp(msg.header.stamp_ns);
    let mut annotations = ImageAnnotations {
        timestamp: Some(stamp),
        ..ImageAnnotations::default()
    };
    for t in tags {
        let corners: Vec<Point2> = t
            .corners_px
            .iter()
            .map(|[x, y]| Point2 {
                x: f64::from(*x),
                y: f64::from(*y),
            })
            .collect();
        let centre = Point2 {
            x: corners.iter().map(|p| p.x).sum::<f64>() / 4.0,
            y: corners.iter().map(|p| p.y).sum::<f64>() / 4.0,
        };
        annotations.points.push(PointsAnnotation {
            timestamp: Some(stamp),
            r#type: points_annotation::Type::LineLoop as i32,
            points: corners,
            outline_color: Some(color(MOVED, 1.0)),
            thickness: 2.0,
            ..PointsAnnotation::default()
        });
        annotations.texts.push(TextAnnotation {
            timestamp: Some(stamp),
            position: Some(centre),
            text: t.id.to_string(),
            font_size: 14.0,
            text_color: Some(color([255, 255, 255], 1.0)),
            background_color: Some(color(MOVED, 0.8)),
            ..TextAnnotation::default()
        });
    }
    let image = CompressedImage {
        timestamp: Some(stamp),
        frame_id: CAMERA_FRAME.to_owned(),
        data: foxglove::bytes::Bytes::copy_from_slice(&msg.jpeg[..n]),
        format: "jpeg".to_owned(),
    };
    Ok((image, annotations))
}
