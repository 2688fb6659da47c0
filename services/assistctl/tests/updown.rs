//! `assistctl up` / `down` on a daemon set of two daemons (solver and robot adapter) in a private
//! iceoryx2 domain: both come up, a daemon killed with SIGKILL is restarted (a new pid, alive, its
//! stale node cleaned), its log file records both starts, and `down` stops everything without
//! leaving shared memory; a supervisor killed with SIGKILL takes its daemons down with it.

use std::path::PathBuf;
use std::process::Command;
use std::time::{Duration, Instant};

use assist_ipc::{query_status, Domain};
use assist_msgs::services::daemons;
use assist_test_support::TestDomain;

/// A set of two daemons (solver and robot adapter) in folder `dir`; returns its configuration.
fn write_set(dir: &std::path::Path) -> PathBuf {
    let cal = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../calibration");
    let c = cal.canonicalize().unwrap();
    let c = c.display();
    std::fs::create_dir_all(dir).unwrap();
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
    config
}

/// `assistctl args` in the test's domain.
fn assistctl(dom: &TestDomain, args: &[&str]) -> std::process::Output {
    dom.run(env!("CARGO_BIN_EXE_assistctl"), args)
}

/// `kill -9` of the supervisor: its daemons get SIGTERM from the kernel and stop (none runs
/// unsupervised); after `assistctl cleanup` (the supervisor's own dead node) nothing is left.
#[test]
fn a_killed_supervisor_takes_its_daemons_down() {
    let dir = std::env::temp_dir().join(format!("assist-updown-k-{}", std::process::id()));
    let config = write_set(&dir);
    let dom = TestDomain::new("upkill");
    let ctl = |args: &[&str]| assistctl(&dom, args);
    let out = ctl(&["up", "--config", config.to_str().unwrap()]);
    let text = String::from_utf8_lossy(&out.stdout).into_owned();
    assert!(
        out.status.success(),
        "up: {text} {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let pid: u32 = text
        .split("supervisor started as pid ")
        .nth(1)
        .and_then(|t| t.split(|c: char| !c.is_ascii_digit()).next())
        .and_then(|p| p.parse().ok())
        .unwrap_or_else(|| panic!("no supervisor pid in {text:?}"));
    assert!(Command::new("kill")
        .args(["-KILL", &pid.to_string()])
        .status()
        .unwrap()
        .success());
    let domain = Domain::new(&dom.prefix, Some(&dom.root_str())).unwrap();
    let start = Instant::now();
    while domain.list_nodes().unwrap().iter().any(|n| n.alive) {
        assert!(
            start.elapsed() < Duration::from_secs(15),
            "daemons still alive 15 s after their supervisor died: {:?}",
            domain.list_nodes().unwrap()
        );
        // Kept: the test polls the domain's node list (nodes going away raise no event it can wait on).
        std::thread::sleep(Duration::from_millis(100));
    }
    assert!(ctl(&["cleanup"]).status.success());
    drop(domain);
    dom.assert_no_leftovers();
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn up_restarts_a_killed_daemon_and_down_stops_the_set() {
    let dir = std::env::temp_dir().join(format!("assist-updown-{}", std::process::id()));
    let config = write_set(&dir);
    let dom = TestDomain::new("updown");
    let ctl = |args: &[&str]| assistctl(&dom, &[args, &["--config", config.to_str().unwrap()]].concat());
    let out = ctl(&["up"]);
    assert!(
        out.status.success(),
        "up: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    a_killed_daemon_is_restarted(&dom);
    let log = std::fs::read_to_string(dir.join("logs/robot-adapter.log")).unwrap();
    // Started twice (restarted once), each start logged as one line with its time and level.
    let starts: Vec<&str> = log
        .lines()
        .filter(|l| l.contains(" INFO scenario") && l.ends_with("daemon=\"robot-adapter\""))
        .collect();
    assert_eq!(starts.len(), 2, "{log}");
    for line in starts {
        let stamp = line.split_whitespace().next().unwrap_or_default();
        assert!(
            stamp.len() >= 20
                && stamp.starts_with("20")
                && stamp.as_bytes()[10] == b'T'
                && stamp.ends_with('Z'),
            "no RFC 3339 time: {line}"
        );
    }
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
    dom.assert_no_leftovers();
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
        // Kept: as above, until the restarted daemon's node appears.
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
