//! The TCC solver daemon (`tcc-solver run` wires it): [`daemon`] is the loop, `load` brings up
//! its scenario; what arrives is checked by `assist_scenario::inputs`.

pub mod daemon;
mod load;

pub use daemon::{run, DaemonOptions};
