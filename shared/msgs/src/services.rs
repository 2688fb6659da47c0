//! Every service name and QoS, in one place. Each topic has a companion event service of the same
//! name: publishers notify after sending, subscribers block in a WaitSet on it.

/// Marker detector → solver: [`crate::ObjectPoses`].
pub const OBJECT_POSES: &str = "assist/object_poses";
/// Marker detector → observers: [`crate::CameraImage`] (the processed frame as JPEG and its tags, at
/// a limited rate).
pub const CAMERA_IMAGE: &str = "assist/camera_image";
/// Skeleton adapter (raw): [`crate::BodySkeleton`].
pub const BODY_SKELETON: &str = "assist/body_skeleton";
/// Skeleton adapter → solver: [`crate::HumanPosture`].
pub const HUMAN_POSTURE: &str = "assist/human_posture";
/// Solver → everyone: [`crate::Prediction`].
pub const PREDICTION: &str = "assist/prediction";
/// Solver → robot adapter: [`crate::InterventionGoals`].
pub const INTERVENTION_GOALS: &str = "assist/intervention_goals";
/// Robot adapter → observers (recorders, an external driver): [`crate::RobotCommand`], each command as it starts.
pub const ROBOT_COMMAND: &str = "assist/robot_command";
/// Robot adapter → everyone: [`crate::RobotState`].
pub const ROBOT_STATE: &str = "assist/robot_state";

/// The e-stop event service: notify [`ESTOP_HALT`] to halt all robot motion at once,
/// [`ESTOP_RELEASE`] to allow new commands again.
pub const ESTOP: &str = "assist/estop";
/// E-stop event id: halt.
pub const ESTOP_HALT: usize = 1;
/// E-stop event id: release.
pub const ESTOP_RELEASE: usize = 2;

/// The status request-response service of daemon `daemon` ([`crate::StatusQuery`] →
/// [`crate::DaemonStatus`]). Its companion event service of the same name wakes the daemon: a
/// client notifies it after sending a query.
pub fn status_service(daemon: &str) -> String {
    format!("assist/{daemon}/status")
}

/// The event service on which daemon `daemon` wakes its status clients: once when its status
/// server comes up, and after each batch of answers.
pub fn status_reply_event(daemon: &str) -> String {
    format!("assist/{daemon}/status_reply")
}

/// Daemon names (also their iceoryx2 node names).
pub mod daemons {
    /// The TCC solver.
    pub const TCC_SOLVER: &str = "tcc-solver";
    /// The AprilTag marker detector.
    pub const MARKER_DETECTOR: &str = "marker-detector";
    /// The Kinect skeleton adapter.
    pub const SKELETON_ADAPTER: &str = "skeleton-adapter";
    /// The robot command adapter.
    pub const ROBOT_ADAPTER: &str = "robot-adapter";
    /// All of them, in start order.
    pub const ALL: [&str; 4] = [MARKER_DETECTOR, SKELETON_ADAPTER, TCC_SOLVER, ROBOT_ADAPTER];
}

/// Publish-subscribe QoS of a topic. Whoever creates a service fixes it; every daemon opens with
/// these values, so the first to start creates it as everyone expects.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Qos {
    /// Samples a late subscriber receives on connecting.
    pub history: usize,
    /// Queue depth per subscriber (oldest overwritten when full).
    pub buffer: usize,
    /// Publishers allowed (a restarted daemon needs a free slot until its dead node is cleaned).
    pub max_publishers: usize,
    /// Subscribers allowed (daemons, assistctl, recorders, debugging tools).
    pub max_subscribers: usize,
}

/// The QoS of every topic: a little history so that a restarted consumer gets the last state,
/// room for a recorder and debugging tools.
pub const TOPIC_QOS: Qos = Qos {
    history: 1,
    buffer: 8,
    max_publishers: 4,
    max_subscribers: 8,
};
