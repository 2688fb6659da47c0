//! The daemons and `assistctl` answer `--version` with their name and the workspace version (the
//! tools without integration tests of their own, ipc-bench and assist-models, check theirs in
//! their own `tests/version.rs`: `cargo test` builds a package's binaries only for its own tests).

use assist_test_support::{assert_prints_version, workspace_binary};

#[test]
fn every_binary_prints_its_version() {
    for name in [
        "assistctl",
        "tcc-solver",
        "marker-detector",
        "skeleton-adapter",
        "robot-adapter",
    ] {
        assert_prints_version(&workspace_binary(name), name);
    }
}
