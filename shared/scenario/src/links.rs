//! Same-time-slice links across branches: where one pose of an object stands for several
//! keyframes of different branches (the paper's cross-branch constancy).
//!
//! Derived from the graph: the robot moves object `o` before several children of one keyframe
//! (interventions on `o` before keyframes with the same parent, a branching). The robot acts while
//! the person leaves the branching keyframe, before it is known which child follows, so `o`'s
//! pose after the intervention is one value in all of them. An intervention after the branching
//! (before keyframes whose parents differ) is specific to its branch: no link.
//!
//! Override: `[[link]]` entries of an object replace what is derived for it (a `[[link]]` with
//! `keyframes = []` leaves the object unlinked: the paper's divergent tree). Every link names at
//! least two keyframes of one time slice (so of different branches).

use std::collections::BTreeMap;

use assist_model::human::profile::Hand;
use assist_tcc::graph::{KeyframeGraph, KeyframeId};

use crate::error::ScenarioError;

/// A link: the object and the keyframes (ascending) in which its pose is one value.
pub type Link = (usize, Vec<KeyframeId>);

/// The links the interventions `(object, before keyframe, arm)` imply in `graph`, in the order of
/// their first intervention.
pub fn derived_links(graph: &KeyframeGraph, interventions: &[(usize, KeyframeId, Hand)]) -> Vec<Link> {
    let mut groups: BTreeMap<(usize, Option<KeyframeId>), (usize, Vec<KeyframeId>)> = BTreeMap::new();
    for (order, &(o, k, _)) in interventions.iter().enumerate() {
        let parent = graph.keyframes()[k].parent;
        let group = groups.entry((o, parent)).or_insert((order, Vec::new()));
        if !group.1.contains(&k) {
            group.1.push(k);
        }
    }
    let mut links: Vec<(usize, Link)> = groups
        .into_iter()
        .filter(|(_, (_, ks))| ks.len() >= 2)
        .map(|((o, _), (order, mut ks))| {
            ks.sort_unstable();
            (order, (o, ks))
        })
        .collect();
    links.sort_by_key(|(order, _)| *order);
    links.into_iter().map(|(_, l)| l).collect()
}

/// The links of the scenario: `derived`, with those of every object that `explicit` names
/// replaced by its entries (empty ones dropped). Each explicit link is checked against `graph`;
/// `object_name` names objects in errors.
pub fn resolve_links(
    graph: &KeyframeGraph,
    derived: Vec<Link>,
    explicit: &[Link],
    object_name: impl Fn(usize) -> String,
) -> Result<Vec<Link>, ScenarioError> {
    for (o, ks) in explicit {
        check_link(graph, ks).map_err(|problem| ScenarioError::Invalid {
            context: format!("link of \"{}\"", object_name(*o)),
            problem,
        })?;
    }
    let overridden = |o: usize| explicit.iter().any(|(x, _)| *x == o);
    Ok(derived
        .into_iter()
        .filter(|(o, _)| !overridden(*o))
        .chain(explicit.iter().filter(|(_, ks)| !ks.is_empty()).cloned())
        .collect())
}

/// None or at least two keyframes, all distinct, of one time slice (so on different branches: an
/// ancestor is in an earlier slice).
fn check_link(graph: &KeyframeGraph, ks: &[KeyframeId]) -> Result<(), String> {
    if ks.len() == 1 {
        return Err("a link needs at least two keyframes (or none, to unlink the object)".into());
    }
    let kfs = graph.keyframes();
    for (i, &a) in ks.iter().enumerate() {
        for &b in &ks[i + 1..] {
            let (na, nb) = (&kfs[a].name, &kfs[b].name);
            if a == b {
                return Err(format!("keyframe \"{na}\" is named twice"));
            }
            if kfs[a].time_slice != kfs[b].time_slice {
                return Err(format!("\"{na}\" and \"{nb}\" are not in one time slice"));
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use assist_tcc::graph::Keyframe;

    /// sensed → {a0, a1}; a0 → b0; a1 → b1 (two branches from the sensed keyframe).
    fn two_branches() -> KeyframeGraph {
        let kf = |name: &str, parent: Option<usize>, slice: u32, branch: u32, p: f64| Keyframe {
            name: name.into(),
            parent,
            time_slice: slice,
            branch,
            probability: p,
        };
        KeyframeGraph::new(vec![
            kf("sensed", None, 0, 0, 1.0),
            kf("a0", Some(0), 1, 0, 0.5),
            kf("a1", Some(0), 1, 1, 0.5),
            kf("b0", Some(1), 2, 0, 0.5),
            kf("b1", Some(2), 2, 1, 0.5),
        ])
        .unwrap()
    }

    /// Interventions on one object before both children of the branching are linked; those after
    /// it (before b0, b1: different parents) and a lone one are not; another object's are apart.
    #[test]
    fn an_intervention_before_a_branching_links_the_branches() {
        let g = two_branches();
        let r = Hand::Right;
        let ivs = [(0, 3, r), (1, 1, r), (0, 4, r), (1, 2, r), (2, 1, r)];
        assert_eq!(derived_links(&g, &ivs), [(1, vec![1, 2])]);
        assert!(derived_links(&g, &[(0, 1, r)]).is_empty());
    }

    /// An explicit link replaces the derived one of its object, an empty one unlinks it, and a
    /// link along one branch or across time slices, of one keyframe or of a keyframe twice is
    /// refused.
    #[test]
    fn explicit_links_override_and_are_checked() {
        let g = two_branches();
        let name = |o: usize| format!("object {o}");
        let derived = vec![(1, vec![1, 2])];
        assert_eq!(resolve_links(&g, derived.clone(), &[], name).unwrap(), derived);
        let unlinked = resolve_links(&g, derived.clone(), &[(1, vec![])], name).unwrap();
        assert!(unlinked.is_empty());
        let moved = resolve_links(&g, derived.clone(), &[(1, vec![3, 4]), (0, vec![1, 2])], name).unwrap();
        assert_eq!(moved, [(1, vec![3, 4]), (0, vec![1, 2])]);
        for (bad, why) in [
            (vec![1, 3], "not in one time slice"),
            (vec![1, 4], "not in one time slice"),
            (vec![2], "at least two keyframes"),
            (vec![1, 1], "named twice"),
        ] {
            let e = resolve_links(&g, derived.clone(), &[(1, bad.clone())], name)
                .unwrap_err()
                .to_string();
            assert!(e.contains(why) && e.contains("object 1"), "{bad:?}: {e}");
        }
    }
}
