//! The daemons and `assistctl` answer `--version` with their name and the workspace version (the
//! tools without integration tests of their own, ipc-bench and assist-models, check theirs in
//! their own `tests/version.rs`: `cargo test` builds a package's binaries only for its own tests).

use std::process::Command;

use assist_test_support::workspace_binary;

#[test]
fn every_binary_prints_its_version() {
    for name in [
        "assistctl",
        "tcc-solver",
        "marker-detector",
        "skeleton-adapter",
        "robot-adapter",
    ] {
        let out = Command::new(workspace_binary(name))
            .arg("--version")
            .output()
            .unwrap();
        assert!(out.status.success(), "{name}: {out:?}");
        let text = String::from_utf8(out.stdout).unwrap();
        assert_eq!(
            text.trim(),
            format!("{name} {}", env!("CARGO_PKG_VERSION")),
            "{name}"
        );
    }
}
