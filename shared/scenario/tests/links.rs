//! The same-time-slice links derived from the graph (issue 22 item 2): on tree_mug the rule gives
//! the link its file writes by hand; the divergent tree unlinks it on purpose; the linear
//! scenarios have none.

mod common;

use assist_scenario::links::derived_links;
use assist_scenario::Scenario;

/// The scenario `name` as its file says, with its `[[link]]` entries removed.
fn without_links(name: &str) -> Scenario {
    let mut spec = common::load(name).spec;
    spec.links.clear();
    Scenario::from_spec(spec, name, &common::calibration()).unwrap()
}

#[test]
fn the_derived_links_are_the_hand_written_ones_on_tree_mug() {
    let written = common::load("tree_mug");
    let derived = without_links("tree_mug");
    assert_eq!(written.links.len(), 1, "{:?}", written.links);
    assert_eq!(derived.links, written.links);
    let g = &derived.graph;
    let names: Vec<&str> = derived.links[0]
        .1
        .iter()
        .map(|&k| g.keyframes()[k].name.as_str())
        .collect();
    assert_eq!(names, ["power_right", "power_left"]);
    assert_eq!(derived_links(g, &derived.interventions), derived.links);
}

#[test]
fn the_divergent_tree_stays_unlinked_and_linear_scenarios_have_no_links() {
    assert!(common::load("divergent_tree").links.is_empty());
    assert_eq!(
        without_links("divergent_tree").links.len(),
        1,
        "the rule would link it"
    );
    for name in ["linear_pour", "linear_pour_live", "milk_mug"] {
        assert!(without_links(name).links.is_empty(), "{name}");
        assert!(common::load(name).links.is_empty(), "{name}");
    }
}
