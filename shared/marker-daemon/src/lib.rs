//! The marker detector daemon (`marker-detector run` wires it): [`source`] reads frames,
//! [`daemon`] runs the perception pipeline and publishes ObjectPoses.

pub mod daemon;
pub mod source;

pub use daemon::{run, CalibrationFiles};
