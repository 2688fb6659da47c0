//! `assistctl hold-cpu-latency` (the robot PC's `assist-cpu-latency.service`): while it runs the
//! kernel's PM QoS target (read back from /dev/cpu_dma_latency) is the requested latency; on
//! SIGTERM it exits 0 and the target is what it was. Needs root (the device is root's): without
//! write access the test says so and passes.

use std::io::{BufRead, BufReader};
use std::process::{Command, Stdio};
use std::time::Duration;

use assist_test_support::{terminate, Guarded};

/// The kernel's current PM QoS CPU latency target, µs.
fn target_us() -> i32 {
    let bytes = std::fs::read("/dev/cpu_dma_latency").unwrap();
    i32::from_ne_bytes(bytes[..4].try_into().unwrap())
}

#[test]
fn the_request_holds_while_the_command_runs_and_ends_with_it() {
    if let Err(e) = std::fs::OpenOptions::new()
        .write(true)
        .open("/dev/cpu_dma_latency")
    {
        eprintln!("SKIPPED: /dev/cpu_dma_latency is not writable here: {e}");
        return;
    }
    let before = target_us();
    let mut child = Guarded(
        Command::new(env!("CARGO_BIN_EXE_assistctl"))
            .args(["hold-cpu-latency", "--us", "3"])
            .stdout(Stdio::piped())
            .spawn()
            .unwrap(),
    );
    let mut line = String::new();
    BufReader::new(child.0.stdout.as_mut().unwrap())
        .read_line(&mut line)
        .unwrap();
    assert!(
        line.starts_with("holding a CPU wake-up latency of 3 µs"),
        "{line}"
    );
    assert_eq!(target_us(), 3.min(before), "the request is not in force");
    let exit = terminate(&mut child.0, Duration::from_secs(5));
    assert!(exit.success(), "hold-cpu-latency exited with {exit}");
    assert_eq!(target_us(), before, "the request outlived the command");
}
