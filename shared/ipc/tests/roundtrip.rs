//! Publish-and-notify reaches a subscriber blocked in a WaitSet, and a status query is answered;
//! in a private iceoryx2 domain, cleaned up afterwards.

use std::time::{Duration, Instant};

use assist_ipc::{query_status, Domain, Ipc, StatusServer, TopicPublisher, TopicSubscriber};
use assist_msgs::{Header, ObjectPoses, Payload};
use iceoryx2::prelude::*;

fn domain(tag: &str) -> (Domain, String, std::path::PathBuf) {
    let prefix = format!("assist_ipc_{tag}_{}_", std::process::id());
    let root = std::env::temp_dir().join(format!("assist-ipc-{tag}-{}", std::process::id()));
    (
        Domain::new(&prefix, Some(&root.display().to_string())).unwrap(),
        prefix,
        root,
    )
}

fn cleanup(prefix: &str, root: &std::path::Path) {
    for e in std::fs::read_dir("/dev/shm").unwrap().flatten() {
        if e.file_name().to_string_lossy().starts_with(prefix) {
            let _ = std::fs::remove_file(e.path());
        }
    }
    let _ = std::fs::remove_dir_all(root);
}

#[test]
fn a_notified_sample_wakes_the_waitset() {
    let (d, prefix, root) = domain("pubsub");
    {
        let node = d.node("test-node").unwrap();
        let publisher = TopicPublisher::<ObjectPoses>::new(&node, "test/poses").unwrap();
        let subscriber = TopicSubscriber::<ObjectPoses>::new(&node, "test/poses").unwrap();
        let waitset = WaitSetBuilder::new().create::<Ipc>().unwrap();
        let guard = waitset.attach_notification(&subscriber.listener).unwrap();
        let mut m = ObjectPoses::zeroed();
        m.header = Header::new(publisher.next_seq(), 7);
        m.count = 1;
        assert_eq!(publisher.send(&m).unwrap(), 1);
        let start = Instant::now();
        let mut got = Vec::new();
        waitset
            .wait_and_process_once_with_timeout(
                |id| {
                    if id.has_event_from(&guard) {
                        subscriber.drain(|s| got.push(*s)).unwrap();
                    }
                    CallbackProgression::Continue
                },
                Duration::from_secs(2),
            )
            .unwrap();
        assert!(
            start.elapsed() < Duration::from_secs(1),
            "woken late: {:?}",
            start.elapsed()
        );
        assert_eq!(got.len(), 1);
        assert_eq!(
            (got[0].header.seq, got[0].header.stamp_ns, got[0].count),
            (1, 7, 1)
        );
        let nodes = d.list_nodes().unwrap();
        assert!(nodes
            .iter()
            .any(|n| n.name == "test-node" && n.alive && n.pid == i64::from(std::process::id())));
    }
    cleanup(&prefix, &root);
}

#[test]
fn a_status_query_is_answered_by_another_thread() {
    let (d, prefix, root) = domain("status");
    let server_domain = d.clone();
    let (ready_tx, ready_rx) = std::sync::mpsc::channel();
    let (stop_tx, stop_rx) = std::sync::mpsc::channel::<()>();
    let server = std::thread::spawn(move || {
        let node = server_domain.node("status-server").unwrap();
        let server = StatusServer::new(&node, "fake-daemon").unwrap();
        ready_tx.send(()).unwrap();
        while stop_rx.try_recv().is_err() {
            server
                .serve(|rid, s| {
                    s.request_id = rid;
                    s.iterations = 42;
                })
                .unwrap();
            // Until a query's event (or 20 ms, to see the stop).
            let _ = server.listener.timed_wait(|_| {}, Duration::from_millis(20));
        }
    });
    ready_rx.recv().unwrap();
    {
        let node = d.node("status-client").unwrap();
        let s = query_status(&node, "fake-daemon", Duration::from_secs(2))
            .unwrap()
            .expect("an answer");
        assert_eq!(s.iterations, 42);
        assert!(query_status(&node, "nobody", Duration::from_millis(50))
            .unwrap()
            .is_none());
    }
    stop_tx.send(()).unwrap();
    server.join().unwrap();
    cleanup(&prefix, &root);
}
