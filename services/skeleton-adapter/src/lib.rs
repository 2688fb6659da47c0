//! The Kinect skeleton adapter: body-tracking frames retargeted onto the subject's model.
//!
//! - [`daemon`]: `skeleton-adapter run`, its WaitSet loop (recordings or live UDP frames in,
//!   HumanPosture out);
//! - [`retarget_cmd`]: `skeleton-adapter retarget`, a whole recording fitted offline.

pub mod daemon;
pub mod retarget_cmd;

pub use daemon::{run, Source};

use std::path::{Path, PathBuf};

/// The subject profile file (relative to `calibration`) to fit onto: `subject` if given, else the
/// subject of scenario `scenario`'s cell (the solver's), else `subjects/nominal_cane.toml`.
pub fn subject_file(
    calibration: &Path,
    subject: Option<PathBuf>,
    scenario: Option<&str>,
) -> anyhow::Result<PathBuf> {
    Ok(match (subject, scenario) {
        (Some(s), _) => s,
        (None, Some(name)) => {
            let (cell, _) = assist_world::WorldSpec::load(&assist_world::scenario_file(calibration, name))?;
            PathBuf::from(cell.subject)
        }
        (None, None) => PathBuf::from("subjects/nominal_cane.toml"),
    })
}
