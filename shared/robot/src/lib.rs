//! Robot interventions for the assistive robot: from an intervention goal (an object and the pose
//! it must reach, table frame) to a time-parameterised motion of one arm of the bimanual robot,
//! and a simulated robot that executes it.
//!
//! - [`arm`]: the arms in the robot model, their limits.
//! - [`ik`]: damped-least-squares IK with limits and a null-space posture.
//! - [`trajectory`]: rest-to-rest trapezoidal segments, sampling, the limit check of every command.
//! - [`geometry`], [`collision`], [`shapes`]: capsules, the table box, object cylinders, the person.
//! - [`motion`]: the kinds of motion, contacts and the validated arm command planner and drivers share.
//! - [`plan`]: goal checks, arm choice, push or pick-and-place, grasp candidates.
//! - [`separation`]: speed and separation monitoring against the sensed person (ISO/TS 15066).
//! - [`driver`]: the [`driver::Driver`] trait a real arm implements, and [`driver::SimDriver`].
//!
//! Frames: everything is in the table frame (z up, origin at the top's centre) unless a name says
//! otherwise; lengths in m, angles in rad, times in s.

pub mod arm;
pub mod collision;
pub mod config;
pub mod driver;
pub mod error;
pub mod geometry;
pub mod ik;
pub mod motion;
pub mod plan;
pub mod sampling;
pub mod separation;
pub mod setup;
pub mod shapes;
pub mod trajectory;

pub use arm::{Arm, Robot};
pub use config::PlannerConfig;
pub use error::{Result, RobotError};
pub use motion::{ArmCommand, Contact, MotionKind};
pub use plan::{Goal, Plan, Planner, PlannerData, PlanningScene, Rejection};
