//! The skeleton adapter daemon (`skeleton-adapter run` wires it).

pub mod daemon;

pub use daemon::{run, Source};
