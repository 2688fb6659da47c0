//! Tracking detection against full-frame detection on a rendered sequence: the glass slides and
//! turns across the table, fast enough that it leaves its search region once, then is lifted out
//! of view and put back. Every frame, tracking must report the same tags with the same corners as a
//! full-frame search of that frame (a tag entering the view waits for the next full search), while
//! searching a fraction of the frame.

use std::path::PathBuf;

use assist_model::Pose;
use assist_perception::apriltag::{Detection, Detector, DetectorOptions};
use assist_perception::camera::Intrinsics;
use assist_perception::render::{look_at, Degradation, RenderScene, Renderer};
use assist_perception::tags::TagMap;
use assist_perception::tracking::{Tracker, TrackingOptions};
use nalgebra::{Point3, Rotation3, Translation3, Vector3};

fn pose(x: f64, y: f64, yaw_deg: f64) -> Pose {
    Pose::from_parts(
        Translation3::new(x, y, 0.0),
        Rotation3::from_axis_angle(&Vector3::z_axis(), yaw_deg.to_radians()),
    )
}

fn ids(d: &[Detection]) -> Vec<i32> {
    let mut v: Vec<i32> = d.iter().map(|d| d.id).collect();
    v.sort_unstable();
    v
}

#[test]
fn tracking_finds_the_tags_of_a_full_frame_search() {
    let cal = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../calibration");
    let camera = Intrinsics::load(cal.join("camera.yml")).unwrap();
    let map = TagMap::load(cal.join("tags.toml"), &cal).unwrap();
    let options = DetectorOptions::default();
    let (mut full, mut tracked_detector) = (Detector::new(&options), Detector::new(&options));
    let renderer = Renderer::new(camera, full.family(), 2);
    let t_table_camera = look_at(&Point3::new(0.55, 0.0, 0.45), &Point3::new(-0.30, 0.0, 0.0));
    let bottle = pose(-0.42, -0.22, 10.0);
    let mut tracker = Tracker::new(TrackingOptions {
        full_frame_every: 10,
        ..TrackingOptions::default()
    });
    let (mut full_searches, mut region_px, mut frames) = (0, 0, 0);
    // A tag entered the view since the last full search: tracking may not know it yet.
    let mut entered = false;
    for k in 0..40u64 {
        // Slides 1 cm per frame, jumps 15 cm at frame 20, is out of view for frames 28-31.
        let x = -0.20 + 0.01 * k as f64 + if k >= 20 { 0.15 } else { 0.0 };
        let mut objects = vec![("bottle".to_owned(), bottle)];
        if !(28..32).contains(&k) {
            objects.push(("glass".to_owned(), pose(x, 0.10, 2.0 * k as f64)));
        }
        entered |= k == 32;
        let scene = RenderScene::from_map(&map, &objects, [0.6, 0.4]).unwrap();
        let degrade = Degradation {
            blur_px: 0.8,
            noise_gray: 2.0,
            seed: k,
        };
        let img = renderer.render(&scene, &t_table_camera, &degrade);
        let truth = full.detect_image(&img);
        let got = tracker.detect(&mut tracked_detector, &img);
        entered &= !got.full_frame;
        full_searches += usize::from(got.full_frame);
        region_px += got.region_px;
        frames += 1;
        let (tracked_ids, truth_ids) = (ids(&got.detections), ids(&truth));
        if entered {
            assert!(
                tracked_ids.iter().all(|i| truth_ids.contains(i)),
                "frame {k}: {tracked_ids:?} {truth_ids:?}"
            );
        } else {
            assert_eq!(tracked_ids, truth_ids, "frame {k}");
        }
        for d in &got.detections {
            let t = truth
                .iter()
                .find(|t| t.id == d.id)
                .expect("a tag of the full search");
            for (c, tc) in d.corners.iter().zip(&t.corners) {
                let e = ((c[0] - tc[0]).powi(2) + (c[1] - tc[1]).powi(2)).sqrt();
                assert!(e < 0.5, "frame {k}: tag {} corner off by {e:.2} px", d.id);
            }
        }
    }
    assert!(!entered, "the returned glass was never found again");
    let frame_px = camera.width as usize * camera.height as usize;
    eprintln!(
        "{full_searches} full-frame searches in {frames} frames; regions {:.1} % of a frame on average",
        100.0 * region_px as f64 / (frames * frame_px) as f64
    );
    // Frames 0, 10 and 38 by the period, 20 (the jump) and 28 (the glass gone) by a lost tag.
    assert!(
        (4..=8).contains(&full_searches),
        "{full_searches} full-frame searches"
    );
    assert!(region_px < frames * frame_px / 3, "regions cover {region_px} px");
}
