//! The study command runs end to end on a reduced sample and writes every file (issue 4 item 6).

use std::path::PathBuf;
use std::process::Command;

#[test]
fn study_on_two_samples_writes_every_file() {
    let repo = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..");
    let out = std::env::temp_dir().join(format!("tcc-study-test-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let status = Command::new(env!("CARGO_BIN_EXE_tcc-solver"))
        .arg("--calibration")
        .arg(repo.join("calibration"))
        .args(["study", "--samples", "2", "--seed", "3", "--out"])
        .arg(&out)
        .status()
        .expect("run tcc-solver");
    assert!(status.success(), "tcc-solver study failed: {status}");
    let mut expected = vec!["study.csv", "study_samples.csv", "study.md"]
        .into_iter()
        .map(String::from)
        .collect::<Vec<_>>();
    for stem in [
        "fig5_linear_pour",
        "fig6_tree_mug",
        "tree_coupled",
        "tree_divergent",
    ] {
        expected.push(format!("{stem}.svg"));
        expected.push(format!("{stem}.png"));
    }
    for scenario in ["linear_pour", "tree_mug"] {
        for method in ["none", "first", "average", "coupled"] {
            expected.push(format!("{scenario}_{method}.svg"));
            expected.push(format!("{scenario}_{method}.png"));
        }
    }
    for subject in [
        "nominal_cane",
        "broken_right_elbow",
        "weak_left_leg_cane",
        "back_injury",
    ] {
        expected.push(format!("personalised_{subject}.svg"));
        expected.push(format!("personalised_{subject}.png"));
    }
    for f in &expected {
        let meta = std::fs::metadata(out.join(f)).unwrap_or_else(|_| panic!("{f} was not written"));
        assert!(meta.len() > 100, "{f} is nearly empty");
    }
    let csv = std::fs::read_to_string(out.join("study.csv")).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines[0], "scenario,method,metric,mean,std,n");
    // 2 scenarios × 4 methods × 4 metrics, each over the 2 samples.
    assert_eq!(lines.len(), 1 + 32, "{csv}");
    assert!(lines[1..].iter().all(|l| l.ends_with(",2")), "{csv}");
    let md = std::fs::read_to_string(out.join("study.md")).unwrap();
    assert!(
        md.contains("--samples 2 --seed 3"),
        "the command line is not recorded"
    );
    std::fs::remove_dir_all(&out).unwrap();
}
