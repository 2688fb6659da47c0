//! The wire layer: the conversions between the model's types and their message fields (poses), and
//! every check a receiver makes before it trusts a payload, with what the check gives back in model
//! types. A daemon checks what it receives here, once per message; it assembles what it publishes
//! from its own state (the services' `messages.rs`, `publish.rs`, `poses_msg`), with these
//! conversions for every pose.
//!
//! | from | to | function | checks |
//! |---|---|---|---|
//! | [`Pose`] (`t_a_b`, rotation matrix + m) | [`PoseMsg`] (m, quaternion xyzw) | [`pose_msg`] | — |
//! | [`PoseMsg`] | [`Pose`] | [`pose_of`] | finite, within [`MAX_POSITION_M`] of the table, unit quaternion within 1e-3 |
//! | [`ObjectPoses`] | `(object index, t_table_object)` per object | [`check_object_poses`] | schema, count, known UTF-8 names, each once, poses |
//! | [`HumanPosture`] | human configuration `q` (m, rad) | [`check_posture`] | schema, joint count, finite, within ±[`MAX_JOINT_VALUE`] |
//! | [`InterventionGoals`] | [`CheckedGoal`] per goal | [`check_goals`] | schema, count, names, poses, arm |
//! | [`Prediction`] | (checked in place) | [`check_prediction`] | schema, 1 to 16 keyframes, joint count, finite, within ±[`MAX_JOINT_VALUE`], one root, parents first |
//! | [`RobotState`] | [`RobotFeedback`]: done goal ids, rejected targets | [`check_robot_state`] | schema, counts, joints finite and in range, poses |
//! | any payload's header | (checked in place) | [`check_stamp`] | acquisition stamp at most [`MAX_FUTURE_NS`] ahead and not older than the receiver's limit |
//!
//! [`same_target`] says whether two targets of a goal are one ([`SAME_TARGET_M`],
//! [`SAME_TARGET_RAD`]): the robot adapter and the solver compare rejected targets with it.
//! Every rejection is a [`Rejection`]: a kind, which a daemon logs once, and the message, which it
//! counts and keeps as its last error.
//!
//! [`Pose`]: assist_model::Pose
//! [`PoseMsg`]: assist_msgs::PoseMsg
//! [`ObjectPoses`]: assist_msgs::ObjectPoses
//! [`HumanPosture`]: assist_msgs::HumanPosture
//! [`InterventionGoals`]: assist_msgs::InterventionGoals
//! [`Prediction`]: assist_msgs::Prediction
//! [`RobotState`]: assist_msgs::RobotState
//! [`SAME_TARGET_M`]: assist_msgs::SAME_TARGET_M
//! [`SAME_TARGET_RAD`]: assist_msgs::SAME_TARGET_RAD

mod check;
mod pose;

pub use check::{
    check_goals, check_object_poses, check_posture, check_prediction, check_robot_state, check_stamp,
    CheckedGoal, Rejection, RobotFeedback, MAX_FUTURE_NS, MAX_JOINT_VALUE,
};
pub use pose::{pose_msg, pose_of, same_target, MAX_POSITION_M};
