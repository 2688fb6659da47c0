//! Scene entities (table frame, m): the table; the predicted keyframes (each keyframe's person
//! and robot as a translucent stick figure, the objects at their predicted poses, the keyframe's
//! name); the intervention goals (an arrow from the object's measured pose to its target, the
//! object drawn at the target); the robot's planned path (its tool centre point along the
//! commanded trajectory). Each update first deletes the entities of the one before, so a keyframe
//! or goal that left the solution leaves the view.

use anyhow::{bail, Result};
use assist_model::{
    forward_kinematics, forward_kinematics_with_base, frame_placement, stick_figure, Data, Model, Pose,
};
use assist_msgs::{InterventionGoals, Prediction, RobotCommand, MAX_TRAJECTORY_POINTS};
use assist_robot::Arm;
use assist_wire::{check_goals, check_prediction, pose_of};
use foxglove::messages::{
    line_primitive, scene_entity_deletion, ArrowPrimitive, Color, CubePrimitive, CylinderPrimitive,
    FrameTransforms, KeyValuePair, LinePrimitive, SceneEntity, SceneEntityDeletion, SceneUpdate,
    TextPrimitive, Timestamp,
};
use nalgebra::{Translation3, UnitQuaternion, Vector3};

use crate::convert::{color, point, pose, timestamp, vector, HUMAN, MOVED, OBJECT, ROBOT, TABLE};
use crate::frames::ROOT_FRAME;
use crate::scene::{rejected, SceneData, SceneModel, SceneObject};

/// Opacity of a predicted keyframe's figures.
const KEYFRAME_ALPHA: f64 = 0.35;
/// Thickness of a stick figure's segments, m.
const FIGURE_THICKNESS_M: f64 = 0.015;
/// Thickness of the table top, m (`calibration/objects/table.urdf`).
const TABLE_THICKNESS_M: f64 = assist_robot::setup::TABLE_THICKNESS_M;

fn entity(id: String, stamp: Timestamp) -> SceneEntity {
    SceneEntity {
        timestamp: Some(stamp),
        frame_id: ROOT_FRAME.to_owned(),
        id,
        ..SceneEntity::default()
    }
}

/// An update that replaces every entity of its topic by `entities`.
fn replacing(stamp: Timestamp, entities: Vec<SceneEntity>) -> SceneUpdate {
    SceneUpdate {
        deletions: vec![SceneEntityDeletion {
            timestamp: Some(stamp),
            r#type: scene_entity_deletion::Type::All as i32,
            id: String::new(),
        }],
        entities,
    }
}

fn figure(model: &Model, data: &Data, rgba: Color) -> LinePrimitive {
    LinePrimitive {
        r#type: line_primitive::Type::LineList as i32,
        pose: Some(pose(&Pose::identity())),
        thickness: FIGURE_THICKNESS_M,
        points: stick_figure(model, data)
            .iter()
            .flat_map(|[a, b]| [point(a), point(b)])
            .collect(),
        color: Some(rgba),
        ..LinePrimitive::default()
    }
}

/// The object's cylinder at `t_table_object` (its root at the bottom).
fn cylinder(o: &SceneObject, t_table_object: &Pose, rgba: Color) -> CylinderPrimitive {
    let h = o.shape.height_m;
    let centre = t_table_object * Translation3::new(0.0, 0.0, 0.5 * h);
    CylinderPrimitive {
        pose: Some(pose(&centre)),
        size: Some(vector(&Vector3::new(
            2.0 * o.shape.radius_m,
            2.0 * o.shape.radius_m,
            h,
        ))),
        bottom_scale: 1.0,
        top_scale: 1.0,
        color: Some(rgba),
    }
}

fn text(at: &Vector3<f64>, s: String, rgba: Color) -> TextPrimitive {
    TextPrimitive {
        pose: Some(pose(&Pose::from_parts(
            Translation3::from(*at),
            Default::default(),
        ))),
        billboard: true,
        font_size: 14.0,
        scale_invariant: true,
        color: Some(rgba),
        text: s,
    }
}

/// The table top (static).
pub fn table(model: &SceneModel, stamp: Timestamp) -> SceneUpdate {
    let [hx, hy] = model.table_half_m;
    let mut e = entity("table".into(), stamp);
    e.cubes.push(CubePrimitive {
        pose: Some(pose(&Pose::from_parts(
            Translation3::new(0.0, 0.0, -0.5 * TABLE_THICKNESS_M),
            Default::default(),
        ))),
        size: Some(vector(&Vector3::new(2.0 * hx, 2.0 * hy, TABLE_THICKNESS_M))),
        color: Some(color(TABLE, 1.0)),
    });
    replacing(stamp, vec![e])
}

/// The measured person as an opaque stick figure, from `data.human` after the posture's forward
/// kinematics (the human URDF has no visuals: its layer shows frames only).
pub fn measured_person(model: &SceneModel, data: &SceneData, stamp: Timestamp) -> SceneUpdate {
    let mut e = entity("person".into(), stamp);
    let mut line = figure(&model.human, &data.human, color(HUMAN, 1.0));
    line.thickness = 2.0 * FIGURE_THICKNESS_M;
    e.lines.push(line);
    replacing(stamp, vec![e])
}

/// The predicted keyframes of `msg` (checked against the person's joint count) as entities, and
/// their frames: each keyframe's person, robot and objects under `keyframe/{name}/` (for a URDF
/// layer with that frame prefix, and for checks of what was predicted).
pub fn prediction(
    model: &SceneModel,
    data: &mut SceneData,
    msg: &Prediction,
) -> Result<(SceneUpdate, FrameTransforms)> {
    check_prediction(msg, model.human.nq()).map_err(rejected)?;
    let stamp = timestamp(msg.header.stamp_ns);
    let robot = &model.robot;
    let mut entities = Vec::new();
    let mut tf = FrameTransforms::default();
    for (k, kf) in msg.keyframes[..msg.n_keyframes as usize].iter().enumerate() {
        let name = kf.name.as_str().unwrap_or("?").to_owned();
        let under = format!("keyframe/{name}/");
        let mut e = entity(format!("keyframe/{k}/{name}"), stamp);
        e.metadata = vec![
            KeyValuePair {
                key: "keyframe".into(),
                value: name.clone(),
            },
            KeyValuePair {
                key: "branch".into(),
                value: kf.branch.to_string(),
            },
            KeyValuePair {
                key: "weight".into(),
                value: format!("{:.3}", kf.weight),
            },
        ];
        forward_kinematics(&model.human, &mut data.human, &kf.human_q[..model.human.nq()])?;
        model
            .human_frames
            .transforms_under(&under, &model.human, &data.human, stamp, &mut tf.transforms);
        e.lines
            .push(figure(&model.human, &data.human, color(HUMAN, KEYFRAME_ALPHA)));
        let head = stick_figure(&model.human, &data.human)
            .iter()
            .flat_map(|s| *s)
            .max_by(|a, b| a.z.total_cmp(&b.z))
            .unwrap_or_default();
        // A branch's keyframe says how likely it is (the file's probability or the belief).
        let label = if kf.weight > 0.0 && kf.weight < 1.0 {
            format!("{name} (p {:.2})", kf.weight)
        } else {
            name
        };
        e.texts.push(text(
            &(head + Vector3::new(0.0, 0.0, 0.15)),
            label,
            color(HUMAN, 1.0),
        ));
        if msg.robot_nq as usize == robot.model.nq() {
            let q = &kf.robot_q[..robot.model.nq()];
            if forward_kinematics_with_base(&robot.model, &mut data.robot, &robot.t_table_robot, q).is_ok() {
                e.lines
                    .push(figure(&robot.model, &data.robot, color(ROBOT, KEYFRAME_ALPHA)));
                model.robot_frames.transforms_under(
                    &under,
                    &robot.model,
                    &data.robot,
                    stamp,
                    &mut tf.transforms,
                );
            }
        }
        let n_objects = (msg.n_objects as usize).min(model.objects.len());
        for (i, (o, p)) in model.objects.iter().zip(&kf.objects[..n_objects]).enumerate() {
            if let Ok(t_table_object) = pose_of(p) {
                e.cylinders
                    .push(cylinder(o, &t_table_object, color(OBJECT, KEYFRAME_ALPHA)));
                let d = &mut data.objects[i];
                forward_kinematics_with_base(&o.model, d, &t_table_object, &[])?;
                o.frames
                    .transforms_under(&under, &o.model, d, stamp, &mut tf.transforms);
            }
        }
        entities.push(e);
    }
    Ok((replacing(stamp, entities), tf))
}

/// An arrow from `from` to `to` (table frame, m).
fn arrow(from: &Vector3<f64>, to: &Vector3<f64>, rgba: Color) -> ArrowPrimitive {
    let d = to - from;
    let length = d.norm().max(1e-6);
    let rotation = UnitQuaternion::rotation_between(&Vector3::x(), &d)
        .unwrap_or_else(|| UnitQuaternion::from_axis_angle(&Vector3::z_axis(), std::f64::consts::PI));
    let head = (0.3 * length).min(0.05);
    ArrowPrimitive {
        pose: Some(pose(&Pose::from_parts(
            Translation3::from(*from),
            rotation.to_rotation_matrix(),
        ))),
        shaft_length: length - head,
        shaft_diameter: 0.01,
        head_length: head,
        head_diameter: 0.025,
        color: Some(rgba),
    }
}

/// The goals of `msg`: each an arrow from its object's last measured pose to the target and the
/// object at the target (green when valid, grey while not).
pub fn goals(model: &SceneModel, data: &SceneData, msg: &InterventionGoals) -> Result<SceneUpdate> {
    let goals = check_goals(msg, &model.object_names).map_err(rejected)?;
    let stamp = timestamp(msg.header.stamp_ns);
    let entities = goals
        .iter()
        .map(|g| {
            let o = &model.objects[g.object];
            let rgb = if g.valid { MOVED } else { [150, 150, 150] };
            let from = data.t_table_objects[g.object].translation.vector;
            let to = g.target.translation.vector;
            let mut e = entity(format!("goal/{}", g.id), stamp);
            e.arrows.push(arrow(&from, &to, color(rgb, 1.0)));
            e.cylinders.push(cylinder(o, &g.target, color(rgb, 0.6)));
            let label = format!("{} before {}", o.name, g.before_keyframe);
            e.texts.push(text(
                &(to + Vector3::new(0.0, 0.0, o.shape.height_m + 0.05)),
                label,
                color(rgb, 1.0),
            ));
            e
        })
        .collect();
    Ok(replacing(stamp, entities))
}

/// The tool centre point's path of a command (the commanded arm's joints along the trajectory,
/// the other joints at the robot's last measured configuration); replaces that arm's last path.
pub fn plan(model: &SceneModel, data: &mut SceneData, msg: &RobotCommand) -> Result<SceneUpdate> {
    let Some(arm) = Arm::from_index(msg.arm) else {
        bail!(
            "RobotCommand seq {}: arm {} (0 left, 1 right)",
            msg.header.seq,
            msg.arm
        );
    };
    let n = msg.n_points as usize;
    if n == 0 || n > MAX_TRAJECTORY_POINTS {
        bail!(
            "RobotCommand seq {}: {n} trajectory points (1 to {MAX_TRAJECTORY_POINTS})",
            msg.header.seq
        );
    }
    let robot = &model.robot;
    let tcp = robot.arm(arm).tcp;
    let mut q = data.robot_q.clone();
    let mut points = Vec::with_capacity(n);
    for p in &msg.points[..n] {
        let mut axes = [0.0; 8];
        axes[..7].copy_from_slice(&p.q);
        axes[7] = p.gripper_m;
        robot.set_axes(arm, &axes, &mut q);
        forward_kinematics_with_base(&robot.model, &mut data.robot, &robot.t_table_robot, &q)?;
        points.push(point(
            &frame_placement(&robot.model, &data.robot, tcp).translation.vector,
        ));
    }
    let stamp = timestamp(msg.header.stamp_ns);
    let mut e = entity(format!("plan/{}", arm.name()), stamp);
    e.lines.push(LinePrimitive {
        r#type: line_primitive::Type::LineStrip as i32,
        pose: Some(pose(&Pose::identity())),
        thickness: 0.008,
        points,
        color: Some(color(MOVED, 1.0)),
        ..LinePrimitive::default()
    });
    Ok(SceneUpdate {
        deletions: Vec::new(),
        entities: vec![e],
    })
}
