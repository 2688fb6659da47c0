//! Bounded, seeded mutation fuzzing of every parser and validator that takes outside input: each
//! valid file or message is mutated (bytes replaced, ranges deleted or repeated, numbers and
//! brackets inserted, truncation) a few hundred times, and every mutant goes through the parser
//! inside `catch_unwind`. The property: no input panics (an error is the right answer to most of
//! them). Seeds are fixed so a failure names a reproducible input; CI runs it as any test.
//!
//! Covered: the Kinect JSON recording, every TOML (scenario, subject, tags, daemon set, adapter,
//! Kinect), the camera intrinsics YAML (OpenCV FileStorage), URDF loading, the motion journal,
//! the MCAP JSON decoding of our messages, and every IPC validator (random bytes and mutated
//! valid messages).

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::{Path, PathBuf};

use assist_msgs::{HumanPosture, InterventionGoals, ObjectPoses, Payload, Prediction, RobotState};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

const TOKENS: [&str; 18] = [
    "nan",
    "inf",
    "-1e309",
    "1e309",
    "\"",
    "[",
    "]",
    "{",
    "}",
    "=",
    ",",
    "\n",
    "-0",
    "99999999999999999999",
    "\u{0}",
    "é",
    "[[",
    "<",
];

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// `n` mutants of `valid` (seeded by `seed`), each 1–4 mutations of it.
fn mutants(valid: &str, seed: u64, n: usize) -> Vec<String> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..n)
        .map(|_| {
            let mut b = valid.as_bytes().to_vec();
            for _ in 0..rng.random_range(1..=4) {
                let at = rng.random_range(0..=b.len());
                match rng.random_range(0..5) {
                    0 if at < b.len() => b[at] = rng.random_range(0x20..0x7f),
                    1 => {
                        let end = (at + rng.random_range(1..64)).min(b.len());
                        b.drain(at..end);
                    }
                    2 => {
                        let end = (at + rng.random_range(1..64)).min(b.len());
                        let piece = b[at..end].to_vec();
                        b.splice(at..at, piece);
                    }
                    3 => {
                        let t = TOKENS[rng.random_range(0..TOKENS.len())];
                        b.splice(at..at, t.bytes());
                    }
                    _ => b.truncate(at),
                }
            }
            String::from_utf8_lossy(&b).into_owned()
        })
        .collect()
}

/// Runs `parse` on every mutant of `valid`; panics (the test fails) naming the first input that
/// panicked.
fn no_panics(what: &str, valid: &str, seed: u64, n: usize, parse: impl Fn(&str)) {
    let mut panicked = Vec::new();
    for m in mutants(valid, seed, n) {
        if catch_unwind(AssertUnwindSafe(|| parse(&m))).is_err() {
            panicked.push(m);
        }
    }
    assert!(
        panicked.is_empty(),
        "{what}: {} of {n} mutants panicked; the first:\n{}",
        panicked.len(),
        panicked[0]
    );
    eprintln!("{what}: {n} mutants, 0 panics");
}

fn read(rel: &str) -> String {
    std::fs::read_to_string(repo().join(rel)).unwrap()
}

/// A parser that reads a file: each mutant is written to a temporary file first.
fn via_file(name: &str, parse: impl Fn(&Path)) -> impl Fn(&str) {
    let path = std::env::temp_dir().join(format!("assist-fuzz-{}-{name}", std::process::id()));
    move |text: &str| {
        std::fs::write(&path, text).unwrap();
        parse(&path);
    }
}

#[test]
fn text_inputs_never_panic() {
    let cal = repo().join("calibration");
    no_panics(
        "adapter TOML",
        &read("calibration/robot/adapter.toml"),
        1,
        1500,
        |t| {
            let _ = assist_robot::PlannerConfig::from_toml(t, "fuzz");
        },
    );
    no_panics(
        "subject TOML",
        &read("calibration/subjects/weak_left_leg_cane.toml"),
        2,
        1500,
        |t| {
            let _ = assist_model::human::profile::SubjectProfile::from_toml(t, "fuzz");
        },
    );
    no_panics(
        "scenario TOML",
        &read("calibration/scenarios/tree_mug.toml"),
        3,
        400,
        |t| {
            let _ = assist_scenario::Scenario::from_toml(t, "fuzz", &cal);
        },
    );
    no_panics(
        "daemon set TOML",
        &read("calibration/daemons.toml"),
        4,
        1500,
        via_file("daemons.toml", |p| {
            let _ = assistctl::supervisor::DaemonSetConfig::load(p);
        }),
    );
}

#[test]
fn data_files_never_panic() {
    no_panics(
        "tags TOML",
        &read("calibration/tags.toml"),
        5,
        1500,
        via_file("tags.toml", |p| {
            let _ = assist_perception::tags::TagMap::load(p, repo().join("calibration"));
        }),
    );
    no_panics(
        "Kinect TOML",
        &read("calibration/kinect.toml"),
        6,
        1500,
        via_file("kinect.toml", |p| {
            let _ = assist_skeleton::camera::KinectCalibration::load(p);
        }),
    );
    no_panics(
        "camera YAML",
        &read("calibration/camera.yml"),
        7,
        1500,
        via_file("camera.yml", |p| {
            let _ = assist_perception::camera::Intrinsics::load(p);
        }),
    );
    no_panics("URDF", &read("calibration/objects/mug.urdf"), 8, 1500, |t| {
        let _ = assist_model::load_urdf_str(t, "fuzz", assist_model::RootJoint::Fixed);
    });
    let journal = "start 65539 glass -0.5 -0.3 0 0 0 0.2 0.98 right 404\nend 65539 completed\n7\n\
                   not-started 65540 driver busy\nend 65541 aborted e-stop\n";
    no_panics(
        "motion journal",
        journal,
        9,
        1500,
        via_file("robot.journal", |p| {
            let _ = robot_adapter::journal::Journal::open(p);
        }),
    );
    let frame = r#"{"frames": [{"timestamp_usec": 100, "bodies": [{"body_id": 1, "joint_positions": ["#
        .to_owned()
        + &vec!["[10.5, -200.0, 1500.0]"; 32].join(",")
        + r#"], "joint_orientations": ["#
        + &vec!["[1, 0, 0, 0]"; 32].join(",")
        + r#"], "joint_confidences": ["#
        + &vec!["2"; 32].join(",")
        + "]}]}]}";
    assist_skeleton::recording::Recording::parse(&frame, "valid").unwrap();
    no_panics("Kinect JSON", &frame, 10, 1500, |t| {
        let _ = assist_skeleton::recording::Recording::parse(t, "fuzz");
    });
    for name in [
        "daemons.toml",
        "tags.toml",
        "kinect.toml",
        "camera.yml",
        "robot.journal",
    ] {
        let _ = std::fs::remove_file(
            std::env::temp_dir().join(format!("assist-fuzz-{}-{name}", std::process::id())),
        );
    }
}

/// A message of random bytes (every field is an integer, a float or a byte array: any bytes are a
/// value), or `valid` with a few bytes changed.
fn scrambled<T: Payload>(valid: &T, rng: &mut ChaCha8Rng, whole: bool) -> Box<T> {
    let mut m = Box::new(*valid);
    let (start, len) = ((&mut *m as *mut T).cast::<u8>(), std::mem::size_of::<T>());
    // SAFETY: T is a #[repr(C)] struct of integers, floats and arrays of them (Payload's
    // contract): every bit pattern is a valid value; `start..start + len` is the boxed value.
    let bytes = unsafe { std::slice::from_raw_parts_mut(start, len) };
    if whole {
        rng.fill(bytes);
    } else {
        for _ in 0..rng.random_range(1..8) {
            let i = rng.random_range(0..bytes.len());
            bytes[i] = rng.random();
        }
    }
    m
}

/// A decoder of one message type's JSON (its result is dropped).
type Decoder = dyn Fn(&serde_json::Value);

#[test]
fn validators_and_mcap_decoding_never_panic() {
    let cal = repo().join("calibration");
    let world = assist_world::World::load_named(&cal, "linear_pour").unwrap();
    let names = world.object_names();
    let standing = world.placed_posture(&world.t_table_pelvis, false).unwrap();
    let nq = standing.len();
    let objects = assist_test_support::object_poses_msg(&world, 1, None);
    let posture = assist_test_support::posture_msg(&standing, 1);
    let goals = assist_test_support::glass_goal_msg(65539, &world.object_poses()[0], true, 1);
    let prediction =
        assist_test_support::posture_prediction(&assist_test_support::linear_pour_keyframes(), &standing);
    let state = RobotState::zeroed();
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let mut panics = 0;
    for i in 0..20_000 {
        let whole = i % 4 == 0;
        let (o, p, g, r, s) = (
            scrambled::<ObjectPoses>(&objects, &mut rng, whole),
            scrambled::<HumanPosture>(&posture, &mut rng, whole),
            scrambled::<InterventionGoals>(&goals, &mut rng, whole),
            scrambled::<Prediction>(&prediction, &mut rng, whole),
            scrambled::<RobotState>(&state, &mut rng, whole),
        );
        let ok = catch_unwind(AssertUnwindSafe(|| {
            let _ = assist_wire::check_object_poses(&o, &names);
            let _ = assist_wire::check_posture(&p, nq);
            let _ = assist_wire::check_goals(&g, &names);
            let _ = assist_wire::check_prediction(&r, nq);
            let _ = assist_wire::check_robot_state(&s);
            let _ = assist_wire::check_stamp("fuzz", o.header(), assist_ipc::now_ns(), 1_000_000_000);
        }));
        panics += usize::from(ok.is_err());
    }
    assert_eq!(panics, 0, "validators panicked on {panics} of 20000 messages");
    eprintln!("IPC validators: 20000 × 5 messages, 0 panics");
    use assist_record::json;
    let cases: [(&str, String, &Decoder); 4] = [
        (
            "ObjectPoses JSON",
            json::object_poses(&objects).to_string(),
            &|v| {
                let _ = json::object_poses_from(v);
            },
        ),
        (
            "HumanPosture JSON",
            json::human_posture(&posture).to_string(),
            &|v| {
                let _ = json::human_posture_from(v);
            },
        ),
        (
            "InterventionGoals JSON",
            json::intervention_goals(&goals).to_string(),
            &|v| {
                let _ = json::intervention_goals_from(v);
            },
        ),
        (
            "Prediction JSON",
            json::prediction(&prediction).to_string(),
            &|v| {
                let _ = json::prediction_from(v);
            },
        ),
    ];
    for (k, (what, text, decode)) in cases.iter().enumerate() {
        no_panics(what, text, 20 + k as u64, 1500, |t| {
            if let Ok(v) = serde_json::from_str::<serde_json::Value>(t) {
                decode(&v);
            }
        });
    }
}
