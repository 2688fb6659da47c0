//! Helpers of the cross-crate tests: where the workspace's binaries are, a private iceoryx2 domain
//! that removes its shared memory when dropped, and a child process that is killed when dropped.

use std::path::PathBuf;
use std::process::Child;

use assist_model::Pose;
use assist_msgs::{Header, HumanPosture, InterventionGoals, Name, ObjectPoses, Payload, Prediction};
use assist_wire::pose_msg;
use assist_world::World;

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

    /// The folder of the domain's persistent state (`ASSIST_STATE_DIR`: the e-stop latch), inside
    /// the root (removed with it).
    pub fn state_dir(&self) -> PathBuf {
        self.root.join("state")
    }

    /// The root as a string.
    pub fn root_str(&self) -> String {
        self.root.display().to_string()
    }

    /// A command running `program` in this domain: its prefix, root and state folder in the
    /// environment.
    pub fn command(&self, program: impl AsRef<std::ffi::OsStr>) -> std::process::Command {
        let mut c = std::process::Command::new(program);
        c.env(assist_ipc::PREFIX_ENV, &self.prefix)
            .env(assist_ipc::ROOT_ENV, self.root_str())
            .env(assist_ipc::STATE_DIR_ENV, self.state_dir());
        c
    }

    /// Runs `program` with `args` in this domain (see [`Self::command`]) and returns its output.
    pub fn run(&self, program: impl AsRef<std::ffi::OsStr>, args: &[&str]) -> std::process::Output {
        let program = program.as_ref();
        self.command(program)
            .args(args)
            .output()
            .unwrap_or_else(|e| panic!("running {program:?}: {e}"))
    }

    /// Panics, naming them, if processes of this domain left files behind ([`Self::leftovers`]).
    pub fn assert_no_leftovers(&self) {
        let left = self.leftovers();
        assert!(left.is_empty(), "shared memory left: {left:?}");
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

/// Runs `binary --version` and asserts it prints `name` and the workspace version.
pub fn assert_prints_version(binary: &std::path::Path, name: &str) {
    let out = std::process::Command::new(binary)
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

/// A prediction with the person at posture `human_q` in every keyframe of `keyframes` (name and
/// parent index, parents first), as the robot adapter needs it (names, parents, human
/// configurations).
pub fn posture_prediction(keyframes: &[(String, Option<usize>)], human_q: &[f64]) -> Box<Prediction> {
    let mut p = Box::new(Prediction::zeroed());
    p.header = Header::new(1, assist_ipc::now_ns());
    p.n_keyframes = keyframes.len() as u32;
    p.nq = human_q.len() as u32;
    for ((name, parent), m) in keyframes.iter().zip(p.keyframes.iter_mut()) {
        m.name = Name::new(name);
        m.parent = parent.map_or(u32::MAX, |x| x as u32);
        m.human_q[..human_q.len()].copy_from_slice(human_q);
    }
    p
}

/// The keyframes of the linear pour (name, parent), for [`posture_prediction`].
pub fn linear_pour_keyframes() -> Vec<(String, Option<usize>)> {
    ["sensed", "pick_bottle", "pour", "place_bottle", "pick_glass"]
        .iter()
        .enumerate()
        .map(|(k, n)| (n.to_string(), k.checked_sub(1)))
        .collect()
}

/// ObjectPoses as a camera would send them: every object of the cell at its initial pose except
/// `skip`, stamped now.
pub fn object_poses_msg(world: &World, seq: u64, skip: Option<usize>) -> ObjectPoses {
    let mut m = ObjectPoses::zeroed();
    m.header = Header::new(seq, assist_ipc::now_ns());
    for (i, o) in world.objects.iter().enumerate() {
        let (name, pose) = (&o.name, &o.t_table_object);
        if Some(i) == skip {
            continue;
        }
        let k = m.count as usize;
        m.objects[k].name = Name::new(name);
        m.objects[k].pose = pose_msg(pose);
        m.objects[k].tags_seen = 2;
        m.count += 1;
    }
    m
}

/// A HumanPosture of configuration `q`, stamped now.
pub fn posture_msg(q: &[f64], seq: u64) -> HumanPosture {
    let mut m = HumanPosture::zeroed();
    m.header = Header::new(seq, assist_ipc::now_ns());
    m.nq = q.len() as u32;
    m.q[..q.len()].copy_from_slice(q);
    m
}

/// InterventionGoals with one goal `id` for the glass to `target` before the pour, right arm.
pub fn glass_goal_msg(id: u64, target: &Pose, valid: bool, seq: u64) -> InterventionGoals {
    let mut g = InterventionGoals::zeroed();
    g.header = Header::new(seq, assist_ipc::now_ns());
    g.count = 1;
    g.goals[0].id = id;
    g.goals[0].object = Name::new("glass");
    g.goals[0].target = pose_msg(target);
    g.goals[0].before_keyframe = Name::new("pour");
    g.goals[0].arm = 1;
    g.goals[0].valid = u32::from(valid);
    g
}
