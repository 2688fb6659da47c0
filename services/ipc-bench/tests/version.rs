//! `ipc-bench --version` prints its name and the workspace version.

#[test]
fn prints_its_version() {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_ipc-bench"))
        .arg("--version")
        .output()
        .unwrap();
    assert!(out.status.success(), "{out:?}");
    let text = String::from_utf8(out.stdout).unwrap();
    assert_eq!(text.trim(), format!("ipc-bench {}", env!("CARGO_PKG_VERSION")));
}
