//! The cell as the view draws it: [`SceneModel`] (immutable: the scenario's person, robot and
//! objects with their frame lists, shapes and URDF texts) and [`SceneData`] (mutable: the
//! kinematics buffers and the latest measured state), and the handlers that turn the measured
//! messages (HumanPosture, RobotState, ObjectPoses) into frame transforms and joint states.

use std::path::{Path, PathBuf};

use anyhow::{bail, Context, Result};
use assist_ergonomics::reba_angles::PostureContext;
use assist_model::human::generator::human_urdf;
use assist_model::{forward_kinematics, forward_kinematics_with_base, Data, Model, Pose};
use assist_msgs::{HumanPosture, ObjectPoses, Rejection, RobotState};
use assist_robot::shapes::ObjectShape;
use assist_robot::{PlannerConfig, Robot};
use assist_scenario::Scenario;
use assist_wire::{check_object_poses, check_posture, check_robot_state};
use foxglove::messages::{FrameTransforms, JointState, JointStates, Timestamp};

use crate::camera::CameraModel;
use crate::convert::timestamp;
use crate::frames::BodyFrames;

/// A movable object of the cell.
#[derive(Debug, Clone)]
pub struct SceneObject {
    /// Its name in the scenario and in messages.
    pub name: String,
    /// Its model (fixed base: the root frame is the object's pose).
    pub model: Model,
    /// Its frames, prefix = its name.
    pub frames: BodyFrames,
    /// The collision cylinder, drawn for it.
    pub shape: ObjectShape,
    /// Its pose before any measurement (the scenario's), table frame.
    pub t_table_initial: Pose,
}

/// A file the recording carries along (a URDF, the scenario).
#[derive(Debug, Clone)]
pub struct Attachment {
    /// The name in the recording (`robot.urdf`, `scenario.toml`, …).
    pub name: String,
    /// Media type (`application/xml`, `application/toml`).
    pub media_type: String,
    /// The text.
    pub text: String,
}

/// The immutable scene.
#[derive(Debug, Clone)]
pub struct SceneModel {
    /// The scenario's name.
    pub scenario: String,
    /// The person (floating base in the table frame) and its frames (prefix `human`).
    pub human: Model,
    /// The person's frames.
    pub human_frames: BodyFrames,
    /// The robot (placement, arms, resting configuration).
    pub robot: Robot,
    /// The robot's frames (prefix `robot`).
    pub robot_frames: BodyFrames,
    /// The objects, in the scenario's order.
    pub objects: Vec<SceneObject>,
    /// Table half extents (x, y), m, table frame (top at z = 0).
    pub table_half_m: [f64; 2],
    /// The URDFs (person, robot, objects) and the scenario file.
    pub attachments: Vec<Attachment>,
    /// The objects' names, in order (for the message checks).
    pub object_names: Vec<String>,
    /// How REBA scores the person's postures (seated or standing, the cane arm supported).
    pub posture: PostureContext,
    /// The scene camera, when the calibration has one.
    pub camera: Option<CameraModel>,
}

fn read(path: &Path) -> Result<String> {
    std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))
}

fn attachment(name: String, media_type: &str, text: String) -> Attachment {
    Attachment {
        name,
        media_type: media_type.to_owned(),
        text,
    }
}

impl SceneModel {
    /// The scene of scenario `name` (a name under `<calibration>/scenarios` or a `.toml` path),
    /// with the robot adapter's planner configuration `<calibration>/robot/adapter.toml`.
    pub fn load(calibration: &Path, name: &str) -> Result<Self> {
        let file = assist_world::scenario_file(calibration, name);
        let scn = Scenario::load(&file, calibration)
            .with_context(|| format!("loading scenario {}", file.display()))?;
        let config = PlannerConfig::from_file(calibration.join("robot/adapter.toml"))?;
        let w = &scn.world;
        let robot = Robot::new(w.robot.clone(), w.t_table_robot, w.robot_home.clone(), &config)?;
        let robot_urdf: PathBuf = calibration.join(&scn.spec.world.robot);
        let mut attachments = vec![
            attachment(
                "human.urdf".into(),
                "application/xml",
                human_urdf(&w.subject.profile.parameters()),
            ),
            attachment("robot.urdf".into(), "application/xml", read(&robot_urdf)?),
            attachment("scenario.toml".into(), "application/toml", read(&file)?),
        ];
        let mut objects = Vec::new();
        for o in &w.objects {
            let symmetric = config.symmetric_objects.contains(&o.name);
            objects.push(SceneObject {
                name: o.name.clone(),
                model: o.model.clone(),
                frames: BodyFrames::new(&o.model, &o.name),
                shape: ObjectShape::from_urdf(&o.name, &o.urdf, symmetric)?,
                t_table_initial: o.t_table_object,
            });
            attachments.push(attachment(
                format!("{}.urdf", o.name),
                "application/xml",
                read(&o.urdf)?,
            ));
        }
        Ok(Self {
            scenario: scn.spec.name.clone(),
            human_frames: BodyFrames::new(&w.subject.model, "human"),
            human: w.subject.model.clone(),
            robot_frames: BodyFrames::new(&robot.model, "robot"),
            robot,
            object_names: objects.iter().map(|o| o.name.clone()).collect(),
            objects,
            table_half_m: [w.table.half_x_m, w.table.half_y_m],
            attachments,
            posture: scn.reba_context(),
            camera: CameraModel::load(calibration)?,
        })
    }
}

/// The mutable side: kinematics buffers and the latest measured robot and object state.
pub struct SceneData {
    /// Kinematics of the person.
    pub human: Data,
    /// Kinematics of the robot.
    pub robot: Data,
    /// Kinematics of each object.
    pub objects: Vec<Data>,
    /// The robot's latest measured configuration (its resting one until a RobotState came).
    pub robot_q: Vec<f64>,
    /// Each object's latest measured pose (its initial one until measured), table frame.
    pub t_table_objects: Vec<Pose>,
}

impl SceneData {
    /// Buffers for `model`, the robot at rest and the objects at their initial poses.
    pub fn new(model: &SceneModel) -> Self {
        Self {
            human: Data::new(&model.human),
            robot: Data::new(&model.robot.model),
            objects: model.objects.iter().map(|o| Data::new(&o.model)).collect(),
            robot_q: model.robot.home_q.clone(),
            t_table_objects: model.objects.iter().map(|o| o.t_table_initial).collect(),
        }
    }
}

/// A message check's rejection as an error (its message and kind).
pub(crate) fn rejected(r: Rejection) -> anyhow::Error {
    anyhow::anyhow!("{} ({})", r.message, r.kind)
}

fn joint_states(model: &Model, q: &[f64], stamp: Timestamp) -> JointStates {
    JointStates {
        timestamp: Some(stamp),
        joints: model
            .joints
            .iter()
            .zip(q)
            .map(|(j, &v)| JointState {
                name: j.name.clone(),
                position: Some(v),
                ..JointState::default()
            })
            .collect(),
    }
}

/// The person's frames and joint states (rad; m for the base position) of a posture message.
pub fn posture(
    model: &SceneModel,
    data: &mut SceneData,
    msg: &HumanPosture,
) -> Result<(FrameTransforms, JointStates)> {
    let q = check_posture(msg, model.human.nq()).map_err(rejected)?;
    forward_kinematics(&model.human, &mut data.human, &q)?;
    let stamp = timestamp(msg.header.stamp_ns);
    let mut tf = FrameTransforms::default();
    model
        .human_frames
        .transforms(&model.human, &data.human, stamp, &mut tf.transforms);
    Ok((tf, joint_states(&model.human, &q, stamp)))
}

/// The robot's frames and joint states (rad; m for the fingers) of a state message.
pub fn robot_state(
    model: &SceneModel,
    data: &mut SceneData,
    msg: &RobotState,
) -> Result<(FrameTransforms, JointStates)> {
    check_robot_state(msg).map_err(rejected)?;
    let robot = &model.robot.model;
    if msg.nq as usize != robot.nq() {
        bail!(
            "RobotState seq {}: {} joints, the robot model has {}",
            msg.header.seq,
            msg.nq,
            robot.nq()
        );
    }
    data.robot_q.copy_from_slice(&msg.q[..robot.nq()]);
    forward_kinematics_with_base(robot, &mut data.robot, &model.robot.t_table_robot, &data.robot_q)?;
    let stamp = timestamp(msg.header.stamp_ns);
    let mut tf = FrameTransforms::default();
    model
        .robot_frames
        .transforms(robot, &data.robot, stamp, &mut tf.transforms);
    Ok((tf, joint_states(robot, &data.robot_q, stamp)))
}

/// The frames of the objects a detector message names.
pub fn object_poses(model: &SceneModel, data: &mut SceneData, msg: &ObjectPoses) -> Result<FrameTransforms> {
    let poses = check_object_poses(msg, &model.object_names).map_err(rejected)?;
    let stamp = timestamp(msg.header.stamp_ns);
    let mut tf = FrameTransforms::default();
    for (i, t_table_object) in poses {
        let o = &model.objects[i];
        data.t_table_objects[i] = t_table_object;
        forward_kinematics_with_base(&o.model, &mut data.objects[i], &t_table_object, &[])?;
        o.frames
            .transforms(&o.model, &data.objects[i], stamp, &mut tf.transforms);
    }
    Ok(tf)
}
