//! The robot command adapter daemon (`robot-adapter run` wires it): [`adapter`] holds the goal
//! logic without IPC, [`daemon`] the iceoryx2 loop, [`journal`] the executed goals kept across
//! restarts.

pub mod adapter;
pub mod daemon;
pub mod journal;

pub use daemon::{run, AdapterOptions};
