//! Collision checks of an arm configuration against the table, the objects, the other arm and the
//! person's predicted keyframes, all as capsules (table frame).

use assist_model::{forward_kinematics_with_base, frame_placement, Data, Model, Pose};
use nalgebra::Point3;

use crate::arm::{Arm, Robot};
use crate::config::PlannerConfig;
use crate::geometry::{Capsule, Cylinder, TableTop};

/// Capsules of one arm after forward kinematics: base–shoulder, upper arm, forearm, wrist,
/// gripper (flange to TCP).
pub fn arm_capsules(robot: &Robot, data: &Data, arm: Arm, radii: &[f64; 5]) -> [Capsule; 5] {
    let a = robot.arm(arm);
    let joint = |k: usize| Point3::from(data.t_world_joint[a.joints[k]].translation.vector);
    let frame = |f| Point3::from(frame_placement(&robot.model, data, f).translation.vector);
    let pts = [frame(a.base), joint(1), joint(3), joint(5), frame(a.flange), frame(a.tcp)];
    std::array::from_fn(|i| Capsule {
        a: pts[i],
        b: pts[i + 1],
        radius_m: radii[i],
    })
}

/// Capsules of a person at configuration `q` (floating base first, table frame): each joint to its
/// parent joint, and each frame to its joint (hands, feet, head tips), where they are 2 cm or more apart.
pub fn human_capsules(model: &Model, data: &mut Data, q: &[f64], radius_m: f64, out: &mut Vec<Capsule>) {
    if forward_kinematics_with_base(model, data, &Pose::identity(), q).is_err() {
        return;
    }
    let mut push = |a: Point3<f64>, b: Point3<f64>| {
        if (a - b).norm() >= 0.02 {
            out.push(Capsule { a, b, radius_m });
        }
    };
    for (j, joint) in model.joints.iter().enumerate() {
        if let Some(p) = joint.parent {
            push(
                Point3::from(data.t_world_joint[p].translation.vector),
                Point3::from(data.t_world_joint[j].translation.vector),
            );
        }
    }
    for f in 0..model.frames.len() {
        if let Some(j) = model.frames[f].parent {
            let at = frame_placement(model, data, f).translation.vector;
            push(Point3::from(data.t_world_joint[j].translation.vector), Point3::from(at));
        }
    }
}

/// What the moving arm must stay clear of.
#[derive(Debug, Clone, Default)]
pub struct Obstacles {
    /// Objects other than the one being moved: (name, cylinder).
    pub objects: Vec<(String, Cylinder)>,
    /// The person over the keyframes the motion overlaps.
    pub person: Vec<Capsule>,
}

/// A collision found by [`check_configuration`].
#[derive(Debug, Clone, PartialEq)]
pub struct Collision {
    /// What collided with what, e.g. `forearm – table`.
    pub what: String,
    /// Surface distance, m (below the required clearance).
    pub distance_m: f64,
}

const ARM_PARTS: [&str; 5] = ["base", "upper arm", "forearm", "wrist", "gripper"];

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
    let mine = arm_capsules(robot, data, arm, &config.link_radius_m);
    let other = arm_capsules(robot, data, arm.other(), &config.link_radius_m);
    let hit = |what: String, d: f64, need: f64| {
        if d < need {
            Err(Collision { what, distance_m: d })
        } else {
            Ok(())
        }
    };
    for (part, c) in ARM_PARTS.iter().zip(&mine) {
        hit(format!("{part} – table"), table.capsule_distance(c), config.clearance_table_m)?;
    }
    if let Some((name, o)) = moving.standing {
        for (part, c) in ARM_PARTS.iter().zip(&mine).take(4) {
            hit(format!("{part} – {name}"), o.capsule_distance(c), config.clearance_objects_m)?;
        }
    }
    let movers = ARM_PARTS
        .iter()
        .copied()
        .zip(mine.iter())
        .chain(moving.carried.map(|c| ("carried object", c)));
    for (part, c) in movers {
        for (name, o) in &obstacles.objects {
            hit(format!("{part} – {name}"), o.capsule_distance(c), config.clearance_objects_m)?;
        }
        for h in &obstacles.person {
            hit(format!("{part} – person"), c.distance(h), config.clearance_person_m)?;
        }
        for (op, oc) in ARM_PARTS.iter().zip(&other) {
            hit(
                format!("{part} – other arm's {op}"),
                c.distance(oc),
                config.clearance_arms_m,
            )?;
        }
    }
    Ok(())
}
