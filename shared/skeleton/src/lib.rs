//! Azure Kinect body tracking to the human model.
//!
//! - [`joints`]: the 32 K4ABT joints and their documented parents;
//! - [`recording`]: the lenient offline_processor JSON parser (mm → m, skipped frames counted,
//!   timestamp gaps, body selection);
//! - [`retarget`]: Kinect joints → model frames, segment scaling, per-frame weighted IK;
//! - [`orientation`]: the Kinect joint orientations as fit terms; [`calibration`]: their offsets,
//!   calibrated per recording or on a live stream's first bodies;
//! - [`camera`]: the depth camera's pose in the table frame (`calibration/kinect.toml`); [`clock`]:
//!   the device's timestamps on the host's clock;
//! - [`synthetic`]: a Kinect recording generated from the human model (demo and CI).

pub mod calibration;
pub mod camera;
pub mod clock;
pub mod joints;
pub mod orientation;
pub mod recording;
pub mod retarget;
pub mod synthetic;

use thiserror::Error;

/// Errors of this crate, naming the input.
#[derive(Debug, Error)]
pub enum SkeletonError {
    /// A file cannot be read.
    #[error("cannot read {path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// The cause.
        source: std::io::Error,
    },
    /// A file is not what it should be.
    #[error("{source_name}: {problem}")]
    Parse {
        /// The file.
        source_name: String,
        /// What is wrong.
        problem: String,
    },
    /// The model lacks what retargeting needs, or the fit failed.
    #[error("retargeting: {0}")]
    Model(String),
}
