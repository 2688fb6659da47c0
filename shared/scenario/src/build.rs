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
//! No chain is made across an intervention edge of an object the task relates.

use std::path::{Path, PathBuf};

use assist_ergonomics::objectives::ErgonomicObjective;
use assist_model::human::profile::{load_subject, Hand};
use assist_model::{load_urdf_file, Pose, RootJoint};
use assist_tcc::cost::CostModel;
use assist_tcc::graph::{Keyframe, KeyframeGraph, KeyframeId};
use assist_tcc::problem::Problem;
use assist_tcc::scene::{Scene, SceneObject, Site, Table};
use assist_tcc::state::KeyframeState;
use nalgebra::{Rotation3, Translation3, Vector3};

use crate::error::ScenarioError;
use crate::spec::{PlanarPose, ScenarioSpec, TaskSpec};
use crate::tasks::{self, Sites, Task};
use crate::variant::VariantSpec;

/// A loaded scenario: models, keyframe graph and expanded tasks.
#[derive(Debug, Clone)]
pub struct Scenario {
    /// The file as parsed.
    pub spec: ScenarioSpec,
    /// The file's name, for messages.
    pub source_name: String,
    /// Models and table.
    pub scene: Scene,
    /// Keyframes (time slice = depth).
    pub graph: KeyframeGraph,
    /// Measured object poses (keyframe 0), table frame.
    pub measured_objects: Vec<Pose>,
    /// The robot's configuration while not intervening, rad (m for fingers).
    pub robot_home: Vec<f64>,
    /// Expanded tasks per keyframe.
    pub tasks: Vec<Vec<Task>>,
    /// Interventions: (object, keyframe before which it holds, arm).
    pub interventions: Vec<(usize, KeyframeId, Hand)>,
    /// Cross-branch links: (object, keyframes).
    pub links: Vec<(usize, Vec<KeyframeId>)>,
    /// Keyframes the study evaluates.
    pub evaluated: Vec<KeyframeId>,
    prefixes: Vec<String>,
    /// Object names as the scenario calls them.
    pub names: Vec<String>,
}

/// What to compile.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct BuildOptions {
    /// Include the robot interventions (false: the "no intervention" method).
    pub interventions: bool,
    /// Apply Algorithm 1 (false keeps every task in every keyframe and makes no chain constancy).
    pub algorithm1: bool,
    /// The heuristics' first phase: after an intervention every keyframe has its own copy of the
    /// intervened object (no constancy or link of it to other keyframes).
    pub decoupled: bool,
}

impl Default for BuildOptions {
    fn default() -> Self {
        Self {
            interventions: true,
            algorithm1: true,
            decoupled: false,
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

/// A pose on the table frame from a planar pose.
pub fn planar_pose(p: &PlanarPose) -> Pose {
    Pose::from_parts(
        Translation3::new(p.xyz_m[0], p.xyz_m[1], p.xyz_m[2]),
        Rotation3::from_axis_angle(&Vector3::z_axis(), p.yaw_deg.to_radians()),
    )
}

fn model_err(source_name: &str) -> impl Fn(assist_model::ModelError) -> ScenarioError + '_ {
    move |source| ScenarioError::Model {
        source_name: source_name.to_owned(),
        source,
    }
}

/// The file of scenario `name`: `<calibration>/scenarios/<name>.toml`, or `name` itself when it
/// is a path to a `.toml` file.
pub fn scenario_file(calibration: &Path, name: &str) -> PathBuf {
    if name.ends_with(".toml") {
        PathBuf::from(name)
    } else {
        calibration.join("scenarios").join(format!("{name}.toml"))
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
        let base: ScenarioSpec = toml::from_str(&base_text).map_err(|e| parse(&e.to_string(), &base_name))?;
        let spec = variant.apply(base, &source_name)?;
        Self::from_spec(spec, &source_name, calibration_dir.as_ref())
    }

    /// Parses and loads a scenario from TOML text.
    pub fn from_toml(text: &str, source_name: &str, calibration_dir: &Path) -> Result<Self, ScenarioError> {
        let spec: ScenarioSpec = toml::from_str(text).map_err(|e| ScenarioError::Parse {
            source_name: source_name.to_owned(),
            message: e.to_string(),
        })?;
        Self::from_spec(spec, source_name, calibration_dir)
    }

    /// Loads the models of a parsed (or generated) scenario and expands its tasks.
    pub fn from_spec(
        spec: ScenarioSpec,
        source_name: &str,
        calibration_dir: &Path,
    ) -> Result<Self, ScenarioError> {
        let at = |rel: &str| -> PathBuf { calibration_dir.join(rel) };
        let err = model_err(source_name);
        let subject = load_subject(at(&spec.subject)).map_err(&err)?;
        let robot = load_urdf_file(at(&spec.robot), RootJoint::Fixed).map_err(&err)?;
        if spec.robot_home_deg.len() != robot.nq() {
            return Err(ScenarioError::Invalid {
                context: format!("scenario {source_name}, robot_home_deg"),
                problem: format!(
                    "{} values for a robot with {} joints",
                    spec.robot_home_deg.len(),
                    robot.nq()
                ),
            });
        }
        let robot_home = spec
            .robot_home_deg
            .iter()
            .zip(&robot.joints)
            .map(|(v, j)| match j.kind {
                assist_model::JointKind::Prismatic => v * 1e-3,
                assist_model::JointKind::Revolute => v.to_radians(),
            })
            .collect();
        let mut objects = Vec::new();
        let mut prefixes = Vec::new();
        for o in &spec.objects {
            objects.push(SceneObject {
                name: o.name.clone(),
                model: load_urdf_file(at(&o.urdf), RootJoint::Fixed).map_err(&err)?,
            });
            prefixes.push(o.frames.clone().unwrap_or_else(|| o.name.clone()));
        }
        let names: Vec<String> = spec.objects.iter().map(|o| o.name.clone()).collect();
        let measured_objects = spec.objects.iter().map(|o| planar_pose(&o.pose)).collect();
        let t = spec.table;
        let scene = Scene {
            subject,
            robot,
            t_table_robot: planar_pose(&spec.robot_base),
            objects,
            table: Table {
                half_x_m: t.half_x_m,
                half_y_m: t.half_y_m,
                floor_z_m: t.floor_z_m,
            },
        };
        let graph = build_graph(&spec, source_name)?;
        let sites = Sites::new(&scene, &prefixes, &names);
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
        let mut links = Vec::new();
        for l in &spec.links {
            let ctx = format!("link of \"{}\"", l.object);
            let o = sites.object(&l.object, &ctx)?;
            let ks = l
                .keyframes
                .iter()
                .map(|n| kf_id(n, &ctx))
                .collect::<Result<Vec<_>, _>>()?;
            links.push((o, ks));
        }
        Ok(Self {
            source_name: source_name.to_owned(),
            spec,
            scene,
            graph,
            measured_objects,
            robot_home,
            tasks: all_tasks,
            interventions,
            links,
            evaluated,
            prefixes,
            names,
        })
    }

    /// Site resolution for this scenario.
    pub fn sites(&self) -> Sites<'_> {
        Sites::new(&self.scene, &self.prefixes, &self.names)
    }

    /// `count` base poses of the person around the nominal one, uniform within the scenario's
    /// sampling ranges, reproducible from `seed` (sample i is the same for any count > i).
    pub fn sampled_bases(&self, count: usize, seed: u64) -> Vec<Pose> {
        use rand::{Rng, SeedableRng};
        let h = &self.spec.human;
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
        let subject = &self.scene.subject;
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
            keyframe_weight: self
                .graph
                .keyframes()
                .iter()
                .enumerate()
                .map(|(k, kf)| if k == 0 { 0.0 } else { kf.probability })
                .collect(),
        })
    }

    /// The measured state of keyframe 0 with `human_q` as the sensed posture.
    pub fn measured_state(&self, human_q: Vec<f64>) -> KeyframeState {
        KeyframeState {
            human_q,
            robot_q: self.robot_home.clone(),
            objects: self.measured_objects.clone(),
        }
    }

    /// Hands holding each object per keyframe, from the grasp tasks.
    pub(crate) fn held(&self) -> Vec<Vec<Vec<Hand>>> {
        let n_obj = self.scene.objects.len();
        self.spec
            .keyframes
            .iter()
            .map(|kf| {
                let mut h = vec![Vec::new(); n_obj];
                for t in &kf.tasks {
                    if let TaskSpec::Grasp { hand, object, .. } = t {
                        if let Some(o) = self.names.iter().position(|n| n == object) {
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
            } if *h == hand && *object == self.names[o] => Some(*grip),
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

fn build_graph(spec: &ScenarioSpec, source_name: &str) -> Result<KeyframeGraph, ScenarioError> {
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
