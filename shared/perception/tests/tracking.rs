//! Tracking detection against full-frame detection on a rendered sequence: the glass slides and
//! turns across the table, fast enough that it leaves its search region once, then is lifted out
//! of view and put back. Every frame, tracking must report the same tags with the same corners as a
//! full-frame search of that frame (a tag entering the view waits for the next full search), while
//! searching a fraction of the frame.

use std::path::PathBuf;

use assist_model::Pose;
use assist_perception::apriltag::{Detection, Detector, DetectorOptions};
use assist_perception::camera::{GrayImage, Intrinsics};
use assist_perception::render::{look_at, Degradation, RenderScene, Renderer};
use assist_perception::tags::TagMap;
use assist_perception::tracking::{FullSearch, SweepGrid, Tracker, TrackingOptions};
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

fn sequence() -> (Vec<(GrayImage, Vec<Detection>)>, DetectorOptions, usize) {
    let cal = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../calibration");
    let camera = Intrinsics::load(cal.join("camera.yml")).unwrap();
    let map = TagMap::load(cal.join("tags.toml"), &cal).unwrap();
    let options = DetectorOptions::default();
    let mut full = Detector::new(&options);
    let renderer = Renderer::new(camera, full.family(), 2);
    let t_table_camera = look_at(&Point3::new(0.55, 0.0, 0.45), &Point3::new(-0.30, 0.0, 0.0));
    let bottle = pose(-0.42, -0.22, 10.0);
    let frames = (0..40u64)
        .map(|k| {
            let x = -0.20 + 0.01 * k as f64 + if k >= 20 { 0.15 } else { 0.0 };
            let mut objects = vec![("bottle".to_owned(), bottle)];
            if !(28..32).contains(&k) {
                objects.push(("glass".to_owned(), pose(x, 0.10, 2.0 * k as f64)));
            }
            let scene = RenderScene::from_map(&map, &objects, [0.6, 0.4]).unwrap();
            let degrade = Degradation {
                blur_px: 0.8,
                noise_gray: 2.0,
                seed: k,
            };
            let img = renderer.render(&scene, &t_table_camera, &degrade);
            let truth = full.detect_image(&img);
            (img, truth)
        })
        .collect();
    (frames, options, camera.width as usize * camera.height as usize)
}

/// Every tag of `got` is in `truth` with its corners within 0.5 px; unless a tag `entered` the
/// view since the last full search, the ids are the same.
fn check(k: usize, got: &[Detection], truth: &[Detection], entered: bool) {
    let (tracked_ids, truth_ids) = (ids(got), ids(truth));
    if entered {
        assert!(
            tracked_ids.iter().all(|i| truth_ids.contains(i)),
            "frame {k}: {tracked_ids:?} {truth_ids:?}"
        );
    } else {
        assert_eq!(tracked_ids, truth_ids, "frame {k}");
    }
    for d in got {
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

/// A tracker with a full search every `every` frames (in the mode `search`), and the detector it
/// searches regions with.
fn tracker(every: u32, search: FullSearch, options: &DetectorOptions) -> (Tracker, Detector) {
    let tracking = TrackingOptions {
        full_frame_every: every,
        search,
        ..TrackingOptions::default()
    };
    (Tracker::new(tracking, options), Detector::new(options))
}

/// Full searches in the frame: every frame reports the tags of a full search, with the same
/// corners, searching a fraction of the frame.
#[test]
fn tracking_finds_the_tags_of_a_full_frame_search() {
    let (frames, options, frame_px) = sequence();
    let (mut tracker, mut detector) = tracker(10, FullSearch::InFrame, &options);
    let (mut full_searches, mut region_px) = (0, 0);
    // A tag entered the view since the last full search: tracking may not know it yet.
    let mut entered = false;
    for (k, (img, truth)) in frames.iter().enumerate() {
        entered |= k == 32;
        let got = tracker.detect(&mut detector, img);
        entered &= !got.full_frame;
        full_searches += usize::from(got.full_frame);
        region_px += got.region_px;
        check(k, &got.detections, truth, entered);
    }
    assert!(!entered, "the returned glass was never found again");
    eprintln!(
        "{full_searches} full-frame searches in {} frames; regions {:.1} % of a frame on average",
        frames.len(),
        100.0 * region_px as f64 / (frames.len() * frame_px) as f64
    );
    // Frames 0, 10 and 38 by the period, 20 (the jump) and 28 (the glass gone) by a lost tag.
    assert!(
        (4..=8).contains(&full_searches),
        "{full_searches} full-frame searches"
    );
    assert!(
        region_px < frames.len() * frame_px / 3,
        "regions cover {region_px} px"
    );
}

/// Full searches on their own thread: a frame's detection never searches the whole frame itself
/// (its searched pixels stay regions), and once the search a lost tag asked for has finished (the
/// test offers the frame again until none is under way), the tags and corners are those of a full
/// search. No periodic searches here (they would keep one under way): the glass coming back into
/// view is not found, and may not be.
#[test]
fn background_tracking_catches_up_with_a_full_frame_search() {
    let (frames, options, frame_px) = sequence();
    let (mut tracker, mut detector) = tracker(1000, FullSearch::Background, &options);
    let mut entered = false;
    for (k, (img, truth)) in frames.iter().enumerate() {
        entered |= k == 32;
        let mut got = tracker.detect(&mut detector, img);
        let mut offers = 1;
        while tracker.searching() || got.full_frame {
            assert!(offers < 200, "frame {k}: the background search never settles");
            // Kept: the background search's thread has no event for the test to wait on; it polls every 5 ms.
            std::thread::sleep(std::time::Duration::from_millis(5));
            got = tracker.detect(&mut detector, img);
            entered &= !got.full_frame;
            offers += 1;
        }
        assert!(
            got.region_px < frame_px / 2,
            "frame {k}: {} px searched in the frame",
            got.region_px
        );
        check(k, &got.detections, truth, entered);
    }
}

/// The sweep: no frame after the first searches more than its regions and one tile (never the
/// whole frame); every tag found is one of the full search's with its corners; a tag missing
/// is found again within one round of the grid. The glass leaves the view after its jump at frame
/// 20; frame 10 (the glass back on the table) is then offered for one more round, so that the
/// sweep must find it.
#[test]
fn sweep_tracking_bounds_every_frame_and_finds_lost_tags_within_a_round() {
    let (frames, options, frame_px) = sequence();
    let grid = SweepGrid::default();
    let (mut tracker, mut detector) = tracker(10, FullSearch::Sweep(grid), &options);
    let mut missing_since: Option<usize> = None;
    let (mut found_again, mut largest_px) = (0, 0);
    let offered = frames
        .iter()
        .chain(std::iter::repeat_n(&frames[10], grid.tiles()));
    for (k, (img, truth)) in offered.enumerate() {
        let got = tracker.detect(&mut detector, img);
        assert_eq!(got.full_frame, k == 0, "frame {k}: a full-frame search");
        assert_eq!(got.sweep_tile.is_some(), k > 0, "frame {k}: its tile");
        if k > 0 {
            largest_px = largest_px.max(got.region_px);
        }
        check(k, &got.detections, truth, true);
        if ids(&got.detections) == ids(truth) {
            if let Some(since) = missing_since.take() {
                eprintln!("frame {k}: the tags missing since frame {since} found again");
                found_again += 1;
            }
        } else {
            let since = *missing_since.get_or_insert(k);
            assert!(
                k - since < grid.tiles(),
                "frame {k}: a tag missing since frame {since}, more than a round of {} tiles",
                grid.tiles()
            );
        }
    }
    eprintln!(
        "largest search after the first frame: {:.1} % of a frame",
        100.0 * largest_px as f64 / frame_px as f64
    );
    assert!(largest_px < frame_px / 2, "a frame searched {largest_px} px");
    assert!(missing_since.is_none(), "the glass put back was never found");
    assert!(found_again >= 1, "no missing tag was found again by the sweep");
}
