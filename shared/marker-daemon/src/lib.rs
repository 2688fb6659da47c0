//! The marker detector daemon (`marker-detector run` wires it): [`source`] reads frames,
//! [`daemon`] runs the perception pipeline and publishes ObjectPoses; [`sim_camera`] renders the
//! simulated robot's world for runs without a camera.

pub mod daemon;
pub mod sim_camera;
pub mod source;

pub use daemon::{run, CalibrationFiles};
