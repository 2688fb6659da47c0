//! Shared set-up of the robot tests: the linear pour scenario's planner and person.

use std::path::PathBuf;

use assist_robot::collision::human_capsules;
use assist_robot::geometry::Capsule;
use assist_robot::{Planner, PlannerConfig};
use assist_scenario::Scenario;

/// The calibration folder.
pub fn calibration() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../calibration")
}

/// The linear pour scenario, its planner (the committed adapter configuration) and the person's
/// capsules at the scenario's nominal base pose.
pub fn linear_pour() -> (Scenario, Planner, Vec<Capsule>) {
    linear_pour_with(|_| {})
}

/// As [`linear_pour`], with the configuration edited by `edit`.
pub fn linear_pour_with(edit: impl FnOnce(&mut PlannerConfig)) -> (Scenario, Planner, Vec<Capsule>) {
    let cal = calibration();
    let scn = Scenario::load_named(&cal, "linear_pour").expect("scenario");
    let mut cfg = PlannerConfig::from_file(cal.join("robot/adapter.toml")).expect("adapter.toml");
    edit(&mut cfg);
    let planner = Planner::from_scenario(&scn, &cal, cfg).expect("planner");
    let base = assist_scenario::build::planar_pose(&scn.spec.human.base);
    let sensed = scn.sensed_state(&base).expect("sensed state");
    let model = &scn.scene.subject.model;
    let mut data = assist_model::Data::new(model);
    let mut person = Vec::new();
    human_capsules(
        model,
        &mut data,
        &sensed.human_q,
        |j| planner.config.human_radius(j),
        &mut person,
    );
    (scn, planner, person)
}
