//! The TCC solver service: the solver daemon and the solver's tools.
//!
//! - [`daemon`]: `tcc-solver run`, its WaitSet loop (measurements in, prediction and goals out);
//! - [`bench`]: `tcc-solver bench`, the solver benchmark; [`work`]: a fixed amount of solver work
//!   for cachegrind; [`export`]: a compiled scenario for CasADi/IPOPT;
//! - [`live_report`]: the report of a recorded live run; [`synthesize`]: a synthetic Kinect
//!   recording of a scenario's predicted motion.

pub mod bench;
pub mod daemon;
pub mod export;
pub mod live_report;
pub mod synthesize;
pub mod work;

pub use daemon::{run, DaemonOptions};
