//! URDF (urdf-rs) to [`Model`]: fixed joints are merged into their parent body and kept as frames,
//! revolute/continuous/prismatic joints become degrees of freedom, and an optional floating base is
//! prepended.
//!
//! # Floating base parametrisation
//! A floating base is six 1-DoF joints between the world and the root link, in this order:
//! `base_px`, `base_py`, `base_pz` (prismatic along world x, y, z, metres), then `base_rz`, `base_ry`,
//! `base_rx` (revolute about the current z, y, x axes, radians). So
//! `t_world_root = Trans(px, py, pz) · Rz(rz) · Ry(ry) · Rx(rx)`: intrinsic Z-Y-X (yaw-pitch-roll)
//! angles, singular only at pitch ±90° (a person lying down; never in table-top tasks). The base is
//! thus a vector space, which the solver's additive updates need; its Jacobian columns are the
//! world-aligned twists of these six joints. Pinocchio reproduces it with the composite root joint
//! PX·PY·PZ·RZ·RY·RX.

use std::collections::HashMap;
use std::path::Path;

use nalgebra::{Matrix3, Vector3};

use crate::error::{ModelError, Result};
use crate::model::{Frame, FrameKind, Joint, JointId, JointKind, JointLimits, Model};
use crate::spatial::{pose_from_xyz_rpy, Inertia, Pose};

/// How the root link is attached to the world.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RootJoint {
    /// The root link is the world frame (robots, objects; place them with a base pose at FK time).
    Fixed,
    /// Six joints `base_px .. base_rx` (see the module documentation).
    FloatingBase,
}

/// Names of the six floating-base joints, in configuration order.
pub const FLOATING_BASE_JOINTS: [&str; 6] =
    ["base_px", "base_py", "base_pz", "base_rz", "base_ry", "base_rx"];

/// Loads a URDF file.
pub fn load_urdf_file(path: impl AsRef<Path>, root: RootJoint) -> Result<Model> {
    let path = path.as_ref();
    let name = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|source| ModelError::Io {
        path: name.clone(),
        source,
    })?;
    load_urdf_str(&text, &name, root)
}

/// Loads a URDF from a string; `source_name` (a file name or `<string>`) appears in errors.
pub fn load_urdf_str(text: &str, source_name: &str, root: RootJoint) -> Result<Model> {
    let robot = urdf_rs::read_from_string(text).map_err(|e| ModelError::MalformedUrdf {
        source_name: source_name.to_owned(),
        message: e.to_string(),
    })?;
    Builder::new(&robot, source_name)?.build(root)
}

struct Builder<'a> {
    robot: &'a urdf_rs::Robot,
    source: &'a str,
    link_index: HashMap<&'a str, usize>,
    children: Vec<Vec<usize>>,
    root_link: usize,
    joints: Vec<Joint>,
    frames: Vec<Frame>,
    root_body: Inertia,
}

impl<'a> Builder<'a> {
    fn new(robot: &'a urdf_rs::Robot, source: &'a str) -> Result<Self> {
        let invalid = |element: String, problem: String| ModelError::InvalidElement {
            source_name: source.to_owned(),
            element,
            problem,
        };
        if robot.links.is_empty() {
            return Err(invalid(format!("robot \"{}\"", robot.name), "has no link".into()));
        }
        let mut link_index = HashMap::new();
        for (i, link) in robot.links.iter().enumerate() {
            if link_index.insert(link.name.as_str(), i).is_some() {
                return Err(invalid(
                    format!("link \"{}\"", link.name),
                    "is defined twice".into(),
                ));
            }
            check_inertial(link, source)?;
        }
        let mut children = vec![Vec::new(); robot.links.len()];
        let mut parent_joint: Vec<Option<usize>> = vec![None; robot.links.len()];
        for (ji, joint) in robot.joints.iter().enumerate() {
            let element = format!("joint \"{}\"", joint.name);
            let find = |role: &str, name: &str| {
                link_index
                    .get(name)
                    .copied()
                    .ok_or_else(|| invalid(element.clone(), format!("{role} link \"{name}\" does not exist")))
            };
            let parent = find("parent", &joint.parent.link)?;
            let child = find("child", &joint.child.link)?;
            if let Some(other) = parent_joint[child] {
                return Err(invalid(
                    element,
                    format!(
                        "child link \"{}\" already has parent joint \"{}\"",
                        joint.child.link, robot.joints[other].name
                    ),
                ));
            }
            parent_joint[child] = Some(ji);
            children[parent].push(ji);
        }
        let roots: Vec<usize> = (0..robot.links.len())
            .filter(|&i| parent_joint[i].is_none())
            .collect();
        let root_link = match roots.as_slice() {
            [r] => *r,
            [] => {
                return Err(invalid(
                    format!("robot \"{}\"", robot.name),
                    "has no root link (the joints form a cycle)".into(),
                ))
            }
            many => {
                let names: Vec<&str> = many.iter().map(|&i| robot.links[i].name.as_str()).collect();
                return Err(invalid(
                    format!("robot \"{}\"", robot.name),
                    format!("has several root links (no parent joint): {}", names.join(", ")),
                ));
            }
        };
        Ok(Self {
            robot,
            source,
            link_index,
            children,
            root_link,
            joints: Vec::new(),
            frames: Vec::new(),
            root_body: Inertia::zero(),
        })
    }

    fn build(mut self, root: RootJoint) -> Result<Model> {
        let root_name = self.robot.links[self.root_link].name.clone();
        let mut carrier = None;
        if root == RootJoint::FloatingBase {
            let axes = [
                Vector3::x(),
                Vector3::y(),
                Vector3::z(),
                Vector3::z(),
                Vector3::y(),
                Vector3::x(),
            ];
            for (k, (name, axis)) in FLOATING_BASE_JOINTS.iter().zip(axes).enumerate() {
                if self.link_index.contains_key(name) || self.robot.joints.iter().any(|j| j.name == *name) {
                    return Err(ModelError::InvalidElement {
                        source_name: self.source.to_owned(),
                        element: format!("\"{name}\""),
                        problem: "name is reserved for the floating base".into(),
                    });
                }
                let id = self.joints.len();
                self.joints.push(Joint {
                    name: (*name).to_owned(),
                    kind: if k < 3 {
                        JointKind::Prismatic
                    } else {
                        JointKind::Revolute
                    },
                    parent: carrier,
                    t_parent_joint: Pose::identity(),
                    axis,
                    limits: JointLimits::unlimited(),
                    body: Inertia::zero(),
                    subtree_end: id + 1,
                    is_floating_base: true,
                });
                self.frames.push(Frame {
                    name: (*name).to_owned(),
                    kind: FrameKind::Joint,
                    parent: Some(id),
                    t_joint_frame: Pose::identity(),
                });
                carrier = Some(id);
            }
        }
        self.add_link_body(self.root_link, carrier, &Pose::identity());
        self.frames.push(Frame {
            name: root_name.clone(),
            kind: FrameKind::Link,
            parent: carrier,
            t_joint_frame: Pose::identity(),
        });
        let mut visited = vec![false; self.robot.links.len()];
        visited[self.root_link] = true;
        self.visit(self.root_link, carrier, Pose::identity(), &mut visited)?;
        // Subtree ends: joints are in DFS pre-order, so a subtree is a contiguous range.
        for id in (0..self.joints.len()).rev() {
            let end = self.joints[id].subtree_end;
            if let Some(p) = self.joints[id].parent {
                self.joints[p].subtree_end = self.joints[p].subtree_end.max(end);
            }
        }
        Ok(Model {
            name: self.robot.name.clone(),
            joints: self.joints,
            frames: self.frames,
            root_link: root_name,
            root_body: self.root_body,
            gravity_mps2: Vector3::new(0.0, 0.0, -9.81),
        })
    }

    /// Depth-first over the links below `link`, whose frame is `t_carrier_link` in the frame of the
    /// moving joint `carrier` (or the root).
    fn visit(
        &mut self,
        link: usize,
        carrier: Option<JointId>,
        t_carrier_link: Pose,
        visited: &mut [bool],
    ) -> Result<()> {
        for ji in self.children[link].clone() {
            let uj = &self.robot.joints[ji];
            let child = self.link_index[uj.child.link.as_str()];
            if visited[child] {
                return Err(self.invalid_joint(uj, "closes a kinematic loop".into()));
            }
            visited[child] = true;
            let t_carrier_joint = t_carrier_link * pose_from_xyz_rpy(uj.origin.xyz.0, uj.origin.rpy.0);
            let kind = match uj.joint_type {
                urdf_rs::JointType::Fixed => None,
                urdf_rs::JointType::Revolute | urdf_rs::JointType::Continuous => Some(JointKind::Revolute),
                urdf_rs::JointType::Prismatic => Some(JointKind::Prismatic),
                ref other => {
                    return Err(self.invalid_joint(
                        uj,
                        format!("type {other:?} is not supported (use 1-DoF joints or the floating base)"),
                    ))
                }
            };
            match kind {
                None => {
                    self.frames.push(Frame {
                        name: uj.name.clone(),
                        kind: FrameKind::FixedJoint,
                        parent: carrier,
                        t_joint_frame: t_carrier_joint,
                    });
                    self.frames.push(Frame {
                        name: uj.child.link.clone(),
                        kind: FrameKind::Link,
                        parent: carrier,
                        t_joint_frame: t_carrier_joint,
                    });
                    self.add_link_body(child, carrier, &t_carrier_joint);
                    self.visit(child, carrier, t_carrier_joint, visited)?;
                }
                Some(kind) => {
                    let axis = Vector3::from(uj.axis.xyz.0);
                    let norm = axis.norm();
                    if !norm.is_finite() || norm < 1e-9 {
                        return Err(
                            self.invalid_joint(uj, format!("axis {:?} has zero length", uj.axis.xyz.0))
                        );
                    }
                    let limits = self.limits(uj)?;
                    let id = self.joints.len();
                    self.joints.push(Joint {
                        name: uj.name.clone(),
                        kind,
                        parent: carrier,
                        t_parent_joint: t_carrier_joint,
                        axis: axis / norm,
                        limits,
                        body: Inertia::zero(),
                        subtree_end: id + 1,
                        is_floating_base: false,
                    });
                    for (name, fk) in [(&uj.name, FrameKind::Joint), (&uj.child.link, FrameKind::Link)] {
                        self.frames.push(Frame {
                            name: name.clone(),
                            kind: fk,
                            parent: Some(id),
                            t_joint_frame: Pose::identity(),
                        });
                    }
                    self.add_link_body(child, Some(id), &Pose::identity());
                    self.visit(child, Some(id), Pose::identity(), visited)?;
                }
            }
        }
        Ok(())
    }

    fn limits(&self, uj: &urdf_rs::Joint) -> Result<JointLimits> {
        let l = &uj.limit;
        if uj.joint_type == urdf_rs::JointType::Continuous {
            return Ok(JointLimits {
                lower: f64::NEG_INFINITY,
                upper: f64::INFINITY,
                velocity: positive_or_inf(l.velocity),
                effort: positive_or_inf(l.effort),
            });
        }
        if l.lower.is_nan() || l.upper.is_nan() || l.lower > l.upper {
            return Err(self.invalid_joint(uj, format!("limit lower {} > upper {}", l.lower, l.upper)));
        }
        let (lower, upper) = if l.lower == 0.0 && l.upper == 0.0 {
            // URDF omits limits as 0/0 for some writers: treat as unlimited rather than locked.
            (f64::NEG_INFINITY, f64::INFINITY)
        } else {
            (l.lower, l.upper)
        };
        Ok(JointLimits {
            lower,
            upper,
            velocity: positive_or_inf(l.velocity),
            effort: positive_or_inf(l.effort),
        })
    }

    fn add_link_body(&mut self, link: usize, carrier: Option<JointId>, t_carrier_link: &Pose) {
        let inertial = &self.robot.links[link].inertial;
        if inertial.mass.value <= 0.0 {
            return;
        }
        let i = &inertial.inertia;
        let body = Inertia {
            mass_kg: inertial.mass.value,
            com_m: Vector3::zeros(),
            inertia_com_kgm2: Matrix3::new(i.ixx, i.ixy, i.ixz, i.ixy, i.iyy, i.iyz, i.ixz, i.iyz, i.izz),
        }
        .transformed(&(t_carrier_link * pose_from_xyz_rpy(inertial.origin.xyz.0, inertial.origin.rpy.0)));
        let target = match carrier {
            Some(id) => &mut self.joints[id].body,
            None => &mut self.root_body,
        };
        *target = target.combined(&body);
    }

    fn invalid_joint(&self, uj: &urdf_rs::Joint, problem: String) -> ModelError {
        ModelError::InvalidElement {
            source_name: self.source.to_owned(),
            element: format!("joint \"{}\"", uj.name),
            problem,
        }
    }
}

fn positive_or_inf(v: f64) -> f64 {
    if v > 0.0 {
        v
    } else {
        f64::INFINITY
    }
}

fn check_inertial(link: &urdf_rs::Link, source: &str) -> Result<()> {
    let m = link.inertial.mass.value;
    let i = &link.inertial.inertia;
    let values = [m, i.ixx, i.ixy, i.ixz, i.iyy, i.iyz, i.izz];
    let problem = if values.iter().any(|v| !v.is_finite()) {
        Some("inertial has a non-finite value".to_owned())
    } else if m < 0.0 {
        Some(format!("mass {m} kg is negative"))
    } else if i.ixx < 0.0 || i.iyy < 0.0 || i.izz < 0.0 {
        Some("inertia has a negative diagonal entry".to_owned())
    } else {
        None
    };
    match problem {
        Some(problem) => Err(ModelError::InvalidElement {
            source_name: source.to_owned(),
            element: format!("link \"{}\"", link.name),
            problem,
        }),
        None => Ok(()),
    }
}

/// The first `<collision>` cylinder of the root link of a URDF file: (radius, top height above the
/// root frame), m. For table-top objects whose root frame is the bottom centre.
pub fn root_collision_cylinder(path: impl AsRef<Path>) -> Result<(f64, f64)> {
    let path = path.as_ref();
    let name = path.display().to_string();
    let robot = urdf_rs::read_file(path).map_err(|e| ModelError::MalformedUrdf {
        source_name: name.clone(),
        message: e.to_string(),
    })?;
    let model = Builder::new(&robot, &name)?.build(RootJoint::Fixed)?;
    robot
        .links
        .iter()
        .find(|l| l.name == model.root_link)
        .and_then(|root| {
            root.collision.iter().find_map(|c| match c.geometry {
                urdf_rs::Geometry::Cylinder { radius, length } => {
                    Some((radius, c.origin.xyz[2] + 0.5 * length))
                }
                _ => None,
            })
        })
        .ok_or_else(|| ModelError::InvalidElement {
            source_name: name,
            element: format!("link \"{}\"", model.root_link),
            problem: "the root link has no collision cylinder".into(),
        })
}
