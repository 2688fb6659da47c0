//! The daemon's log: `RUST_LOG` filters it by level, and under systemd (`JOURNAL_STREAM` set) its
//! lines carry no time of their own (the journal stamps them). Own iceoryx2 domain.

use std::io::{BufRead, BufReader};
use std::path::PathBuf;
use std::process::{Command, Stdio};
use std::time::Duration;

use assist_ipc::{PREFIX_ENV, ROOT_ENV};
use assist_test_support::{terminate, Guarded, TestDomain};

/// The solver daemon's log lines until it has loaded its scenario (or its first WARN line under a
/// filter that hides the INFO ones), then SIGTERM; with `env` added.
fn log_lines(dom: &TestDomain, env: &[(&str, &str)], until: &str) -> Vec<String> {
    let calibration = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../calibration");
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_tcc-solver"));
    cmd.arg("--calibration")
        .arg(&calibration)
        // The retired option: the daemon warns that it is ignored.
        .args(["run", "--budget-ms", "5"])
        .env(PREFIX_ENV, &dom.prefix)
        .env(ROOT_ENV, dom.root_str())
        .env_remove("RUST_LOG")
        .env_remove("JOURNAL_STREAM")
        .stderr(Stdio::piped());
    for (k, v) in env {
        cmd.env(k, v);
    }
    let mut daemon = Guarded(cmd.spawn().unwrap());
    let stderr = daemon.0.stderr.take().unwrap();
    let mut lines = Vec::new();
    for line in BufReader::new(stderr).lines() {
        let line = line.unwrap();
        let done = line.contains(until);
        lines.push(line);
        if done {
            break;
        }
    }
    terminate(&mut daemon.0, Duration::from_secs(5));
    lines
}

#[test]
fn rust_log_filters_the_levels_and_the_journal_gets_no_timestamps() {
    let dom = TestDomain::new("solverlog");
    // Default filter (info), run by hand: timestamped INFO and WARN lines.
    let lines = log_lines(&dom, &[], "INFO scenario");
    let warn = lines
        .iter()
        .find(|l| l.contains(" WARN "))
        .expect("the --budget-ms warning");
    assert!(
        warn.starts_with("20") && warn.contains("--budget-ms is ignored"),
        "{lines:?}"
    );
    assert!(
        lines
            .iter()
            .any(|l| l.contains(" INFO ") && l.contains("daemon=\"tcc-solver\"")),
        "{lines:?}"
    );
    // RUST_LOG=warn under the journal: the warning alone, its level first.
    let lines = log_lines(
        &dom,
        &[("RUST_LOG", "warn"), ("JOURNAL_STREAM", "8:12345")],
        "WARN",
    );
    assert!(lines.iter().all(|l| !l.contains("INFO")), "{lines:?}");
    let warn = lines.iter().find(|l| l.contains("WARN")).expect("the warning");
    assert!(
        warn.trim_start().starts_with("WARN"),
        "a time before the level: {warn}"
    );
    drop(dom);
}
