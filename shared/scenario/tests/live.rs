//! What the live daemons rely on: the variant scenario file (`extends`), and the projection of a
//! measured posture onto the sensed keyframe's tasks, after which the coupled prediction is
//! feasible again.

mod common;

use assist_scenario::variant::VariantSpec;
use assist_scenario::{BuildOptions, Scenario, ScenarioError};
use assist_tcc::solver::{SolverConfig, TccSolver};

#[test]
fn the_live_variant_changes_only_what_it_says() {
    let base = common::load("linear_pour");
    let live = common::load("linear_pour_live");
    assert_eq!(live.spec.name, "linear_pour_live");
    assert_eq!(live.spec.interventions[0].before, "pick_bottle");
    assert_eq!(base.spec.interventions[0].before, "pour");
    let pick = |s: &Scenario| s.spec.keyframes[1].tasks.clone();
    assert_eq!(pick(&live).len(), pick(&base).len() + 1);
    assert_eq!(pick(&live)[..pick(&base).len()], pick(&base)[..]);
    assert_eq!(live.spec.keyframes[2..], base.spec.keyframes[2..]);
    assert_eq!(live.spec.world, base.spec.world);
}

#[test]
fn a_variant_naming_an_unknown_keyframe_or_extending_a_variant_is_refused() {
    let dir = std::env::temp_dir().join(format!("assist-variant-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let cal = common::calibration();
    std::fs::copy(
        cal.join("scenarios/linear_pour.toml"),
        dir.join("linear_pour.toml"),
    )
    .unwrap();
    let unknown = "extends = \"linear_pour\"\nname = \"x\"\n[[add_tasks]]\nkeyframe = \"nap\"\ntasks = [{ task = \"balance\" }]\n";
    std::fs::write(dir.join("x.toml"), unknown).unwrap();
    let e = Scenario::load(dir.join("x.toml"), &cal).unwrap_err();
    assert!(
        matches!(e, ScenarioError::UnknownName { what: "keyframe", .. }),
        "{e}"
    );
    std::fs::write(dir.join("y.toml"), "extends = \"x\"\nname = \"y\"\n").unwrap();
    let e = Scenario::load(dir.join("y.toml"), &cal).unwrap_err();
    assert!(e.to_string().contains("cannot extend another variant"), "{e}");
    assert!(VariantSpec::is_variant("extends = \"a\""));
    assert!(!VariantSpec::is_variant("name = \"a\""));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_measured_posture_off_the_floor_is_projected_and_the_prediction_is_feasible_again() {
    let scn = common::load("linear_pour_live");
    let base = scn.world.t_table_pelvis;
    let sensed = scn.sensed_state(&base).unwrap();
    let model = &scn.world.subject.model;
    // A retargeted skeleton: 3 cm above the floor, 4 cm off in x, every joint a little off.
    let mut measured = sensed.clone();
    measured.human_q[model.joint_id("base_pz").unwrap()] += 0.03;
    measured.human_q[model.joint_id("base_px").unwrap()] += 0.04;
    for (j, q) in measured.human_q.iter_mut().enumerate().skip(6) {
        let joint = &model.joints[j];
        if joint.limits.lower < joint.limits.upper {
            *q = (*q + 0.05 * ((j as f64) * 1.7).sin()).clamp(joint.limits.lower, joint.limits.upper);
        }
    }
    let built = scn.build(&sensed, BuildOptions::default()).unwrap();
    let mut coupled =
        TccSolver::new(built.problem, built.cost, built.states, SolverConfig::default()).unwrap();
    assert!(coupled.solve(600).unwrap().converged);
    // Unprojected, the measurement breaks the constancies from keyframe 0 (the feet off the floor).
    coupled.set_measurement(&measured).unwrap();
    let raw = coupled.solve(600).unwrap();
    assert!(
        raw.max_error_ratio > 1.0,
        "the raw measurement should be infeasible: {raw:?}"
    );
    let mut projector = scn.measurement_projector(&sensed).unwrap();
    projector.set_measurement(&measured).unwrap();
    let p = projector.solve(100).unwrap();
    assert!(p.converged && p.max_error_ratio <= 1.0, "{p:?}");
    let projected = projector.states()[1].clone();
    let pz = model.joint_id("base_pz").unwrap();
    assert!(
        (projected.human_q[pz] - sensed.human_q[pz]).abs() < 0.01,
        "put back on the floor"
    );
    let mut m = measured.clone();
    m.human_q = projected.human_q;
    coupled.set_measurement(&m).unwrap();
    let r = coupled.solve(600).unwrap();
    assert!(r.converged && r.max_error_ratio <= 1.0, "{r:?}");
}
