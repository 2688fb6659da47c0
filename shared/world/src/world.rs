//! The loaded cell: models, placements and initial poses.

use std::path::{Path, PathBuf};

use assist_model::human::profile::{load_subject, Subject};
use assist_model::{load_urdf_file, JointKind, Model, Pose, RootJoint};

use crate::error::WorldError;
use crate::spec::{planar_pose, WorldSpec};
use crate::table::Table;

/// A body of the cell.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Body {
    /// The person (floating base + joints).
    Human,
    /// The bimanual robot (placed at [`World::t_table_robot`]).
    Robot,
    /// Object `i` of [`World::objects`] (a free pose on SE(3)).
    Object(usize),
}

/// A movable object.
#[derive(Debug, Clone)]
pub struct WorldObject {
    /// Name (`bottle`, `glass`, `mug`, ...), as tasks and messages call it.
    pub name: String,
    /// Its model: a fixed-base URDF whose root frame is the object's pose (grasp, rim, spout and
    /// tag frames below it).
    pub model: Model,
    /// The URDF file.
    pub urdf: PathBuf,
    /// Prefix of the object's frames in its URDF (`bottle` for `bottle_grasp`).
    pub frames: String,
    /// Initial (measured) pose, `t_table_object`.
    pub t_table_object: Pose,
}

/// The cell (see the crate documentation).
#[derive(Debug, Clone)]
pub struct World {
    /// The file it was read from, for messages.
    pub source_name: String,
    /// The person, with impairments applied.
    pub subject: Subject,
    /// The bimanual robot.
    pub robot: Model,
    /// Robot base (torso) pose in the table frame.
    pub t_table_robot: Pose,
    /// The robot's configuration while it is not intervening, model order (rad; m for fingers).
    pub robot_home: Vec<f64>,
    /// Movable objects.
    pub objects: Vec<WorldObject>,
    /// The table.
    pub table: Table,
    /// The person's nominal pelvis pose in the table frame (x, y and heading; z is found from the
    /// floor or the seat, see [`crate::placement`]).
    pub t_table_pelvis: Pose,
}

/// The file of scenario `name`: `<calibration>/scenarios/<name>.toml`, or `name` itself when it is
/// a path to a `.toml` file.
pub fn scenario_file(calibration: &Path, name: &str) -> PathBuf {
    if name.ends_with(".toml") {
        PathBuf::from(name)
    } else {
        calibration.join("scenarios").join(format!("{name}.toml"))
    }
}

impl World {
    /// The cell of scenario `name` (see [`scenario_file`]), models relative to `calibration`.
    pub fn load_named(calibration: &Path, name: &str) -> Result<Self, WorldError> {
        Self::load(&scenario_file(calibration, name), calibration)
    }

    /// The cell of the scenario file `path` (of its base, for a variant file), models relative to
    /// `calibration`.
    pub fn load(path: &Path, calibration: &Path) -> Result<Self, WorldError> {
        let (spec, source_name) = WorldSpec::load(path)?;
        Self::from_spec(&spec, &source_name, calibration)
    }

    /// Loads the models of a parsed (or generated) cell; `source_name` names it in errors.
    pub fn from_spec(spec: &WorldSpec, source_name: &str, calibration: &Path) -> Result<Self, WorldError> {
        let err = |source| WorldError::Model {
            source_name: source_name.to_owned(),
            source,
        };
        let subject = load_subject(calibration.join(&spec.subject)).map_err(err)?;
        let robot = load_urdf_file(calibration.join(&spec.robot), RootJoint::Fixed).map_err(err)?;
        if spec.robot_home_deg.len() != robot.nq() {
            return Err(WorldError::Invalid {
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
                JointKind::Prismatic => v * 1e-3,
                JointKind::Revolute => v.to_radians(),
            })
            .collect();
        let objects = spec
            .objects
            .iter()
            .map(|o| {
                let urdf = calibration.join(&o.urdf);
                Ok(WorldObject {
                    name: o.name.clone(),
                    model: load_urdf_file(&urdf, RootJoint::Fixed).map_err(err)?,
                    urdf,
                    frames: o.frames.clone().unwrap_or_else(|| o.name.clone()),
                    t_table_object: planar_pose(&o.pose),
                })
            })
            .collect::<Result<Vec<_>, WorldError>>()?;
        let t = spec.table;
        Ok(Self {
            source_name: source_name.to_owned(),
            subject,
            robot,
            t_table_robot: planar_pose(&spec.robot_base),
            robot_home,
            objects,
            table: Table {
                half_x_m: t.half_x_m,
                half_y_m: t.half_y_m,
                floor_z_m: t.floor_z_m,
            },
            t_table_pelvis: planar_pose(&spec.human.base),
        })
    }

    /// The model of a body.
    pub fn model(&self, body: Body) -> &Model {
        match body {
            Body::Human => &self.subject.model,
            Body::Robot => &self.robot,
            Body::Object(i) => &self.objects[i].model,
        }
    }

    /// Index of the object named `name`.
    pub fn object_index(&self, name: &str) -> Option<usize> {
        self.objects.iter().position(|o| o.name == name)
    }

    /// The objects' names, in order.
    pub fn object_names(&self) -> Vec<String> {
        self.objects.iter().map(|o| o.name.clone()).collect()
    }

    /// The objects' names with their initial poses, in order (`t_table_object`).
    pub fn named_object_poses(&self) -> Vec<(String, Pose)> {
        self.objects
            .iter()
            .map(|o| (o.name.clone(), o.t_table_object))
            .collect()
    }

    /// The objects' initial poses, in order (`t_table_object`).
    pub fn object_poses(&self) -> Vec<Pose> {
        self.objects.iter().map(|o| o.t_table_object).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn calibration() -> PathBuf {
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../calibration")
    }

    /// A scratch scenarios folder with `files` (name, text) beside copies of the linear pour.
    fn scratch(tag: &str, files: &[(&str, &str)]) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("assist-world-{tag}-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let base = std::fs::read_to_string(calibration().join("scenarios/linear_pour.toml")).unwrap();
        std::fs::write(dir.join("linear_pour.toml"), base).unwrap();
        for (name, text) in files {
            std::fs::write(dir.join(name), text).unwrap();
        }
        dir
    }

    #[test]
    fn a_variant_has_its_base_cell_and_cannot_change_it() {
        let cal = calibration();
        let live = World::load_named(&cal, "linear_pour_live").unwrap();
        let base = World::load_named(&cal, "linear_pour").unwrap();
        assert_eq!(live.object_names(), base.object_names());
        assert_eq!(live.object_poses(), base.object_poses());
        assert!(
            live.source_name.ends_with("linear_pour.toml"),
            "{}",
            live.source_name
        );
        let dir = scratch(
            "variant",
            &[
                (
                    "moved.toml",
                    "extends = \"linear_pour\"\nname = \"moved\"\nrobot_base = { xyz_m = [0.0, 0.0, 0.0] }\n",
                ),
                ("v1.toml", "extends = \"linear_pour\"\nname = \"v1\"\n"),
                ("v2.toml", "extends = \"v1\"\nname = \"v2\"\n"),
            ],
        );
        let err = |name: &str| World::load(&dir.join(name), &cal).unwrap_err().to_string();
        let moved = err("moved.toml");
        assert!(
            moved.contains("moved.toml") && moved.contains("`robot_base`"),
            "{moved}"
        );
        let chained = err("v2.toml");
        assert!(
            chained.contains("v1.toml") && chained.contains("another variant"),
            "{chained}"
        );
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn a_missing_model_and_a_bad_cell_key_are_named() {
        let cal = calibration();
        let base = std::fs::read_to_string(cal.join("scenarios/linear_pour.toml")).unwrap();
        let dir = scratch(
            "errors",
            &[
                (
                    "missing.toml",
                    &base.replace("objects/glass.urdf", "objects/glass_missing.urdf"),
                ),
                ("typo.toml", &base.replace("half_x_m", "half_x")),
            ],
        );
        let missing = World::load(&dir.join("missing.toml"), &cal)
            .unwrap_err()
            .to_string();
        assert!(
            missing.contains("missing.toml") && missing.contains("glass_missing.urdf"),
            "{missing}"
        );
        let typo = World::load(&dir.join("typo.toml"), &cal).unwrap_err().to_string();
        assert!(typo.contains("typo.toml") && typo.contains("half_x"), "{typo}");
        let _ = std::fs::remove_dir_all(&dir);
    }
}
