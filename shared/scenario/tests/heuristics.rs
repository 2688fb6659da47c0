//! The paper's heuristics' first phase (issue 23 item 1): each linked keyframe solved alone from
//! the sensed state, and which keyframes' copies of the intervened object Average takes.

mod common;

use assist_scenario::{BuildOptions, Scenario};
use assist_tcc::solver::{SolverConfig, TccSolver};
use assist_world::Body;

fn names(scn: &Scenario, ks: &[usize]) -> Vec<String> {
    ks.iter()
        .map(|&k| scn.graph.keyframes()[k].name.clone())
        .collect()
}

/// On the linear pour the glass is linked from pour to pick_glass; place_bottle has no task that
/// relates the glass (its copy there is carried along, not determined), so Average leaves it out.
/// On tree_mug both branches' first keyframes grasp the mug: both count.
#[test]
fn average_takes_the_keyframes_that_determine_the_object() {
    let lp = common::load("linear_pour");
    let glass = lp.world.objects.iter().position(|o| o.name == "glass").unwrap();
    assert_eq!(
        names(&lp, &lp.linked_keyframes(glass)),
        ["pour", "place_bottle", "pick_glass"]
    );
    assert_eq!(names(&lp, &lp.heuristic_keyframes(glass)), ["pour", "pick_glass"]);
    let tm = common::load("tree_mug");
    let mug = tm.world.objects.iter().position(|o| o.name == "mug").unwrap();
    assert_eq!(
        names(&tm, &tm.heuristic_keyframes(mug)),
        ["power_right", "power_left"]
    );
}

/// Keyframe `name` of `scn` alone with the intervention on `object`, built and solved: the
/// problem, and whether every row ends within tolerance.
fn solved_alone(scn: &Scenario, name: &str, object: usize) -> (assist_tcc::problem::Problem, bool) {
    let alone = scn
        .keyframe_alone(scn.graph.id(name).unwrap(), &[object])
        .unwrap();
    assert_eq!(names(&alone, &[0, 1]), ["sensed", name]);
    assert_eq!(alone.interventions.len(), 1);
    let sensed = scn.sensed_state(&scn.world.t_table_pelvis).unwrap();
    let opts = BuildOptions {
        alone: true,
        ..BuildOptions::default()
    };
    let built = alone.build(&sensed, opts).unwrap();
    let problem = built.problem.clone();
    let mut solver =
        TccSolver::new(built.problem, built.cost, built.states, SolverConfig::default()).unwrap();
    let r = solver.solve(common::MAX_ITERATIONS).unwrap();
    (problem, r.max_error_ratio <= 1.0)
}

/// pick_glass alone: two keyframes (sensed, pick_glass) with pick_glass's tasks; the glass (the
/// intervened object) is an unknown there and the robot reaches it, the bottle (not held there)
/// stays where it was sensed; the solve meets every task. pour alone: the bottle, held there, is
/// free (it was carried there in the keyframes left out).
#[test]
fn a_keyframe_alone_keeps_its_tasks_and_frees_only_what_moves() {
    let lp = common::load("linear_pour");
    let index = |name: &str| lp.world.objects.iter().position(|o| o.name == name).unwrap();
    let (glass, bottle) = (index("glass"), index("bottle"));
    let (problem, feasible) = solved_alone(&lp, "pick_glass", glass);
    assert!(
        problem.layout.col(1, Body::Object(glass), 0).is_some(),
        "the glass is not free"
    );
    assert!(
        problem.layout.col(1, Body::Object(bottle), 0).is_none(),
        "the bottle (put down, not held) moves"
    );
    assert!(problem
        .blocks
        .iter()
        .any(|b| b.name.contains("robot_reach_glass")));
    assert!(feasible, "pick_glass alone is not solved within tolerance");
    let (problem, feasible) = solved_alone(&lp, "pour", glass);
    assert!(
        problem.layout.col(1, Body::Object(bottle), 0).is_some(),
        "the held bottle is fixed"
    );
    assert!(feasible, "pour alone is not solved within tolerance");
}
