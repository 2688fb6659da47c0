//! Calibration from `../shared/data/perception/chessboard` (OpenCV's left01–14 samples, 9×6 inner
//! corners, 25 mm) reproduces its `left_intrinsics.yml` (fx, fy within 0.5 %, cx, cy within 1 px);
//! the intrinsics round-trip through our FileStorage YAML; a missing or corrupt file is an error
//! that names it. Needs ../shared/data/perception; skips with a message where it is absent.

use std::path::PathBuf;

use assist_perception::calibrate::{calibrate, Board};
use assist_perception::camera::{GrayImage, Intrinsics};

fn data() -> Option<PathBuf> {
    let d = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../../shared/data/perception/chessboard");
    if d.is_dir() {
        Some(d)
    } else {
        absent(&d.display().to_string(), "the chessboard images");
        None
    }
}

#[test]
fn chessboard_calibration_reproduces_the_reference() {
    let Some(dir) = data() else { return };
    let reference = Intrinsics::load(dir.join("left_intrinsics.yml")).unwrap();
    let mut paths: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap()
        .flatten()
        .map(|e| e.path())
        .filter(|p| {
            p.file_name().unwrap().to_string_lossy().starts_with("left")
                && p.extension().is_some_and(|e| e == "jpg")
        })
        .collect();
    paths.sort();
    let images: Vec<GrayImage> = paths.iter().map(|p| GrayImage::load(p).unwrap()).collect();
    let board = Board {
        columns: 9,
        rows: 6,
        square_m: 0.025,
    };
    let cal = calibrate(&images, &board).unwrap();
    let k = cal.intrinsics;
    eprintln!(
        "calibration: {} of {} views, fx {:.2} fy {:.2} cx {:.2} cy {:.2}, RMS {:.3} px; reference fx {:.2} cx {:.2} cy {:.2}",
        cal.views_used, cal.views_given, k.fx, k.fy, k.cx, k.cy, cal.rms_px, reference.fx, reference.cx, reference.cy
    );
    assert_eq!(cal.views_used, 13);
    assert!((k.fx / reference.fx - 1.0).abs() <= 0.005);
    assert!((k.fy / reference.fy - 1.0).abs() <= 0.005);
    assert!((k.cx - reference.cx).abs() <= 1.0 && (k.cy - reference.cy).abs() <= 1.0);
    assert!(cal.rms_px < 1.0);

    // Round trip through our YAML.
    let out = std::env::temp_dir().join(format!("assist-intrinsics-{}.yml", std::process::id()));
    k.save(&out, &[("rms_px", cal.rms_px)]).unwrap();
    let back = Intrinsics::load(&out).unwrap();
    std::fs::remove_file(&out).unwrap();
    assert_eq!(back, k);
}

#[test]
fn missing_and_corrupt_calibration_files_are_named_errors() {
    let missing = std::env::temp_dir().join("assist-no-such-intrinsics.yml");
    let e = Intrinsics::load(&missing).unwrap_err().to_string();
    assert!(
        e.contains("assist-no-such-intrinsics.yml") && e.contains("no such file"),
        "{e}"
    );
    let corrupt = std::env::temp_dir().join(format!("assist-corrupt-{}.yml", std::process::id()));
    std::fs::write(&corrupt, "%YAML:1.0\n---\nimage_width: 640\ncamera_matrix: 3\n").unwrap();
    let e = Intrinsics::load(&corrupt).unwrap_err().to_string();
    std::fs::remove_file(&corrupt).unwrap();
    assert!(e.contains("assist-corrupt") && e.contains("camera_matrix"), "{e}");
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
