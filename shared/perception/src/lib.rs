//! Perception of the table-top objects from AprilTags (tag36h11): detection over Debian's
//! libapriltag ([`apriltag`]), camera intrinsics and calibration ([`camera`]), the tag map and
//! object poses by joint PnP over every tag of an object ([`objects`]), and a renderer of tagged
//! scenes through a distorting pinhole camera ([`render`]) for recordings with ground truth;
//! detection by regions around the last tags between full-frame searches or a sweep of tiles ([`tracking`]).
//!
//! Frames: camera x right, y down, z forward (OpenCV); table frame z up at the top's centre; tag
//! frames x right, y down, z into the tag (AprilTag convention). Pixels: x right, y down, origin at
//! the top-left pixel's centre.

pub mod apriltag;
pub mod calibrate;
pub mod camera;
pub mod error;
mod ffi;
pub mod full_search;

pub use error::{PerceptionError, Result};
pub mod objects;
pub mod pipeline;
pub mod recording;
pub mod render;
mod sweep;
pub mod tags;
pub mod tracking;
