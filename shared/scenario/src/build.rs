//! Loading a scenario and compiling it into a [`Problem`], an initial guess and a [`CostModel`].
//!
//! Object motion rules, per edge `p → k` and object `o`:
//! - held by the same hand in `p` and `k`: the object's orientation relative to that hand is constant
//!   (its position relative to the hand is constant through the chained grasp): a held bottle does
//!   not slide or turn in the hand;
//! - held in both, by different hands: free across the edge;
//! - picked up in `k` or released in `p`: constant across the edge (a pick happens where the object
//!   lies, a release where it was put down);
//! - the robot intervenes on `o` before `k`: free across the edge;
//! - otherwise the pose is constant across the edge (nobody moves it). An object whose pose is
//!   constant from keyframe 0 on is a constant, not an unknown.
//!
//! The paper's Algorithm 1: a chained task that stands in both `p` and `k` is removed from `p` and a
//! constancy `g(x_k) − g(x_p) = 0` is added (skipped when the object rule above already implies it).
//! No chain is made across an intervention edge of an object the task relates. A bounded constancy
//! (the scenario's `stand.shift_m`, `grasp.slip_m`) is `|g(x_k) − g(x_p)| ≤ bound` per row and keeps
//! the task in `p` (it only limits the change). The same-time-slice links: [`crate::links`].

use std::path::Path;

use assist_ergonomics::objectives::ErgonomicObjective;
use assist_ergonomics::reba_angles::PostureContext;
use assist_model::human::profile::Hand;
use assist_model::Pose;
use assist_tcc::cost::CostModel;
use assist_tcc::graph::{Keyframe, KeyframeGraph, KeyframeId};
use assist_tcc::problem::Problem;
use assist_tcc::site::Site;
use assist_tcc::state::KeyframeState;
use assist_world::{planar_pose, scenario_file, World};

use crate::error::ScenarioError;
use crate::links;
use crate::spec::{ScenarioSpec, TaskSpec};
use crate::tasks::{self, Sites, Task};
use crate::variant::VariantSpec;

/// A loaded scenario: the cell, the keyframe graph and the expanded tasks.
#[derive(Debug, Clone)]
pub struct Scenario {
    /// The file as parsed.
    pub spec: ScenarioSpec,
    /// The file's name, for messages.
    pub source_name: String,
    /// The cell: models, placements, the objects' measured (initial) poses, the table.
    pub world: World,
    /// Keyframes (time slice = depth).
    pub graph: KeyframeGraph,
    /// Expanded tasks per keyframe.
    pub tasks: Vec<Vec<Task>>,
    /// Interventions: (object, keyframe before which it holds, arm).
    pub interventions: Vec<(usize, KeyframeId, Hand)>,
    /// Cross-branch links: (object, keyframes).
    pub links: Vec<(usize, Vec<KeyframeId>)>,
    /// Keyframes the study evaluates.
    pub evaluated: Vec<KeyframeId>,
}

/// What to compile.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct BuildOptions {
    /// Include the robot interventions (false: the "no intervention" method).
    pub interventions: bool,
    /// Apply Algorithm 1 (false keeps every task in every keyframe and makes no chain constancy).
    pub algorithm1: bool,
    /// The heuristics' first phase ([`crate::alone`]): the problem is one keyframe alone after the
    /// sensed one, so an object held in it moves freely across the edge (it was carried there in
    /// the keyframes left out).
    pub alone: bool,
}

impl Default for BuildOptions {
    fn default() -> Self {
        Self {
            interventions: true,
            algorithm1: true,
            alone: false,
        }
    }
}

/// A compiled problem with its initial guess and cost.
#[derive(Debug, Clone)]
pub struct Built {
    /// The problem.
    pub problem: Problem,
    /// Initial guess (keyframe 0 = the sensed state).
    pub states: Vec<KeyframeState>,
    /// The secondary cost.
    pub cost: CostModel,
}

fn model_err(source_name: &str) -> impl Fn(assist_model::ModelError) -> ScenarioError + '_ {
    move |source| ScenarioError::Model {
        source_name: source_name.to_owned(),
        source,
    }
}

impl Scenario {
    /// Loads scenario `name` (see [`scenario_file`]) with the models of `calibration`.
    pub fn load_named(calibration: &Path, name: &str) -> Result<Self, ScenarioError> {
        Self::load(scenario_file(calibration, name), calibration)
    }

    /// Reads `path` (a scenario, or a variant of one: [`VariantSpec`]); model paths in it are
    /// relative to `calibration_dir`.
    pub fn load(path: impl AsRef<Path>, calibration_dir: impl AsRef<Path>) -> Result<Self, ScenarioError> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|source| ScenarioError::Io {
            path: path.display().to_string(),
            source,
        })?;
        let source_name = path.display().to_string();
        if !VariantSpec::is_variant(&text) {
            return Self::from_toml(&text, &source_name, calibration_dir.as_ref());
        }
        let parse = |text: &str, source_name: &str| ScenarioError::Parse {
            source_name: source_name.to_owned(),
            message: text.to_owned(),
        };
        let variant: VariantSpec = toml::from_str(&text).map_err(|e| parse(&e.to_string(), &source_name))?;
        let base_path = path.with_file_name(format!("{}.toml", variant.extends));
        let base_name = base_path.display().to_string();
        let base_text = std::fs::read_to_string(&base_path).map_err(|source| ScenarioError::Io {
            path: base_name.clone(),
            source,
        })?;
        if VariantSpec::is_variant(&base_text) {
            return Err(parse("a variant cannot extend another variant", &base_name));
        }
        let base = ScenarioSpec::from_toml(&base_text, &base_name)?;
        let spec = variant.apply(base, &source_name)?;
        Self::from_spec(spec, &source_name, calibration_dir.as_ref())
    }

    /// Parses and loads a scenario from TOML text.
    pub fn from_toml(text: &str, source_name: &str, calibration_dir: &Path) -> Result<Self, ScenarioError> {
        Self::from_spec(
            ScenarioSpec::from_toml(text, source_name)?,
            source_name,
            calibration_dir,
        )
    }

    /// Loads the models of a parsed (or generated) scenario and expands its tasks.
    pub fn from_spec(
        spec: ScenarioSpec,
        source_name: &str,
        calibration_dir: &Path,
    ) -> Result<Self, ScenarioError> {
        let world = World::from_spec(&spec.world, source_name, calibration_dir)?;
        Self::from_world(spec, source_name, world)
    }

    /// A scenario of `spec`'s keyframes and interventions in the loaded cell `world` (a changed
    /// copy of a scenario: [`crate::branches`]).
    pub fn from_world(spec: ScenarioSpec, source_name: &str, world: World) -> Result<Self, ScenarioError> {
        spec.belief.check().map_err(|problem| ScenarioError::Invalid {
            context: format!("scenario {source_name}"),
            problem,
        })?;
        let graph = build_graph(&spec, source_name)?;
        let sites = Sites::new(&world);
        let mut all_tasks = Vec::new();
        for (k, kf) in spec.keyframes.iter().enumerate() {
            all_tasks.push(tasks::expand(&sites, k, &kf.name, &kf.tasks)?);
        }
        let kf_id = |name: &str, context: &str| {
            graph.id(name).map_err(|_| ScenarioError::UnknownName {
                what: "keyframe",
                name: name.to_owned(),
                context: context.to_owned(),
            })
        };
        let mut interventions = Vec::new();
        for iv in &spec.interventions {
            let ctx = format!("intervention on \"{}\"", iv.object);
            let o = sites.object(&iv.object, &ctx)?;
            let k = kf_id(&iv.before, &ctx)?;
            if k == 0 {
                return Err(ScenarioError::Invalid {
                    context: ctx,
                    problem: "an intervention cannot happen before the sensed keyframe".into(),
                });
            }
            interventions.push((o, k, iv.arm));
        }
        let evaluated = if spec.evaluate.is_empty() {
            (1..graph.len()).collect()
        } else {
            spec.evaluate
                .iter()
                .map(|n| kf_id(n, "evaluate"))
                .collect::<Result<Vec<_>, _>>()?
        };
        let mut explicit = Vec::new();
        for l in &spec.links {
            let ctx = format!("link of \"{}\"", l.object);
            let o = sites.object(&l.object, &ctx)?;
            let ks = l
                .keyframes
                .iter()
                .map(|n| kf_id(n, &ctx))
                .collect::<Result<Vec<_>, _>>()?;
            explicit.push((o, ks));
        }
        let derived = links::derived_links(&graph, &interventions);
        let links = links::resolve_links(&graph, derived, &explicit, |o| world.objects[o].name.clone())?;
        Ok(Self {
            source_name: source_name.to_owned(),
            spec,
            world,
            graph,
            tasks: all_tasks,
            interventions,
            links,
            evaluated,
        })
    }

    /// Site resolution for this scenario.
    pub fn sites(&self) -> Sites<'_> {
        Sites::new(&self.world)
    }

    /// `count` base poses of the person around the nominal one, uniform within the scenario's
    /// sampling ranges, reproducible from `seed` (sample i is the same for any count > i).
    pub fn sampled_bases(&self, count: usize, seed: u64) -> Vec<Pose> {
        use rand::{Rng, SeedableRng};
        let h = &self.spec.world.human;
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        (0..count)
            .map(|_| {
                let mut p = h.base;
                p.xyz_m[0] += rng.random_range(-1.0..=1.0) * h.sample_position_m;
                p.xyz_m[1] += rng.random_range(-1.0..=1.0) * h.sample_position_m;
                p.yaw_deg += rng.random_range(-1.0..=1.0) * h.sample_yaw_deg;
                planar_pose(&p)
            })
            .collect()
    }

    /// How REBA scores this scenario's person (the study and the view alike): seated if the
    /// sensed keyframe seats them, the left arm supported when they use a cane.
    pub fn reba_context(&self) -> PostureContext {
        PostureContext {
            sitting: self.seated(),
            // A cane user leans on the cane with that arm.
            left_arm_supported: self.world.subject.profile.cane.is_some(),
            ..PostureContext::default()
        }
    }

    /// Whether the sensed keyframe's tasks seat the subject.
    pub fn seated(&self) -> bool {
        self.spec.keyframes[0]
            .tasks
            .iter()
            .any(|t| matches!(t, TaskSpec::Seat))
    }

    /// The cost: weights from the scenario, the sensed posture as the preferred one (the profile's
    /// preferred joints override it), branch probabilities as keyframe weights.
    pub fn cost_model(&self, sensed: &KeyframeState) -> Result<CostModel, ScenarioError> {
        let subject = &self.world.subject;
        let mut preferred = sensed.human_q.clone();
        for pj in &subject.profile.preferred_posture {
            let j = subject
                .model
                .joint_id(&pj.joint)
                .map_err(model_err(&self.source_name))?;
            preferred[j] = subject.preferred_q[j];
        }
        let ergonomic = ErgonomicObjective::new(subject, self.spec.hand_load_kg, self.spec.head_load_kg)
            .map_err(model_err(&self.source_name))?
            .with_preferred_posture(&preferred);
        let c = self.spec.cost;
        Ok(CostModel {
            w_motion: c.motion,
            w_ergonomic: c.ergonomic,
            w_barrier: c.barrier,
            ergonomic,
            keyframe_weight: self.keyframe_weights(),
        })
    }

    /// Each keyframe's weight in c₂: its probability (0 for keyframe 0, the measurement).
    pub fn keyframe_weights(&self) -> Vec<f64> {
        self.graph
            .keyframes()
            .iter()
            .enumerate()
            .map(|(k, kf)| if k == 0 { 0.0 } else { kf.probability })
            .collect()
    }

    /// The measured state of keyframe 0 with `human_q` as the sensed posture.
    pub fn measured_state(&self, human_q: Vec<f64>) -> KeyframeState {
        KeyframeState {
            human_q,
            robot_q: self.world.robot_home.clone(),
            objects: self.world.object_poses(),
        }
    }

    /// Hands holding each object per keyframe, from the grasp tasks.
    pub(crate) fn held(&self) -> Vec<Vec<Vec<Hand>>> {
        let n_obj = self.world.objects.len();
        self.spec
            .keyframes
            .iter()
            .map(|kf| {
                let mut h = vec![Vec::new(); n_obj];
                for t in &kf.tasks {
                    if let TaskSpec::Grasp { hand, object, .. } = t {
                        if let Some(o) = self.world.object_index(object) {
                            h[o].push(*hand);
                        }
                    }
                }
                h
            })
            .collect()
    }

    /// The hand frame of the grasp of object `o` by `hand` at keyframe `k`.
    pub(crate) fn grasp_site(&self, k: KeyframeId, o: usize, hand: Hand) -> Result<Site, ScenarioError> {
        let grip = self.spec.keyframes[k].tasks.iter().find_map(|t| match t {
            TaskSpec::Grasp {
                hand: h,
                object,
                grip,
                ..
            } if *h == hand && *object == self.world.objects[o].name => Some(*grip),
            _ => None,
        });
        let kind = match grip {
            Some(crate::spec::Grip::Pinch) => "pinch",
            _ => "power",
        };
        self.sites()
            .human(&format!("{}_{kind}_grasp", hand.prefix()), "held grasp")
    }
}

pub(crate) fn build_graph(spec: &ScenarioSpec, source_name: &str) -> Result<KeyframeGraph, ScenarioError> {
    let graph_err = |source| ScenarioError::Graph {
        source_name: source_name.to_owned(),
        source,
    };
    let mut kfs = Vec::new();
    for kf in &spec.keyframes {
        let parent = match &kf.parent {
            None => None,
            Some(p) => Some(spec.keyframes.iter().position(|k| &k.name == p).ok_or_else(|| {
                ScenarioError::UnknownName {
                    what: "keyframe",
                    name: p.clone(),
                    context: format!("parent of keyframe \"{}\" in {source_name}", kf.name),
                }
            })?),
        };
        kfs.push(Keyframe {
            name: kf.name.clone(),
            parent,
            time_slice: 0,
            branch: kf.branch,
            probability: kf.probability,
        });
    }
    let graph = KeyframeGraph::new(kfs.clone()).map_err(graph_err)?;
    for (k, kf) in kfs.iter_mut().enumerate() {
        let mut depth = 0;
        let mut cur = k;
        while let Some(p) = graph.parent(cur) {
            depth += 1;
            cur = p;
        }
        kf.time_slice = depth;
    }
    KeyframeGraph::new(kfs).map_err(graph_err)
}
