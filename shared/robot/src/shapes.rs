//! Object shapes for planning: the collision cylinder of each object's URDF and its grasp frame.

use std::path::Path;

use assist_model::{load_urdf_file, root_collision_cylinder, Pose, RootJoint};
use nalgebra::{Point3, Vector3};

use crate::error::{Result, RobotError};
use crate::geometry::{Capsule, Cylinder};

/// A table-top object as the planner sees it: an upright cylinder with a grasp point on its axis.
#[derive(Debug, Clone, PartialEq)]
pub struct ObjectShape {
    /// Name, as in the scenario.
    pub name: String,
    /// Cylinder radius, m.
    pub radius_m: f64,
    /// Cylinder height above the object's root (its bottom), m.
    pub height_m: f64,
    /// Grasp point on the axis, object frame (`{root}_grasp` or `{root}_power_grasp`), m.
    pub grasp_m: Vector3<f64>,
    /// Rotationally symmetric about its axis: its heading does not matter (a glass, a bottle).
    pub symmetric: bool,
}

impl ObjectShape {
    /// The first `<collision>` cylinder of the URDF's root link and its grasp frame.
    pub fn from_urdf(name: &str, path: impl AsRef<Path>, symmetric: bool) -> Result<Self> {
        let path = path.as_ref();
        let err = |message: String| RobotError::Object {
            object: name.to_owned(),
            message: format!("{}: {message}", path.display()),
        };
        let model = load_urdf_file(path, RootJoint::Fixed)?;
        let (radius_m, height_m) = root_collision_cylinder(path)?;
        let grasp = [
            format!("{}_grasp", model.root_link),
            format!("{}_power_grasp", model.root_link),
        ]
        .iter()
        .find_map(|f| model.frame_id(f).ok())
        .ok_or_else(|| err("no `_grasp` or `_power_grasp` frame".into()))?;
        let t = model.frames[grasp].t_joint_frame;
        Ok(Self {
            name: name.to_owned(),
            radius_m,
            height_m,
            grasp_m: t.translation.vector,
            symmetric,
        })
    }

    /// The object's collision cylinder at `t_table_object`, table frame.
    pub fn cylinder(&self, t_table_object: &Pose) -> Cylinder {
        Cylinder {
            t_table_cylinder: nalgebra::Isometry3::from_parts(
                t_table_object.translation,
                nalgebra::UnitQuaternion::from_rotation_matrix(&t_table_object.rotation),
            ),
            radius_m: self.radius_m,
            height_m: self.height_m,
        }
    }

    /// A capsule that covers the whole cylinder at `t_table_object` (for the moved object), table frame.
    pub fn capsule(&self, t_table_object: &Pose) -> Capsule {
        Capsule {
            a: t_table_object * Point3::origin(),
            b: t_table_object * Point3::new(0.0, 0.0, self.height_m),
            radius_m: self.radius_m,
        }
    }
}
