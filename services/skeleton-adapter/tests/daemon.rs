//! The skeleton adapter as a process: a synthetic recording of the pour task retargeted and
//! published as HumanPosture at 5 Hz; live frames over UDP, garbage counted; clean shutdown. Each
//! part in a private iceoryx2 domain.

use std::net::UdpSocket;
use std::path::PathBuf;
use std::process::Command;
use std::time::{Duration, Instant};

use assist_ipc::{query_status, Domain, TopicSubscriber, PREFIX_ENV, ROOT_ENV};
use assist_msgs::services::{self, daemons};
use assist_msgs::HumanPosture;
use assist_test_support::{terminate, Guarded, TestDomain};

fn calibration() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../calibration")
}

fn stop(mut child: Guarded) {
    let status = terminate(&mut child.0, Duration::from_secs(10));
    assert!(status.success(), "exited with {status}");
}

fn synthetic(path: &PathBuf) {
    let ok = Command::new(env!("CARGO_BIN_EXE_skeleton-adapter"))
        .arg("--calibration")
        .arg(calibration())
        .args(["synthesize", "--out"])
        .arg(path)
        .status()
        .unwrap();
    assert!(ok.success());
}

#[test]
fn a_replayed_recording_becomes_human_posture_at_10_hz() {
    let dom = TestDomain::new("skel_replay");
    let (prefix, root) = (dom.prefix.clone(), dom.root.clone());
    let file = std::env::temp_dir().join(format!("assist-synth-{}.json", std::process::id()));
    synthetic(&file);
    let daemon = Guarded(
        Command::new(env!("CARGO_BIN_EXE_skeleton-adapter"))
            .arg("--calibration")
            .arg(calibration())
            .args(["run", "--loop", "--input"])
            .arg(&file)
            .env(PREFIX_ENV, &prefix)
            .env(ROOT_ENV, root.display().to_string())
            .spawn()
            .unwrap(),
    );
    {
        let d = Domain::new(&prefix, Some(&root.display().to_string())).unwrap();
        let node = d.node("skel-test").unwrap();
        let sub = TopicSubscriber::<HumanPosture>::new(&node, services::HUMAN_POSTURE).unwrap();
        let start = Instant::now();
        let mut got: Vec<(Instant, HumanPosture)> = Vec::new();
        while got.len() < 8 && start.elapsed() < Duration::from_secs(20) {
            sub.wait_drain(Duration::from_millis(100), |m| got.push((Instant::now(), *m)))
                .unwrap();
        }
        assert!(got.len() >= 8, "only {} postures in 20 s", got.len());
        for (_, m) in &got {
            assert_eq!(m.nq, 47);
            assert!(m.q[..47].iter().all(|v| v.is_finite()));
            // The offline fit (`skeleton-adapter retarget`) of this synthesized recording: at most
            // 38 mm on any joint of any frame.
            assert!(
                m.residual_m.iter().all(|r| r.is_finite() && *r < 0.06),
                "{:?}",
                m.residual_m
            );
        }
        let mut dts: Vec<f64> = got[2..]
            .windows(2)
            .map(|w| (w[1].0 - w[0].0).as_secs_f64())
            .collect();
        dts.sort_by(f64::total_cmp);
        let median = dts[dts.len() / 2];
        eprintln!("HumanPosture every {:.0} ms (median)", median * 1e3);
        assert!((0.075..0.125).contains(&median), "not 10 Hz: {median} s");
        let s = query_status(&node, daemons::SKELETON_ADAPTER, Duration::from_secs(2))
            .unwrap()
            .expect("status");
        assert!(s.inputs[0].received > 10);
        // The status's REBA is that of a posture it published (scored here on the subject's
        // model, with the cane's arm supported, as the adapter scores its fits).
        let scores = reba_of(got.iter().map(|(_, m)| m.q[..47].to_vec()));
        assert!(
            scores.contains(&(s.reba as u8)),
            "REBA {} not among {scores:?}",
            s.reba
        );
        eprintln!(
            "status: {} frames at {:.1} Hz, REBA {}",
            s.inputs[0].received, s.inputs[0].rate_hz, s.reba
        );
    }
    stop(daemon);
    let _ = std::fs::remove_file(&file);
}

#[test]
fn live_udp_frames_are_fitted_and_garbage_several_frames_and_oversize_datagrams_are_counted() {
    let dom = TestDomain::new("skel_udp");
    let (prefix, root) = (dom.prefix.clone(), dom.root.clone());
    let file = std::env::temp_dir().join(format!("assist-synth-udp-{}.json", std::process::id()));
    synthetic(&file);
    let doc: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&file).unwrap()).unwrap();
    let frames = doc["frames"].as_array().unwrap();
    let port = 20000 + (std::process::id() % 20000) as u16;
    let addr = format!("127.0.0.1:{port}");
    let daemon = Guarded(
        Command::new(env!("CARGO_BIN_EXE_skeleton-adapter"))
            .arg("--calibration")
            .arg(calibration())
            .args(["run", "--udp", &addr])
            .env(PREFIX_ENV, &prefix)
            .env(ROOT_ENV, root.display().to_string())
            .spawn()
            .unwrap(),
    );
    {
        let d = Domain::new(&prefix, Some(&root.display().to_string())).unwrap();
        let node = d.node("skel-udp-test").unwrap();
        let sock = UdpSocket::bind("127.0.0.1:0").unwrap();
        // Kept: the daemon needs a moment to bind its UDP port; there is no event for it.
        std::thread::sleep(Duration::from_millis(500));
        sock.send_to(b"{ not json", &addr).unwrap();
        sock.send_to(
            br#"{"timestamp_usec": 5, "bodies": [{"body_id": 1, "joint_positions": [[1,2,3]]}]}"#,
            &addr,
        )
        .unwrap();
        // Two frames in one datagram, and one datagram over the size limit: refused.
        sock.send_to(format!("{},{}", frames[0], frames[1]).as_bytes(), &addr)
            .unwrap();
        let padded = format!("{}{}", " ".repeat(30 * 1024), frames[0]);
        sock.send_to(padded.as_bytes(), &addr).unwrap();
        for f in frames.iter().take(20) {
            sock.send_to(f.to_string().as_bytes(), &addr).unwrap();
            // Kept: the test is the Kinect, sending at 30 Hz.
            std::thread::sleep(Duration::from_millis(33));
        }
        // Kept: the last datagrams are fitted and counted before the test asks for the status.
        std::thread::sleep(Duration::from_millis(300));
        let s = query_status(&node, daemons::SKELETON_ADAPTER, Duration::from_secs(2))
            .unwrap()
            .expect("status");
        assert_eq!(
            s.inputs[0].rejected, 4,
            "garbage not counted: {}",
            s.inputs[0].rejected
        );
        assert!(
            s.inputs[0].received >= 15,
            "only {} frames fitted",
            s.inputs[0].received
        );
    }
    stop(daemon);
    let _ = std::fs::remove_file(&file);
}

/// REBA scores of postures `qs` on the linear pour's subject (nominal, with a cane).
fn reba_of(qs: impl Iterator<Item = Vec<f64>>) -> Vec<u8> {
    use assist_ergonomics::reba::RebaConfig;
    use assist_ergonomics::reba_angles::{reba_score, PostureContext};
    let world = assist_world::World::load_named(&calibration(), "linear_pour").unwrap();
    let model = &world.subject.model;
    let mut data = assist_model::Data::new(model);
    let ctx = PostureContext {
        left_arm_supported: world.subject.profile.cane.is_some(),
        ..PostureContext::default()
    };
    qs.map(|q| {
        assist_model::forward_kinematics(model, &mut data, &q).unwrap();
        assist_model::update_frame_placements(model, &mut data);
        reba_score(model, &data, &ctx, &RebaConfig::default())
            .unwrap()
            .reba
    })
    .collect()
}
