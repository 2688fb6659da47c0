//! The paper's evaluation section, reproduced: [`metrics`] of predicted keyframes, the four-method
//! comparative [`study`] with its [`paired`] statistics, the personalised predictions and the
//! divergent tree; [`plot`] (bar charts
//! like the paper's Figs. 5–6) and [`picture`] (front and side views of the predicted keyframes);
//! [`report`] writes everything into one folder, with [`personal`] (the personalised predictions'
//! section) and [`bounds`] (the active bounds and their multipliers).

pub mod belief;
pub mod belief_report;
pub mod bounds;
pub mod metrics;
pub mod paired;
pub mod personal;
pub mod picture;
pub mod plot;
pub mod render;
pub mod report;
pub mod study;

use thiserror::Error;

/// What can stop the study.
#[derive(Debug, Error)]
pub enum StudyError {
    /// A scenario failed to load, build or solve.
    #[error(transparent)]
    Scenario(#[from] assist_scenario::ScenarioError),
    /// A metric could not be computed.
    #[error("metric: {0}")]
    Metric(String),
    /// A solve failed.
    #[error("solve: {0}")]
    Solve(String),
    /// Drawing a figure failed.
    #[error("drawing {path}: {message}")]
    Draw {
        /// The file.
        path: String,
        /// The cause.
        message: String,
    },
    /// Writing a file failed.
    #[error("writing {path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// The cause.
        source: std::io::Error,
    },
}
