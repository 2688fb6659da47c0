//! The operator's tool: [`supervisor`] runs the daemon set of `calibration/daemons.toml`
//! (`assistctl up`, `down`, `supervise`); the binary adds status, e-stop, recording and cleanup.

pub mod supervisor;
