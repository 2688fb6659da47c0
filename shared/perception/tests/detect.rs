//! Detections against pupil-apriltags (an independent build of the detector, its own libapriltag):
//! on `../shared/data/perception/apriltag-pupil-gray` (and the gray rotation images), for every
//! setting of the reference (decimate 1 and 2, refine edges off and on), the same tags are found
//! and every corner agrees within 0.01 px. Needs ../shared/data/perception; skips with a message
//! where it is absent.

use std::path::{Path, PathBuf};

use assist_perception::apriltag::{Detector, DetectorOptions};
use assist_perception::camera::GrayImage;

fn data() -> Option<PathBuf> {
    let d = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../../shared/data/perception");
    if d.is_dir() {
        Some(d)
    } else {
        absent(&d.display().to_string(), "the pupil-apriltags reference data");
        None
    }
}

struct Reference {
    id: i32,
    center: [f64; 2],
    corners: [[f64; 2]; 4],
}

fn reference(path: &Path) -> Vec<Reference> {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .filter(|l| !l.trim().is_empty())
        .map(|l| {
            let v: serde_json::Value = serde_json::from_str(l).unwrap();
            let pt = |p: &serde_json::Value| [p[0].as_f64().unwrap(), p[1].as_f64().unwrap()];
            Reference {
                id: v["id"].as_i64().unwrap() as i32,
                center: pt(&v["c"]),
                corners: std::array::from_fn(|k| pt(&v["p"][k])),
            }
        })
        .collect()
}

#[test]
fn detections_match_pupil_apriltags_within_a_hundredth_of_a_pixel() {
    let Some(data) = data() else { return };
    let refs = data.join("apriltag-pupil-reference");
    let mut images: Vec<(PathBuf, String)> = std::fs::read_dir(data.join("apriltag-pupil-gray"))
        .unwrap()
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|e| e == "png"))
        .map(|p| {
            let stem = p.file_stem().unwrap().to_string_lossy().into_owned();
            (p, stem)
        })
        .collect();
    for e in std::fs::read_dir(data.join("apriltag-pupil")).unwrap().flatten() {
        let name = e.file_name().to_string_lossy().into_owned();
        if name.starts_with("test_image_rotation_") && name.ends_with(".png") {
            let stem = name.trim_end_matches(".png").to_owned();
            images.push((e.path(), stem));
        }
    }
    images.sort();
    assert!(
        images.len() >= 20,
        "expected the 11 gray and 15 rotation images, found {}",
        images.len()
    );
    let (mut tags, mut files, mut worst) = (0, 0, 0.0f64);
    for (path, stem) in &images {
        let img = GrayImage::load(path).unwrap();
        for (dec, refine) in [(1, 0), (1, 1), (2, 0), (2, 1)] {
            let file = refs.join(format!("{stem}.dec{dec}.refine{refine}.jsonl"));
            if !file.exists() {
                continue;
            }
            let expected = reference(&file);
            let mut det = Detector::new(&DetectorOptions {
                decimate: dec as f32,
                sigma: 0.0,
                threads: 1,
                refine_edges: refine == 1,
                decode_sharpening: 0.25,
                max_hamming: 2,
            });
            let got = det.detect(&img.data, img.width, img.height, img.width, None);
            assert_eq!(
                got.len(),
                expected.len(),
                "{stem} dec {dec} refine {refine}: {} tags, the reference has {}",
                got.len(),
                expected.len()
            );
            for r in &expected {
                let (d, _) = got
                    .iter()
                    .find(|(d, _)| {
                        d.id == r.id && (d.center[0] - r.center[0]).hypot(d.center[1] - r.center[1]) < 1.0
                    })
                    .unwrap_or_else(|| {
                        panic!(
                            "{stem} dec {dec} refine {refine}: tag {} at {:?} not found",
                            r.id, r.center
                        )
                    });
                for k in 0..4 {
                    let e = (d.corners[k][0] - r.corners[k][0]).hypot(d.corners[k][1] - r.corners[k][1]);
                    worst = worst.max(e);
                    assert!(
                        e <= 0.01,
                        "{stem} dec {dec} refine {refine}: tag {} corner {k} {e:.4} px off",
                        r.id
                    );
                }
                tags += 1;
            }
            files += 1;
        }
    }
    eprintln!("{tags} tags in {files} image × setting cases agree with pupil-apriltags, worst corner {worst:.2e} px");
    assert!(files >= 80 && tags >= 100);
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
