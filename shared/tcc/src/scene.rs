//! What the solver reasons about: the subject's human model, the bimanual robot placed in the table
//! frame, the movable objects, and the table; and *sites*, the points and frames constraints refer to.

use assist_model::human::profile::Subject;
use assist_model::{FrameId, Model, Pose};
use nalgebra::Vector3;

/// A body whose configuration the solver carries per keyframe.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Body {
    /// The person (floating base + 41 joints).
    Human,
    /// The bimanual robot (placed at `Scene::t_table_robot`).
    Robot,
    /// Object `i` of `Scene::objects` (a free pose on SE(3)).
    Object(usize),
}

/// A point with a frame that a constraint refers to.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Site {
    /// The table frame itself (origin on the table top, z up).
    World,
    /// A frame of a body, optionally with a point offset (m, in that frame); the site's orientation is
    /// the frame's.
    Frame {
        /// The body carrying the frame.
        body: Body,
        /// Frame index in that body's model.
        frame: FrameId,
        /// Point offset in the frame, m.
        offset_m: Vector3<f64>,
    },
    /// The human's whole-body centre of mass (a point; no orientation).
    HumanCom,
}

impl Site {
    /// A frame site without offset.
    pub fn frame(body: Body, frame: FrameId) -> Self {
        Site::Frame {
            body,
            frame,
            offset_m: Vector3::zeros(),
        }
    }

    /// The body this site moves with, if any.
    pub fn body(&self) -> Option<Body> {
        match self {
            Site::World => None,
            Site::Frame { body, .. } => Some(*body),
            Site::HumanCom => Some(Body::Human),
        }
    }
}

/// A movable object.
#[derive(Debug, Clone)]
pub struct SceneObject {
    /// Name (`bottle`, `glass`, `mug`, ...).
    pub name: String,
    /// Its model: a fixed-base URDF whose root frame is the object's pose.
    pub model: Model,
}

/// The table top: a rectangle at z = 0 of the table frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Table {
    /// Half extent along x, m.
    pub half_x_m: f64,
    /// Half extent along y, m.
    pub half_y_m: f64,
    /// Height of the floor in the table frame (negative: the table height), m.
    pub floor_z_m: f64,
}

/// The immutable models of a scenario.
#[derive(Debug, Clone)]
pub struct Scene {
    /// The person, with impairments applied.
    pub subject: Subject,
    /// The bimanual robot.
    pub robot: Model,
    /// Robot base (torso) pose in the table frame.
    pub t_table_robot: Pose,
    /// Movable objects.
    pub objects: Vec<SceneObject>,
    /// The table.
    pub table: Table,
}

impl Scene {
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
}
