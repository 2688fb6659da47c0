//! The operator's tool: [`supervisor`] runs the daemon set of `calibration/daemons.toml`
//! (`assistctl up`, `down`, `supervise`), [`estop`] the latched e-stop, [`units`] the systemd units
//! of the same daemon set, [`status`] what `assistctl status` reports and its exit code, [`view`]
//! the Foxglove recording and live view, [`topics`] `topics`, `echo` and `hz`, [`ros2_out`] the
//! loop's state out to ROS 2; the binary adds replay and cleanup.

pub mod estop;
pub mod ros2_out;
pub mod status;
pub mod supervisor;
pub mod topics;
pub mod units;
pub mod view;
