//! The operator's tool: [`supervisor`] runs the daemon set of `calibration/daemons.toml`
//! (`assistctl up`, `down`, `supervise`), [`estop`] the latched e-stop, [`units`] the systemd units
//! of the same daemon set; the binary adds status, recording and cleanup.

pub mod estop;
pub mod supervisor;
pub mod units;
