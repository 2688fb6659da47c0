//! The AprilTag marker detector: object poses in the table frame from camera frames.
//!
//! - [`daemon`]: `marker-detector run`, its WaitSet loop; [`source`]: where frames come from (PNG
//!   sequences, video files, V4L2 devices on a [`capture_thread`], the [`sim_camera`] of runs with
//!   the simulated robot),
//!   [`frame`]: what a source gives; [`image_out`]: the processed frames as JPEG for observers;
//! - [`commands`]: the one-shot subcommands (detect, calibrate, extrinsics, record);
//! - [`bench`]: `marker-detector bench`, detection and latency against pupil-apriltags.

pub mod bench;
pub mod capture_thread;
pub mod commands;
pub mod daemon;
pub mod frame;
pub mod image_out;
pub mod sim_camera;
pub mod source;

pub use daemon::{run, CalibrationFiles};
pub use image_out::ImageOptions;
