//! The robot command adapter daemon (`robot-adapter run` wires it): [`adapter`] holds the goal
//! logic without IPC, [`daemon`] the iceoryx2 loop.

pub mod adapter;
pub mod daemon;

pub use daemon::{run, AdapterOptions};
