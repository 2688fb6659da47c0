//! `assistctl estop` with no robot adapter: the halt is latched on disk but not acknowledged, so
//! the command exits 2 and says so; the release removes the latch (also exit 2: nobody
//! acknowledged); the history names both. Runs in its own domain and state folder.

use assist_ipc::EstopLatch;
use assist_test_support::TestDomain;

fn assistctl(dom: &TestDomain, args: &[&str]) -> std::process::Output {
    dom.run(env!("CARGO_BIN_EXE_assistctl"), args)
}

#[test]
fn an_estop_nobody_acknowledges_exits_2_and_stays_latched() {
    let dom = TestDomain::new("estop");
    let latch = EstopLatch::in_dir(&dom.state_dir(), &dom.prefix);
    let out = assistctl(&dom, &["estop", "--timeout-ms", "300", "--reason", "no adapter"]);
    assert_eq!(out.status.code(), Some(2), "{out:?}");
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("LATCHED") && err.contains("no robot adapter acknowledged"),
        "{err}"
    );
    assert!(latch.is_set());
    assert!(
        latch.reason().unwrap().contains("no adapter"),
        "{:?}",
        latch.reason()
    );
    let out = assistctl(&dom, &["estop", "--release", "--timeout-ms", "300"]);
    assert_eq!(out.status.code(), Some(2), "{out:?}");
    assert!(!latch.is_set());
    assert!(latch.last_event().unwrap().contains("release by assistctl"));
    dom.assert_no_leftovers();
}
