//! Errors of model loading, profile application and the kinematic algorithms.

use thiserror::Error;

/// Every error names its source (file or `<string>`), the element and the problem.
#[derive(Debug, Error)]
pub enum ModelError {
    /// A file could not be read.
    #[error("{path}: cannot read: {source}")]
    Io {
        /// Path of the file.
        path: String,
        /// The underlying I/O error.
        #[source]
        source: std::io::Error,
    },
    /// The URDF is not well-formed XML or does not follow the URDF schema.
    #[error("{source_name}: malformed URDF: {message}")]
    MalformedUrdf {
        /// File name or `<string>`.
        source_name: String,
        /// What the parser reported.
        message: String,
    },
    /// A URDF element is inconsistent (missing link, two parents, zero axis, ...).
    #[error("{source_name}: {element}: {problem}")]
    InvalidElement {
        /// File name or `<string>`.
        source_name: String,
        /// The element, e.g. `joint "r_elbow"` or `link "pelvis"`.
        element: String,
        /// What is wrong with it.
        problem: String,
    },
    /// A TOML file (subject profile, scenario) is malformed or inconsistent.
    #[error("{source_name}: {element}: {problem}")]
    InvalidConfig {
        /// File name or `<string>`.
        source_name: String,
        /// The offending key or table.
        element: String,
        /// What is wrong with it.
        problem: String,
    },
    /// A configuration vector has the wrong length.
    #[error("configuration has {got} entries, the model \"{model}\" has {expected} degrees of freedom")]
    DimensionMismatch {
        /// Model name.
        model: String,
        /// Expected length (`Model::nq`).
        expected: usize,
        /// Given length.
        got: usize,
    },
    /// A configuration entry is NaN or infinite.
    #[error("configuration entry {index} (joint \"{joint}\") is not finite: {value}")]
    NonFiniteConfiguration {
        /// Index into q.
        index: usize,
        /// Joint name.
        joint: String,
        /// The offending value.
        value: f64,
    },
    /// A frame or joint name is not in the model.
    #[error("model \"{model}\" has no {kind} named \"{name}\"")]
    UnknownName {
        /// Model name.
        model: String,
        /// `frame` or `joint`.
        kind: &'static str,
        /// The name looked up.
        name: String,
    },
}

/// Result alias of this crate.
pub type Result<T> = std::result::Result<T, ModelError>;
