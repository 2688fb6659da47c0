//! The body tracking input on the wire: Eclipse Cyclone DDS (`scripts/ros2/kinect_peer.py`)
//! plays the Azure Kinect ROS driver, turning an offline_processor recording into MarkerArrays in
//! Python; what arrives must be the recording's frames as our JSON reader reads them, bit for bit,
//! and every malformed array must be refused with its reason. Woken by the input's descriptor
//! (as the daemon's WaitSet is). Run by `scripts/ros2/check.sh` in a loopback-only namespace.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use assist_ros2::config::DdsConfig;
use assist_ros2::kinect::{BodyTrackingConfig, BodyTrackingInput};
use assist_skeleton::recording::{Frame, Recording};
use assist_test_support::{terminate, Guarded};
use std::os::fd::AsRawFd;

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// A recording of `frames` frames at 30 Hz with two bodies, positions with fractional mm.
fn recording(frames: usize) -> String {
    let mut out = Vec::new();
    for f in 0..frames {
        let bodies: Vec<String> = [3u32, 8]
            .iter()
            .map(|&id| {
                let pos: Vec<String> = (0..32)
                    .map(|j| {
                        let x = 0.1 * f as f64 + j as f64 * 13.7 + f64::from(id);
                        format!(
                            "[{:.3}, {:.3}, {:.3}]",
                            x - 200.0,
                            -300.0 + 7.31 * j as f64,
                            2100.5 + x / 3.0
                        )
                    })
                    .collect();
                let ori: Vec<String> = (0..32)
                    .map(|j| {
                        let a = 0.05 * j as f64 + 0.01 * f as f64;
                        format!(
                            "[{}, {}, 0.0, {}]",
                            (a / 2.0).cos(),
                            (a / 2.0).sin() * 0.6,
                            (a / 2.0).sin() * 0.8
                        )
                    })
                    .collect();
                format!(
                    "{{\"body_id\": {id}, \"joint_positions\": [{}], \"joint_orientations\": [{}]}}",
                    pos.join(", "),
                    ori.join(", ")
                )
            })
            .collect();
        out.push(format!(
            "{{\"timestamp_usec\": {}, \"bodies\": [{}]}}",
            1_000_000 + f as u64 * 33_333,
            bodies.join(", ")
        ));
    }
    format!("{{\"frames\": [{}]}}", out.join(",\n"))
}

/// Waits until `fd` is readable, at most `ms`.
fn readable(fd: i32, ms: i32) -> bool {
    let mut p = libc::pollfd {
        fd,
        events: libc::POLLIN,
        revents: 0,
    };
    // SAFETY: one valid pollfd, its count, a timeout; no memory is retained.
    unsafe { libc::poll(&mut p, 1, ms) > 0 }
}

/// The Kinect driver's stand-in, playing `file` on domain 65 (every 7th array malformed).
fn start_peer(file: &Path, report: &Path) -> Guarded {
    let venv = std::env::var("ASSIST_VENV").unwrap_or_else(|_| repo().join(".venv").display().to_string());
    Guarded(
        Command::new(Path::new(&venv).join("bin/python"))
            .arg(repo().join("scripts/ros2/kinect_peer.py"))
            .args(["--domain", "65", "--bad-every", "7", "--recording"])
            .arg(file)
            .arg("--report")
            .arg(report)
            .env(
                "CYCLONEDDS_URI",
                include_str!("../../../scripts/ros2/cyclonedds_lo.xml"),
            )
            .stdout(Stdio::null())
            .spawn()
            .expect("start the Cyclone DDS peer"),
    )
}

/// What arrives for up to 20 s, until `n` arrays: the frames, the refusals, and how often the
/// descriptor woke the reader.
fn collect(input: &mut BodyTrackingInput, n: usize) -> (Vec<Frame>, Vec<String>, usize) {
    let (mut frames, mut refused, mut wakeups) = (Vec::new(), Vec::new(), 0);
    let start = Instant::now();
    while frames.len() + refused.len() < n && start.elapsed() < Duration::from_secs(20) {
        if readable(input.as_raw_fd(), 200) {
            wakeups += 1;
        }
        for r in input.take() {
            match r {
                Ok(Some(f)) => frames.push(f),
                Ok(None) => panic!("an empty array"),
                Err(e) => refused.push(e.to_string()),
            }
        }
    }
    (frames, refused, wakeups)
}

#[test]
#[ignore = "needs a loopback-only network namespace and the venv's cyclonedds: scripts/ros2/check.sh"]
fn marker_arrays_arrive_as_the_recordings_frames_and_bad_ones_are_refused() {
    let dir = std::env::temp_dir().join(format!("assist_kinect_wire_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (file, report) = (dir.join("rec.json"), dir.join("report.json"));
    let n = 40;
    std::fs::write(&file, recording(n)).unwrap();
    let mut peer = start_peer(&file, &report);
    let config = BodyTrackingConfig {
        dds: DdsConfig {
            domain_id: 65,
            networks: vec!["127.0.0.1".parse().unwrap()],
            node_namespace: "/assist".into(),
            node_name: "skeleton_adapter".into(),
        },
        topic: "/body_tracking_data".into(),
        max_bodies: 6,
    };
    let mut input = BodyTrackingInput::open(&config).unwrap();
    let expected = Recording::load(&file).unwrap();
    let (frames, refused, wakeups) = collect(&mut input, n);
    let status = terminate(&mut peer.0, Duration::from_secs(10));
    assert!(status.success());
    let sent: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&report).unwrap()).unwrap();
    let _ = std::fs::remove_dir_all(&dir);
    assert_eq!(sent["sent"].as_u64(), Some(n as u64));
    assert_eq!(frames.len() + refused.len(), n, "every array arrived, once");
    assert_eq!(refused.len() as u64, sent["bad"].as_u64().unwrap());
    assert!(
        refused.iter().all(|e| e.contains("has 31 joints, not 32")),
        "{refused:?}"
    );
    assert!(
        wakeups >= frames.len() / 2,
        "the descriptor woke {wakeups} times for {} frames",
        frames.len()
    );
    for f in &frames {
        // The recording's frame with the same first joint (frames differ in every position).
        let e = expected
            .frames
            .iter()
            .find(|e| e.bodies[0].positions_m[0] == f.bodies[0].positions_m[0])
            .expect("a frame of the recording");
        assert_eq!(f.bodies.len(), 2);
        for (b, eb) in f.bodies.iter().zip(&e.bodies) {
            assert_eq!(b.id, eb.id);
            assert_eq!(b.positions_m, eb.positions_m, "positions of body {}", b.id);
            // serde_json parses decimals to within an ulp, Python exactly: 1e-15.
            let (o, eo) = (b.orientations.unwrap(), eb.orientations.unwrap());
            for (q, eq) in o.iter().zip(&eo) {
                assert!(
                    (q.coords - eq.coords).amax() < 1e-15,
                    "orientation of body {}: {q:?} vs {eq:?}",
                    b.id
                );
            }
        }
    }
}
