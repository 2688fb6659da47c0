//! The ROS 2 messages on our edges, as their CDR layout: serde structs with the fields in the
//! order of their `.msg` files (CDR carries no names; a wrong order or width shifts every later
//! field). Sources: ros2/common_interfaces (`std_msgs`, `sensor_msgs`, `trajectory_msgs`,
//! `visualization_msgs`, `geometry_msgs`, Humble and later), ros2/rcl_interfaces
//! (`builtin_interfaces`).

use serde::{Deserialize, Serialize};

/// `builtin_interfaces/Time`: seconds and nanoseconds since the Unix epoch (the sender's clock).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Time {
    /// Whole seconds.
    pub sec: i32,
    /// Nanoseconds within the second, 0..1e9.
    pub nanosec: u32,
}

impl Time {
    /// From nanoseconds since the Unix epoch.
    pub fn from_unix_ns(ns: u64) -> Self {
        Self {
            sec: (ns / 1_000_000_000) as i32,
            nanosec: (ns % 1_000_000_000) as u32,
        }
    }

    /// Nanoseconds since the Unix epoch (negative times are 0).
    pub fn unix_ns(&self) -> u64 {
        (i64::from(self.sec) * 1_000_000_000 + i64::from(self.nanosec)).max(0) as u64
    }
}

/// `builtin_interfaces/Duration`: a signed span.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Duration {
    /// Whole seconds.
    pub sec: i32,
    /// Nanoseconds added to `sec`, 0..1e9.
    pub nanosec: u32,
}

impl Duration {
    /// From seconds (rounded to the nanosecond; negative spans are 0).
    pub fn from_secs_f64(s: f64) -> Self {
        let ns = (s.max(0.0) * 1e9).round() as u64;
        Self {
            sec: (ns / 1_000_000_000) as i32,
            nanosec: (ns % 1_000_000_000) as u32,
        }
    }

    /// In seconds.
    pub fn as_secs_f64(&self) -> f64 {
        f64::from(self.sec) + f64::from(self.nanosec) * 1e-9
    }
}

/// `std_msgs/Header`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Header {
    /// Acquisition time (zero: "now" for a trajectory).
    pub stamp: Time,
    /// The frame the data is expressed in.
    pub frame_id: String,
}

/// `sensor_msgs/JointState`: positions (rad or m), velocities (per s) and efforts (N·m or N) by
/// name; velocity and effort may be empty.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct JointState {
    /// Stamp of the measurement.
    pub header: Header,
    /// Joint names.
    pub name: Vec<String>,
    /// Positions, as `name`.
    pub position: Vec<f64>,
    /// Velocities, as `name` or empty.
    pub velocity: Vec<f64>,
    /// Efforts, as `name` or empty.
    pub effort: Vec<f64>,
}

/// `trajectory_msgs/JointTrajectoryPoint`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct JointTrajectoryPoint {
    /// Positions, as the trajectory's joint names (rad or m).
    pub positions: Vec<f64>,
    /// Velocities (per s), as the names or empty.
    pub velocities: Vec<f64>,
    /// Accelerations (per s²), as the names or empty.
    pub accelerations: Vec<f64>,
    /// Efforts, as the names or empty.
    pub effort: Vec<f64>,
    /// When to be there, from the trajectory's start.
    pub time_from_start: Duration,
}

/// `trajectory_msgs/JointTrajectory`; a zero stamp starts it on arrival.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct JointTrajectory {
    /// Start time (zero: now).
    pub header: Header,
    /// The joints the points move.
    pub joint_names: Vec<String>,
    /// The points, by increasing `time_from_start`.
    pub points: Vec<JointTrajectoryPoint>,
}

/// `geometry_msgs/Point` (m).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Point {
    /// x.
    pub x: f64,
    /// y.
    pub y: f64,
    /// z.
    pub z: f64,
}

/// `geometry_msgs/Quaternion` (x, y, z, w on the wire).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Quaternion {
    /// x.
    pub x: f64,
    /// y.
    pub y: f64,
    /// z.
    pub z: f64,
    /// w.
    pub w: f64,
}

/// `geometry_msgs/Pose`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Pose {
    /// Position, m.
    pub position: Point,
    /// Orientation.
    pub orientation: Quaternion,
}

/// `std_msgs/ColorRGBA` (0..1).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct ColorRgba {
    /// Red.
    pub r: f32,
    /// Green.
    pub g: f32,
    /// Blue.
    pub b: f32,
    /// Opacity.
    pub a: f32,
}

/// `sensor_msgs/CompressedImage`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct CompressedImage {
    /// Acquisition stamp and camera frame.
    pub header: Header,
    /// `jpeg` or `png` (the Kinect driver: `bgra8; jpeg compressed bgr8`).
    pub format: String,
    /// The encoded image.
    pub data: Vec<u8>,
}

/// `visualization_msgs/UVCoordinate`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct UvCoordinate {
    /// u.
    pub u: f32,
    /// v.
    pub v: f32,
}

/// `visualization_msgs/MeshFile`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct MeshFile {
    /// File name (extension gives the format).
    pub filename: String,
    /// Its bytes.
    pub data: Vec<u8>,
}

/// `visualization_msgs/Marker` as of Humble (Foxy lacks the texture, UV and mesh-file fields).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Marker {
    /// Stamp and frame of `pose`.
    pub header: Header,
    /// Namespace.
    pub ns: String,
    /// Id within the namespace (the Kinect driver: body id × 100 + joint).
    pub id: i32,
    /// Shape (2: sphere).
    #[serde(rename = "type")]
    pub kind: i32,
    /// 0 add/modify, 2 delete, 3 delete all.
    pub action: i32,
    /// Pose in `header.frame_id`.
    pub pose: Pose,
    /// Size, m.
    pub scale: Point,
    /// Colour.
    pub color: ColorRgba,
    /// How long the marker stays (0: forever).
    pub lifetime: Duration,
    /// Re-transformed with its frame.
    pub frame_locked: bool,
    /// Points of line and list shapes.
    pub points: Vec<Point>,
    /// Their colours.
    pub colors: Vec<ColorRgba>,
    /// Texture resource.
    pub texture_resource: String,
    /// Texture.
    pub texture: CompressedImage,
    /// Texture coordinates.
    pub uv_coordinates: Vec<UvCoordinate>,
    /// Text of text markers.
    pub text: String,
    /// Mesh resource.
    pub mesh_resource: String,
    /// Embedded mesh.
    pub mesh_file: MeshFile,
    /// Use the mesh's materials.
    pub mesh_use_embedded_materials: bool,
}

/// `geometry_msgs/PoseArray`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct PoseArray {
    /// Stamp and the poses' frame.
    pub header: Header,
    /// The poses.
    pub poses: Vec<Pose>,
}

/// `visualization_msgs/MarkerArray`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct MarkerArray {
    /// The markers.
    pub markers: Vec<Marker>,
}

/// `sensor_msgs/Image`: raw pixels, rows of `step` bytes.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Image {
    /// Acquisition stamp and camera frame.
    pub header: Header,
    /// Rows, px.
    pub height: u32,
    /// Columns, px.
    pub width: u32,
    /// Pixel layout (`mono8`, `rgb8`, `bgr8`, `rgba8`, `bgra8`, …).
    pub encoding: String,
    /// 1 if multi-byte values are big-endian.
    pub is_bigendian: u8,
    /// Bytes per row.
    pub step: u32,
    /// `step × height` bytes.
    pub data: Vec<u8>,
}

/// `sensor_msgs/RegionOfInterest`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct RegionOfInterest {
    /// Left column, px.
    pub x_offset: u32,
    /// Top row, px.
    pub y_offset: u32,
    /// Rows, px.
    pub height: u32,
    /// Columns, px.
    pub width: u32,
    /// Whether to rectify the region.
    pub do_rectify: bool,
}

/// `sensor_msgs/CameraInfo`: the camera's calibration as ROS holds it.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct CameraInfo {
    /// Stamp and camera frame.
    pub header: Header,
    /// Rows of the calibrated images, px.
    pub height: u32,
    /// Columns, px.
    pub width: u32,
    /// `plumb_bob`, `rational_polynomial`, `equidistant`.
    pub distortion_model: String,
    /// Distortion coefficients.
    pub d: Vec<f64>,
    /// Intrinsic matrix, row-major (fx 0 cx; 0 fy cy; 0 0 1).
    pub k: [f64; 9],
    /// Rectification rotation, row-major.
    pub r: [f64; 9],
    /// Projection matrix, row-major 3 × 4.
    pub p: [f64; 12],
    /// Horizontal binning.
    pub binning_x: u32,
    /// Vertical binning.
    pub binning_y: u32,
    /// Region of interest.
    pub roi: RegionOfInterest,
}

impl ros2_client::Message for Image {}
impl ros2_client::Message for CompressedImage {}
impl ros2_client::Message for CameraInfo {}
impl ros2_client::Message for JointState {}
impl ros2_client::Message for JointTrajectory {}
impl ros2_client::Message for MarkerArray {}
impl ros2_client::Message for PoseArray {}

/// The ROS 2 type names of these messages (package, type), as `MessageTypeName` takes them.
pub mod type_names {
    /// `sensor_msgs/JointState`.
    pub const JOINT_STATE: (&str, &str) = ("sensor_msgs", "JointState");
    /// `trajectory_msgs/JointTrajectory`.
    pub const JOINT_TRAJECTORY: (&str, &str) = ("trajectory_msgs", "JointTrajectory");
    /// `visualization_msgs/MarkerArray`.
    pub const MARKER_ARRAY: (&str, &str) = ("visualization_msgs", "MarkerArray");
    /// `geometry_msgs/PoseArray`.
    pub const POSE_ARRAY: (&str, &str) = ("geometry_msgs", "PoseArray");
    /// `sensor_msgs/Image`.
    pub const IMAGE: (&str, &str) = ("sensor_msgs", "Image");
    /// `sensor_msgs/CompressedImage`.
    pub const COMPRESSED_IMAGE: (&str, &str) = ("sensor_msgs", "CompressedImage");
    /// `sensor_msgs/CameraInfo`.
    pub const CAMERA_INFO: (&str, &str) = ("sensor_msgs", "CameraInfo");
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn times_round_trip() {
        let t = Time::from_unix_ns(1_766_000_000_123_456_789);
        assert_eq!(t.unix_ns(), 1_766_000_000_123_456_789);
        assert_eq!(t.nanosec, 123_456_789);
        let d = Duration::from_secs_f64(2.25);
        assert_eq!((d.sec, d.nanosec), (2, 250_000_000));
        assert!((d.as_secs_f64() - 2.25).abs() < 1e-12);
        assert_eq!(Duration::from_secs_f64(-1.0), Duration::default());
    }
}
