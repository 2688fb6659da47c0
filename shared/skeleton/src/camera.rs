//! The depth camera's pose in the table frame, from `calibration/kinect.toml`:
//!
//! ```toml
//! # where the depth camera is, in the table frame (m, deg); its optical axes are handled here
//! xyz_m = [-1.9, 0.0, 0.55]
//! rpy_deg = [0.0, 6.0, 0.0]   # pitched 6° down (the depth camera's tilt)
//! ```
//!
//! `t_table_camera = T(xyz) · R(rpy) · CAMERA_TO_ZUP`, so that with rpy = 0 the camera looks along
//! the table's +x with its image "down" along −z.

use assist_model::{pose_from_xyz_rpy, Pose};
use nalgebra::{Rotation3, Translation3};
use serde::Deserialize;

use crate::retarget::camera_to_zup;
use crate::SkeletonError;

/// The calibration file's content.
#[derive(Debug, Clone, Copy, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct KinectCalibration {
    /// Camera position in the table frame, m.
    pub xyz_m: [f64; 3],
    /// Roll, pitch, yaw of the z-up camera frame in the table frame, deg.
    pub rpy_deg: [f64; 3],
}

impl KinectCalibration {
    /// Reads the file.
    pub fn load(path: impl AsRef<std::path::Path>) -> Result<Self, SkeletonError> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|source| SkeletonError::Io {
            path: path.display().to_string(),
            source,
        })?;
        toml::from_str(&text).map_err(|e| SkeletonError::Parse {
            source_name: path.display().to_string(),
            problem: e.to_string(),
        })
    }

    /// `t_table_camera` (depth-camera optical frame → table frame).
    pub fn t_table_camera(&self) -> Pose {
        let [r, p, y] = self.rpy_deg.map(f64::to_radians);
        let placed = pose_from_xyz_rpy(self.xyz_m, [r, p, y]);
        placed
            * Pose::from_parts(
                Translation3::identity(),
                Rotation3::from_matrix_unchecked(camera_to_zup()),
            )
    }
}
