//! The TCC solver daemon (`tcc-solver run` wires it): [`daemon`] is the loop; what arrives is
//! checked by `assist_scenario::inputs`.

pub mod daemon;

pub use daemon::{run, DaemonOptions};
