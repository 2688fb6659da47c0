//! Collision checks of an arm configuration against the table, the objects, the other arm and the
//! person's predicted keyframes, all as capsules (table frame).

use assist_model::{forward_kinematics_with_base, frame_placement, Data, Model, Pose};
use nalgebra::Point3;

use crate::arm::{Arm, Robot};
use crate::config::PlannerConfig;
use crate::geometry::{Capsule, Cylinder, TableTop};

/// Number of capsules of one arm: base–shoulder, upper arm, forearm, wrist, gripper base, two fingers.
pub const ARM_CAPSULES: usize = 7;

/// Capsules of one arm after forward kinematics: base–shoulder, upper arm, forearm and wrist
/// (between joint origins, radii `config.link_radius_m`), the gripper base and the two fingers
/// (`config.gripper`, in the flange and finger frames: they follow the fingers' opening).
pub fn arm_capsules(robot: &Robot, data: &Data, arm: Arm, config: &PlannerConfig) -> [Capsule; ARM_CAPSULES] {
    let a = robot.arm(arm);
    let joint = |k: usize| Point3::from(data.t_world_joint[a.joints[k]].translation.vector);
    let flange = frame_placement(&robot.model, data, a.flange);
    let pts = [
        Point3::from(frame_placement(&robot.model, data, a.base).translation.vector),
        joint(1),
        joint(3),
        joint(5),
        Point3::from(flange.translation.vector),
    ];
    let r = &config.link_radius_m;
    let g = &config.gripper;
    let finger = |k: usize, side: f64| {
        let t = data.t_world_joint[a.fingers[k]];
        Capsule {
            a: t * Point3::new(0.0, side * g.finger_offset_m, g.finger_z_m[0]),
            b: t * Point3::new(0.0, side * g.finger_offset_m, g.finger_z_m[1]),
            radius_m: g.finger_radius_m,
        }
    };
    [
        Capsule {
            a: pts[0],
            b: pts[1],
            radius_m: r[0],
        },
        Capsule {
            a: pts[1],
            b: pts[2],
            radius_m: r[1],
        },
        Capsule {
            a: pts[2],
            b: pts[3],
            radius_m: r[2],
        },
        Capsule {
            a: pts[3],
            b: pts[4],
            radius_m: r[3],
        },
        Capsule {
            a: flange * Point3::from(g.base_a_m),
            b: flange * Point3::from(g.base_b_m),
            radius_m: g.base_radius_m,
        },
        finger(0, 1.0),
        finger(1, -1.0),
    ]
}

/// Capsules of a person at configuration `q` (floating base first, table frame): each joint to its
/// parent joint, and each frame to its joint (hands, feet, head tips), where they are 2 cm or more
/// apart. A capsule lies on the body of the joint it starts from; its radius is `radius_m(name of
/// that joint)`, m.
pub fn human_capsules(
    model: &Model,
    data: &mut Data,
    q: &[f64],
    radius_m: impl Fn(&str) -> f64,
    out: &mut Vec<Capsule>,
) {
    if forward_kinematics_with_base(model, data, &Pose::identity(), q).is_err() {
        return;
    }
    let mut push = |body: usize, a: Point3<f64>, b: Point3<f64>| {
        if (a - b).norm() >= 0.02 {
            out.push(Capsule {
                a,
                b,
                radius_m: radius_m(&model.joints[body].name),
            });
        }
    };
    for (j, joint) in model.joints.iter().enumerate() {
        if let Some(p) = joint.parent {
            push(
                p,
                Point3::from(data.t_world_joint[p].translation.vector),
                Point3::from(data.t_world_joint[j].translation.vector),
            );
        }
    }
    for f in 0..model.frames.len() {
        if let Some(j) = model.frames[f].parent {
            let at = frame_placement(model, data, f).translation.vector;
            push(
                j,
                Point3::from(data.t_world_joint[j].translation.vector),
                Point3::from(at),
            );
        }
    }
}

/// What the moving arm must stay clear of.
#[derive(Debug, Clone, Default)]
pub struct Obstacles {
    /// Objects other than the one being moved: (name, cylinder).
    pub objects: Vec<(String, Cylinder)>,
    /// The person now (the sensed posture).
    pub person: Vec<Capsule>,
    /// The person at the predicted keyframes the motion may overlap.
    pub predicted_person: Vec<Capsule>,
    /// Bounding spheres of `person` then `predicted_person` (broad phase).
    spheres: Vec<(Point3<f64>, f64)>,
}

impl Obstacles {
    /// The obstacles, with their bounding spheres.
    pub fn new(
        objects: Vec<(String, Cylinder)>,
        person: Vec<Capsule>,
        predicted_person: Vec<Capsule>,
    ) -> Self {
        let spheres = person
            .iter()
            .chain(&predicted_person)
            .map(Capsule::bounding_sphere)
            .collect();
        Self {
            objects,
            person,
            predicted_person,
            spheres,
        }
    }
}

/// A sphere around a cylinder: (centre, radius m).
fn cylinder_sphere(c: &Cylinder) -> (Point3<f64>, f64) {
    let centre = c.t_table_cylinder * Point3::new(0.0, 0.0, 0.5 * c.height_m);
    (centre, c.radius_m.hypot(0.5 * c.height_m))
}

/// A collision found by [`check_configuration`].
#[derive(Debug, Clone, PartialEq)]
pub struct Collision {
    /// What collided with what, e.g. `forearm – table`.
    pub what: String,
    /// Surface distance, m (below the required clearance).
    pub distance_m: f64,
}

const CARRIED: &str = "carried object";
const ARM_PARTS: [&str; ARM_CAPSULES] = [
    "base",
    "upper arm",
    "forearm",
    "wrist",
    "gripper",
    "left finger",
    "right finger",
];
/// Capsules that must come close to the moved object or the predicted hands: gripper and fingers.
const HAND_PARTS: usize = 3;

/// The object being moved, as the collision check sees it at one instant.
#[derive(Debug, Clone, Copy, Default)]
pub struct Moving<'a> {
    /// Its capsule while grasped or pushed (checked against everything but the table).
    pub carried: Option<&'a Capsule>,
    /// Its capsule while it stands, before contact or after release (checked against the arm's
    /// links except the gripper, which must come close to grasp or push it).
    pub standing: Option<&'a (&'a str, Cylinder)>,
}

/// Checks the arm `arm` at the configuration in `data` (after forward kinematics of the whole
/// robot), with the object it moves.
pub fn check_configuration(
    robot: &Robot,
    data: &Data,
    arm: Arm,
    moving: Moving,
    table: &TableTop,
    obstacles: &Obstacles,
    config: &PlannerConfig,
) -> Result<(), Collision> {
    let mine = arm_capsules(robot, data, arm, config);
    let other = arm_capsules(robot, data, arm.other(), config);
    for (part, c) in ARM_PARTS.iter().zip(&mine) {
        if table.capsule_distance_lower_bound(c) < config.clearance_table_m {
            hit(
                || format!("{part} – table"),
                table.capsule_distance(c),
                config.clearance_table_m,
            )?;
        }
    }
    if let Some((name, o)) = moving.standing {
        let sphere = cylinder_sphere(o);
        for (part, c) in ARM_PARTS.iter().zip(&mine).take(ARM_CAPSULES - HAND_PARTS) {
            if c.distance_lower_bound(&sphere) < config.clearance_objects_m {
                hit(
                    || format!("{part} – {name}"),
                    o.capsule_distance(c),
                    config.clearance_objects_m,
                )?;
            }
        }
    }
    let movers = ARM_PARTS
        .iter()
        .copied()
        .zip(mine.iter())
        .enumerate()
        .chain(moving.carried.map(|c| (ARM_CAPSULES, (CARRIED, c))));
    for (index, (part, c)) in movers {
        check_mover(index, part, c, &other, obstacles, config)?;
    }
    Ok(())
}

/// A [`Collision`] of `what` at surface distance `d` if that is below the clearance `need`, m (the
/// name is only made for a collision).
fn hit(what: impl FnOnce() -> String, d: f64, need: f64) -> Result<(), Collision> {
    if d < need {
        Err(Collision {
            what: what(),
            distance_m: d,
        })
    } else {
        Ok(())
    }
}

/// Checks one moving capsule `c` (the arm's capsule number `index`, or [`ARM_CAPSULES`] for the
/// carried object), named `part`, against the objects, the person now and at the predicted
/// keyframes, and the `other` arm's capsules, in this order.
fn check_mover(
    index: usize,
    part: &str,
    c: &Capsule,
    other: &[Capsule; ARM_CAPSULES],
    obstacles: &Obstacles,
    config: &PlannerConfig,
) -> Result<(), Collision> {
    for (name, o) in &obstacles.objects {
        if c.distance_lower_bound(&cylinder_sphere(o)) < config.clearance_objects_m {
            hit(
                || format!("{part} – {name}"),
                o.capsule_distance(c),
                config.clearance_objects_m,
            )?;
        }
    }
    // The predicted postures bound the arm's links only: the gripper, fingers and moved object end
    // where the solver put the object, next to the predicted hands by design (the solver's
    // own constraints keep the person clear of it there); they keep clear of the person now.
    let later_count = if index >= ARM_CAPSULES - HAND_PARTS {
        0
    } else {
        obstacles.predicted_person.len()
    };
    let now = obstacles
        .person
        .iter()
        .map(|h| (h, "person", config.clearance_person_m));
    let later = obstacles.predicted_person[..later_count]
        .iter()
        .map(|h| (h, "predicted person", config.clearance_predicted_person_m));
    for ((h, who, need), s) in now.chain(later).zip(&obstacles.spheres) {
        if c.distance_lower_bound(s) < need {
            hit(|| format!("{part} – {who}"), c.distance(h), need)?;
        }
    }
    for (op, oc) in ARM_PARTS.iter().zip(other) {
        if c.distance_lower_bound(&oc.bounding_sphere()) < config.clearance_arms_m {
            hit(
                || format!("{part} – other arm's {op}"),
                c.distance(oc),
                config.clearance_arms_m,
            )?;
        }
    }
    Ok(())
}
