//! The robot's planner on a target the solver found: the linear pour's glass from its place near
//! the robot to (−0.520, −0.277), a coupled solution's target at the person's side of the table (an
//! earlier solver's, kept fixed so that the planner is tested on its own), with the person in the
//! scenario's sensed posture (the solver's, so this is a cross-crate test). The grasp needs a side
//! approach, the place a frontal one, which only a free heading allows.

use std::path::PathBuf;

use assist_model::Pose;
use assist_robot::collision::human_capsules;
use assist_robot::{Goal, Planner, PlannerConfig, PlannerData, PlanningScene};
use assist_scenario::Scenario;
use nalgebra::Translation3;

#[test]
fn the_linear_pour_intervention_is_planned() {
    let cal = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../calibration");
    let scn = Scenario::load_named(&cal, "linear_pour").expect("scenario");
    let cfg = PlannerConfig::from_file(cal.join("robot/adapter.toml")).expect("adapter.toml");
    let planner = Planner::from_world(&scn.world, cfg).expect("planner");
    let sensed = scn.sensed_state(&scn.world.t_table_pelvis).expect("sensed state");
    let model = &scn.world.subject.model;
    let mut person = Vec::new();
    human_capsules(
        model,
        &mut assist_model::Data::new(model),
        &sensed.human_q,
        |j| planner.config.human_radius(j),
        &mut person,
    );
    let glass = scn.world.object_index("glass").unwrap();
    let target = Pose::from_parts(
        Translation3::new(-0.520, -0.277, 0.0),
        nalgebra::Rotation3::identity(),
    );
    let objects = scn.world.object_poses();
    let scene = PlanningScene {
        robot_q: &planner.robot.home_q,
        objects: &objects,
        person: &person,
        predicted_person: &[],
        busy: [false, false],
    };
    let mut ws = PlannerData::new(&planner);
    let goal = Goal {
        object: glass,
        target,
        preferred_arm: None,
    };
    let plan = planner.plan(&mut ws, &scene, &goal).expect("planned");
    let end = plan.t_table_object_final;
    assert!((end.translation.vector - target.translation.vector).norm() < 0.005);
    assert!(planner.angle_error(&planner.shapes[glass], &end, &target) < 2f64.to_radians());
}
