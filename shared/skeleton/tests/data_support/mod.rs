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
        absent(
            &path.display().to_string(),
            "reference data beside the repository",
        );
        None
    }
}

/// The nominal subject's model (`calibration/subjects/nominal_cane.toml`), the Kinect calibration,
/// and the model standing at the table: neutral joints within their limits, the pelvis at
/// x = −0.9 m, z = 0.2 m (table frame), for the synthetic recordings.
pub fn nominal_subject_standing() -> (
    assist_model::Model,
    assist_skeleton::camera::KinectCalibration,
    Vec<f64>,
) {
    let cal = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../calibration");
    let model = assist_model::human::profile::load_subject(cal.join("subjects/nominal_cane.toml"))
        .unwrap()
        .model;
    let cam = assist_skeleton::camera::KinectCalibration::load(cal.join("kinect.toml")).unwrap();
    let mut q = model.neutral_configuration();
    q[model.joint_id("base_px").unwrap()] = -0.9;
    q[model.joint_id("base_pz").unwrap()] = 0.2;
    (model, cam, q)
}

/// Missing reference data: a visible SKIPPED line on a developer machine, a failure in CI
/// (`CI=true`), where `../shared/data` must be present.
fn absent(path: &str, what: &str) {
    assert!(
        std::env::var("CI").as_deref() != Ok("true"),
        "{path} is absent ({what}) and CI=true: the reference data must be present in CI"
    );
    eprintln!("SKIPPED: {path} is absent ({what})");
}
