//! Issue 3 acceptance: every scenario reaches its primary tolerances (1 mm, 0.5°) for 10 seeded
//! base poses of the person, and the coupled solution's c₂ is never above the no-intervention one.

mod common;

use assist_scenario::BuildOptions;

fn check(name: &str) {
    let scn = common::load(name);
    eprintln!("{name}: sample, iterations, max error/tolerance, c2 coupled, c2 none");
    for i in 0..10 {
        let (_, coupled) = common::solve(&scn, i, BuildOptions::default());
        let (_, none) = common::solve(&scn, i, common::NO_INTERVENTION);
        eprintln!(
            "  {i}: {:4} {:4}  {:.2} {:.2}  {:.4} {:.4}",
            coupled.iteration,
            none.iteration,
            coupled.max_error_ratio,
            none.max_error_ratio,
            coupled.cost.ergonomic,
            none.cost.ergonomic
        );
        assert!(
            coupled.max_error_ratio <= 1.0,
            "{name} sample {i}: coupled not feasible: {coupled:?}"
        );
        assert!(
            none.max_error_ratio <= 1.0,
            "{name} sample {i}: no-intervention not feasible: {none:?}"
        );
        assert!(
            coupled.converged && none.converged,
            "{name} sample {i}: not converged"
        );
        assert!(
            coupled.cost.ergonomic <= none.cost.ergonomic,
            "{name} sample {i}: coupled c2 {} > no-intervention c2 {}",
            coupled.cost.ergonomic,
            none.cost.ergonomic
        );
    }
}

#[test]
fn linear_pour_is_feasible_and_the_intervention_helps() {
    check("linear_pour");
}

#[test]
fn tree_mug_is_feasible_and_the_intervention_helps() {
    check("tree_mug");
}

#[test]
fn divergent_tree_is_feasible_and_the_intervention_helps() {
    check("divergent_tree");
}

#[test]
fn milk_mug_is_feasible_and_the_intervention_helps() {
    check("milk_mug");
}

#[test]
fn linear_pour_live_is_feasible_and_the_intervention_helps() {
    check("linear_pour_live");
}
