//! Shared set-up of the robot tests: the planner of the linear pour's cell and the person.

use std::path::PathBuf;

use assist_robot::collision::human_capsules;
use assist_robot::geometry::Capsule;
use assist_robot::{Planner, PlannerConfig};
use assist_world::World;

/// The calibration folder.
pub fn calibration() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../calibration")
}

/// The linear pour's cell, its planner (the committed adapter configuration) and the person's
/// capsules: the subject's neutral posture standing at the cell's nominal base pose.
pub fn linear_pour() -> (World, Planner, Vec<Capsule>) {
    linear_pour_with(|_| {})
}

/// As [`linear_pour`], with the configuration edited by `edit`.
pub fn linear_pour_with(edit: impl FnOnce(&mut PlannerConfig)) -> (World, Planner, Vec<Capsule>) {
    let cal = calibration();
    let world = World::load_named(&cal, "linear_pour").expect("the linear pour's cell");
    let mut cfg = PlannerConfig::from_file(cal.join("robot/adapter.toml")).expect("adapter.toml");
    edit(&mut cfg);
    let planner = Planner::from_world(&world, cfg).expect("planner");
    let q = world
        .placed_posture(&world.t_table_pelvis, false)
        .expect("the person's posture");
    let model = &world.subject.model;
    let mut data = assist_model::Data::new(model);
    let mut person = Vec::new();
    human_capsules(
        model,
        &mut data,
        &q,
        |j| planner.config.human_radius(j),
        &mut person,
    );
    (world, planner, person)
}
