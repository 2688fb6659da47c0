//! Subject profiles (`calibration/subjects/*.toml`): anthropometry plus impairments, applied to the
//! human [`Model`] at load time, and the data the solver's scenarios need (cane, wheelchair,
//! preferred posture, objective weights).
//!
//! Angles are in degrees in the file and radians in memory. Unknown keys are rejected.

use std::path::Path;

use nalgebra::Vector3;
use serde::Deserialize;

use super::anthropometry::Sex;
use super::generator::{human_urdf, HumanParameters, SegmentScale};
use crate::error::{ModelError, Result};
use crate::model::{JointId, Model};
use crate::urdf::{load_urdf_str, RootJoint};

/// Which hand.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Hand {
    /// The subject's left hand (`l_` frames).
    Left,
    /// The subject's right hand (`r_` frames).
    Right,
}

impl Hand {
    /// Frame/joint prefix: `l` or `r`.
    pub fn prefix(self) -> &'static str {
        match self {
            Hand::Left => "l",
            Hand::Right => "r",
        }
    }

    /// Shaft direction of a cane held in this hand (grasp → tip) in its power-grasp frame: a
    /// T-handle cane is gripped across its handle (grasp z forward, thumb on top), and the shaft
    /// leaves the fist downwards, which is grasp +y for the left hand and −y for the right
    /// (y = z × x, x the palm normal).
    pub fn cane_shaft(self) -> Vector3<f64> {
        match self {
            Hand::Left => Vector3::y(),
            Hand::Right => -Vector3::y(),
        }
    }
}

/// A joint held at one angle (cast, arthrodesis).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LockedJoint {
    /// Joint name in the human model.
    pub joint: String,
    /// Angle, degrees.
    pub angle_deg: f64,
}

/// A reduced range of motion.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RangeLimit {
    /// Joint name.
    pub joint: String,
    /// Lower limit, degrees.
    pub lower_deg: f64,
    /// Upper limit, degrees.
    pub upper_deg: f64,
}

/// A weak joint: its torque capacity is `capacity_scale` times the healthy one.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WeakJoint {
    /// Joint name.
    pub joint: String,
    /// Factor in (0, 1] on the model's effort limit.
    pub capacity_scale: f64,
}

/// Walking cane held in one hand: the hand is fixed to the handle, the tip stands on the floor and
/// pushes the hand up with `support_force_n`.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Cane {
    /// Hand on the handle.
    pub hand: Hand,
    /// Handle (power-grasp point) to tip, m.
    pub length_m: f64,
    /// Upward force of the cane on the hand, N (the share of body weight on the cane).
    pub support_force_n: f64,
}

impl Cane {
    /// The tip in the holding hand's power-grasp frame, m.
    pub fn tip_in_grasp_m(&self) -> Vector3<f64> {
        self.hand.cane_shaft() * self.length_m
    }
}

/// Seated in a wheelchair: the pelvis's `seat_contact` frame is on the seat, the legs are fixed.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Wheelchair {
    /// Seat surface above the floor, m.
    pub seat_height_m: f64,
    /// Hip flexion of the fixed legs, degrees.
    pub hip_flexion_deg: f64,
    /// Knee flexion of the fixed legs, degrees.
    pub knee_flexion_deg: f64,
}

/// One joint of the preferred posture, degrees.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PostureJoint {
    /// Joint name.
    pub joint: String,
    /// Preferred angle, degrees.
    pub angle_deg: f64,
}

/// Weights of the secondary (ergonomic) objectives of this subject.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObjectiveWeights {
    /// Weight of the posture term (squared distance to the preferred posture, rad²).
    pub posture: f64,
    /// Weight of the static effort term ((N·m)²).
    pub static_effort: f64,
    /// Weight of the spine loading term ((N·m)²).
    pub spine_loading: f64,
}

/// A subject profile as written in TOML.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SubjectProfile {
    /// Short identifier.
    pub name: String,
    /// One-line description of the case.
    pub description: String,
    /// Stature, m.
    pub height_m: f64,
    /// Body mass, kg.
    pub mass_kg: f64,
    /// de Leva table.
    pub sex: Sex,
    /// Per-segment length factors (default 1: the table's proportions; the skeleton adapter fits
    /// them to a recording).
    #[serde(default)]
    pub segment_scale: SegmentScale,
    /// Joints held at one angle.
    #[serde(default)]
    pub locked_joint: Vec<LockedJoint>,
    /// Reduced ranges.
    #[serde(default)]
    pub range: Vec<RangeLimit>,
    /// Weak joints.
    #[serde(default)]
    pub weak_joint: Vec<WeakJoint>,
    /// Cane, if the subject uses one.
    pub cane: Option<Cane>,
    /// Wheelchair, if seated.
    pub wheelchair: Option<Wheelchair>,
    /// Preferred posture (joints not listed prefer 0).
    #[serde(default)]
    pub preferred_posture: Vec<PostureJoint>,
    /// Objective weights.
    pub weights: ObjectiveWeights,
}

/// A profile applied to its human model.
#[derive(Debug, Clone)]
pub struct Subject {
    /// The profile as read.
    pub profile: SubjectProfile,
    /// The human model with the impairments applied (floating base).
    pub model: Model,
    /// Preferred configuration (rad), len `model.nq()`; floating-base entries are 0.
    pub preferred_q: Vec<f64>,
}

impl SubjectProfile {
    /// Reads and validates a profile file.
    pub fn from_file(path: impl AsRef<Path>) -> Result<Self> {
        let path = path.as_ref();
        let name = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|source| ModelError::Io {
            path: name.clone(),
            source,
        })?;
        Self::from_toml(&text, &name)
    }

    /// Parses a profile; `source_name` appears in errors.
    pub fn from_toml(text: &str, source_name: &str) -> Result<Self> {
        let profile: SubjectProfile = toml::from_str(text).map_err(|e| ModelError::InvalidConfig {
            source_name: source_name.to_owned(),
            element: "subject profile".into(),
            problem: e.to_string(),
        })?;
        let bad = |element: &str, problem: String| ModelError::InvalidConfig {
            source_name: source_name.to_owned(),
            element: element.to_owned(),
            problem,
        };
        if !(1.0..=2.3).contains(&profile.height_m) {
            return Err(bad(
                "height_m",
                format!("{} m is outside 1.0–2.3 m", profile.height_m),
            ));
        }
        if !(25.0..=250.0).contains(&profile.mass_kg) {
            return Err(bad(
                "mass_kg",
                format!("{} kg is outside 25–250 kg", profile.mass_kg),
            ));
        }
        for w in &profile.weak_joint {
            if !(w.capacity_scale > 0.0 && w.capacity_scale <= 1.0) {
                return Err(bad(
                    &format!("weak_joint \"{}\"", w.joint),
                    format!("capacity_scale {} is not in (0, 1]", w.capacity_scale),
                ));
            }
        }
        for r in &profile.range {
            if r.lower_deg.is_nan() || r.upper_deg.is_nan() || r.lower_deg > r.upper_deg {
                return Err(bad(
                    &format!("range \"{}\"", r.joint),
                    format!("lower {}° > upper {}°", r.lower_deg, r.upper_deg),
                ));
            }
        }
        if let Some(c) = &profile.cane {
            if !(c.length_m > 0.3 && c.support_force_n >= 0.0) {
                return Err(bad(
                    "cane",
                    "length_m must exceed 0.3 m and support_force_n be ≥ 0".into(),
                ));
            }
        }
        Ok(profile)
    }

    /// Anthropometry of the subject.
    pub fn parameters(&self) -> HumanParameters {
        HumanParameters {
            height_m: self.height_m,
            mass_kg: self.mass_kg,
            sex: self.sex,
            segment_scale: self.segment_scale,
        }
    }

    /// Generates the subject's human model (floating base) and applies the impairments.
    /// `source_name` (the profile's file) appears in errors about unknown joints.
    pub fn build(self, source_name: &str) -> Result<Subject> {
        let params = self.parameters();
        let mut model = load_urdf_str(&human_urdf(&params), &params.file_name(), RootJoint::FloatingBase)?;
        let lookup = |model: &Model, key: &str, joint: &str| -> Result<JointId> {
            model.joint_id(joint).map_err(|_| ModelError::InvalidConfig {
                source_name: source_name.to_owned(),
                element: format!("{key} \"{joint}\""),
                problem: "no such joint in the human model".into(),
            })
        };
        for r in &self.range {
            let id = lookup(&model, "range", &r.joint)?;
            let l = &mut model.joints[id].limits;
            l.lower = r.lower_deg.to_radians();
            l.upper = r.upper_deg.to_radians();
        }
        for w in &self.weak_joint {
            let id = lookup(&model, "weak_joint", &w.joint)?;
            model.joints[id].limits.effort *= w.capacity_scale;
        }
        for lj in &self.locked_joint {
            let id = lookup(&model, "locked_joint", &lj.joint)?;
            let a = lj.angle_deg.to_radians();
            model.joints[id].limits.lower = a;
            model.joints[id].limits.upper = a;
        }
        let mut preferred_q = model.neutral_configuration();
        for pj in &self.preferred_posture {
            let id = lookup(&model, "preferred_posture", &pj.joint)?;
            let l = model.joints[id].limits;
            preferred_q[id] = pj.angle_deg.to_radians().clamp(l.lower, l.upper);
        }
        for lj in &self.locked_joint {
            preferred_q[lookup(&model, "locked_joint", &lj.joint)?] = lj.angle_deg.to_radians();
        }
        Ok(Subject {
            profile: self,
            model,
            preferred_q,
        })
    }
}

/// Reads a profile file and builds its subject.
pub fn load_subject(path: impl AsRef<Path>) -> Result<Subject> {
    let path = path.as_ref();
    SubjectProfile::from_file(path)?.build(&path.display().to_string())
}
