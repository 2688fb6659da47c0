//! A scenario with an error does not crash the daemon: it answers its status degraded with the
//! error (the unknown object named) and a count of failed loads, and once the file is fixed it
//! loads it and serves normally. Own iceoryx2 domain; the scenario lives in a temporary folder.

use std::path::PathBuf;
use std::process::Command;
use std::time::{Duration, Instant};

use assist_ipc::{query_status, Domain, PREFIX_ENV, ROOT_ENV};
use assist_msgs::services::daemons;
use assist_test_support::{terminate, Guarded, TestDomain};

#[test]
fn a_broken_scenario_is_reported_and_loaded_once_fixed() {
    let calibration = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../calibration");
    let dir = std::env::temp_dir().join(format!("assist-badscn-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let good = std::fs::read_to_string(calibration.join("scenarios/linear_pour.toml")).unwrap();
    let broken = good.replacen("object = \"bottle\" }", "object = \"teapot\" }", 1);
    assert_ne!(broken, good);
    let file = dir.join("scenario.toml");
    std::fs::write(&file, &broken).unwrap();
    let dom = TestDomain::new("badscn");
    let mut daemon = Guarded(
        Command::new(env!("CARGO_BIN_EXE_tcc-solver"))
            .arg("--calibration")
            .arg(&calibration)
            .arg("run")
            .arg("--scenario")
            .arg(&file)
            .env(PREFIX_ENV, &dom.prefix)
            .env(ROOT_ENV, dom.root_str())
            .spawn()
            .unwrap(),
    );
    {
        let domain = Domain::new(&dom.prefix, Some(&dom.root_str())).unwrap();
        let node = domain.node("badscn-test").unwrap();
        let status = || query_status(&node, daemons::TCC_SOLVER, Duration::from_millis(300)).unwrap();
        let start = Instant::now();
        let st = loop {
            if let Some(st) = status() {
                break st;
            }
            assert!(start.elapsed() < Duration::from_secs(20), "no status");
        };
        let why = assist_msgs::text_of(&st.last_error);
        assert_eq!(st.degraded, 1);
        assert!(st.errors >= 1);
        assert!(why.contains("teapot"), "{why}");
        std::fs::write(&file, &good).unwrap();
        loop {
            if status().is_some_and(|s| s.iterations > 0) {
                break;
            }
            assert!(
                start.elapsed() < Duration::from_secs(30),
                "the fixed scenario was not loaded"
            );
            // Kept: the test polls the solver's status (a status raises no event).
            std::thread::sleep(Duration::from_millis(100));
        }
    }
    assert!(terminate(&mut daemon.0, Duration::from_secs(10)).success());
    dom.assert_no_leftovers();
    let _ = std::fs::remove_dir_all(&dir);
}
