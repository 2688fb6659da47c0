//! The TCC solver daemon (`tcc-solver run` wires it): [`daemon`] is the loop, [`inputs`] the checks
//! of what arrives.

pub mod daemon;
pub mod inputs;

pub use daemon::{run, DaemonOptions};
