//! Impairments act on the solution: a weak left knee and hip (the profile `weak_left_leg_cane`)
//! move the body's weight to the right leg, against the same subject with healthy legs.

mod common;

use assist_scenario::{BuildOptions, Scenario};
use assist_tcc::solver::{SolverConfig, TccSolver};

/// The linear pour with `subject` (a path relative to the calibration folder, or absolute), solved
/// from the nominal base pose.
fn solve_with(subject: &str) -> (Scenario, TccSolver) {
    let mut spec = common::load("linear_pour").spec;
    spec.world.subject = subject.to_owned();
    let scn = Scenario::from_spec(spec, subject, &common::calibration()).unwrap();
    let sensed = scn.sensed_state(&scn.world.t_table_pelvis).unwrap();
    let built = scn.build(&sensed, BuildOptions::default()).unwrap();
    let mut solver =
        TccSolver::new(built.problem, built.cost, built.states, SolverConfig::default()).unwrap();
    let report = solver.solve(common::MAX_ITERATIONS).unwrap();
    assert!(report.converged, "{subject}: {report:?}");
    (scn, solver)
}

#[test]
fn a_weak_left_leg_moves_the_weight_to_the_right_leg() {
    let weak_path = common::calibration().join("subjects/weak_left_leg_cane.toml");
    // The same profile with healthy legs: its weak joints removed.
    let mut profile: toml::Table = std::fs::read_to_string(&weak_path).unwrap().parse().unwrap();
    assert!(profile.remove("weak_joint").is_some());
    profile.insert("name".into(), "healthy_legs_cane".into());
    let dir = std::env::temp_dir().join(format!("assist-impairments-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let healthy_path = dir.join("healthy_legs_cane.toml");
    std::fs::write(&healthy_path, toml::to_string(&profile).unwrap()).unwrap();
    let (weak_scn, weak) = solve_with("subjects/weak_left_leg_cane.toml");
    let (_, healthy) = solve_with(healthy_path.to_str().unwrap());
    std::fs::remove_dir_all(&dir).unwrap();
    // The weak subject's stance measures both solutions (the same body, the same cane).
    let objective = &weak.cost().ergonomic;
    let stance = objective.stance().expect("the weak subject stands on a weak leg");
    let model = &weak_scn.world.subject.model;
    let left_share = |solver: &TccSolver| {
        let shares: Vec<f64> = weak_scn
            .evaluated
            .iter()
            .map(|&k| {
                let [l, r] = stance.sole_forces_n(model, &solver.kinematics().keyframes[k].human);
                l / (l + r)
            })
            .collect();
        shares.iter().sum::<f64>() / shares.len() as f64
    };
    let (weak_share, healthy_share) = (left_share(&weak), left_share(&healthy));
    eprintln!(
        "left sole's share of the weight on the feet (mean over the evaluated keyframes): weak {weak_share:.3}, \
         healthy {healthy_share:.3}"
    );
    assert!(
        weak_share < healthy_share - 0.05,
        "weak {weak_share} vs healthy {healthy_share}"
    );
}
