//! The scenario file (`calibration/scenarios/*.toml`), as parsed. Every table rejects unknown keys.
//! Lengths are metres, angles degrees, positions in the table frame (origin at the centre of the
//! table top, z up, x along the long side, the person on the −x side facing +x).

use serde::Deserialize;

use assist_model::human::profile::Hand;

/// A whole scenario.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ScenarioSpec {
    /// Short name, e.g. `linear_pour`.
    pub name: String,
    /// One line for people.
    #[serde(default)]
    pub description: String,
    /// Subject profile, relative to the calibration folder.
    pub subject: String,
    /// Robot URDF, relative to the calibration folder.
    pub robot: String,
    /// Robot base (torso) pose in the table frame.
    pub robot_base: PlanarPose,
    /// Robot configuration while it is not intervening (deg; prismatic fingers in mm).
    pub robot_home_deg: Vec<f64>,
    /// Load held at the right hand for the static-effort term, kg.
    pub hand_load_kg: f64,
    /// Load at the head's centre of mass for the spine-loading term, kg.
    pub head_load_kg: f64,
    /// Weights of the secondary cost.
    pub cost: CostSpec,
    /// The table.
    pub table: TableSpec,
    /// Nominal pose of the person (pelvis), and how the study samples it.
    pub human: HumanSpec,
    /// Movable objects with their measured poses.
    #[serde(rename = "object")]
    pub objects: Vec<ObjectSpec>,
    /// Keyframes; the first is the sensed present (its tasks shape the sensed posture).
    #[serde(rename = "keyframe")]
    pub keyframes: Vec<KeyframeSpec>,
    /// Robot interventions.
    #[serde(rename = "intervention", default)]
    pub interventions: Vec<InterventionSpec>,
    /// Same-time-slice links across branches: the object's pose is one value in these keyframes.
    #[serde(rename = "link", default)]
    pub links: Vec<LinkSpec>,
    /// Keyframes the study evaluates (the post-intervention ones); empty: every keyframe after the
    /// sensed one.
    #[serde(default)]
    pub evaluate: Vec<String>,
}

/// A position on the table frame with a yaw about z.
#[derive(Debug, Clone, Copy, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct PlanarPose {
    /// Position, m.
    pub xyz_m: [f64; 3],
    /// Rotation about z, deg.
    #[serde(default)]
    pub yaw_deg: f64,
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

/// The table top.
#[derive(Debug, Clone, Copy, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct TableSpec {
    /// Half extent along x, m.
    pub half_x_m: f64,
    /// Half extent along y, m.
    pub half_y_m: f64,
    /// Floor height (negative: below the top), m.
    pub floor_z_m: f64,
}

/// The person's placement.
#[derive(Debug, Clone, Copy, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct HumanSpec {
    /// Pelvis position (x, y; z is found from the floor or the seat) and heading.
    pub base: PlanarPose,
    /// Study sampling: uniform offsets within ± this many metres in x and y.
    pub sample_position_m: f64,
    /// Study sampling: uniform heading offset within ± this many degrees.
    pub sample_yaw_deg: f64,
}

/// A movable object.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ObjectSpec {
    /// Name used by tasks (may differ from the URDF's, e.g. a `milk` carton modelled as a bottle).
    pub name: String,
    /// URDF, relative to the calibration folder.
    pub urdf: String,
    /// Frame name prefix in the URDF (`bottle` for `bottle_grasp`); defaults to `name`.
    #[serde(default)]
    pub frames: Option<String>,
    /// Measured pose of the root frame.
    pub pose: PlanarPose,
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

/// A task macro; each expands to row blocks (see `tasks.rs` for what each means exactly).
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(tag = "task", rename_all = "snake_case", deny_unknown_fields)]
pub enum TaskSpec {
    /// Both soles flat on the floor, where they are (chained: fixed along the sequence).
    Stand,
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
