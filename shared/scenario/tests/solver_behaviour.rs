//! The solver on the real scenarios, where what is asserted depends on the scenario: the release
//! policies' factorisation counts and costs on the linear pour, the scenario files' error messages,
//! the study's heuristics (linked keyframes, mean pose) and methods, and held joints. The solver's
//! own mechanics (null space, cost gradient, warm start, damping, bad input, the dense baseline, no
//! allocation) are tested on a hand-built problem in `shared/tcc/tests/`.

mod common;

use assist_scenario::{BuildOptions, Scenario, ScenarioError};
use assist_tcc::solver::{Release, SolverConfig, TccSolver};

#[test]
fn released_rows_carried_and_deferred_save_factorisations() {
    // Decided afresh, every iteration in which some row is released factorises twice; carried,
    // only those in which the released set changes; deferred to the next iteration, none does.
    // All three reach a solution within tolerance, and of about the same cost: deferred, rows are
    // still released (held for good, the cost would stay higher).
    let scn = common::load("linear_pour");
    let policies = [Release::Afresh, Release::AtOnce, Release::NextIteration];
    let mut total = [0usize; 3];
    let mut c2 = [0.0; 3];
    for base in scn.sampled_bases(3, 7) {
        for (i, release) in policies.into_iter().enumerate() {
            let built = scn
                .build(&scn.sensed_state(&base).unwrap(), BuildOptions::default())
                .unwrap();
            let config = SolverConfig {
                release,
                ..SolverConfig::default()
            };
            let mut solver = TccSolver::new(built.problem, built.cost, built.states, config).unwrap();
            let (mut factorizations, mut iterations) = (0, 0);
            for _ in 0..common::MAX_ITERATIONS {
                let r = solver.iterate().unwrap();
                if release == Release::NextIteration {
                    assert_eq!(r.factorizations, 1, "{release:?}: {r:?}");
                }
                factorizations += r.factorizations;
                iterations += 1;
                if r.converged || r.stalled {
                    break;
                }
            }
            let r = solver.report();
            assert!(r.converged && r.max_error_ratio <= 1.0, "{release:?}: {r:?}");
            eprintln!(
                "{release:?}: {factorizations} factorisations in {iterations} iterations, c2 {:.4}",
                r.cost.ergonomic
            );
            total[i] += factorizations;
            c2[i] += r.cost.ergonomic;
        }
    }
    assert!(
        total[0] > total[1] && total[1] > total[2],
        "factorisations afresh / carried / deferred: {total:?}"
    );
    assert!(c2[2] <= 1.01 * c2[1], "c2 afresh / carried / deferred: {c2:?}");
}

fn from_text(text: &str) -> Result<Scenario, ScenarioError> {
    Scenario::from_toml(text, "test.toml", &common::calibration())
}

fn linear_text() -> String {
    std::fs::read_to_string(common::calibration().join("scenarios/linear_pour.toml")).unwrap()
}

#[test]
fn scenario_errors_name_the_input_and_the_problem() {
    let text = linear_text();
    let cases: Vec<(String, &str)> = vec![
        (text.replacen("object = \"glass\" }", "object = \"glas\" }", 1), "unknown object \"glas\""),
        (text.replacen("parent = \"pour\"", "parent = \"pouring\"", 1), "unknown keyframe \"pouring\""),
        (text.replace("before = \"pour\"", "before = \"later\""), "unknown keyframe \"later\""),
        (
            text.replacen("{ task = \"stand\" }, { task = \"cane\" }, { task = \"balance\" },\n  { task = \"keep_out\"", "{ task = \"stand\" }, { task = \"cane\" }, { task = \"balance\" },\n  { task = \"joint\", joint = \"r_elbow_flexion\", lo_deg = 30.0, hi_deg = 10.0 },\n  { task = \"keep_out\"", 1),
            "infeasible interval",
        ),
        (
            text.replacen("{ task = \"stand\" }, { task = \"cane\" }, { task = \"balance\" },\n  { task = \"keep_out\"", "{ task = \"joint\", joint = \"r_elbow\", lo_deg = 0.0, hi_deg = 10.0 },\n  { task = \"keep_out\"", 1),
            "unknown joint \"r_elbow\"",
        ),
        (
            text.replace("parent = \"sensed\"", "parent = \"pick_glass\""),
            "cycle",
        ),
        (text.replace("urdf = \"objects/glass.urdf\"", "urdf = \"objects/glass_missing.urdf\""), "glass_missing.urdf"),
        (text.replace("hand_load_kg", "hand_load"), "hand_load"),
    ];
    for (bad, expected) in cases {
        assert!(bad != text, "the case for {expected:?} did not change the file");
        let err = from_text(&bad).expect_err(expected).to_string();
        assert!(err.contains(expected), "error {err:?} does not say {expected:?}");
    }
}

#[test]
fn linked_keyframes_and_mean_pose_define_the_heuristics() {
    let linear = common::load("linear_pour");
    let names = |scn: &Scenario, ks: Vec<usize>| -> Vec<String> {
        ks.into_iter()
            .map(|k| scn.graph.keyframes()[k].name.clone())
            .collect()
    };
    let glass = linear.intervened_objects()[0];
    assert_eq!(
        names(&linear, linear.linked_keyframes(glass)),
        ["pour", "place_bottle", "pick_glass"]
    );
    let tree = common::load("tree_mug");
    let mug = tree.intervened_objects()[0];
    assert_eq!(
        names(&tree, tree.linked_keyframes(mug)),
        ["power_right", "power_left"]
    );
    // The mean of two headings ±30° about z is heading 0, at the mean position.
    use assist_model::Pose;
    use nalgebra::{Rotation3, Translation3, Vector3};
    let p = |x: f64, deg: f64| {
        Pose::from_parts(
            Translation3::new(x, 0.0, 0.0),
            Rotation3::from_axis_angle(&Vector3::z_axis(), deg.to_radians()),
        )
    };
    let m = assist_scenario::methods::mean_pose([p(0.1, 30.0), p(0.3, -30.0)].into_iter());
    assert!((m.translation.x - 0.2).abs() < 1e-12);
    assert!(m.rotation.angle() < 1e-9, "{}", m.rotation.angle());
}

#[test]
fn every_method_gives_a_feasible_prediction() {
    use assist_scenario::{Method, MethodConfig};
    let scn = common::load("linear_pour");
    let sensed = scn.sensed_state(&scn.sampled_bases(1, 7)[0]).unwrap();
    let glass = scn.intervened_objects()[0];
    for method in Method::ALL {
        let out = scn
            .solve_method(&sensed, method, &MethodConfig::default())
            .unwrap();
        assert!(out.feasible, "{}: not feasible", method.name());
        let moved = (out.solver.states()[2].objects[glass].translation.vector
            - sensed.objects[glass].translation.vector)
            .norm();
        if method == Method::NoIntervention {
            assert!(moved < 1e-9, "no intervention moved the glass by {moved}");
        } else {
            assert!(moved > 0.02, "{} did not move the glass", method.name());
        }
        // The linked keyframes share one glass pose in every method.
        let ks = scn.linked_keyframes(glass);
        for &k in &ks[1..] {
            let d = (out.solver.states()[k].objects[glass].translation.vector
                - out.solver.states()[ks[0]].objects[glass].translation.vector)
                .norm();
            assert!(
                d < 2e-3,
                "{}: glass differs by {d} m between linked keyframes",
                method.name()
            );
        }
    }
}

#[test]
fn held_joints_keep_one_value_along_the_chain() {
    let text = linear_text().replace(
        "{ task = \"grasp\", hand = \"right\", object = \"bottle\" },",
        "{ task = \"grasp\", hand = \"right\", object = \"bottle\" }, { task = \"hold_joints\", joints = [\"neck_rotation\", \"r_wrist_deviation\"] },",
    );
    assert!(text != linear_text());
    let scn = from_text(&text).unwrap();
    let sensed = scn.sensed_state(&scn.sampled_bases(1, 7)[0]).unwrap();
    let built = scn.build(&sensed, BuildOptions::default()).unwrap();
    let mut solver =
        TccSolver::new(built.problem, built.cost, built.states, SolverConfig::default()).unwrap();
    let r = solver.solve(common::MAX_ITERATIONS).unwrap();
    assert!(r.max_error_ratio <= 1.0);
    let model = &scn.world.subject.model;
    // The grasp of the bottle stands in keyframes 1, 2, 3: the joints are one value there.
    for name in ["neck_rotation", "r_wrist_deviation"] {
        let j = model.joint_id(name).unwrap();
        let q = |k: usize| solver.states()[k].human_q[j];
        for k in [2, 3] {
            assert!((q(k) - q(1)).abs() < 1e-3, "{name}: {} vs {}", q(k), q(1));
        }
    }
    let j = model.joint_id("r_wrist_deviation").unwrap();
    eprintln!(
        "r_wrist_deviation held at {:.1}°",
        solver.states()[1].human_q[j].to_degrees()
    );
}
