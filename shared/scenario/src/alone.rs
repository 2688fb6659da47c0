//! One keyframe alone: the paper's heuristics "optimize the configuration of each keyframe
//! separately without considering transitions". Keyframe `k` of a scenario becomes the only
//! keyframe after the sensed one, with its own tasks: the person's support chained to the sensed
//! keyframe (Algorithm 1 across the one edge), the objects held in `k` free (they were carried
//! there in the keyframes left out), every other object where it was sensed, and the robot's
//! interventions on the objects whose post-intervention pose `k` has.

use assist_model::human::profile::Hand;
use assist_tcc::graph::KeyframeId;

use crate::build::{build_graph, Scenario};
use crate::error::ScenarioError;
use crate::spec::InterventionSpec;
use crate::tasks;

impl Scenario {
    /// Keyframe `k` (≥ 1) alone after the sensed keyframe (see the module), with the
    /// interventions of the objects `objects` (each before it, by the arm of its first
    /// intervention in this scenario).
    pub fn keyframe_alone(&self, k: KeyframeId, objects: &[usize]) -> Result<Scenario, ScenarioError> {
        let mut spec = self.spec.clone();
        let sensed = spec.keyframes[0].clone();
        let mut kf = spec.keyframes[k].clone();
        kf.parent = Some(sensed.name.clone());
        kf.branch = 0;
        kf.probability = 1.0;
        let mut interventions: Vec<(usize, KeyframeId, Hand)> = Vec::new();
        for &(o, _, arm) in &self.interventions {
            if objects.contains(&o) && !interventions.iter().any(|iv| iv.0 == o) {
                interventions.push((o, 1, arm));
            }
        }
        spec.interventions = interventions
            .iter()
            .map(|&(o, _, arm)| InterventionSpec {
                object: self.world.objects[o].name.clone(),
                before: kf.name.clone(),
                arm,
            })
            .collect();
        spec.keyframes = vec![sensed, kf];
        spec.links.clear();
        spec.evaluate.clear();
        let source_name = format!(
            "{} (keyframe \"{}\" alone)",
            self.source_name, spec.keyframes[1].name
        );
        let graph = build_graph(&spec, &source_name)?;
        let sites = self.sites();
        let alone = &spec.keyframes[1];
        let tasks = vec![
            self.tasks[0].clone(),
            tasks::expand(&sites, 1, &alone.name, &alone.tasks)?,
        ];
        Ok(Scenario {
            spec,
            source_name,
            world: self.world.clone(),
            graph,
            tasks,
            interventions,
            links: Vec::new(),
            evaluated: vec![1],
        })
    }

    /// Whether keyframe `k`'s tasks determine object `o`'s place: a task ties it, within a
    /// two-sided interval, to the person (a grasp of it) or to an object the person holds there
    /// (a pour into it). Tasks that only keep it somewhere on the table, apart from others or clear
    /// of the person (one-sided) leave its place free: such a keyframe's copy is carried along,
    /// not determined.
    pub fn determines(&self, k: KeyframeId, o: usize) -> bool {
        let held = self.held();
        self.tasks[k].iter().any(|t| {
            let bounded = t
                .block
                .lo
                .iter()
                .zip(&t.block.hi)
                .any(|(l, h)| l.is_finite() && h.is_finite());
            let to_held = t.objects.iter().any(|&x| x != o && !held[k][x].is_empty());
            t.objects.contains(&o) && bounded && (t.human || to_held)
        })
    }
}
