//! The generated systemd units checked by systemd itself (`systemd-analyze verify`, an independent
//! parser of the unit format): every directive parses (scheduling, environment, restart policy,
//! ordering); the only complaints allowed are those of a machine that is not the robot PC (the
//! binaries under /opt/assist, the user `assist`). Without `systemd-analyze` the test says so and
//! passes on a developer machine, and fails under `CI=true` (scripts/setup.sh installs systemd).

use std::path::Path;
use std::process::Command;

#[test]
fn systemd_parses_every_generated_unit() {
    if Command::new("systemd-analyze").arg("--version").output().is_err() {
        assert!(
            std::env::var("CI").as_deref() != Ok("true"),
            "systemd-analyze is missing under CI=true (scripts/setup.sh installs systemd)"
        );
        eprintln!("SKIPPED: systemd-analyze is not installed");
        return;
    }
    let repo = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let out = std::env::temp_dir().join(format!("assist-units-verify-{}", std::process::id()));
    let generated = Command::new(env!("CARGO_BIN_EXE_assistctl"))
        .arg("units")
        .arg("--config")
        .arg(repo.join("calibration/daemons.toml"))
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert!(generated.status.success(), "{generated:?}");
    let mut units: Vec<_> = std::fs::read_dir(&out)
        .unwrap()
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|x| x == "service" || x == "target"))
        .collect();
    units.sort();
    assert_eq!(units.len(), 6, "{units:?}");
    let verify = Command::new("systemd-analyze")
        .args(["verify", "--man=no"])
        .args(&units)
        .env("SYSTEMD_LOG_LEVEL", "warning")
        .output()
        .unwrap();
    let text =
        String::from_utf8_lossy(&verify.stderr).into_owned() + &String::from_utf8_lossy(&verify.stdout);
    let not_robot_pc =
        |l: &str| l.contains("is not executable") || l.contains("assist") && l.contains("user");
    let complaints: Vec<&str> = text
        .lines()
        .filter(|l| !l.trim().is_empty() && !not_robot_pc(l))
        .collect();
    std::fs::remove_dir_all(&out).unwrap();
    assert!(complaints.is_empty(), "systemd-analyze verify: {complaints:#?}");
    let robot = std::fs::read_to_string(repo.join("scripts/systemd/assist-robot-adapter.service")).unwrap();
    assert!(robot.contains("CPUSchedulingPolicy=fifo"), "{robot}");
}
