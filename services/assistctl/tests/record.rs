//! `assistctl record` on a stand-in detector in a private iceoryx2 domain: good ObjectPoses become
//! the glass's frames on `/tf`, a NaN pose is kept on its JSON topic but not drawn (counted in the
//! summary), every channel has a schema, the chunks are zstd, the URDFs and the scenario are
//! attached, and `assist_record::read_messages` reads our topic back.

use std::process::Command;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::Duration;

use assist_ipc::{now_ns, Domain, TopicPublisher, PREFIX_ENV, ROOT_ENV};
use assist_msgs::services::OBJECT_POSES;
use assist_msgs::{Header, Name, ObjectPoses};

#[test]
fn a_recording_draws_good_poses_and_keeps_the_bad_ones() {
    let repo = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..");
    let dom = assist_test_support::TestDomain::new("record");
    let domain = Domain::new(&dom.prefix, Some(&dom.root_str())).unwrap();
    let stop = Arc::new(AtomicBool::new(false));
    let publisher = stand_in_detector(&domain, &stop);
    let dir = std::env::temp_dir().join(format!("assist-record-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mcap = dir.join("run.mcap");
    let out = Command::new(env!("CARGO_BIN_EXE_assistctl"))
        .args([
            "record",
            "--scenario",
            "linear_pour_live",
            "--seconds",
            "2",
            "--calibration",
        ])
        .arg(repo.join("calibration"))
        .arg("--out")
        .arg(&mcap)
        .env(PREFIX_ENV, &dom.prefix)
        .env(ROOT_ENV, dom.root_str())
        .output()
        .unwrap();
    stop.store(true, Ordering::Relaxed);
    publisher.join().unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{text}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        text.contains("message(s) not drawn"),
        "the NaN poses are counted: {text}"
    );

    let tf_messages = check_file(&mcap);
    let recorded = assist_record::read_messages(&mcap).unwrap();
    let nan = recorded
        .iter()
        .filter(|r| r.message["objects"][0]["pose"]["position_m"][0].is_null())
        .count();
    assert!(
        recorded.len() >= 50 && nan >= 5,
        "{} recorded, {nan} with the NaN pose",
        recorded.len()
    );
    assert!(
        tf_messages >= 40 && tf_messages + nan == recorded.len(),
        "{tf_messages} /tf for {} poses",
        recorded.len()
    );
    drop(domain);
    dom.assert_no_leftovers();
    let _ = std::fs::remove_dir_all(&dir);
}

/// Publishes ObjectPoses of the glass at 50 Hz until `stop`, every tenth with a NaN position.
fn stand_in_detector(domain: &Domain, stop: &Arc<AtomicBool>) -> std::thread::JoinHandle<()> {
    let (stop, domain) = (stop.clone(), domain.clone());
    std::thread::spawn(move || {
        let node = domain.node("stand-in-detector").unwrap();
        let out = TopicPublisher::<ObjectPoses>::new(&node, OBJECT_POSES).unwrap();
        let mut k = 0u64;
        while !stop.load(Ordering::Relaxed) {
            out.publish(|m| {
                m.header = Header::from_source(out.next_seq(), now_ns(), k);
                m.count = 1;
                m.objects[0].name = Name::new("glass");
                m.objects[0].pose.quaternion_xyzw = [0.0, 0.0, 0.0, 1.0];
                // Every tenth pose is garbage.
                let x = if k % 10 == 9 { f64::NAN } else { -0.5 };
                m.objects[0].pose.position_m = [x, 0.1, 0.0];
            })
            .unwrap();
            k += 1;
            // Kept: the stand-in's 50 Hz pacing.
            std::thread::sleep(Duration::from_millis(20));
        }
    })
}

/// Checks the file's summary (schemas, zstd, channels, attachments); returns its /tf messages,
/// each of which holds a glass frame.
fn check_file(mcap: &std::path::Path) -> usize {
    let bytes = std::fs::read(mcap).unwrap();
    let summary = mcap::Summary::read(&bytes).unwrap().unwrap();
    assert!(summary
        .channels
        .values()
        .all(|c| c.schema.as_ref().is_some_and(|s| !s.data.is_empty())));
    assert!(summary.chunk_indexes.iter().all(|c| c.compression == "zstd"));
    let topics: Vec<&str> = summary.channels.values().map(|c| c.topic.as_str()).collect();
    // Channels appear with their first message: the latched ones and what was published.
    for t in [
        "/tf",
        "/table",
        "/robot_description",
        "/human_description",
        OBJECT_POSES,
    ] {
        assert!(topics.contains(&t), "{t} in {topics:?}");
    }
    let attachments: Vec<String> = summary
        .attachment_indexes
        .iter()
        .map(|a| a.name.clone())
        .collect();
    for a in ["human.urdf", "robot.urdf", "glass.urdf", "scenario.toml"] {
        assert!(attachments.iter().any(|n| n == a), "{a} in {attachments:?}");
    }
    let mut tf_messages = 0;
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        let m = m.unwrap();
        if m.channel.topic == "/tf" {
            tf_messages += 1;
            // The child frame ids are plain strings in the protobuf bytes.
            assert!(
                m.data.windows(5).any(|w| w == b"glass"),
                "a glass frame in every /tf message"
            );
        }
    }
    tf_messages
}
