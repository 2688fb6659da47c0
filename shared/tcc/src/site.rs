//! *Sites*: the points and frames constraints refer to, on the bodies of the cell
//! ([`assist_world::World`]: the person, the robot, the objects; the table frame itself).

use assist_model::FrameId;
use assist_world::Body;
use nalgebra::Vector3;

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
