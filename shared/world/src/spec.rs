//! The cell keys of a scenario file, as parsed ([`WORLD_KEYS`]). Every nested table rejects unknown
//! keys; the file's other top-level keys belong to the tasks (the scenario compiler checks that
//! every key is one or the other). Lengths are metres, angles degrees, positions in the table frame.

use std::path::Path;

use assist_model::Pose;
use nalgebra::{Rotation3, Translation3, Vector3};
use serde::Deserialize;

/// The top-level keys of a scenario file that describe the cell.
pub const WORLD_KEYS: [&str; 7] = [
    "subject",
    "robot",
    "robot_base",
    "robot_home_deg",
    "table",
    "human",
    "object",
];

/// The cell of a scenario file (its [`WORLD_KEYS`]).
#[derive(Debug, Clone, Default, Deserialize, PartialEq)]
pub struct WorldSpec {
    /// Subject profile, relative to the calibration folder.
    pub subject: String,
    /// Robot URDF, relative to the calibration folder.
    pub robot: String,
    /// Robot base (torso) pose in the table frame.
    pub robot_base: PlanarPose,
    /// Robot configuration while it is not intervening (deg; prismatic fingers in mm).
    pub robot_home_deg: Vec<f64>,
    /// The table.
    pub table: TableSpec,
    /// Nominal pose of the person (pelvis), and how the study samples it.
    pub human: HumanSpec,
    /// Movable objects with their initial (measured) poses.
    #[serde(rename = "object")]
    pub objects: Vec<ObjectSpec>,
}

/// A position in the table frame with a yaw about z.
#[derive(Debug, Clone, Copy, Default, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct PlanarPose {
    /// Position, m.
    pub xyz_m: [f64; 3],
    /// Rotation about z, deg.
    #[serde(default)]
    pub yaw_deg: f64,
}

/// A pose in the table frame from a planar pose.
pub fn planar_pose(p: &PlanarPose) -> Pose {
    Pose::from_parts(
        Translation3::new(p.xyz_m[0], p.xyz_m[1], p.xyz_m[2]),
        Rotation3::from_axis_angle(&Vector3::z_axis(), p.yaw_deg.to_radians()),
    )
}

/// The table top.
#[derive(Debug, Clone, Copy, Default, Deserialize, PartialEq)]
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
#[derive(Debug, Clone, Copy, Default, Deserialize, PartialEq)]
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
#[derive(Debug, Clone, Default, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ObjectSpec {
    /// Name used by tasks and messages (may differ from the URDF's, e.g. a `milk` carton modelled
    /// as a bottle).
    pub name: String,
    /// URDF, relative to the calibration folder.
    pub urdf: String,
    /// Frame name prefix in the URDF (`bottle` for `bottle_grasp`); defaults to `name`.
    #[serde(default)]
    pub frames: Option<String>,
    /// Initial (measured) pose of the root frame.
    pub pose: PlanarPose,
}

impl WorldSpec {
    /// The cell of the scenario file `path` (of its base, the file beside it named by `extends`,
    /// for a variant file: a variant changes tasks, never the cell), with the name of the file it
    /// came from.
    pub fn load(path: &Path) -> Result<(Self, String), crate::WorldError> {
        let source_name = path.display().to_string();
        let (text, table) = read_table(path)?;
        let parse = |source_name: &str, message: String| crate::WorldError::Parse {
            source_name: source_name.to_owned(),
            message,
        };
        let Some(base) = table.get("extends") else {
            return Ok((Self::from_toml(&text, &source_name)?, source_name));
        };
        let base = base.as_str().ok_or_else(|| {
            parse(
                &source_name,
                "`extends` must name the base scenario (a string)".into(),
            )
        })?;
        if let Some(key) = WORLD_KEYS.iter().find(|k| table.contains_key(**k)) {
            return Err(parse(
                &source_name,
                format!("a variant cannot change the cell: `{key}` belongs in its base `{base}`"),
            ));
        }
        let base_path = path.with_file_name(format!("{base}.toml"));
        let base_name = base_path.display().to_string();
        let (base_text, base_table) = read_table(&base_path)?;
        if is_variant(&base_table) {
            return Err(parse(
                &base_name,
                "a variant cannot extend another variant".into(),
            ));
        }
        Ok((Self::from_toml(&base_text, &base_name)?, base_name))
    }

    /// The cell keys of scenario text `text` (`source_name` names it in errors); other top-level
    /// keys are left to the task compiler.
    pub fn from_toml(text: &str, source_name: &str) -> Result<Self, crate::WorldError> {
        toml::from_str(text).map_err(|e| crate::WorldError::Parse {
            source_name: source_name.to_owned(),
            message: e.to_string(),
        })
    }
}

/// Whether a scenario file's top-level table is a variant of another (has an `extends` key).
pub fn is_variant(table: &toml::Table) -> bool {
    table.contains_key("extends")
}

/// The text of the scenario file `path` and its top-level table.
fn read_table(path: &Path) -> Result<(String, toml::Table), crate::WorldError> {
    let text = std::fs::read_to_string(path).map_err(|source| crate::WorldError::Io {
        path: path.display().to_string(),
        source,
    })?;
    let table = text
        .parse()
        .map_err(|e: toml::de::Error| crate::WorldError::Parse {
            source_name: path.display().to_string(),
            message: e.to_string(),
        })?;
    Ok((text, table))
}
