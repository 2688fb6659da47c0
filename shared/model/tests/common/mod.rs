//! Helpers shared by the model tests.
#![allow(dead_code)]

use std::path::PathBuf;

use assist_model::{load_urdf_file, Model, RootJoint};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

pub fn repo_root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

pub fn human() -> Model {
    load_urdf_file(
        repo_root().join("calibration/human_1.75m_75kg_male.urdf"),
        RootJoint::FloatingBase,
    )
    .expect("default human loads")
}

pub fn robot() -> Model {
    load_urdf_file(
        repo_root().join("calibration/robot/bimanual_iiwa14.urdf"),
        RootJoint::Fixed,
    )
    .expect("robot loads")
}

pub fn random_qs(model: &Model, n: usize, seed: u64) -> Vec<Vec<f64>> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..n)
        .map(|_| model.random_configuration(|| rng.random::<f64>()))
        .collect()
}
