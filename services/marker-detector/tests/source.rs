//! Frame sources: a lossless FFV1 video written by OpenCV replays pixel-exact, also through the
//! capture thread of camera devices (every frame it hands over pixel-exact and in order, the rest
//! counted as dropped, then the end); a camera device that is not there is reported as a failed
//! frame, through the thread's wake-up descriptor, and retried no more than once a second.

use std::os::fd::AsRawFd;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use assist_perception::camera::GrayImage;
use marker_detector::capture_thread::CaptureThread;
use marker_detector::frame::Next;
use marker_detector::source::Source;
use opencv::prelude::*;
use opencv::videoio::{VideoWriter, CAP_ANY};

/// Writes `n` distinct 320×240 gray frames into an FFV1 video at `path`; returns them.
fn write_clip(path: &Path, n: u32) -> Vec<GrayImage> {
    let (w, h) = (320, 240);
    let frames: Vec<GrayImage> = (0..n)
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
    frames
}

/// Whether `fd` becomes readable within `timeout` (poll(2), as the daemon's WaitSet waits).
fn readable(fd: &impl AsRawFd, timeout: Duration) -> bool {
    let mut p = libc::pollfd {
        fd: fd.as_raw_fd(),
        events: libc::POLLIN,
        revents: 0,
    };
    // SAFETY: one valid pollfd for the duration of the call.
    let n = unsafe { libc::poll(&mut p, 1, timeout.as_millis() as i32) };
    n == 1 && p.revents & libc::POLLIN != 0
}

/// A clip of `count` frames (`write_clip`) in a fresh folder `<tmp>/<prefix>-<pid>`: the folder
/// (the test removes it), the file and its frames.
fn temp_clip(prefix: &str, count: u32) -> (std::path::PathBuf, std::path::PathBuf, Vec<GrayImage>) {
    let dir = std::env::temp_dir().join(format!("{prefix}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("clip.mkv");
    let frames = write_clip(&path, count);
    (dir, path, frames)
}

#[test]
fn an_ffv1_video_replays_pixel_exact() {
    let (dir, path, frames) = temp_clip("assist-source", 5);
    let mut source = Source::video(path.clone());
    for (k, f) in frames.iter().enumerate() {
        match source.next_frame() {
            Next::Frame(g, _) => assert_eq!(&g, f, "frame {k} differs"),
            _ => panic!("frame {k} was not read"),
        }
    }
    assert!(matches!(source.next_frame(), Next::End));
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The capture thread reads a file as fast as it can: the consumer, woken by its descriptor, gets
/// frames pixel-exact and in order; those it did not take in time are counted as dropped; then the
/// end.
#[test]
fn the_capture_thread_hands_over_frames_in_order_and_counts_the_dropped() {
    let (dir, path, frames) = temp_clip("assist-capture", 30);
    let mut thread = CaptureThread::spawn(path, false).unwrap();
    let (mut taken, mut last_index) = (0u64, None::<usize>);
    loop {
        assert!(
            readable(thread.wake_fd(), Duration::from_secs(5)),
            "no wake-up within 5 s"
        );
        match thread.take() {
            Next::Frame(f, stamp_ns) => {
                let k = frames
                    .iter()
                    .position(|g| *g == f)
                    .expect("a frame of the clip, pixel-exact");
                assert!(last_index.is_none_or(|l| k > l), "frame {k} after {last_index:?}");
                assert!(stamp_ns > 0);
                last_index = Some(k);
                taken += 1;
            }
            Next::End => break,
            Next::NotYet => {}
            Next::Failed(e) => panic!("{e}"),
        }
    }
    assert_eq!(
        last_index,
        Some(frames.len() - 1),
        "the last frame is handed over before the end"
    );
    assert_eq!(
        taken + thread.dropped(),
        frames.len() as u64,
        "taken {taken}, dropped {}",
        thread.dropped()
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_missing_camera_device_is_reported_and_retried_later() {
    let mut source = Source::device(PathBuf::from("/dev/assist-no-such-camera")).unwrap();
    let fd = source.wake_fd().unwrap().try_clone_to_owned().unwrap();
    assert!(
        readable(&fd, Duration::from_secs(5)),
        "no report of the missing device"
    );
    let t0 = Instant::now();
    match source.next_frame() {
        Next::Failed(why) => assert!(why.contains("assist-no-such-camera"), "{why}"),
        _ => panic!("expected a failure"),
    }
    assert!(matches!(source.next_frame(), Next::NotYet), "nothing more yet");
    assert!(
        !readable(&fd, Duration::from_millis(500)),
        "reopened within half a second"
    );
    assert!(readable(&fd, Duration::from_secs(3)), "not reopened within 3 s");
    assert!(
        t0.elapsed() >= Duration::from_millis(900),
        "reopened after {:?}",
        t0.elapsed()
    );
    assert!(matches!(source.next_frame(), Next::Failed(_)));
}
