//! Errors of the perception crate.

use thiserror::Error;

/// What can go wrong.
#[derive(Debug, Error)]
pub enum PerceptionError {
    /// An OpenCV call failed.
    #[error("OpenCV: {context}: {source}")]
    OpenCv {
        /// What was being done.
        context: String,
        /// OpenCV's error.
        source: opencv::Error,
    },
    /// A file is missing, unreadable or has the wrong content.
    #[error("{file}: {message}")]
    File {
        /// The file.
        file: String,
        /// What is wrong.
        message: String,
    },
    /// Too little data for the operation.
    #[error("{0}")]
    Insufficient(String),
}

/// Result with [`PerceptionError`].
pub type Result<T> = std::result::Result<T, PerceptionError>;

/// Adds context to OpenCV results.
pub(crate) trait CvContext<T> {
    fn cv(self, context: &str) -> Result<T>;
}

impl<T> CvContext<T> for opencv::Result<T> {
    fn cv(self, context: &str) -> Result<T> {
        self.map_err(|source| PerceptionError::OpenCv {
            context: context.to_owned(),
            source,
        })
    }
}
