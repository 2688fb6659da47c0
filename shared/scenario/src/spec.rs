//! The scenario file (`calibration/scenarios/*.toml`), as parsed: the cell ([`WorldSpec`], the keys
//! of [`WORLD_KEYS`]) and the tasks (the keys of [`TASK_KEYS`]). Every table rejects unknown keys.
//! Lengths are metres, angles degrees, positions in the table frame (origin at the centre of the
//! table top, z up, x along the long side, the person on the −x side facing +x).

use serde::Deserialize;

use assist_model::human::profile::Hand;
pub use assist_world::spec::{HumanSpec, ObjectSpec, PlanarPose, TableSpec, WorldSpec, WORLD_KEYS};

use crate::error::ScenarioError;

/// The top-level keys of a scenario file that describe its tasks (the others, [`WORLD_KEYS`],
/// describe the cell). Keep in step with [`ScenarioSpec`]'s fields.
pub const TASK_KEYS: [&str; 10] = [
    "name",
    "description",
    "hand_load_kg",
    "head_load_kg",
    "cost",
    "keyframe",
    "intervention",
    "link",
    "evaluate",
    "belief",
];

/// A whole scenario: the cell ([`WorldSpec`], read by [`assist_world`]) and the tasks.
#[derive(Debug, Clone, Deserialize, PartialEq)]
pub struct ScenarioSpec {
    /// The cell: subject, robot and its placement, table, person, objects.
    #[serde(skip)]
    pub world: WorldSpec,
    /// Short name, e.g. `linear_pour`.
    pub name: String,
    /// One line for people.
    #[serde(default)]
    pub description: String,
    /// Load held at the right hand for the static-effort term, kg.
    pub hand_load_kg: f64,
    /// Load at the head's centre of mass for the spine-loading term, kg.
    pub head_load_kg: f64,
    /// Weights of the secondary cost.
    pub cost: CostSpec,
    /// Keyframes; the first is the sensed present (its tasks shape the sensed posture).
    #[serde(rename = "keyframe")]
    pub keyframes: Vec<KeyframeSpec>,
    /// Robot interventions.
    #[serde(rename = "intervention", default)]
    pub interventions: Vec<InterventionSpec>,
    /// Same-time-slice links across branches: the object's pose is one value in these keyframes.
    /// Derived from interventions at a branching ([`crate::links`]); entries here replace the
    /// derived links of their object (`keyframes = []`: not linked).
    #[serde(rename = "link", default)]
    pub links: Vec<LinkSpec>,
    /// Keyframes the study evaluates (the post-intervention ones); empty: every keyframe after the
    /// sensed one.
    #[serde(default)]
    pub evaluate: Vec<String>,
    /// The branch belief's parameters (`[belief]`; defaults when absent).
    #[serde(default)]
    pub belief: assist_belief::BeliefParams,
}

impl ScenarioSpec {
    /// Parses scenario text (`source_name` names it in errors): the cell and the tasks, each with the
    /// parser's line and column on a mistake; a top-level key that is neither is refused.
    pub fn from_toml(text: &str, source_name: &str) -> Result<Self, ScenarioError> {
        let parse = |message: String| ScenarioError::Parse {
            source_name: source_name.to_owned(),
            message,
        };
        let table: toml::Table = text.parse().map_err(|e: toml::de::Error| parse(e.to_string()))?;
        if let Some(key) = table
            .keys()
            .find(|k| !TASK_KEYS.contains(&k.as_str()) && !WORLD_KEYS.contains(&k.as_str()))
        {
            return Err(parse(format!(
                "unknown field `{key}`, expected one of {}",
                TASK_KEYS
                    .iter()
                    .chain(&WORLD_KEYS)
                    .map(|k| format!("`{k}`"))
                    .collect::<Vec<_>>()
                    .join(", ")
            )));
        }
        let mut spec: ScenarioSpec = toml::from_str(text).map_err(|e| parse(e.to_string()))?;
        spec.world = WorldSpec::from_toml(text, source_name)?;
        Ok(spec)
    }
}

/// Weights of c = w₁ c₁ + w₂ c₂.
#[derive(Debug, Clone, Copy, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct CostSpec {
    /// w₁, motion between parent and child keyframes.
    pub motion: f64,
    /// w₂, the ergonomic cost.
    pub ergonomic: f64,
    /// Weight of the human joint-limit barrier inside c₁.
    pub barrier: f64,
}

/// One keyframe.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct KeyframeSpec {
    /// Unique name.
    pub name: String,
    /// Parent keyframe's name (absent only for the first).
    #[serde(default)]
    pub parent: Option<String>,
    /// Branch label (trees).
    #[serde(default)]
    pub branch: u32,
    /// Probability of this keyframe's future, in (0, 1].
    #[serde(default = "one")]
    pub probability: f64,
    /// Task constraints that hold in this keyframe.
    #[serde(default)]
    pub tasks: Vec<TaskSpec>,
}

fn one() -> f64 {
    1.0
}

/// Grip type.
#[derive(Debug, Clone, Copy, Deserialize, PartialEq, Eq, Hash)]
#[serde(rename_all = "snake_case")]
pub enum Grip {
    /// Fingers around the object's body (`<object>_grasp` or `<object>_power_grasp`).
    Power,
    /// Thumb and index on the handle (`<object>_handle`).
    Pinch,
}

/// A task macro; each expands to row blocks (see `tasks/` for what each means exactly).
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(tag = "task", rename_all = "snake_case", deny_unknown_fields)]
pub enum TaskSpec {
    /// Both soles flat on the floor, where they are (chained: fixed along the sequence, or, with
    /// `shift_m`, each sole's position on the floor changing by at most that much per edge).
    Stand {
        /// Largest shift of a sole on the floor between a keyframe and its parent (each of x, y),
        /// m; 0: the feet stay where they are.
        #[serde(default)]
        shift_m: f64,
    },
    /// Seated: the seat contact at the seat height where it is, the pelvis level and at its pitch
    /// (chained).
    Seat,
    /// The cane's tip on the floor where it is, shaft within 15° of vertical (chained).
    Cane,
    /// Centre of pressure on the feet within the support box (with the cane's force).
    Balance,
    /// A hand grasps an object.
    Grasp {
        /// Which hand.
        hand: Hand,
        /// Object name.
        object: String,
        /// Power (default) or pinch.
        #[serde(default = "power")]
        grip: Grip,
        /// Largest in-hand slip of the object between a keyframe and its parent where the same
        /// hand holds it in both (each axis of the grip position), m; 0: it does not slide.
        #[serde(default)]
        slip_m: f64,
    },
    /// Upright on the table, inside its extents (chained while nobody moves the object).
    OnTable {
        /// Object name.
        object: String,
    },
    /// The spout of `object` above the rim of `into`, tilted between 90° and 135°.
    Pour {
        /// Poured object (a bottle).
        object: String,
        /// Receiving object (a glass or mug).
        into: String,
    },
    /// An object held at least `min_m` above the table top (its root frame).
    Lift {
        /// Object name.
        object: String,
        /// Minimum height, m.
        min_m: f64,
    },
    /// Two objects on the table at least this far apart (centre to centre, m).
    Apart {
        /// First object.
        a: String,
        /// Second object.
        b: String,
        /// Minimum distance, m.
        min_m: f64,
    },
    /// Human frames stay behind the table's near edge by `margin_m` (no leaning into the table).
    KeepOut {
        /// Human frame names.
        frames: Vec<String>,
        /// Clearance, m.
        margin_m: f64,
    },
    /// Collision avoidance: each human frame at least `min_m` from each object's centre (its grasp
    /// frame).
    Clear {
        /// Human frame names.
        frames: Vec<String>,
        /// Object names.
        objects: Vec<String>,
        /// Minimum distance, m.
        min_m: f64,
    },
    /// These human joints keep their values along the chain (chained, unbounded: by Algorithm 1 a
    /// constancy between consecutive keyframes that both state it).
    HoldJoints {
        /// Joint names.
        joints: Vec<String>,
    },
    /// A human joint within an interval (deg).
    Joint {
        /// Joint name.
        joint: String,
        /// Lower bound, deg.
        lo_deg: f64,
        /// Upper bound, deg.
        hi_deg: f64,
    },
}

impl TaskSpec {
    /// Every kind a scenario file may name (what [`Self::kind`] returns).
    pub const KINDS: [&'static str; 13] = [
        "stand",
        "seat",
        "cane",
        "balance",
        "grasp",
        "on_table",
        "pour",
        "lift",
        "apart",
        "keep_out",
        "clear",
        "hold_joints",
        "joint",
    ];

    /// The task's kind as the file names it (`task = "…"`).
    pub fn kind(&self) -> &'static str {
        match self {
            Self::Stand { .. } => "stand",
            Self::Seat => "seat",
            Self::Cane => "cane",
            Self::Balance => "balance",
            Self::Grasp { .. } => "grasp",
            Self::OnTable { .. } => "on_table",
            Self::Pour { .. } => "pour",
            Self::Lift { .. } => "lift",
            Self::Apart { .. } => "apart",
            Self::KeepOut { .. } => "keep_out",
            Self::Clear { .. } => "clear",
            Self::HoldJoints { .. } => "hold_joints",
            Self::Joint { .. } => "joint",
        }
    }
}

fn power() -> Grip {
    Grip::Power
}

/// A robot intervention on an object.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct InterventionSpec {
    /// The object the robot moves.
    pub object: String,
    /// The keyframe by which the new pose must hold; the object may move across the edge from its
    /// parent.
    pub before: String,
    /// Arm that does it.
    pub arm: Hand,
}

/// A cross-branch link of an object's pose.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct LinkSpec {
    /// The object.
    pub object: String,
    /// Keyframes of one time slice in different branches.
    pub keyframes: Vec<String>,
}
