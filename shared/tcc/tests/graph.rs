//! Keyframe graphs: linear sequences, trees, and every malformed graph rejected with a clear error.

use assist_tcc::graph::{GraphError, Keyframe, KeyframeGraph};

fn kf(name: &str, parent: Option<usize>, slice: u32, branch: u32) -> Keyframe {
    Keyframe {
        name: name.into(),
        parent,
        time_slice: slice,
        branch,
        probability: 1.0,
    }
}

#[test]
fn linear_sequence_has_one_branch() {
    let g = KeyframeGraph::linear(&["sensed", "pick_bottle", "pour", "place_bottle", "pick_glass"]).unwrap();
    assert_eq!(g.len(), 5);
    assert_eq!(g.branch_count(), 1);
    assert_eq!(g.parent(3), Some(2));
    assert!(g.is_ancestor_or_self(1, 4) && !g.is_ancestor_or_self(4, 1));
    assert!(g.same_time_slice_pairs().is_empty());
}

#[test]
fn tree_pairs_keyframes_of_the_same_time_slice_across_branches() {
    // sensed → (right power grasp → left pinch) | (left power grasp → right pinch)
    let g = KeyframeGraph::new(vec![
        kf("sensed", None, 0, 0),
        kf("right_power", Some(0), 1, 0),
        kf("left_power", Some(0), 1, 1),
        kf("left_pinch", Some(1), 2, 0),
        kf("right_pinch", Some(2), 2, 1),
    ])
    .unwrap();
    assert_eq!(g.branch_count(), 2);
    assert_eq!(g.children(0).collect::<Vec<_>>(), [1, 2]);
    assert_eq!(g.same_time_slice_pairs(), [(1, 2), (3, 4)]);
}

#[test]
fn malformed_graphs_are_rejected() {
    let e = KeyframeGraph::new(vec![kf("a", Some(0), 0, 0)]).unwrap_err();
    assert_eq!(e, GraphError::RootHasParent("a".into()));
    let e = KeyframeGraph::new(vec![kf("a", None, 0, 0), kf("b", None, 1, 0)]).unwrap_err();
    assert!(matches!(e, GraphError::SecondRoot { index: 1, .. }));
    let e = KeyframeGraph::new(vec![kf("a", None, 0, 0), kf("b", Some(7), 1, 0)]).unwrap_err();
    assert_eq!(
        e.to_string(),
        "keyframe \"b\" names parent 7, but there are only 2 keyframes"
    );
    let e = KeyframeGraph::new(vec![
        kf("a", None, 0, 0),
        kf("b", Some(2), 1, 0),
        kf("c", Some(1), 2, 0),
    ])
    .unwrap_err();
    assert!(matches!(e, GraphError::Cycle(_)), "{e}");
    let e = KeyframeGraph::new(vec![kf("a", None, 0, 0), kf("a", Some(0), 1, 0)]).unwrap_err();
    assert_eq!(e, GraphError::DuplicateName("a".into()));
    let mut bad = kf("b", Some(0), 1, 0);
    bad.probability = 0.0;
    assert!(matches!(
        KeyframeGraph::new(vec![kf("a", None, 0, 0), bad]),
        Err(GraphError::BadProbability { .. })
    ));
    assert_eq!(
        KeyframeGraph::linear(&["a"]).unwrap().id("zzz"),
        Err(GraphError::UnknownName("zzz".into()))
    );
}
