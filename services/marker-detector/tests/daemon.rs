//! The marker detector as a process on a rendered recording: ObjectPoses at the ground-truth poses
//! (also after the glass moved), unknown tag ids and an unreadable frame counted, a missing
//! calibration file reported and picked up once it appears, `detect --json` on one frame, clean
//! shutdown without shared memory left. Private iceoryx2 domain; the recording is rendered at test
//! time into a temporary folder.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

use assist_ipc::{query_status, Domain, TopicSubscriber, PREFIX_ENV, ROOT_ENV};
use assist_msgs::services::{self, daemons};
use assist_msgs::ObjectPoses;
use assist_test_support::{terminate, Guarded, TestDomain};
use nalgebra::Vector3;

fn bin() -> &'static str {
    env!("CARGO_BIN_EXE_marker-detector")
}

/// A copy of the calibration folder without `camera.yml`, and a tag map without the bottle's tags.
fn scratch_calibration(repo_cal: &Path, dir: &Path) {
    for sub in ["objects", "scenarios", "subjects", "robot"] {
        std::fs::create_dir_all(dir.join(sub)).unwrap();
        for e in std::fs::read_dir(repo_cal.join(sub)).unwrap().flatten() {
            std::fs::copy(e.path(), dir.join(sub).join(e.file_name())).unwrap();
        }
    }
    std::fs::copy(
        repo_cal.join("camera_extrinsics.toml"),
        dir.join("camera_extrinsics.toml"),
    )
    .unwrap();
    let tags = std::fs::read_to_string(repo_cal.join("tags.toml")).unwrap();
    let without_bottle: Vec<&str> = tags
        .split("[[tag]]")
        .filter(|b| !b.contains("\"bottle_tag"))
        .collect();
    std::fs::write(dir.join("tags.toml"), without_bottle.join("[[tag]]")).unwrap();
}

#[test]
fn the_detector_publishes_object_poses_and_reports_bad_input() {
    let repo_cal = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../calibration");
    let tmp = std::env::temp_dir().join(format!("assist-marker-test-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&tmp);
    let rec = tmp.join("rec");
    render_recording(&repo_cal, &rec);
    detect_json_on_the_first_frame(&rec);
    let glass_end = final_glass_position(&rec);
    // An unreadable frame in the middle of the sequence (it sorts between frame 10 and 11).
    std::fs::write(rec.join("frame_00010b.png"), b"not a png").unwrap();
    let stamps = std::fs::read_to_string(rec.join("timestamps.txt")).unwrap();
    let mut lines: Vec<&str> = stamps.lines().collect();
    lines.insert(11, "1050000000");
    std::fs::write(rec.join("timestamps.txt"), lines.join("\n") + "\n").unwrap();

    let cal = tmp.join("cal");
    scratch_calibration(&repo_cal, &cal);
    let dom = TestDomain::new("marker");
    let mut daemon = Guarded(
        Command::new(bin())
            .arg("--calibration")
            .arg(&cal)
            .args(["run", "--loop"])
            .arg("--images")
            .arg(&rec)
            .env(PREFIX_ENV, &dom.prefix)
            .env(ROOT_ENV, dom.root_str())
            .spawn()
            .unwrap(),
    );
    check_the_running_detector(&dom, &repo_cal, &cal, glass_end);
    let exit = terminate(&mut daemon.0, Duration::from_secs(10));
    assert!(exit.success(), "exit {exit}");
    dom.assert_no_leftovers();
    let _ = std::fs::remove_dir_all(&tmp);
}

/// Renders the recording into `rec` with the calibration `repo_cal`: 20 frames at 10 Hz, the
/// glass moving between 0.5 s and 1.5 s.
fn render_recording(repo_cal: &Path, rec: &Path) {
    let ok = Command::new(bin())
        .arg("--calibration")
        .arg(repo_cal)
        .args([
            "record",
            "--frames",
            "20",
            "--fps",
            "10",
            "--move",
            "glass:-0.05,0.05,25@0.5+1",
        ])
        .arg("--out")
        .arg(rec)
        .status()
        .unwrap();
    assert!(ok.success());
}

/// `detect --json` on the recording's first frame lists every tag of the scene in view (the
/// bottle's id 10, the glass's id 20), each with 4 corners and a rotation matrix.
fn detect_json_on_the_first_frame(rec: &Path) {
    let out = Command::new(bin())
        .args([
            "detect",
            "--json",
            "--intrinsics",
            "900,900,640,360",
            "--tag-size-m",
            "0.04",
            "--image",
        ])
        .arg(rec.join("frame_00000.png"))
        .output()
        .unwrap();
    assert!(out.status.success());
    let ids: Vec<i64> = String::from_utf8_lossy(&out.stdout)
        .lines()
        .map(|l| {
            let v: serde_json::Value = serde_json::from_str(l).unwrap();
            assert_eq!(v["corners"].as_array().unwrap().len(), 4);
            assert_eq!(v["R"].as_array().unwrap().len(), 9);
            v["id"].as_i64().unwrap()
        })
        .collect();
    assert!(
        ids.contains(&10) && ids.contains(&20),
        "bottle and glass tags in {ids:?}"
    );
}

/// The glass's position in the recording's last frame (its ground truth), table frame, m.
fn final_glass_position(rec: &Path) -> Vector3<f64> {
    let truth: Vec<serde_json::Value> = std::fs::read_to_string(rec.join("ground_truth.jsonl"))
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    Vector3::from_iterator(
        truth.last().unwrap()["objects"]["glass"]["position_m"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_f64().unwrap()),
    )
}

/// The running detector (in `dom`, on the scratch calibration `cal`): without `camera.yml` it runs
/// degraded and names the file in its status; once the file is copied from `repo_cal` it
/// publishes the glass within 5 mm of `glass_end` (its final pose, table frame, m) and its status
/// counts at least 20 frames, the unreadable one and the unknown (bottle) tags.
fn check_the_running_detector(dom: &TestDomain, repo_cal: &Path, cal: &Path, glass_end: Vector3<f64>) {
    let domain = Domain::new(&dom.prefix, Some(&dom.root_str())).unwrap();
    let node = domain.node("marker-test").unwrap();
    let poses = TopicSubscriber::<ObjectPoses>::new(&node, services::OBJECT_POSES).unwrap();
    // Without camera.yml: running, degraded, the file named in the status.
    let start = Instant::now();
    let st = loop {
        if let Some(s) = query_status(&node, daemons::MARKER_DETECTOR, Duration::from_millis(200)).unwrap() {
            if s.errors > 0 {
                break s;
            }
        }
        assert!(
            start.elapsed() < Duration::from_secs(20),
            "no status with the calibration error"
        );
    };
    let why = assist_msgs::text_of(&st.last_error);
    assert!(st.degraded == 1 && why.contains("camera.yml"), "{why}");
    std::fs::copy(repo_cal.join("camera.yml"), cal.join("camera.yml")).unwrap();

    // Now it loads, and publishes the glass where it went (after the move, the loop restarts
    // at the first frames, so take the newest estimate near the end of a pass).
    let mut glass_seen = Vec::new();
    let start = Instant::now();
    while start.elapsed() < Duration::from_secs(8) {
        poses
            .wait_drain(Duration::from_millis(100), |m| {
                for o in &m.objects[..m.count as usize] {
                    if o.name.as_str() == Some("glass") {
                        glass_seen.push(Vector3::from(o.pose.position_m));
                    }
                }
            })
            .unwrap();
    }
    let best = glass_seen
        .iter()
        .map(|p| (p - glass_end).norm())
        .fold(f64::INFINITY, f64::min);
    assert!(
        best < 0.005,
        "closest glass estimate {:.1} mm from its final pose",
        best * 1e3
    );
    let st = query_status(&node, daemons::MARKER_DETECTOR, Duration::from_millis(300))
        .unwrap()
        .unwrap();
    eprintln!(
        "marker-detector: {} frames, {} failed, {} unknown tags, latency p50 {:.1} ms p99 {:.1} ms, detect p50 {:.1} ms",
        st.marker.frames,
        st.marker.frames_failed,
        st.marker.unknown_tags,
        st.marker.latency_ms_p50,
        st.marker.latency_ms_p99,
        st.marker.detect_ms_p50
    );
    assert!(st.marker.frames >= 20);
    assert!(st.marker.frames_failed >= 1, "the corrupt frame is counted");
    assert!(
        st.marker.unknown_tags >= 1,
        "the bottle's tags are not in this map"
    );
}
