//! The TCC solver daemon (`tcc-solver run` wires it): [`daemon`] is the loop, `load` brings up
//! its scenario, `starts` another start when the robot rejects a target; what arrives is checked
//! by `assist_scenario::inputs`.

pub mod daemon;
mod input_stats;
mod load;
mod starts;

pub use daemon::{run, DaemonOptions};
