//! Errors of loading and compiling a scenario; each names the input and the problem.

use thiserror::Error;

/// What can go wrong with a scenario.
#[derive(Debug, Error)]
pub enum ScenarioError {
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
    /// The cell (subject, robot, objects, table) failed to load.
    #[error(transparent)]
    World(#[from] assist_world::WorldError),
    /// A model lookup failed (a joint or frame name).
    #[error("scenario {source_name}: {source}")]
    Model {
        /// The file.
        source_name: String,
        /// The cause.
        source: assist_model::ModelError,
    },
    /// A name refers to nothing.
    #[error("unknown {what} \"{name}\" in {context}")]
    UnknownName {
        /// Kind of thing (frame, object, keyframe, joint).
        what: &'static str,
        /// The name.
        name: String,
        /// Where it was used.
        context: String,
    },
    /// An interval with lo > hi (or NaN).
    #[error("task {task} has an infeasible interval [{lo}, {hi}]")]
    InfeasibleInterval {
        /// Task name.
        task: String,
        /// Lower bound.
        lo: f64,
        /// Upper bound.
        hi: f64,
    },
    /// The keyframe graph is not a tree rooted at the first keyframe.
    #[error("scenario {source_name}: {source}")]
    Graph {
        /// The file.
        source_name: String,
        /// The cause.
        source: assist_tcc::graph::GraphError,
    },
    /// Anything else that is not consistent.
    #[error("{context}: {problem}")]
    Invalid {
        /// Where.
        context: String,
        /// What.
        problem: String,
    },
    /// The sensed posture could not be found.
    #[error("scenario {source_name}: the sensed posture does not solve: {problem}")]
    Sensed {
        /// The file.
        source_name: String,
        /// Why.
        problem: String,
    },
    /// A solve failed (diverged, or the factorisation failed).
    #[error("scenario {source_name}: {problem}")]
    Solve {
        /// The file.
        source_name: String,
        /// Why.
        problem: String,
    },
}
