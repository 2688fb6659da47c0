//! `assistctl up` / `down` on a daemon set of two daemons (solver and robot adapter) in a private
//! iceoryx2 domain: both come up, a daemon killed with SIGKILL is restarted (a new pid, alive, its
//! stale node cleaned), its log file records both starts, and `down` stops everything without
//! leaving shared memory.

use std::path::PathBuf;
use std::process::Command;
use std::time::{Duration, Instant};

use assist_ipc::{query_status, Domain, PREFIX_ENV, ROOT_ENV};
use assist_msgs::services::daemons;
use assist_test_support::TestDomain;

#[test]
fn up_restarts_a_killed_daemon_and_down_stops_the_set() {
    let cal = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../calibration");
    let cal = cal.canonicalize().unwrap();
    let dir = std::env::temp_dir().join(format!("assist-updown-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let c = cal.display();
    let config = dir.join("daemons.toml");
    std::fs::write(
        &config,
        format!(
            "log_dir = \"{d}/logs\"\nrun_dir = \"{d}/run\"\nrestart_delay_s = 0.5\nstop_grace_s = 5.0\n\n\
             [[daemon]]\nname = \"tcc-solver\"\nargs = [\"--calibration\", \"{c}\", \"run\", \"--scenario\", \"linear_pour\"]\n\n\
             [[daemon]]\nname = \"robot-adapter\"\nargs = [\"--calibration\", \"{c}\", \"--scenario\", \"linear_pour\", \"run\"]\n",
            d = dir.display()
        ),
    )
    .unwrap();
    let dom = TestDomain::new("updown");
    let ctl = |args: &[&str]| {
        Command::new(env!("CARGO_BIN_EXE_assistctl"))
            .args(args)
            .arg("--config")
            .arg(&config)
            .env(PREFIX_ENV, &dom.prefix)
            .env(ROOT_ENV, dom.root_str())
            .output()
            .unwrap()
    };
    let out = ctl(&["up"]);
    assert!(
        out.status.success(),
        "up: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    a_killed_daemon_is_restarted(&dom);
    let log = std::fs::read_to_string(dir.join("logs/robot-adapter.log")).unwrap();
    assert_eq!(log.matches("robot-adapter: scenario").count(), 2, "{log}");
    let out = ctl(&["down"]);
    assert!(
        out.status.success(),
        "down: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let domain = Domain::new(&dom.prefix, Some(&dom.root_str())).unwrap();
    assert!(
        domain.list_nodes().unwrap().iter().all(|n| !n.alive),
        "every daemon stopped"
    );
    drop(domain);
    assert!(
        dom.leftovers().is_empty(),
        "shared memory left: {:?}",
        dom.leftovers()
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// With the daemon set running in `dom`: the robot adapter, killed with SIGKILL, comes back under
/// a new pid within 30 s, the solver keeps running, and the dead node is cleaned.
fn a_killed_daemon_is_restarted(dom: &TestDomain) {
    let domain = Domain::new(&dom.prefix, Some(&dom.root_str())).unwrap();
    let node = domain.node("updown-test").unwrap();
    let pid_of = |daemon: &str| {
        query_status(&node, daemon, Duration::from_millis(300))
            .ok()
            .flatten()
            .map(|s| s.pid)
    };
    let start = Instant::now();
    let first = loop {
        if let Some(p) = pid_of(daemons::ROBOT_ADAPTER) {
            break p;
        }
        assert!(
            start.elapsed() < Duration::from_secs(30),
            "the robot adapter never answered"
        );
    };
    assert!(Command::new("kill")
        .args(["-KILL", &first.to_string()])
        .status()
        .unwrap()
        .success());
    let start = Instant::now();
    let second = loop {
        match pid_of(daemons::ROBOT_ADAPTER) {
            Some(p) if p != first => break p,
            _ => {}
        }
        assert!(
            start.elapsed() < Duration::from_secs(30),
            "the killed robot adapter was not restarted"
        );
        std::thread::sleep(Duration::from_millis(100));
    };
    assert_ne!(first, second);
    assert!(pid_of(daemons::TCC_SOLVER).is_some(), "the solver kept running");
    let nodes = domain.list_nodes().unwrap();
    assert!(
        !nodes.iter().any(|n| n.name == daemons::ROBOT_ADAPTER && !n.alive),
        "the dead node was cleaned"
    );
}
