//! Frame sources: a lossless FFV1 video written by OpenCV replays pixel-exact; a camera device that
//! is not there is reported as a failed frame and retried no more than once a second.

use std::path::PathBuf;

use assist_perception::camera::GrayImage;
use marker_detector::frame::Next;
use marker_detector::source::Source;
use opencv::prelude::*;
use opencv::videoio::{VideoWriter, CAP_ANY};

#[test]
fn an_ffv1_video_replays_pixel_exact() {
    let dir = std::env::temp_dir().join(format!("assist-source-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("clip.mkv");
    let (w, h) = (320, 240);
    let frames: Vec<GrayImage> = (0..5u32)
        .map(|k| GrayImage {
            width: w,
            height: h,
            data: (0..w * h)
                .map(|i| ((i as u32 * 7 + k * 31) % 251) as u8)
                .collect(),
        })
        .collect();
    let fourcc = VideoWriter::fourcc('F', 'F', 'V', '1').unwrap();
    let mut writer = VideoWriter::new_with_backend(
        path.to_str().unwrap(),
        CAP_ANY,
        fourcc,
        10.0,
        opencv::core::Size::new(w as i32, h as i32),
        false,
    )
    .unwrap();
    assert!(
        writer.is_opened().unwrap(),
        "OpenCV could not open an FFV1 writer"
    );
    for f in &frames {
        writer.write(&f.to_mat().unwrap()).unwrap();
    }
    writer.release().unwrap();
    let mut source = Source::capture(path.clone(), false);
    for (k, f) in frames.iter().enumerate() {
        match source.next_frame() {
            Next::Frame(g, _) => assert_eq!(&g, f, "frame {k} differs"),
            _ => panic!("frame {k} was not read"),
        }
    }
    assert!(matches!(source.next_frame(), Next::End));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_missing_camera_device_is_reported_and_retried_later() {
    let mut source = Source::capture(PathBuf::from("/dev/assist-no-such-camera"), true);
    match source.next_frame() {
        Next::Failed(why) => assert!(why.contains("assist-no-such-camera"), "{why}"),
        _ => panic!("expected a failure"),
    }
    assert!(
        matches!(source.next_frame(), Next::NotYet),
        "no reopen within a second"
    );
}
