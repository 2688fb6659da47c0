//! Solver properties on the real scenarios: the null-space property of the secondary step (at
//! feasible, not yet optimal states), the
//! analytic cost gradient against finite differences, warm starts, and bad input.

mod common;

use assist_scenario::{BuildOptions, Scenario, ScenarioError};
use assist_tcc::kinematics::KinematicsCache;
use assist_tcc::linalg::NormalSolver;
use assist_tcc::solver::{Release, SolverConfig, SolverError, TccSolver};
use assist_tcc::state::apply_step;
use assist_tcc::step::{hierarchical_step, StepWorkspace};

#[test]
fn secondary_step_lies_in_the_null_space_of_the_active_rows() {
    for name in ["linear_pour", "tree_mug"] {
        let scn = common::load(name);
        for sample in 0..3 {
            // A feasible state that is not yet optimal (at the optimum P g vanishes): the first
            // iterate within tolerance.
            let base = scn.sampled_bases(sample + 1, 7)[sample];
            let built = scn
                .build(&scn.sensed_state(&base).unwrap(), BuildOptions::default())
                .unwrap();
            let mut solver =
                TccSolver::new(built.problem, built.cost, built.states, SolverConfig::default()).unwrap();
            while solver.iterate().unwrap().max_error_ratio > 1.0 {}
            let problem = &solver.problem();
            let states = solver.states();
            let mut kin = KinematicsCache::new(&problem.world, states.len());
            kin.update(&problem.world, states).unwrap();
            let mut values = problem.row_values();
            let mut jac = problem.jacobian();
            problem.evaluate(
                &kin,
                states,
                &mut values,
                Some(&mut jac),
                &mut problem.workspace(),
            );
            let mut cd = solver.cost().data(problem);
            let mut g = vec![0.0; problem.layout.n()];
            solver
                .cost()
                .evaluate(problem, &kin, states, &mut cd, Some(&mut g));
            let metric: Vec<f64> = problem
                .layout
                .metric
                .iter()
                .zip(&cd.curvature)
                .map(|(m, c)| 0.01 * m + c)
                .collect();
            let mut normal = NormalSolver::new(&jac).unwrap();
            let mut ws = StepWorkspace::new(problem.layout.n(), problem.n_rows());
            hierarchical_step(
                &mut normal,
                &jac,
                &values.error,
                &values.weight,
                &metric,
                1e-12,
                &g,
                &mut ws,
            )
            .unwrap();
            let mut jpg = vec![0.0; problem.n_rows()];
            jac.mul(&ws.projected_gradient, &mut jpg);
            let step_norm = ws.projected_gradient.iter().map(|v| v * v).sum::<f64>().sqrt();
            let active = values.weight.iter().filter(|&&w| w > 0.0).count();
            let worst = jpg
                .iter()
                .zip(&values.weight)
                .filter(|(_, &w)| w > 0.0)
                .fold(0.0f64, |m, (v, _)| m.max(v.abs()));
            eprintln!(
                "{name} {sample}: {active} active rows, |J Pg|∞ / |Pg| = {:.2e}",
                worst / step_norm
            );
            assert!(active > 0);
            assert!(
                worst <= 1e-6 * step_norm,
                "{name} sample {sample}: {worst} vs {step_norm}"
            );
        }
    }
}

#[test]
fn cost_gradient_matches_finite_differences() {
    let scn = common::load("linear_pour");
    let base = scn.sampled_bases(1, 7)[0];
    let sensed = scn.sensed_state(&base).unwrap();
    let built = scn.build(&sensed, BuildOptions::default()).unwrap();
    // A state away from the sensed one, so that motion, barrier and posture terms all act.
    let mut solver =
        TccSolver::new(built.problem, built.cost, built.states, SolverConfig::default()).unwrap();
    for _ in 0..15 {
        solver.iterate().unwrap();
    }
    let (problem, cost) = (&solver.problem(), &solver.cost());
    let states = solver.states().to_vec();
    let mut kin = KinematicsCache::new(&problem.world, states.len());
    let mut cd = cost.data(problem);
    let n = problem.layout.n();
    let mut g = vec![0.0; n];
    kin.update(&problem.world, &states).unwrap();
    cost.evaluate(problem, &kin, &states, &mut cd, Some(&mut g));
    let h = 1e-6;
    let mut worst: f64 = 0.0;
    for c in 0..n {
        let mut value = |s: f64| {
            let mut st = states.clone();
            let mut dx = vec![0.0; n];
            dx[c] = s;
            apply_step(&mut st, &problem.layout, &dx);
            kin.update(&problem.world, &st).unwrap();
            cost.evaluate(problem, &kin, &st, &mut cd, None).total
        };
        let fd = (value(h) - value(-h)) / (2.0 * h);
        let err = (fd - g[c]).abs() / (1.0 + fd.abs());
        worst = worst.max(err);
        assert!(
            err < 1e-5,
            "column {c} ({:?}): analytic {} vs FD {fd}",
            problem.layout.columns[c],
            g[c]
        );
    }
    eprintln!("cost gradient: worst relative error {worst:.1e} over {n} columns");
}

#[test]
fn a_new_measurement_warm_starts_from_the_last_solution() {
    let scn = common::load("linear_pour");
    // The next skeleton frame: the person has shifted by 1 cm and turned by 1°.
    let base0 = scn.sampled_bases(1, 11)[0];
    let nudge = assist_model::Pose::from_parts(
        nalgebra::Translation3::new(0.01, -0.005, 0.0),
        nalgebra::Rotation3::from_axis_angle(&nalgebra::Vector3::z_axis(), 1f64.to_radians()),
    );
    let (s0, s1) = (
        scn.sensed_state(&base0).unwrap(),
        scn.sensed_state(&(base0 * nudge)).unwrap(),
    );
    let built = scn.build(&s0, BuildOptions::default()).unwrap();
    let mut warm = TccSolver::new(built.problem, built.cost, built.states, SolverConfig::default()).unwrap();
    assert!(warm.solve(common::MAX_ITERATIONS).unwrap().converged);
    // The person moved slightly: the same problem with the new keyframe 0.
    warm.set_measurement(&s1).unwrap();
    let rw = warm.solve(common::MAX_ITERATIONS).unwrap();
    let built = scn.build(&s1, BuildOptions::default()).unwrap();
    let mut cold = TccSolver::new(built.problem, built.cost, built.states, SolverConfig::default()).unwrap();
    let rc = cold.solve(common::MAX_ITERATIONS).unwrap();
    eprintln!(
        "after a new measurement: warm {} iterations, cold {}",
        rw.iteration, rc.iteration
    );
    assert!(rw.converged && rw.max_error_ratio <= 1.0);
    assert!(
        rw.iteration < rc.iteration,
        "warm {} vs cold {}",
        rw.iteration,
        rc.iteration
    );
}

#[test]
fn a_failing_primary_step_raises_the_damping_after_two_trials() {
    // While rows are violated, a trial is judged on φ, which the secondary step does not change to
    // first order: once the first trial fails, the primary step alone is tried, and if it fails
    // too the iteration is rejected (λ × 10) without trying shorter secondary steps (which cost
    // 4 more evaluations per rejection and, on long chains, made the trials grow with keyframes).
    let scn = common::load("milk_mug");
    let (mut rejected, mut iterations) = (0, 0);
    let configs = [
        SolverConfig::default(),
        SolverConfig {
            max_backtracks: 0,
            ..SolverConfig::default()
        },
    ];
    for (config, base) in configs
        .into_iter()
        .flat_map(|c| scn.sampled_bases(3, 7).into_iter().map(move |b| (c, b)))
    {
        let built = scn
            .build(&scn.sensed_state(&base).unwrap(), BuildOptions::default())
            .unwrap();
        let mut solver = TccSolver::new(built.problem, built.cost, built.states, config).unwrap();
        for _ in 0..common::MAX_ITERATIONS {
            let before = solver.report();
            let r = solver.iterate().unwrap();
            iterations += 1;
            if before.max_error_ratio > 1.0 && !r.accepted {
                rejected += 1;
                assert_eq!(r.trials, 2, "iteration {}: {r:?}", r.iteration);
                assert!(
                    (r.lambda - 10.0 * before.lambda).abs() <= 1e-9 * r.lambda,
                    "λ {} → {}",
                    before.lambda,
                    r.lambda
                );
            }
            assert!(r.trials <= config.max_backtracks + 3, "{r:?}");
            if r.converged || r.stalled {
                break;
            }
        }
    }
    eprintln!("{rejected} of {iterations} iterations rejected while rows were violated, each after 2 trials");
    assert!(
        rejected > 0,
        "no rejection while infeasible: the check above was never exercised"
    );
}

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

#[test]
fn a_nan_measurement_is_rejected_and_a_diverging_solve_reports_it() {
    let scn = common::load("linear_pour");
    let sensed = scn.sensed_state(&scn.sampled_bases(1, 7)[0]).unwrap();
    let built = scn.build(&sensed, BuildOptions::default()).unwrap();
    let mut solver = TccSolver::new(
        built.problem.clone(),
        built.cost.clone(),
        built.states.clone(),
        SolverConfig::default(),
    )
    .unwrap();
    let mut bad = sensed.clone();
    bad.human_q[7] = f64::NAN;
    let err = solver.set_measurement(&bad).unwrap_err();
    assert!(matches!(err, SolverError::InvalidMeasurement(_)), "{err}");
    assert!(err.to_string().contains("NaN"), "{err}");
    // A cost that turns NaN (here a NaN weight) is reported as a divergence, not returned.
    let mut cost = built.cost;
    cost.w_ergonomic = f64::NAN;
    let mut solver = TccSolver::new(built.problem, cost, built.states, SolverConfig::default()).unwrap();
    let err = solver.iterate().unwrap_err();
    assert!(matches!(err, SolverError::Diverged(_)), "{err}");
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
fn the_dense_baseline_computes_the_same_step() {
    // One iteration from the same state: the same linearisation, so the same step up to the
    // rounding of two factorisations (later iterates diverge slowly: at λ = 1e-6 the damped normal
    // matrix is badly conditioned and rounding differences grow).
    let scn = common::load("linear_pour");
    let sensed = scn.sensed_state(&scn.sampled_bases(1, 7)[0]).unwrap();
    let built = scn.build(&sensed, BuildOptions::default()).unwrap();
    let mut solvers = Vec::new();
    for dense in [false, true] {
        let config = SolverConfig {
            dense,
            ..SolverConfig::default()
        };
        let mut s = TccSolver::new(
            built.problem.clone(),
            built.cost.clone(),
            built.states.clone(),
            config,
        )
        .unwrap();
        s.iterate().unwrap();
        solvers.push(s);
    }
    let (sp, de) = (&solvers[0], &solvers[1]);
    let mut worst: f64 = 0.0;
    for (a, b) in sp.states().iter().zip(de.states()) {
        for (x, y) in a
            .human_q
            .iter()
            .zip(&b.human_q)
            .chain(a.robot_q.iter().zip(&b.robot_q))
        {
            worst = worst.max((x - y).abs());
        }
    }
    assert!(worst < 1e-8, "sparse and dense steps differ by {worst}");
    let (rs, rd) = (sp.report(), de.report());
    assert!(
        (rs.cost.total - rd.cost.total).abs() <= 1e-9 * rs.cost.total,
        "{rs:?} vs {rd:?}"
    );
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
