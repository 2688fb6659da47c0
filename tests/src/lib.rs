//! Helpers of the cross-crate tests: where the workspace's binaries are, a private iceoryx2 domain
//! that removes its shared memory when dropped, and a child process that is killed when dropped.

use std::path::PathBuf;
use std::process::Child;

use assist_msgs::{Header, Name, Payload, Prediction};
use assist_scenario::Scenario;

/// A workspace binary built into the same profile folder as the running test
/// (`cargo test --workspace` builds every package's binaries before running any test).
pub fn workspace_binary(name: &str) -> PathBuf {
    let exe = std::env::current_exe().expect("the test's own path");
    let dir = exe
        .parent()
        .and_then(|d| d.parent())
        .expect("target/<profile>/deps/<test>");
    let path = dir.join(name);
    assert!(
        path.exists(),
        "{} is not built; run the tests with `cargo test --release --workspace` (scripts/test.sh)",
        path.display()
    );
    path
}

/// A private iceoryx2 domain (prefix and root unique to this process and `tag`).
pub struct TestDomain {
    /// The prefix.
    pub prefix: String,
    /// The root folder.
    pub root: PathBuf,
}

impl TestDomain {
    /// A new domain for `tag`.
    pub fn new(tag: &str) -> Self {
        Self {
            prefix: format!("assist_e2e_{tag}_{}_", std::process::id()),
            root: std::env::temp_dir().join(format!("assist-e2e-{tag}-{}", std::process::id())),
        }
    }

    /// The root as a string.
    pub fn root_str(&self) -> String {
        self.root.display().to_string()
    }

    /// Files of this domain in /dev/shm.
    pub fn shm_files(&self) -> Vec<String> {
        std::fs::read_dir("/dev/shm")
            .map(|d| {
                d.flatten()
                    .map(|e| e.file_name().to_string_lossy().into_owned())
                    .filter(|n| n.starts_with(&self.prefix))
                    .collect()
            })
            .unwrap_or_default()
    }
}

impl TestDomain {
    /// Files processes of this domain left behind: every file but iceoryx2's persistent per-domain
    /// node counter (`…node.<version>.global_mgmt`, removed when the domain is dropped).
    pub fn leftovers(&self) -> Vec<String> {
        self.shm_files()
            .into_iter()
            .filter(|n| !n.ends_with(".global_mgmt"))
            .collect()
    }
}

impl Drop for TestDomain {
    fn drop(&mut self) {
        for f in self.shm_files() {
            let _ = std::fs::remove_file(format!("/dev/shm/{f}"));
        }
        let _ = std::fs::remove_dir_all(&self.root);
    }
}

/// A child process killed (if still running) when dropped.
pub struct Guarded(pub Child);

impl Drop for Guarded {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

/// Sends SIGTERM to the child and waits (at most `timeout`) for it to exit; returns its status.
pub fn terminate(child: &mut Child, timeout: std::time::Duration) -> std::process::ExitStatus {
    let pid = child.id().to_string();
    let sent = std::process::Command::new("kill")
        .args(["-TERM", &pid])
        .status()
        .expect("run kill");
    assert!(sent.success(), "kill -TERM {pid} failed");
    let start = std::time::Instant::now();
    loop {
        if let Some(s) = child.try_wait().expect("wait for the child") {
            return s;
        }
        assert!(
            start.elapsed() < timeout,
            "process {pid} did not stop on SIGTERM within {timeout:?}"
        );
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
}

/// A prediction with the person at the scenario's sensed posture (its nominal base) in every
/// keyframe of its graph, as the robot adapter needs it (names, parents, human configurations).
pub fn sensed_prediction(scn: &Scenario) -> Box<Prediction> {
    let base = assist_scenario::build::planar_pose(&scn.spec.human.base);
    let sensed = scn.sensed_state(&base).expect("the scenario's sensed state");
    let mut p = Box::new(Prediction::zeroed());
    p.header = Header::new(1, assist_ipc::now_ns());
    let kfs = scn.graph.keyframes();
    p.n_keyframes = kfs.len() as u32;
    p.nq = sensed.human_q.len() as u32;
    for (k, m) in kfs.iter().zip(p.keyframes.iter_mut()) {
        m.name = Name::new(&k.name);
        m.parent = k.parent.map_or(u32::MAX, |x| x as u32);
        m.human_q[..sensed.human_q.len()].copy_from_slice(&sensed.human_q);
    }
    p
}
