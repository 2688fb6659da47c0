//! The vocabulary shared by the planner and the drivers: how an object is moved, when the robot
//! touches it, and a validated motion of one arm.

use crate::arm::Arm;
use crate::trajectory::Axes;

/// How the object is moved.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MotionKind {
    /// Pushed along the table with the closed gripper (short moves without turning).
    Push,
    /// Grasped, lifted, carried, placed, released.
    PickAndPlace,
}

/// When the robot holds or pushes the object along the trajectory.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Contact {
    /// Object index.
    pub object: usize,
    /// Grasped (rigidly carried) or pushed (follows the TCP's planar motion).
    pub kind: MotionKind,
    /// Contact starts, s from the trajectory's start.
    pub start_s: f64,
    /// Contact ends (release, or end of the push), s.
    pub end_s: f64,
}

/// A validated motion of one arm.
#[derive(Debug, Clone, PartialEq)]
pub struct ArmCommand {
    /// The goal it carries out.
    pub goal_id: u64,
    /// Which arm.
    pub arm: Arm,
    /// Points: time from start (s), positions, velocities (7 joints, gripper).
    pub points: Vec<(f64, Axes, Axes)>,
    /// When the planner expects to hold or push which object (simulation only).
    pub contact: Option<Contact>,
}
