//! The operator's tool: [`supervisor`] runs the daemon set of `calibration/daemons.toml`
//! (`assistctl up`, `down`, `supervise`), [`estop`] the latched e-stop; the binary adds status,
//! recording and cleanup.

pub mod estop;
pub mod supervisor;
