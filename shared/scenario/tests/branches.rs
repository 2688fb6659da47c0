//! A tree's branches for the branch belief (issue 26): the first branching, a branch pruned away
//! with its keyframes, interventions and links, the branches weighted by a belief, and the
//! belief's targets from a solve.

mod common;

use assist_scenario::{BuildOptions, Method, MethodConfig};

#[test]
fn the_first_branching_and_each_keyframes_branch() {
    let scn = common::load("tree_pour");
    let br = scn.branching().expect("a tree");
    assert_eq!(br.at, 0);
    assert_eq!(scn.branch_names(&br), ["pick_right", "pick_left"]);
    let id = |n: &str| scn.graph.id(n).unwrap();
    assert_eq!(scn.branch_of(&br, id("pour_right")), Some(0));
    assert_eq!(scn.branch_of(&br, id("pour_left")), Some(1));
    assert_eq!(scn.branch_of(&br, 0), None);
    assert!(common::load("linear_pour").branching().is_none());
    let chain = common::load("linear_pour");
    assert!(chain.pruned(&[true]).unwrap_err().to_string().contains("chain"));
}

#[test]
fn pruning_removes_the_branch_its_interventions_and_its_links() {
    let scn = common::load("tree_pour");
    assert_eq!(scn.links.len(), 1, "the file links the glass across the pours");
    let right = scn.pruned(&[true, false]).unwrap();
    let names: Vec<&str> = right.graph.keyframes().iter().map(|k| k.name.as_str()).collect();
    assert_eq!(names, ["sensed", "pick_right", "pour_right"]);
    assert_eq!(right.interventions.len(), 1);
    assert!(right.links.is_empty(), "a link left with one keyframe is dropped");
    assert_eq!(right.spec.evaluate, ["pour_right"]);
    assert!(
        right.graph.keyframes()[1..].iter().all(|k| k.probability == 1.0),
        "one branch left is certain"
    );
    assert!(scn.pruned(&[false, false]).is_err());
    assert!(scn.pruned(&[true]).is_err());
    // The pruned problem is a relaxation of the tree's for its branch: no worse for it.
    let sensed = scn.sensed_state(&scn.world.t_table_pelvis).unwrap();
    let config = MethodConfig::default();
    let tree = scn.solve_method(&sensed, Method::Coupled, &config).unwrap();
    let alone = right
        .solve_method_from(&sensed, Method::Coupled, &config, &[&tree.solver.states()[..3]])
        .unwrap();
    assert!(alone.feasible);
    let w = &tree.solver.cost().ergonomic.weights;
    let c2 = |s: &assist_tcc::solver::TccSolver, ks: &[usize]| -> f64 {
        ks.iter().map(|&k| s.ergonomic_terms()[k].weighted(w)).sum()
    };
    assert!(c2(&alone.solver, &[1, 2]) <= c2(&tree.solver, &[1, 2]) + 1e-9);
}

#[test]
fn weights_follow_the_belief_and_must_be_probabilities() {
    let scn = common::load("tree_mug");
    let w = scn.weighted(&[0.8, 0.2]).unwrap();
    let sensed = scn.sensed_state(&scn.world.t_table_pelvis).unwrap();
    let cost = w.build(&sensed, BuildOptions::default()).unwrap().cost;
    let by_name = |n: &str| cost.keyframe_weight[w.graph.id(n).unwrap()];
    assert_eq!(by_name("sensed"), 0.0);
    assert!((by_name("power_right") - 0.8).abs() < 1e-12);
    assert!((by_name("handover_to_left") - 0.8).abs() < 1e-12);
    assert!((by_name("power_left") - 0.2).abs() < 1e-12);
    assert!((by_name("handover_to_right") - 0.2).abs() < 1e-12);
    assert_eq!(w.links, scn.links, "weighting keeps the links");
    for bad in [vec![0.5], vec![1.0, 0.0], vec![f64::NAN, 0.5]] {
        assert!(scn.weighted(&bad).is_err(), "{bad:?}");
    }
}

/// Re-weighting a solver in place (the daemon's re-weight) gives the cost of a solver built from
/// the weighted scenario (the same value at the same states), keeps its damping (so its
/// iterations differ from a fresh solve's) and converges again from its solution.
#[test]
fn weights_set_in_place_give_the_weighted_scenarios_cost() {
    let scn = common::load("tree_mug");
    let sensed = scn.sensed_state(&scn.world.t_table_pelvis).unwrap();
    let mut tree = scn
        .solve_method(&sensed, Method::Coupled, &MethodConfig::default())
        .unwrap()
        .solver;
    let w = scn.weighted(&[0.8, 0.2]).unwrap();
    let built = w.build(&sensed, BuildOptions::default()).unwrap();
    let rebuilt = assist_tcc::solver::TccSolver::new(
        built.problem,
        built.cost,
        tree.states().to_vec(),
        tree.model.config,
    )
    .unwrap();
    let shared = tree.model.clone();
    tree.set_keyframe_weights(&w.keyframe_weights()).unwrap();
    assert_eq!(
        shared.cost.keyframe_weight,
        scn.keyframe_weights(),
        "a shared model was changed"
    );
    assert_eq!(tree.cost().keyframe_weight, rebuilt.cost().keyframe_weight);
    assert_eq!(tree.report().cost.total, rebuilt.report().cost.total);
    assert!(!tree.report().converged, "the convergence test was not restarted");
    let start = tree.report().cost.total;
    let r = tree.solve(600).unwrap();
    assert!(r.converged && r.max_error_ratio <= 1.0, "{r:?}");
    assert!(r.cost.total <= start, "{} after {start}", r.cost.total);
    let bad = [vec![0.5; 2], vec![f64::NAN; 5], vec![-1.0; 5]];
    for b in bad {
        assert!(tree.set_keyframe_weights(&b).is_err(), "{b:?}");
    }
}

#[test]
fn the_beliefs_targets_are_where_each_branch_puts_the_hands() {
    let scn = common::load("tree_pour");
    let sensed = scn.sensed_state(&scn.world.t_table_pelvis).unwrap();
    let tree = scn
        .solve_method(&sensed, Method::Coupled, &MethodConfig::default())
        .unwrap();
    let (belief, features) = scn.branch_belief(tree.solver.states()).unwrap();
    assert_eq!((belief.branches(), features.len()), (2, 6));
    // At rest, then the right hand 0.2 m of the way to its target: branch 0 gains.
    let model = &scn.world.subject.model;
    let mut md = assist_model::Data::new(model);
    let mut rest = vec![0.0; 6];
    features
        .values(model, &mut md, &tree.solver.states()[0].human_q, &mut rest)
        .unwrap();
    let mut right = vec![0.0; 6];
    features
        .values(model, &mut md, &tree.solver.states()[1].human_q, &mut right)
        .unwrap();
    let mut data = belief.data(&[0.5, 0.5]).unwrap();
    for i in 0..30 {
        let s = (i as f64 / 29.0) * 0.5;
        let f: Vec<f64> = rest.iter().zip(&right).map(|(a, b)| a + s * (b - a)).collect();
        belief.observe(&mut data, i as f64 / 30.0, &f);
    }
    assert!(data.belief()[0] > 0.9, "{:?}", data.belief());
    assert!(scn.branch_belief(&tree.solver.states()[..2]).is_err());
}

/// A tree that branches after a common keyframe: the person's first motion goes to that keyframe,
/// not towards a branch, so the belief (which weighs the motion from the sensed posture) is
/// refused with the reason.
#[test]
fn a_branching_after_the_sensed_keyframe_has_no_belief() {
    let calibration = common::calibration();
    let text = std::fs::read_to_string(calibration.join("scenarios/tree_pour.toml")).unwrap();
    // pick_left after pick_right (the pours are then in different time slices: no link).
    let late = text
        .replacen(
            "name = \"pick_left\"\nparent = \"sensed\"",
            "name = \"pick_left\"\nparent = \"pick_right\"",
            1,
        )
        .replacen(
            "[[link]]\nobject = \"glass\"\nkeyframes = [\"pour_right\", \"pour_left\"]",
            "",
            1,
        );
    assert_ne!(late, text);
    let dir = std::env::temp_dir().join(format!("assist-late-branching-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("late_branching.toml");
    std::fs::write(&path, late).unwrap();
    let scn = assist_scenario::Scenario::load(&path, &calibration);
    std::fs::remove_dir_all(&dir).unwrap();
    let scn = scn.unwrap();
    let br = scn.branching().expect("a tree");
    assert_eq!(scn.graph.keyframes()[br.at].name, "pick_right");
    let sensed = scn.sensed_state(&scn.world.t_table_pelvis).unwrap();
    let states = scn.build(&sensed, BuildOptions::default()).unwrap().states;
    let err = scn.branch_belief(&states).unwrap_err().to_string();
    assert!(
        err.contains("pick_right") && err.contains("after the sensed"),
        "{err}"
    );
}

/// The daemon's start for a prior's weights on `tree_mug` (a regression check of these basins):
/// the hedge solved as the daemon does at load (600 iterations from the built states); the
/// weighted problem (0.8 / 0.2) solved from the built states (the daemon's path before
/// [`assist_scenario::Scenario::weighted_start`]), from the hedge, and from the weighted start.
#[test]
fn the_weighted_start_reaches_a_better_basin() {
    use assist_tcc::solver::{SolverConfig, TccSolver};
    let scn = common::load("tree_mug");
    let sensed = scn.sensed_state(&scn.world.t_table_pelvis).unwrap();
    let b = scn.build(&sensed, BuildOptions::default()).unwrap();
    let built = b.states.clone();
    let mut hedged = TccSolver::new(b.problem, b.cost, b.states, SolverConfig::default()).unwrap();
    hedged.solve(600).unwrap();
    let c2_at = |belief: &[f64], states: Vec<_>| {
        let weights = scn.weighted(belief).unwrap().keyframe_weights();
        let mut s = TccSolver::from_model(hedged.model.clone(), states).unwrap();
        s.set_keyframe_weights(&weights).unwrap();
        let r = s.solve(600).unwrap();
        assert!(r.converged && r.max_error_ratio <= 1.0, "{r:?}");
        r.cost.ergonomic
    };
    let belief = [0.8, 0.2];
    let from_built = c2_at(&belief, built);
    let from_hedge = c2_at(&belief, hedged.states().to_vec());
    let t0 = std::time::Instant::now();
    let found = scn.weighted_start(&sensed, &hedged, &belief, 600).unwrap();
    println!(
        "weighted_start: {:.1} ms, {found:?}",
        t0.elapsed().as_secs_f64() * 1e3
    );
    assert!(found.failed.is_empty() && found.candidate.is_some());
    let from_start = c2_at(&belief, found.states);
    println!("weighted c₂: {from_built} from the built states, {from_hedge} from the hedge, {from_start} from the weighted start");
    // The daemon's path before: 2.61 against 2.08 (the built states' basin).
    assert!(from_start < from_built - 0.1, "{from_start} against {from_built}");
    assert!(
        from_start <= from_hedge * (1.0 + 1e-6),
        "{from_start} against {from_hedge}"
    );
    // At the hedge's own weights the hedge is a candidate: nothing worse than it comes back.
    let hedge_weights = [0.5, 0.5];
    let same = scn.weighted_start(&sensed, &hedged, &hedge_weights, 600).unwrap();
    let (same, own) = (
        c2_at(&hedge_weights, same.states),
        c2_at(&hedge_weights, hedged.states().to_vec()),
    );
    assert!(same <= own + 1e-6 * own, "{same} against {own}");
}

/// The daemon's hedge at load ([`assist_scenario::Scenario::hedge`]: the multistart, settled)
/// against one solve from the built states (the daemon's start before) on `tree_mug`, with the
/// file's probabilities: a lower c₂ (a regression check of these basins).
#[test]
fn the_hedge_is_below_one_solve_from_the_built_states() {
    use assist_scenario::MethodConfig;
    use assist_tcc::solver::{SolverConfig, TccSolver};
    let scn = common::load("tree_mug");
    let sensed = scn.sensed_state(&scn.world.t_table_pelvis).unwrap();
    let config = MethodConfig::default();
    let b = scn.build(&sensed, BuildOptions::default()).unwrap();
    let mut one = TccSolver::new(b.problem, b.cost, b.states, SolverConfig::default()).unwrap();
    let r = one.solve(config.max_iterations).unwrap();
    let hedge = scn.hedge(&sensed, &config).unwrap();
    let h = hedge.report();
    println!(
        "c₂ {} from one start, {} the hedge",
        r.cost.ergonomic, h.cost.ergonomic
    );
    assert!(h.max_error_ratio <= 1.0);
    assert!(
        h.cost.ergonomic < r.cost.ergonomic - 0.05,
        "{} against {}",
        h.cost.ergonomic,
        r.cost.ergonomic
    );
}
