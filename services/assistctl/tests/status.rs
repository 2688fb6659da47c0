//! `assistctl status --json` against a stand-in daemon in a private iceoryx2 domain, and its exit code.

use std::process::Command;
use std::time::Duration;

use assist_ipc::{Domain, StatusServer, PREFIX_ENV, ROOT_ENV};
use assist_msgs::Name;

#[test]
fn status_reports_a_live_daemon_and_the_absent_ones() {
    let dom = assist_test_support::TestDomain::new("ctl");
    let (prefix, root_s) = (dom.prefix.clone(), dom.root_str());
    let domain = Domain::new(&prefix, Some(&root_s)).unwrap();
    let (stop_tx, stop_rx) = std::sync::mpsc::channel::<()>();
    let (ready_tx, ready_rx) = std::sync::mpsc::channel();
    let d = domain.clone();
    let fake = std::thread::spawn(move || {
        let node = d.node("tcc-solver").unwrap();
        let server = StatusServer::new(&node, "tcc-solver").unwrap();
        ready_tx.send(()).unwrap();
        while stop_rx.try_recv().is_err() {
            server
                .serve(|rid, s| {
                    s.request_id = rid;
                    s.daemon = Name::new("tcc-solver");
                    s.iterations = 7;
                    s.n_inputs = 1;
                    s.inputs[0].topic = Name::new("assist/object_poses");
                    s.inputs[0].rejected = 2;
                })
                .unwrap();
            // Until a query's event (or 20 ms, to see the stop).
            let _ = server.listener.timed_wait(|_| {}, Duration::from_millis(20));
        }
    });
    ready_rx.recv().unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_assistctl"))
        .args(["status", "--json", "--timeout-ms", "2000"])
        .env(PREFIX_ENV, &prefix)
        .env(ROOT_ENV, &root_s)
        .output()
        .unwrap();
    stop_tx.send(()).unwrap();
    fake.join().unwrap();
    // Three daemons of the set are not running: exit 3, the report printed all the same.
    assert_eq!(
        out.status.code(),
        Some(3),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let daemons = v.as_array().unwrap();
    assert_eq!(daemons.len(), 4);
    let solver = daemons.iter().find(|d| d["daemon"] == "tcc-solver").unwrap();
    assert_eq!(solver["alive"], true);
    assert_eq!(solver["answered"], true);
    assert_eq!(solver["iterations"], 7);
    assert_eq!(solver["inputs"][0]["rejected"], 2);
    assert_eq!(solver["pid"], i64::from(std::process::id()));
    for d in daemons.iter().filter(|d| d["daemon"] != "tcc-solver") {
        assert_eq!(d["alive"], false, "{d}");
    }
}
