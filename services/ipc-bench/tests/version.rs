//! `ipc-bench --version` prints its name and the workspace version.

#[test]
fn prints_its_version() {
    assist_test_support::assert_prints_version(
        std::path::Path::new(env!("CARGO_BIN_EXE_ipc-bench")),
        "ipc-bench",
    );
}
