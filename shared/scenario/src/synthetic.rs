//! Synthetic scenarios for the scaling benchmarks, generated from the linear pour: its four
//! post-sensing keyframes (pick bottle, pour, place bottle, pick glass) repeated along a longer
//! chain, or copied into several branches of a tree.

use crate::spec::{KeyframeSpec, LinkSpec, ScenarioSpec};

fn renamed(kf: &KeyframeSpec, suffix: &str, parent: &str, branch: u32, probability: f64) -> KeyframeSpec {
    KeyframeSpec {
        name: format!("{}_{suffix}", kf.name),
        parent: Some(parent.to_owned()),
        branch,
        probability,
        tasks: kf.tasks.clone(),
    }
}

/// A chain of `keyframes` keyframes (≥ 2): the sensed one, then the base scenario's keyframes after
/// it, cycled. The base's interventions apply to the first cycle only.
pub fn chain(base: &ScenarioSpec, keyframes: usize) -> ScenarioSpec {
    let cycle = &base.keyframes[1..];
    let mut spec = base.clone();
    spec.name = format!("{}_chain{keyframes}", base.name);
    spec.keyframes = vec![base.keyframes[0].clone()];
    for i in 0..keyframes.saturating_sub(1) {
        let parent = spec.keyframes.last().expect("the sensed keyframe").name.clone();
        spec.keyframes.push(renamed(
            &cycle[i % cycle.len()],
            &format!("c{}", i / cycle.len()),
            &parent,
            0,
            1.0,
        ));
    }
    for iv in &mut spec.interventions {
        iv.before = format!("{}_c0", iv.before);
    }
    spec.links.clear();
    spec.evaluate.clear();
    spec
}

/// A tree of `branches` equally likely copies of the base scenario's post-sensing chain, all
/// starting at the sensed keyframe. Every intervention happens in every branch, and the moved
/// object's pose is linked across the branches at the intervention keyframes (the robot acts
/// before the person chooses).
pub fn tree(base: &ScenarioSpec, branches: usize) -> ScenarioSpec {
    let chain = &base.keyframes[1..];
    let mut spec = base.clone();
    spec.name = format!("{}_tree{branches}", base.name);
    spec.keyframes = vec![base.keyframes[0].clone()];
    let p = 1.0 / branches as f64;
    for b in 0..branches {
        let mut parent = base.keyframes[0].name.clone();
        for kf in chain {
            let k = renamed(kf, &format!("b{b}"), &parent, b as u32, p);
            parent = k.name.clone();
            spec.keyframes.push(k);
        }
    }
    spec.interventions = base
        .interventions
        .iter()
        .flat_map(|iv| {
            (0..branches).map(move |b| {
                let mut iv = iv.clone();
                iv.before = format!("{}_b{b}", iv.before);
                iv
            })
        })
        .collect();
    spec.links = base
        .interventions
        .iter()
        .map(|iv| LinkSpec {
            object: iv.object.clone(),
            keyframes: (0..branches).map(|b| format!("{}_b{b}", iv.before)).collect(),
        })
        .collect();
    spec.evaluate.clear();
    spec
}
