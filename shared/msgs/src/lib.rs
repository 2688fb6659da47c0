//! The IPC contracts of the daemons: every payload exchanged over iceoryx2, and (in [`services`]) every
//! service name and QoS. Payloads are `#[repr(C)]`, [`ZeroCopySend`], of fixed capacity (a count plus
//! a fixed array), and start with a [`Header`] carrying [`SCHEMA_VERSION`]; a receiver rejects any
//! other version. Positions are metres, angles radians; poses are in the table frame (origin at the
//! centre of the table top, z up) unless a type says otherwise.
//!
//! **Time.** Every stamp is the acquisition time of the data the payload comes from (a camera
//! frame, a Kinect frame, a robot state), in nanoseconds since the Unix epoch on the host's
//! `CLOCK_REALTIME` ([`std::time::SystemTime`]), and a derived payload carries the stamps of the
//! measurements it used. The realtime clock because it is the one clock that every process and,
//! disciplined by PTP or chrony, every machine of a lab shares (issue 25 puts the Kinect on its own
//! PC); `CLOCK_MONOTONIC` counts from each machine's boot. Its cost: a stepped clock (run chrony or
//! ptp4l slewing only) moves every stamp's age, which the receivers' stale and future checks then
//! catch rather than trust. Consumers judge freshness by the age of the stamp, not by arrival.

pub mod services;

use iceoryx2::prelude::ZeroCopySend;

/// Version of every payload layout in this crate; bump it on any change.
pub const SCHEMA_VERSION: u32 = 10;

mod camera;
mod status;
mod text;
pub use camera::{CameraImage, ImageTag, MAX_IMAGE_TAGS, MAX_JPEG_BYTES};
pub use status::{
    BeliefStatus, DaemonStatus, InputStatus, MarkerDetectorStatus, RobotAdapterStatus, StatusQuery,
};
pub use text::{fixed_text, text_of};

/// Objects per [`ObjectPoses`] and per keyframe of a [`Prediction`].
pub const MAX_OBJECTS: usize = 8;
/// Joints of a human configuration (the default model has 47).
pub const MAX_HUMAN_JOINTS: usize = 64;
/// Joints of the robot (the bimanual model has 18).
pub const MAX_ROBOT_JOINTS: usize = 32;
/// Keyframes of a [`Prediction`].
pub const MAX_KEYFRAMES: usize = 16;
/// Goals of one [`InterventionGoals`].
pub const MAX_GOALS: usize = 4;
/// Rejected goal targets listed in one [`RobotState`] (4 per goal of an [`InterventionGoals`]).
pub const MAX_REJECTED_GOALS: usize = 16;
/// Two targets of a goal closer than this are the same target (robot adapter and solver), m.
pub const SAME_TARGET_M: f64 = 0.01;
/// Two targets of a goal turned by less than this against each other are the same target, rad
/// (2°, the robot adapter's goal angle tolerance).
pub const SAME_TARGET_RAD: f64 = 2.0 * std::f64::consts::PI / 180.0;
/// Joints of an Azure Kinect body (K4ABT_JOINT_COUNT).
pub const KINECT_JOINTS: usize = 32;
/// Points of a [`RobotCommand`] trajectory.
pub const MAX_TRAJECTORY_POINTS: usize = 512;
/// Branches of a tree's first branching the solver's [`BeliefStatus`] reports.
pub const MAX_BRANCHES: usize = 4;
/// Inputs described in a [`DaemonStatus`].
pub const MAX_STATUS_INPUTS: usize = 4;

/// A short name, NUL-padded UTF-8.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, ZeroCopySend)]
#[repr(C)]
pub struct Name {
    /// The bytes.
    pub bytes: [u8; 32],
}

impl Name {
    /// `s` truncated to 32 bytes (at a character boundary).
    pub fn new(s: &str) -> Self {
        let mut bytes = [0u8; 32];
        let mut end = s.len().min(32);
        while !s.is_char_boundary(end) {
            end -= 1;
        }
        bytes[..end].copy_from_slice(&s.as_bytes()[..end]);
        Self { bytes }
    }

    /// The name, or `None` if the bytes are not UTF-8.
    pub fn as_str(&self) -> Option<&str> {
        let end = self.bytes.iter().position(|&b| b == 0).unwrap_or(32);
        std::str::from_utf8(&self.bytes[..end]).ok()
    }
}

/// Starts every payload.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, ZeroCopySend)]
#[repr(C)]
pub struct Header {
    /// [`SCHEMA_VERSION`] of the sender.
    pub schema_version: u32,
    /// Reserved, 0.
    pub reserved: u32,
    /// Sequence number per publisher.
    pub seq: u64,
    /// Acquisition time of the data the payload derives from, ns since the Unix epoch
    /// (`CLOCK_REALTIME`; see the crate documentation).
    pub stamp_ns: u64,
    /// Sequence number of that data at its source: the camera frame, the Kinect frame, the robot's
    /// control cycle (0 where a payload has no single source).
    pub source_seq: u64,
}

impl Header {
    /// A header of this schema version for data of source sequence number 0.
    pub fn new(seq: u64, stamp_ns: u64) -> Self {
        Self::from_source(seq, stamp_ns, 0)
    }

    /// A header of this schema version for data acquired at `stamp_ns` as number `source_seq` of
    /// its source.
    pub fn from_source(seq: u64, stamp_ns: u64, source_seq: u64) -> Self {
        Self {
            schema_version: SCHEMA_VERSION,
            reserved: 0,
            seq,
            stamp_ns,
            source_seq,
        }
    }
}

/// The measurements a derived payload (a prediction, goals) was computed from: the stamps and
/// source sequence numbers of the newest object poses and posture it used.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, ZeroCopySend)]
#[repr(C)]
pub struct InputStamps {
    /// Acquisition time of the newest ObjectPoses used, ns since the Unix epoch (0: none).
    pub objects_stamp_ns: u64,
    /// Its camera frame's sequence number.
    pub objects_source_seq: u64,
    /// Acquisition time of the newest HumanPosture used (its Kinect frame), ns (0: none).
    pub posture_stamp_ns: u64,
    /// Its Kinect frame's sequence number.
    pub posture_source_seq: u64,
}

/// A rigid pose: position (m) and unit quaternion `[x, y, z, w]`.
#[derive(Debug, Clone, Copy, Default, PartialEq, ZeroCopySend)]
#[repr(C)]
pub struct PoseMsg {
    /// Position, m.
    pub position_m: [f64; 3],
    /// Orientation, unit quaternion `[x, y, z, w]`.
    pub quaternion_xyzw: [f64; 4],
}

/// One object's pose as the marker detector saw it (table frame).
#[derive(Debug, Clone, Copy, Default, PartialEq, ZeroCopySend)]
#[repr(C)]
pub struct ObjectPose {
    /// Object name (`bottle`, `glass`, ...), as in the scenario.
    pub name: Name,
    /// `t_table_object`.
    pub pose: PoseMsg,
    /// Tags that contributed.
    pub tags_seen: u32,
    /// Reprojection error of the joint PnP, px.
    pub reprojection_px: f32,
}

/// Detector output: the objects seen in one camera frame, table frame.
#[derive(Debug, Clone, Copy, ZeroCopySend)]
#[type_name("assist::ObjectPoses")]
#[repr(C)]
pub struct ObjectPoses {
    /// Header (stamp: the camera frame's time).
    pub header: Header,
    /// Valid entries of `objects`.
    pub count: u32,
    /// Process id of the publisher (a daemon that publishes and subscribes skips its own).
    pub source_pid: u32,
    /// The objects.
    pub objects: [ObjectPose; MAX_OBJECTS],
}

/// One Kinect joint, depth-camera frame, m.
#[derive(Debug, Clone, Copy, Default, PartialEq, ZeroCopySend)]
#[repr(C)]
pub struct BodyJoint {
    /// Position, m (depth-camera frame).
    pub position_m: [f32; 3],
    /// Absolute orientation, quaternion `[w, x, y, z]` as the SDK gives it.
    pub orientation_wxyz: [f32; 4],
    /// Confidence level (0 none … 3 high).
    pub confidence: u32,
}

/// A raw Azure Kinect body (32 joints, depth-camera frame).
#[derive(Debug, Clone, Copy, ZeroCopySend)]
#[type_name("assist::BodySkeleton")]
#[repr(C)]
pub struct BodySkeleton {
    /// Header (stamp: the depth frame's time).
    pub header: Header,
    /// The SDK's persistent body id.
    pub body_id: u32,
    /// Reserved, 0.
    pub reserved: u32,
    /// Joints in K4ABT order.
    pub joints: [BodyJoint; KINECT_JOINTS],
}

/// The person's posture retargeted onto the human model (keyframe 0 of the solver).
#[derive(Debug, Clone, Copy, ZeroCopySend)]
#[type_name("assist::HumanPosture")]
#[repr(C)]
pub struct HumanPosture {
    /// Header (stamp: the skeleton's time).
    pub header: Header,
    /// Used entries of `q` (the model's joint count).
    pub nq: u32,
    /// Reserved, 0.
    pub reserved: u32,
    /// Configuration, model order (floating base first: m, rad).
    pub q: [f64; MAX_HUMAN_JOINTS],
    /// Fit residual per Kinect joint, m.
    pub residual_m: [f32; KINECT_JOINTS],
}

/// One predicted keyframe.
#[derive(Debug, Clone, Copy, PartialEq, ZeroCopySend)]
#[repr(C)]
pub struct KeyframeMsg {
    /// Keyframe name.
    pub name: Name,
    /// Parent keyframe index (`u32::MAX` for keyframe 0).
    pub parent: u32,
    /// Branch label.
    pub branch: u32,
    /// Human configuration (first `Prediction::nq` entries).
    pub human_q: [f64; MAX_HUMAN_JOINTS],
    /// Robot configuration (first `Prediction::robot_nq` entries).
    pub robot_q: [f64; MAX_ROBOT_JOINTS],
    /// Object poses (first `Prediction::n_objects` entries, scenario order).
    pub objects: [PoseMsg; MAX_OBJECTS],
    /// Weighted ergonomic cost of this keyframe.
    pub c2: f64,
    /// Weight of this keyframe in c₂: its branch's probability in the scenario file, or the
    /// branch belief's (0 for keyframe 0; dimensionless).
    pub weight: f64,
}

/// All keyframes of all branches of the current solution.
#[derive(Debug, Clone, Copy, ZeroCopySend)]
#[type_name("assist::Prediction")]
#[repr(C)]
pub struct Prediction {
    /// Header (stamp: the newest input used).
    pub header: Header,
    /// The measurements it was computed from.
    pub inputs: InputStamps,
    /// Solver iteration that produced it.
    pub iteration: u64,
    /// Valid keyframes.
    pub n_keyframes: u32,
    /// Human joints used per keyframe.
    pub nq: u32,
    /// Robot joints used per keyframe.
    pub robot_nq: u32,
    /// Objects per keyframe.
    pub n_objects: u32,
    /// Largest row error relative to its tolerance (≤ 1: every constraint met).
    pub max_error_ratio: f64,
    /// c₂ of the prediction.
    pub c2: f64,
    /// The keyframes.
    pub keyframes: [KeyframeMsg; MAX_KEYFRAMES],
}

/// One intervention the robot should carry out.
#[derive(Debug, Clone, Copy, Default, PartialEq, ZeroCopySend)]
#[repr(C)]
pub struct InterventionGoal {
    /// Goal id: the same id for the same (object, keyframe) while the solver runs.
    pub id: u64,
    /// Object to move.
    pub object: Name,
    /// Where it must be, `t_table_object`.
    pub target: PoseMsg,
    /// The keyframe before which it must happen.
    pub before_keyframe: Name,
    /// Arm (0 left, 1 right).
    pub arm: u32,
    /// 1 if the goal may be executed: the prediction meets its constraints, its inputs are fresh
    /// and it is not done.
    pub valid: u32,
    /// 1 once the robot adapter reports it executed (RobotState `done_goals`): the prediction
    /// then has the object where it is, with no further intervention.
    pub done: u32,
    /// Expected gain: c₂ without the intervention minus c₂ with it.
    pub expected_gain: f64,
}

/// The solver's intervention goals.
#[derive(Debug, Clone, Copy, ZeroCopySend)]
#[type_name("assist::InterventionGoals")]
#[repr(C)]
pub struct InterventionGoals {
    /// Header (stamp: the newest input used).
    pub header: Header,
    /// The measurements the goals were computed from.
    pub inputs: InputStamps,
    /// Valid entries of `goals`.
    pub count: u32,
    /// Reserved, 0.
    pub reserved: u32,
    /// The goals.
    pub goals: [InterventionGoal; MAX_GOALS],
}

/// One point of a joint trajectory.
#[derive(Debug, Clone, Copy, Default, PartialEq, ZeroCopySend)]
#[repr(C)]
pub struct TrajectoryPoint {
    /// Time from the command's start, s.
    pub time_s: f64,
    /// Arm joint positions, rad.
    pub q: [f64; 7],
    /// Arm joint velocities, rad/s.
    pub qd: [f64; 7],
    /// Finger position (each finger; opening = 2×), m.
    pub gripper_m: f64,
    /// Finger velocity, m/s.
    pub gripper_mps: f64,
}

/// How a [`RobotCommand`] moves its object.
pub mod motion {
    /// Pushed along the table.
    pub const PUSH: u32 = 1;
    /// Grasped, carried and placed.
    pub const PICK_AND_PLACE: u32 = 2;
}

/// A time-parameterised arm motion, checked against every limit before it is sent.
#[derive(Debug, Clone, Copy, ZeroCopySend)]
#[type_name("assist::RobotCommand")]
#[repr(C)]
pub struct RobotCommand {
    /// Header.
    pub header: Header,
    /// The goal this command carries out.
    pub goal_id: u64,
    /// The object it moves.
    pub object: Name,
    /// Where the object will be at the end (`t_table_object`, as planned: the goal's target, or
    /// for a symmetric object the target turned about its axis).
    pub target: PoseMsg,
    /// Arm (0 left, 1 right).
    pub arm: u32,
    /// [`motion::PUSH`] or [`motion::PICK_AND_PLACE`].
    pub kind: u32,
    /// Contact with the object starts, s from the start.
    pub contact_start_s: f64,
    /// Contact ends, s from the start.
    pub contact_end_s: f64,
    /// Valid points.
    pub n_points: u32,
    /// Reserved, 0.
    pub reserved: u32,
    /// The trajectory.
    pub points: [TrajectoryPoint; MAX_TRAJECTORY_POINTS],
}

/// Robot modes of [`RobotState::mode`].
pub mod robot_mode {
    /// No motion.
    pub const IDLE: u32 = 0;
    /// Executing a command.
    pub const EXECUTING: u32 = 1;
    /// Halted by the e-stop.
    pub const HALTED: u32 = 2;
    /// Controller fault.
    pub const FAULT: u32 = 3;
    /// Planning the next goal (no motion).
    pub const PLANNING: u32 = 4;
}

/// What the robot is doing.
#[derive(Debug, Clone, Copy, ZeroCopySend)]
#[type_name("assist::RobotState")]
#[repr(C)]
pub struct RobotState {
    /// Header.
    pub header: Header,
    /// Joint positions, model order.
    pub q: [f64; MAX_ROBOT_JOINTS],
    /// Used entries of `q`.
    pub nq: u32,
    /// One of [`robot_mode`].
    pub mode: u32,
    /// Goal being executed (0 if none).
    pub goal_id: u64,
    /// The most recent goals executed (or found already met), oldest first; never executed
    /// again, also after a restart of the adapter (its journal).
    pub done_goals: [u64; MAX_GOALS],
    /// Used entries of `done_goals`.
    pub n_done_goals: u32,
    /// Targets the adapter rejected and will not plan again while the objects stay where they
    /// were at the rejection (the newest last): the solver looks for another intervention.
    pub rejected_goals: [RejectedGoal; MAX_REJECTED_GOALS],
    /// Used entries of `rejected_goals`.
    pub n_rejected_goals: u32,
}

/// A goal's target the robot adapter rejected (out of reach, colliding, ...).
#[derive(Debug, Clone, Copy, Default, PartialEq, ZeroCopySend)]
#[repr(C)]
pub struct RejectedGoal {
    /// The goal's id ([`InterventionGoal::id`]).
    pub id: u64,
    /// The rejected target, `t_table_object`.
    pub target: PoseMsg,
    /// 1 if the object is symmetric about its vertical axis (the robot places it at any heading):
    /// the rejection holds for every heading at that place.
    pub heading_free: u32,
    /// Reserved, 0.
    pub reserved: u32,
}

/// Why a receiver refused a payload: a kind, which a daemon logs the first time it sees it, and the
/// message naming the payload and the problem, which it counts and keeps as its last error.
#[derive(Debug, Clone, PartialEq)]
pub struct Rejection {
    /// Kind of problem: `schema`, `count`, `name`, `unknown object`, `pose`, `joint count`, `nan`,
    /// `arm`, `graph`.
    pub kind: &'static str,
    /// What exactly, naming the payload (type and sequence number).
    pub message: String,
}

/// What every payload type has: an all-zero value (every field is a number or a byte array, so zero
/// is valid) and its [`Header`].
pub trait Payload: Sized + Copy + ZeroCopySend + std::fmt::Debug + 'static {
    /// The all-zero value.
    fn zeroed() -> Self;
    /// The header.
    fn header(&self) -> &Header;
    /// The header, to fill in.
    fn header_mut(&mut self) -> &mut Header;
}

macro_rules! payload {
    ($($t:ty),*) => {$(
        impl Payload for $t {
            fn zeroed() -> Self {
                // SAFETY: a #[repr(C)] struct of integers, floats and arrays of them: all-zero bytes
                // are a valid value.
                unsafe { std::mem::zeroed() }
            }
            fn header(&self) -> &Header {
                &self.header
            }
            fn header_mut(&mut self) -> &mut Header {
                &mut self.header
            }
        }
    )*};
}

payload!(
    CameraImage,
    ObjectPoses,
    BodySkeleton,
    HumanPosture,
    Prediction,
    InterventionGoals,
    RobotCommand,
    RobotState,
    DaemonStatus
);
