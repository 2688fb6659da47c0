//! The adapter's planning parameters (`calibration/robot/adapter.toml`): limits, distances,
//! collision geometry and goal tolerances. SI units (m, rad, s) unless a name says `_deg`.

use std::path::Path;

use serde::Deserialize;

use crate::error::{Result, RobotError};
use crate::separation::SeparationConfig;

/// The gripper as capsules, from the URDF's collision boxes (`calibration/robot/bimanual_iiwa14.urdf`).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GripperGeometry {
    /// One end of the base capsule's axis, flange frame, m.
    pub base_a_m: [f64; 3],
    /// The other end, flange frame, m.
    pub base_b_m: [f64; 3],
    /// Base capsule radius, m.
    pub base_radius_m: f64,
    /// Finger capsule axis from/to along z, finger joint frame, m.
    pub finger_z_m: [f64; 2],
    /// Finger capsule axis offset outward from the contact face (finger y), m.
    pub finger_offset_m: f64,
    /// Finger capsule radius, m.
    pub finger_radius_m: f64,
}

/// Planning parameters, as in the TOML file.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlannerConfig {
    /// Arm joints 1..7 at rest between interventions, degrees (both arms).
    pub rest_deg: [f64; 7],
    /// Arm joints 1..7 of the working posture: the IK's seed and null-space target, degrees.
    pub work_posture_deg: [f64; 7],
    /// Fraction of each joint's rated speed (URDF `velocity`) a plan may use, (0, 1].
    pub velocity_scale: f64,
    /// Acceleration limit per arm joint, rad/s².
    pub acceleration_rad_s2: [f64; 7],
    /// Finger speed limit, m/s (each finger).
    pub gripper_speed_mps: f64,
    /// Finger acceleration limit, m/s².
    pub gripper_acceleration_mps2: f64,
    /// Open finger position, m (each finger).
    pub gripper_open_m: f64,
    /// Approach and retreat distance along the approach axis, m.
    pub pre_grasp_m: f64,
    /// Heights of a carried object's bottom above the table, tried in order (low first, then over
    /// the other objects), m.
    pub carry_heights_m: Vec<f64>,
    /// Longest planar move done as a push, m.
    pub push_max_m: f64,
    /// Approach pitch angles below the horizontal, tried in order, degrees.
    pub approach_pitch_deg: Vec<f64>,
    /// Step of grasp candidates around the object's axis, degrees.
    pub approach_yaw_step_deg: f64,
    /// Candidates on each side of the direction from the arm's base.
    pub approach_yaw_steps: usize,
    /// Capsule radii: base–shoulder, upper arm, forearm, wrist (joint 6 to the flange), m.
    pub link_radius_m: [f64; 4],
    /// The gripper's capsules.
    pub gripper: GripperGeometry,
    /// Required clearance to the table top, m.
    pub clearance_table_m: f64,
    /// Required clearance to objects other than the moved one, m.
    pub clearance_objects_m: f64,
    /// Required clearance to the person's current (sensed) posture, m.
    pub clearance_person_m: f64,
    /// Required clearance to the person's predicted postures before the intervention, m (smaller:
    /// the robot acts now, and when the person reaches them is not predicted).
    pub clearance_predicted_person_m: f64,
    /// Required clearance between the two arms, m.
    pub clearance_arms_m: f64,
    /// Radius of the person's segment capsules where no rule of `human_radii_m` applies, m.
    pub human_radius_m: f64,
    /// Capsule radius by the name of the joint whose body the segment belongs to: the longest key
    /// contained in the joint name wins (`wrist` → the hand), m.
    pub human_radii_m: std::collections::BTreeMap<String, f64>,
    /// Time step of the collision and limit checks along a trajectory, s.
    pub check_step_s: f64,
    /// A goal is reached when the object is this close to the target, m.
    pub goal_position_tolerance_m: f64,
    /// ... and its orientation this close, degrees.
    pub goal_angle_tolerance_deg: f64,
    /// Objects must stand this far inside the table edges, m.
    pub table_edge_margin_m: f64,
    /// Objects symmetric about their vertical axis: their heading is free at the place.
    pub symmetric_objects: Vec<String>,
    /// Speed and separation monitoring while an arm moves (defaults when the table is absent).
    #[serde(default)]
    pub separation: SeparationConfig,
}

impl PlannerConfig {
    /// Reads and checks the file.
    pub fn from_file(path: impl AsRef<Path>) -> Result<Self> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|e| RobotError::Config {
            source_name: path.display().to_string(),
            message: e.to_string(),
        })?;
        Self::from_toml(&text, &path.display().to_string())
    }

    /// Parses and checks TOML text; `source_name` names it in errors.
    pub fn from_toml(text: &str, source_name: &str) -> Result<Self> {
        let cfg: Self = toml::from_str(text).map_err(|e| RobotError::Config {
            source_name: source_name.to_owned(),
            message: e.to_string(),
        })?;
        cfg.check(source_name)?;
        Ok(cfg)
    }

    fn check(&self, source_name: &str) -> Result<()> {
        let bad = |message: String| {
            Err(RobotError::Config {
                source_name: source_name.to_owned(),
                message,
            })
        };
        if !(self.velocity_scale > 0.0 && self.velocity_scale <= 1.0) {
            return bad(format!("velocity_scale {} is not in (0, 1]", self.velocity_scale));
        }
        let positive = [
            ("gripper_speed_mps", self.gripper_speed_mps),
            ("gripper_acceleration_mps2", self.gripper_acceleration_mps2),
            ("gripper_open_m", self.gripper_open_m),
            ("pre_grasp_m", self.pre_grasp_m),
            ("check_step_s", self.check_step_s),
            ("goal_position_tolerance_m", self.goal_position_tolerance_m),
            ("goal_angle_tolerance_deg", self.goal_angle_tolerance_deg),
            ("human_radius_m", self.human_radius_m),
        ];
        for (name, v) in positive {
            if !(v.is_finite() && v > 0.0) {
                return bad(format!("{name} = {v} must be a positive number"));
            }
        }
        if let Some(a) = self
            .acceleration_rad_s2
            .iter()
            .find(|a| !(a.is_finite() && **a > 0.0))
        {
            return bad(format!(
                "acceleration_rad_s2 holds {a}, every entry must be positive"
            ));
        }
        if self.carry_heights_m.is_empty()
            || self.carry_heights_m.iter().any(|h| !(h.is_finite() && *h > 0.0))
        {
            return bad(format!(
                "carry_heights_m {:?} must hold positive heights",
                self.carry_heights_m
            ));
        }
        if self.approach_pitch_deg.is_empty() {
            return bad("approach_pitch_deg is empty".into());
        }
        self.separation.check().or_else(bad)
    }

    /// The capsule radius of a person's segment on the body of joint `joint_name`, m.
    pub fn human_radius(&self, joint_name: &str) -> f64 {
        self.human_radii_m
            .iter()
            .filter(|(k, _)| joint_name.contains(k.as_str()))
            .max_by_key(|(k, _)| k.len())
            .map_or(self.human_radius_m, |(_, r)| *r)
    }

    /// The goal's angle tolerance, rad.
    pub fn goal_angle_tolerance_rad(&self) -> f64 {
        self.goal_angle_tolerance_deg.to_radians()
    }
}
