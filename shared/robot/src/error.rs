//! Errors of the robot crate.

use thiserror::Error;

/// What can go wrong loading the robot or planning.
#[derive(Debug, Error)]
pub enum RobotError {
    /// The planner configuration is unreadable or out of range.
    #[error("robot adapter configuration {source_name}: {message}")]
    Config {
        /// File name.
        source_name: String,
        /// What is wrong.
        message: String,
    },
    /// The robot model lacks a joint or frame the adapter needs.
    #[error("robot model: {0}")]
    Model(#[from] assist_model::ModelError),
    /// An object URDF has no usable collision cylinder.
    #[error("object {object}: {message}")]
    Object {
        /// Object name.
        object: String,
        /// What is wrong.
        message: String,
    },
}

/// Result with [`RobotError`].
pub type Result<T> = std::result::Result<T, RobotError>;
