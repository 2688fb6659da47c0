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
        let rules = EdgeRules::new(self, opts, poses);
        let order = topological_order(&self.graph);
        let mut removed: Vec<Vec<bool>> = self.tasks.iter().map(|t| vec![false; t.len()]).collect();
        let mut blocks = Vec::new();
        for &k in order.iter().skip(1) {
            self.chain_edge(&rules, k, &mut removed, &mut blocks)?;
        }
        self.link_blocks(&rules, &mut blocks)?;
        let robot_mask = self.reach_blocks(opts, &mut blocks)?;
        for &k in order.iter().skip(1) {
            for (i, t) in self.tasks[k].iter().enumerate() {
                if !removed[k][i] {
                    blocks.push(t.block.clone());
                }
            }
        }
        let mask = self.unknown_mask(&rules, robot_mask);
        let problem = Problem::new(self.world.clone(), self.graph.clone(), blocks, &mask);
        let mut states = vec![sensed.clone(); self.graph.len()];
        for (k, st) in states.iter_mut().enumerate() {
            for (o, v) in rules.value[k].iter().enumerate() {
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

    /// The blocks of edge `parent(k) → k`: Algorithm 1's constancies of chained tasks standing in
    /// both keyframes (the parent's copy marked `removed`), and the object motion rules.
    fn chain_edge(
        &self,
        rules: &EdgeRules,
        k: KeyframeId,
        removed: &mut [Vec<bool>],
        blocks: &mut Vec<RowBlock>,
    ) -> Result<(), ScenarioError> {
        let p = rules.parent(k);
        if rules.opts.algorithm1 {
            for t in self.tasks[k].iter().filter(|t| t.chained) {
                if t.objects.iter().any(|&o| rules.free(k, o)) {
                    continue;
                }
                let Some(i) = self.tasks[p]
                    .iter()
                    .position(|tp| tp.chained && same_task(&tp.block, &t.block))
                else {
                    continue;
                };
                // A bounded constancy only limits the change: the parent keeps its task.
                removed[p][i] = t.constancy_bound == 0.0;
                let implied = !t.human && t.objects.iter().all(|&o| !rules.moved(k, o));
                if !implied {
                    blocks.push(bounded_constancy(&t.block, k, p, t.constancy_bound));
                }
            }
        }
        let sites = self.sites();
        for o in 0..self.world.objects.len() {
            if rules.fixed[k][o] {
                continue;
            }
            let root = sites.object_frame(o, "", "object motion rule")?;
            if let Some(h) = rules.held[k][o].iter().find(|h| rules.held[p][o].contains(h)) {
                let hand = self.grasp_site(k, o, *h)?;
                blocks.push(rotation_constancy(
                    format!("{}_in_{}_hand", self.world.objects[o].name, h.prefix()),
                    root,
                    hand,
                    k,
                    p,
                ));
            } else if !rules.moved(k, o) {
                blocks.extend(pose_constancy(&self.world.objects[o].name, root, k, p));
            }
        }
        Ok(())
    }

    /// The same-time-slice links across branches: one pose of the object in the linked keyframes
    /// (none where the pose is a constant in both).
    fn link_blocks(&self, rules: &EdgeRules, blocks: &mut Vec<RowBlock>) -> Result<(), ScenarioError> {
        let sites = self.sites();
        for (o, ks) in &self.links {
            let root = sites.object_frame(*o, "", "link")?;
            for w in ks.windows(2) {
                if !(rules.fixed[w[0]][*o] && rules.fixed[w[1]][*o]) {
                    blocks.extend(pose_constancy(
                        &format!("{}_link", self.world.objects[*o].name),
                        root,
                        w[1],
                        w[0],
                    ));
                }
            }
        }
        Ok(())
    }

    /// The robot's reach of each intervened object at its intervention keyframe (with
    /// interventions); returns which keyframes have the robot's joints as unknowns.
    fn reach_blocks(
        &self,
        opts: BuildOptions,
        blocks: &mut Vec<RowBlock>,
    ) -> Result<Vec<bool>, ScenarioError> {
        let mut robot_mask = vec![false; self.graph.len()];
        if opts.interventions {
            let sites = self.sites();
            for &(o, k, arm) in &self.interventions {
                robot_mask[k] = true;
                blocks.extend(
                    crate::reach::robot_reach(&sites, k, &self.graph.keyframes()[k].name, o, arm)?
                        .into_iter()
                        .map(|t| t.block),
                );
            }
        }
        Ok(robot_mask)
    }

    /// The unknowns: the human joints with a range in every keyframe after the sensed one, the
    /// robot where it intervenes, the objects' poses that are not constants.
    fn unknown_mask(&self, rules: &EdgeRules, robot: Vec<bool>) -> UnknownMask {
        let human = &self.world.subject.model;
        UnknownMask {
            human: (0..self.graph.len())
                .map(|k| {
                    human
                        .joints
                        .iter()
                        .map(|j| k > 0 && j.limits.lower < j.limits.upper)
                        .collect()
                })
                .collect(),
            robot,
            objects: rules
                .fixed
                .iter()
                .map(|f| f.iter().map(|x| !x).collect())
                .collect(),
            objects_selected: rules.selected.clone(),
        }
    }
}

/// What happens to each object across each edge `parent(k) → k` (the rules of the `build`
/// module's documentation), per keyframe and object.
struct EdgeRules<'a> {
    scn: &'a Scenario,
    opts: BuildOptions,
    /// Hands holding each object per keyframe, from the grasp tasks.
    held: Vec<Vec<Vec<assist_model::human::profile::Hand>>>,
    /// The object has been intervened on at or before the keyframe (the secondary cost may move
    /// it there).
    selected: Vec<Vec<bool>>,
    /// The object's pose is a constant (no unknown) in the keyframe.
    fixed: Vec<Vec<bool>>,
    /// The object's given pose in the keyframe, if any (`poses` of the heuristics' second phase).
    value: Vec<Vec<Option<Pose>>>,
}

impl<'a> EdgeRules<'a> {
    fn new(scn: &'a Scenario, opts: BuildOptions, poses: &[(usize, Pose)]) -> Self {
        let (n, n_obj) = (scn.graph.len(), scn.world.objects.len());
        let order = topological_order(&scn.graph);
        let mut rules = Self {
            scn,
            opts,
            held: scn.held(),
            selected: vec![vec![false; n_obj]; n],
            fixed: vec![vec![true; n_obj]; n],
            value: vec![vec![None; n_obj]; n],
        };
        for &k in order.iter().skip(1) {
            let above = rules.selected[rules.parent(k)].clone();
            for (o, up) in above.into_iter().enumerate() {
                rules.selected[k][o] = up || rules.iv_edge(k, o);
            }
        }
        let given = |k: KeyframeId, o: usize| {
            poses
                .iter()
                .find(|(po, _)| *po == o)
                .filter(|_| rules.iv_edge(k, o))
                .map(|(_, p)| *p)
        };
        let mut fixed = rules.fixed.clone();
        let mut value = rules.value.clone();
        for &k in order.iter().skip(1) {
            let p = rules.parent(k);
            for o in 0..n_obj {
                if let Some(pose) = given(k, o) {
                    value[k][o] = Some(pose);
                } else {
                    fixed[k][o] = fixed[p][o] && !rules.moved(k, o);
                    value[k][o] = value[p][o];
                }
            }
        }
        rules.fixed = fixed;
        rules.value = value;
        rules
    }

    fn parent(&self, k: KeyframeId) -> KeyframeId {
        self.scn.graph.parent(k).expect("only keyframe 0 is a root")
    }

    /// The robot intervenes on object `o` before keyframe `k` (with interventions).
    fn iv_edge(&self, k: KeyframeId, o: usize) -> bool {
        self.opts.interventions
            && self
                .scn
                .interventions
                .iter()
                .any(|&(io, ik, _)| io == o && ik == k)
    }

    /// Free across the edge for the robot: the intervention edge.
    fn free(&self, k: KeyframeId, o: usize) -> bool {
        self.iv_edge(k, o)
    }

    /// Carried (held in both keyframes) or moved by the robot; a pick or a release happens where
    /// the object lies. In a keyframe solved alone ([`BuildOptions::alone`]) an object held in it
    /// was carried there: it moves.
    fn moved(&self, k: KeyframeId, o: usize) -> bool {
        let p = self.parent(k);
        let held_k = !self.held[k][o].is_empty();
        (held_k && (self.opts.alone || !self.held[p][o].is_empty())) || self.free(k, o)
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
    bounded_constancy(task, k, p, 0.0)
}

/// Algorithm 1's constancy of `task` with the change `g(x_k) − g(x_p)` of each row within
/// `±bound` (the rows' unit; 0: [`constancy`]).
pub fn bounded_constancy(task: &RowBlock, k: KeyframeId, p: KeyframeId, bound: f64) -> RowBlock {
    let dims = task.kind.dims();
    let name = if bound == 0.0 {
        format!("{} (constant from its parent)", task.name)
    } else {
        format!("{} (within ±{bound} of its parent)", task.name)
    };
    RowBlock {
        name,
        kind: task.kind.clone(),
        keyframe: k,
        other: Some(p),
        // 0 exactly, not −0: the equality of every scenario without bounds stays bit for bit.
        lo: vec![if bound == 0.0 { 0.0 } else { -bound }; dims],
        hi: vec![bound; dims],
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
