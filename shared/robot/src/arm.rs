//! The bimanual robot as the adapter sees it: which joints and frames make each arm, their limits,
//! and where the robot stands on the table.

use assist_model::{FrameId, JointId, Model, Pose};

use crate::config::PlannerConfig;
use crate::error::Result;

/// One of the two arms (index 0 left, 1 right, as in the messages).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Arm {
    /// The robot's left arm.
    Left,
    /// The robot's right arm.
    Right,
}

impl Arm {
    /// Both arms.
    pub const BOTH: [Arm; 2] = [Arm::Left, Arm::Right];

    /// Index in messages and arrays (0 left, 1 right).
    pub fn index(self) -> usize {
        match self {
            Arm::Left => 0,
            Arm::Right => 1,
        }
    }

    /// From a message index; anything but 0 and 1 is `None`.
    pub fn from_index(index: u32) -> Option<Self> {
        match index {
            0 => Some(Arm::Left),
            1 => Some(Arm::Right),
            _ => None,
        }
    }

    /// The other arm.
    pub fn other(self) -> Self {
        match self {
            Arm::Left => Arm::Right,
            Arm::Right => Arm::Left,
        }
    }

    /// `left` or `right`, the URDF's name prefix.
    pub fn name(self) -> &'static str {
        match self {
            Arm::Left => "left",
            Arm::Right => "right",
        }
    }
}

/// Number of axes a plan moves per arm: 7 joints and the gripper (both fingers move together).
pub const AXES: usize = 8;

/// Limits of the axes of one arm: 7 joints (rad) and the gripper (m, per finger).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AxisLimits {
    /// Lower position limit.
    pub lower: [f64; AXES],
    /// Upper position limit.
    pub upper: [f64; AXES],
    /// Speed limit used for planning (rated speed × velocity scale), per s.
    pub velocity: [f64; AXES],
    /// Acceleration limit, per s².
    pub acceleration: [f64; AXES],
}

/// The joints and frames of one arm in the robot model.
#[derive(Debug, Clone, PartialEq)]
pub struct ArmJoints {
    /// Which arm.
    pub arm: Arm,
    /// Joints 1..7, model indices (= positions in q).
    pub joints: [JointId; 7],
    /// The two finger joints (prismatic, m).
    pub fingers: [JointId; 2],
    /// Arm base frame (`{side}_iiwa_link_0`).
    pub base: FrameId,
    /// Flange frame (`{side}_iiwa_link_ee`).
    pub flange: FrameId,
    /// Tool centre point (`{side}_tcp`): z = approach, y = closing direction.
    pub tcp: FrameId,
    /// Planning limits.
    pub limits: AxisLimits,
}

/// The immutable robot: model, placement on the table, arms, its resting configuration and the
/// working posture of the IK.
#[derive(Debug, Clone)]
pub struct Robot {
    /// The bimanual model (fixed base, root = torso).
    pub model: Model,
    /// Torso pose in the table frame (a calibration result).
    pub t_table_robot: Pose,
    /// Left and right arm.
    pub arms: [ArmJoints; 2],
    /// Configuration between interventions, model order (rad, m).
    pub home_q: Vec<f64>,
    /// Arm joints 1..7 of the working posture (IK seed and null-space target), rad.
    pub work_posture: [f64; 7],
}

impl Robot {
    /// Finds both arms in `model`; `scenario_q` is a full configuration whose fingers (and any other
    /// joints) are kept while the arms rest at `config.rest_deg` (URDF names `{side}_iiwa_joint_1..7`, `{side}_gripper_finger_
    /// {left,right}_joint`, `{side}_iiwa_link_0`, `{side}_iiwa_link_ee`, `{side}_tcp`).
    pub fn new(
        model: Model,
        t_table_robot: Pose,
        scenario_q: Vec<f64>,
        config: &PlannerConfig,
    ) -> Result<Self> {
        model.check_configuration(&scenario_q)?;
        let arm = |arm: Arm| -> Result<ArmJoints> {
            let side = arm.name();
            let mut joints = [0; 7];
            for (k, j) in joints.iter_mut().enumerate() {
                *j = model.joint_id(&format!("{side}_iiwa_joint_{}", k + 1))?;
            }
            let fingers = [
                model.joint_id(&format!("{side}_gripper_finger_left_joint"))?,
                model.joint_id(&format!("{side}_gripper_finger_right_joint"))?,
            ];
            let mut limits = AxisLimits {
                lower: [0.0; AXES],
                upper: [0.0; AXES],
                velocity: [0.0; AXES],
                acceleration: [0.0; AXES],
            };
            for (k, &j) in joints.iter().enumerate() {
                let l = &model.joints[j].limits;
                limits.lower[k] = l.lower;
                limits.upper[k] = l.upper;
                limits.velocity[k] = l.velocity * config.velocity_scale;
                limits.acceleration[k] = config.acceleration_rad_s2[k];
            }
            let f = &model.joints[fingers[0]].limits;
            limits.lower[7] = f.lower;
            limits.upper[7] = f.upper.min(config.gripper_open_m);
            limits.velocity[7] = config.gripper_speed_mps;
            limits.acceleration[7] = config.gripper_acceleration_mps2;
            Ok(ArmJoints {
                arm,
                joints,
                fingers,
                base: model.frame_id(&format!("{side}_iiwa_link_0"))?,
                flange: model.frame_id(&format!("{side}_iiwa_link_ee"))?,
                tcp: model.frame_id(&format!("{side}_tcp"))?,
                limits,
            })
        };
        let arms = [arm(Arm::Left)?, arm(Arm::Right)?];
        let mut home_q = scenario_q;
        for a in &arms {
            for (k, &j) in a.joints.iter().enumerate() {
                home_q[j] = config.rest_deg[k]
                    .to_radians()
                    .clamp(a.limits.lower[k], a.limits.upper[k]);
            }
        }
        Ok(Self {
            model,
            t_table_robot,
            arms,
            home_q,
            work_posture: config.work_posture_deg.map(f64::to_radians),
        })
    }

    /// The joints of `arm`.
    pub fn arm(&self, arm: Arm) -> &ArmJoints {
        &self.arms[arm.index()]
    }

    /// The 8 axes of `arm` (7 joints, the first finger) read from a full configuration.
    pub fn axes(&self, arm: Arm, q: &[f64]) -> [f64; AXES] {
        let a = self.arm(arm);
        let mut out = [0.0; AXES];
        for (o, &j) in out.iter_mut().zip(&a.joints) {
            *o = q[j];
        }
        out[7] = q[a.fingers[0]];
        out
    }

    /// Writes the 8 axes of `arm` into a full configuration (both fingers get the gripper value).
    pub fn set_axes(&self, arm: Arm, axes: &[f64; AXES], q: &mut [f64]) {
        let a = self.arm(arm);
        for (&j, v) in a.joints.iter().zip(axes) {
            q[j] = *v;
        }
        q[a.fingers[0]] = axes[7];
        q[a.fingers[1]] = axes[7];
    }
}
