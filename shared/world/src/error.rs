//! Errors of loading the cell; each names the input and the problem.

use thiserror::Error;

/// What can go wrong with a cell description.
#[derive(Debug, Error)]
pub enum WorldError {
    /// The file cannot be read.
    #[error("cannot read scenario {path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// The cause.
        source: std::io::Error,
    },
    /// The TOML does not parse or does not match the schema.
    #[error("scenario {source_name}: {message}")]
    Parse {
        /// The file.
        source_name: String,
        /// The parser's message (with line and column).
        message: String,
    },
    /// A model (subject, robot, object) failed to load.
    #[error("scenario {source_name}: {source}")]
    Model {
        /// The file.
        source_name: String,
        /// The cause.
        source: assist_model::ModelError,
    },
    /// A value that is not consistent with the models.
    #[error("{context}: {problem}")]
    Invalid {
        /// Where.
        context: String,
        /// What.
        problem: String,
    },
}
