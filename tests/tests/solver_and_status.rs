//! The solver daemon and `assistctl status` as separate processes: the status tool sees the
//! daemon alive, its inputs, its iterations and its current goals.

use std::process::Command;
use std::time::{Duration, Instant};

use assist_ipc::{Domain, TopicPublisher, PREFIX_ENV, ROOT_ENV};
use assist_msgs::services;
use assist_msgs::{HumanPosture, ObjectPoses};
use assist_scenario::Scenario;
use assist_test_support::{object_poses_msg, posture_msg, workspace_binary, Guarded, TestDomain};

#[test]
fn assistctl_reports_the_running_solver() {
    let repo = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..");
    let calibration = repo.join("calibration");
    let dom = TestDomain::new("status");
    let scn = Scenario::load(calibration.join("scenarios/linear_pour.toml"), &calibration).unwrap();
    let sensed = scn.sensed_state(&scn.world.t_table_pelvis).unwrap();
    let solver = Guarded(
        Command::new(workspace_binary("tcc-solver"))
            .arg("--calibration")
            .arg(&calibration)
            .args(["run", "--scenario", "linear_pour"])
            .env(PREFIX_ENV, &dom.prefix)
            .env(ROOT_ENV, dom.root_str())
            .spawn()
            .unwrap(),
    );
    let status = {
        let domain = Domain::new(&dom.prefix, Some(&dom.root_str())).unwrap();
        let node = domain.node("e2e-inputs").unwrap();
        let objects = TopicPublisher::<ObjectPoses>::new(&node, services::OBJECT_POSES).unwrap();
        let human = TopicPublisher::<HumanPosture>::new(&node, services::HUMAN_POSTURE).unwrap();
        let start = Instant::now();
        loop {
            let msg = object_poses_msg(&scn.world, objects.next_seq(), None);
            objects.send(&msg).unwrap();
            let msg = posture_msg(&sensed.human_q, human.next_seq());
            human.send(&msg).unwrap();
            std::thread::sleep(Duration::from_millis(50));
            if start.elapsed() < Duration::from_secs(1) {
                continue;
            }
            let out = Command::new(workspace_binary("assistctl"))
                .args(["status", "--json"])
                .env(PREFIX_ENV, &dom.prefix)
                .env(ROOT_ENV, dom.root_str())
                .output()
                .unwrap();
            // Only the solver of the set runs here: exit 3 (a daemon not running), the JSON all the same.
            assert_eq!(
                out.status.code(),
                Some(3),
                "{}",
                String::from_utf8_lossy(&out.stderr)
            );
            let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
            let s = v
                .as_array()
                .unwrap()
                .iter()
                .find(|d| d["daemon"] == "tcc-solver")
                .unwrap()
                .clone();
            if s["goals"]
                .as_array()
                .is_some_and(|g| g.iter().any(|g| g["valid"] == true))
            {
                break s;
            }
            assert!(
                start.elapsed() < Duration::from_secs(30),
                "no valid goal in assistctl's view: {s}"
            );
        }
    };
    assert_eq!(status["alive"], true);
    assert_eq!(status["pid"], i64::from(solver.0.id()));
    assert!(status["iterations"].as_u64().unwrap() > 0);
    assert!(status["inputs"]
        .as_array()
        .unwrap()
        .iter()
        .all(|i| i["received"].as_u64().unwrap() > 0));
    assert_eq!(status["goals"][0]["object"], "glass");
    let mut solver = solver;
    let exit = assist_test_support::terminate(&mut solver.0, Duration::from_secs(10));
    assert!(exit.success(), "the solver exited with {exit}");
}
