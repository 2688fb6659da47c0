//! Bounded constancies (issue 22 item 2): a scenario may let a sole shift on the floor
//! (`stand.shift_m`) and a held object slip in the hand (`grasp.slip_m`) by a bounded amount per
//! edge. Algorithm 1 then makes interval constancies `|g(x_k) − g(x_p)| ≤ bound` and keeps the
//! parent's task; the solve meets every task and stays within the bounds.

mod common;

use assist_scenario::spec::TaskSpec;
use assist_scenario::{BuildOptions, Scenario};
use assist_tcc::solver::{SolverConfig, TccSolver};

const SHIFT_M: f64 = 0.05;
const SLIP_M: f64 = 0.01;

/// linear_pour with every stand allowed `shift_m` and every grasp `slip_m`.
fn bounded(shift_m: f64, slip_m: f64) -> Scenario {
    let mut spec = common::load("linear_pour").spec;
    for kf in &mut spec.keyframes {
        for t in &mut kf.tasks {
            match t {
                TaskSpec::Stand { shift_m: s } => *s = shift_m,
                TaskSpec::Grasp { slip_m: s, .. } => *s = slip_m,
                _ => {}
            }
        }
    }
    Scenario::from_spec(spec, "linear_pour (bounded)", &common::calibration()).unwrap()
}

fn solved(scn: &Scenario) -> TccSolver {
    let base = scn.sampled_bases(1, 7)[0];
    let sensed = scn.sensed_state(&base).unwrap();
    let built = scn.build(&sensed, BuildOptions::default()).unwrap();
    let mut solver =
        TccSolver::new(built.problem, built.cost, built.states, SolverConfig::default()).unwrap();
    let report = solver.solve(common::MAX_ITERATIONS).unwrap();
    assert!(report.max_error_ratio <= 1.0, "not feasible: {report:?}");
    solver
}

#[test]
fn bounded_constancies_bound_the_change_and_keep_the_parents_task() {
    let solver = solved(&bounded(SHIFT_M, SLIP_M));
    let problem = solver.problem();
    let y = &solver.row_values().y;
    let mut checked = [0usize; 2];
    for (b, first) in problem.blocks.iter().zip(&problem.block_first_row) {
        let (bound, which) = if b.name.contains("sole_xy (within") {
            (SHIFT_M, 0)
        } else if b.name.contains("_position (within") {
            (SLIP_M, 1)
        } else {
            continue;
        };
        assert_eq!(
            (b.lo.clone(), b.hi.clone()),
            (vec![-bound; b.lo.len()], vec![bound; b.lo.len()]),
            "{}",
            b.name
        );
        for change in &y[*first..first + b.lo.len()] {
            assert!(
                change.abs() <= bound + b.tolerance,
                "{}: change {change:.4} m over ±{bound} m",
                b.name
            );
        }
        checked[which] += 1;
    }
    // Soles: 2 per edge of the 5-keyframe chain (4 edges); the bottle held from pick_bottle to
    // place_bottle: 2 edges.
    assert_eq!(checked, [8, 2], "bounded constancies found");
    // The parents keep their tasks: pick_bottle's and pour's grasp rows stand beside the constancies.
    for kf in ["pick_bottle", "pour"] {
        let name = format!("{kf}:grasp_r_bottle_position");
        assert!(
            problem.blocks.iter().any(|b| b.name == name),
            "{name} was dropped"
        );
    }
    let equal = solved(&bounded(0.0, 0.0));
    eprintln!(
        "c2 with shift ±{SHIFT_M} m and slip ±{SLIP_M} m: {:.4}; with equalities: {:.4}",
        solver.report().cost.ergonomic,
        equal.report().cost.ergonomic
    );
    assert!(!equal.problem().blocks.iter().any(|b| b.name.contains("(within")));
    // The bounds relax the equalities: the solve reaches a lower c2 with them.
    assert!(solver.report().cost.ergonomic < equal.report().cost.ergonomic);
}

#[test]
fn a_negative_or_non_finite_bound_is_refused_with_the_task_named() {
    for bad in [-0.01, f64::NAN] {
        let mut spec = common::load("linear_pour").spec;
        spec.keyframes[1].tasks[0] = TaskSpec::Stand { shift_m: bad };
        let e = Scenario::from_spec(spec, "bad", &common::calibration())
            .unwrap_err()
            .to_string();
        assert!(e.contains("shift_m") && e.contains("pick_bottle"), "{e}");
    }
}
