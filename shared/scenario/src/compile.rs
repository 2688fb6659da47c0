//! Compilation of a loaded scenario into a [`Problem`] (the rules are in the `build` module's
//! documentation), with the variants the study's methods need.

use assist_model::Pose;
use assist_tcc::graph::{KeyframeGraph, KeyframeId};
use assist_tcc::layout::UnknownMask;
use assist_tcc::problem::Problem;
use assist_tcc::rows::{RowBlock, RowKind};
use assist_tcc::site::Site;
use assist_tcc::state::KeyframeState;

use crate::build::{BuildOptions, Built, Scenario};
use crate::error::ScenarioError;
use crate::tasks::{LENGTH_TOLERANCE_M, ROTATION_TOLERANCE_RAD};

impl Scenario {
    /// Compiles the problem around the sensed state of keyframe 0.
    pub fn build(&self, sensed: &KeyframeState, opts: BuildOptions) -> Result<Built, ScenarioError> {
        self.build_with_poses(sensed, opts, &[])
    }

    /// As [`Self::build`], with the intervened objects of `poses` fixed (constants) at the given
    /// table-frame pose from their intervention keyframe on (the heuristic methods' second phase).
    pub fn build_with_poses(
        &self,
        sensed: &KeyframeState,
        opts: BuildOptions,
        poses: &[(usize, Pose)],
    ) -> Result<Built, ScenarioError> {
        let n = self.graph.len();
        let n_obj = self.world.objects.len();
        let parent = |k: KeyframeId| self.graph.parent(k).expect("only keyframe 0 is a root");
        let order = topological_order(&self.graph);
        let held = self.held();
        let iv_edge = |k: KeyframeId, o: usize| {
            opts.interventions && self.interventions.iter().any(|&(io, ik, _)| io == o && ik == k)
        };
        let mut selected = vec![vec![false; n_obj]; n];
        for &k in order.iter().skip(1) {
            let above = selected[parent(k)].clone();
            for (o, (sel, up)) in selected[k].iter_mut().zip(above).enumerate() {
                *sel = up || iv_edge(k, o);
            }
        }
        // Free across the edge for the robot: the intervention edge, and with `decoupled` every
        // edge after it (each keyframe its own copy of the object).
        let free = |k: KeyframeId, o: usize| iv_edge(k, o) || (opts.decoupled && selected[parent(k)][o]);
        // Carried (held in both keyframes) or moved by the robot; a pick or a release happens where
        // the object lies.
        let moved = |k: KeyframeId, o: usize| {
            (!held[parent(k)][o].is_empty() && !held[k][o].is_empty()) || free(k, o)
        };
        let given = |k: KeyframeId, o: usize| {
            poses
                .iter()
                .find(|(po, _)| *po == o)
                .filter(|_| iv_edge(k, o))
                .map(|(_, p)| *p)
        };
        let mut fixed = vec![vec![true; n_obj]; n];
        let mut value: Vec<Vec<Option<Pose>>> = vec![vec![None; n_obj]; n];
        for &k in order.iter().skip(1) {
            for o in 0..n_obj {
                if let Some(p) = given(k, o) {
                    value[k][o] = Some(p);
                } else {
                    fixed[k][o] = fixed[parent(k)][o] && !moved(k, o);
                    value[k][o] = value[parent(k)][o];
                }
            }
        }
        let sites = self.sites();
        let mut removed: Vec<Vec<bool>> = self.tasks.iter().map(|t| vec![false; t.len()]).collect();
        let mut blocks = Vec::new();
        for &k in order.iter().skip(1) {
            let p = parent(k);
            if opts.algorithm1 {
                for t in self.tasks[k].iter().filter(|t| t.chained) {
                    if t.objects.iter().any(|&o| free(k, o)) {
                        continue;
                    }
                    let Some(i) = self.tasks[p]
                        .iter()
                        .position(|tp| tp.chained && same_task(&tp.block, &t.block))
                    else {
                        continue;
                    };
                    removed[p][i] = true;
                    let implied = !t.human && t.objects.iter().all(|&o| !moved(k, o));
                    if !implied {
                        blocks.push(constancy(&t.block, k, p));
                    }
                }
            }
            for o in 0..n_obj {
                if fixed[k][o] {
                    continue;
                }
                let root = sites.object_frame(o, "", "object motion rule")?;
                if let Some(h) = held[k][o].iter().find(|h| held[p][o].contains(h)) {
                    let hand = self.grasp_site(k, o, *h)?;
                    blocks.push(rotation_constancy(
                        format!("{}_in_{}_hand", self.world.objects[o].name, h.prefix()),
                        root,
                        hand,
                        k,
                        p,
                    ));
                } else if !moved(k, o) {
                    blocks.extend(pose_constancy(&self.world.objects[o].name, root, k, p));
                }
            }
        }
        for (o, ks) in self.links.iter().filter(|_| !opts.decoupled) {
            let root = sites.object_frame(*o, "", "link")?;
            for w in ks.windows(2) {
                if !(fixed[w[0]][*o] && fixed[w[1]][*o]) {
                    blocks.extend(pose_constancy(
                        &format!("{}_link", self.world.objects[*o].name),
                        root,
                        w[1],
                        w[0],
                    ));
                }
            }
        }
        let mut robot_mask = vec![false; n];
        if opts.interventions {
            for &(o, k, arm) in &self.interventions {
                robot_mask[k] = true;
                blocks.extend(
                    crate::reach::robot_reach(&sites, k, &self.graph.keyframes()[k].name, o, arm)?
                        .into_iter()
                        .map(|t| t.block),
                );
            }
        }
        for &k in order.iter().skip(1) {
            for (i, t) in self.tasks[k].iter().enumerate() {
                if !removed[k][i] {
                    blocks.push(t.block.clone());
                }
            }
        }
        let human = &self.world.subject.model;
        let mask = UnknownMask {
            human: (0..n)
                .map(|k| {
                    human
                        .joints
                        .iter()
                        .map(|j| k > 0 && j.limits.lower < j.limits.upper)
                        .collect()
                })
                .collect(),
            robot: robot_mask,
            objects: fixed.iter().map(|f| f.iter().map(|x| !x).collect()).collect(),
            objects_selected: selected,
        };
        let problem = Problem::new(self.world.clone(), self.graph.clone(), blocks, &mask);
        let mut states = vec![sensed.clone(); n];
        for (k, st) in states.iter_mut().enumerate() {
            for (o, v) in value[k].iter().enumerate() {
                if let Some(p) = v {
                    st.objects[o] = *p;
                }
            }
        }
        Ok(Built {
            cost: self.cost_model(sensed)?,
            problem,
            states,
        })
    }
}

/// Keyframes with every parent before its children (breadth first from 0).
pub fn topological_order(graph: &KeyframeGraph) -> Vec<KeyframeId> {
    let mut order = vec![0];
    let mut i = 0;
    while i < order.len() {
        order.extend(graph.children(order[i]));
        i += 1;
    }
    order
}

/// Whether two blocks are the same task (kind and interval).
pub fn same_task(a: &RowBlock, b: &RowBlock) -> bool {
    a.kind == b.kind && a.lo == b.lo && a.hi == b.hi
}

/// The constancy `g(x_k) − g(x_p) = 0` of a task.
pub fn constancy(task: &RowBlock, k: KeyframeId, p: KeyframeId) -> RowBlock {
    let dims = task.kind.dims();
    RowBlock {
        name: format!("{} (constant from its parent)", task.name),
        kind: task.kind.clone(),
        keyframe: k,
        other: Some(p),
        lo: vec![0.0; dims],
        hi: vec![0.0; dims],
        weight: task.weight,
        tolerance: task.tolerance,
    }
}

fn rotation_constancy(name: String, a: Site, b: Site, k: KeyframeId, p: KeyframeId) -> RowBlock {
    RowBlock {
        name,
        kind: RowKind::RelativeRotation { a, b },
        keyframe: k,
        other: Some(p),
        lo: vec![0.0; 3],
        hi: vec![0.0; 3],
        weight: 1.0,
        tolerance: ROTATION_TOLERANCE_RAD,
    }
}

/// "Object `root` does not move between keyframes p and k": position and orientation constancy.
fn pose_constancy(name: &str, root: Site, k: KeyframeId, p: KeyframeId) -> [RowBlock; 2] {
    let w = Site::World;
    [
        RowBlock {
            name: format!("{name}_position_unchanged"),
            kind: RowKind::Position {
                a: root,
                b: w,
                frame: w,
                axes: [true; 3],
            },
            keyframe: k,
            other: Some(p),
            lo: vec![0.0; 3],
            hi: vec![0.0; 3],
            weight: 1.0,
            tolerance: LENGTH_TOLERANCE_M,
        },
        rotation_constancy(format!("{name}_orientation_unchanged"), root, w, k, p),
    ]
}
