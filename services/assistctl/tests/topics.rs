//! `assistctl topics`, `echo` and `hz` against a stand-in publisher of ObjectPoses at 50 Hz in a
//! private iceoryx2 domain.

use std::process::{Command, Output};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::Duration;

use assist_ipc::{now_ns, Domain, TopicPublisher, PREFIX_ENV, ROOT_ENV};
use assist_msgs::services::OBJECT_POSES;
use assist_msgs::{Header, Name, ObjectPoses};

fn ctl(dom: &assist_test_support::TestDomain, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_assistctl"))
        .args(args)
        .env(PREFIX_ENV, &dom.prefix)
        .env(ROOT_ENV, dom.root_str())
        .output()
        .unwrap()
}

#[test]
fn topics_echo_and_hz_show_what_flows() {
    let dom = assist_test_support::TestDomain::new("topics");
    let domain = Domain::new(&dom.prefix, Some(&dom.root_str())).unwrap();
    let stop = Arc::new(AtomicBool::new(false));
    let (ready_tx, ready_rx) = std::sync::mpsc::channel();
    let publisher = {
        let (stop, domain) = (stop.clone(), domain.clone());
        std::thread::spawn(move || {
            let node = domain.node("stand-in-detector").unwrap();
            let out = TopicPublisher::<ObjectPoses>::new(&node, OBJECT_POSES).unwrap();
            ready_tx.send(()).unwrap();
            while !stop.load(Ordering::Relaxed) {
                out.publish(|m| {
                    m.header = Header::from_source(out.next_seq(), now_ns(), 7);
                    m.count = 1;
                    m.objects[0].name = Name::new("glass");
                    m.objects[0].pose.quaternion_xyzw = [0.0, 0.0, 0.0, 1.0];
                    m.objects[0].pose.position_m = [-0.5, 0.1, 0.0];
                })
                .unwrap();
                // Kept: the stand-in's 50 Hz pacing.
                std::thread::sleep(Duration::from_millis(20));
            }
        })
    };
    ready_rx.recv().unwrap();
    let topics = ctl(&dom, &["topics"]);
    let text = String::from_utf8_lossy(&topics.stdout);
    let row = text.lines().find(|l| l.starts_with(OBJECT_POSES)).unwrap();
    assert!(
        row.split_whitespace()
            .nth(2)
            .is_some_and(|n| n.parse::<usize>().unwrap() >= 1),
        "{text}"
    );
    assert!(
        text.lines()
            .any(|l| l.starts_with("assist/prediction") && l.contains(" - ")),
        "{text}"
    );

    let echo = ctl(&dom, &["echo", OBJECT_POSES, "--count", "3"]);
    assert!(echo.status.success(), "{}", String::from_utf8_lossy(&echo.stderr));
    let lines: Vec<serde_json::Value> = String::from_utf8_lossy(&echo.stdout)
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(lines.len(), 3);
    assert!(lines
        .iter()
        .all(|v| v["objects"][0]["name"] == "glass" && v["header"]["source_seq"] == 7));

    let hz = ctl(&dom, &["hz", OBJECT_POSES, "--seconds", "2"]);
    let text = String::from_utf8_lossy(&hz.stdout);
    let last = text.lines().last().unwrap_or_default();
    let rate: f64 = last
        .strip_prefix("average rate ")
        .and_then(|r| r.split(' ').next())
        .and_then(|r| r.parse().ok())
        .unwrap_or_else(|| panic!("no rate in {text}"));
    assert!((35.0..=55.0).contains(&rate), "{last}");

    let unknown = ctl(&dom, &["echo", "assist/nothing", "--count", "1"]);
    assert!(!unknown.status.success());
    assert!(String::from_utf8_lossy(&unknown.stderr).contains("unknown topic \"assist/nothing\""));
    stop.store(true, Ordering::Relaxed);
    publisher.join().unwrap();
    drop(domain);
    dom.assert_no_leftovers();
}
