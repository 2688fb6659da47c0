//! The reference data beside the repository that the skeleton tests read.

use std::path::PathBuf;

/// The real 90-frame Kinect excerpt, or `None` (after printing a visible SKIPPED line naming it)
/// when `../shared/data` is absent.
pub fn real_excerpt() -> Option<PathBuf> {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../../shared/data/kinect/guenterg_excerpt90_offline_processor_format.json");
    if path.exists() {
        Some(path)
    } else {
        eprintln!(
            "SKIPPED: {} is absent (reference data beside the repository)",
            path.display()
        );
        None
    }
}
