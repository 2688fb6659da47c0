//! REBA inputs measured geometrically on the human model after forward kinematics.
//!
//! The model is the one of `assist_model::human::generator`: Xsens segment axes (x forward, y to the
//! subject's left, z up at rest), q = 0 standing upright with the arms hanging. Every angle is
//! taken from the world placements of frames (`Data::t_world_frame`, filled by
//! `assist_model::update_frame_placements`), not from q, so it does not depend on how a posture was
//! reached. Angles are in degrees.
//!
//! | quantity | definition |
//! |---|---|
//! | trunk flexion | pelvis origin → thorax top (frame of joint `neck_flexion`, C7) against gravity-up, both projected on the pelvis's sagittal plane (normal: pelvis y); positive forward |
//! | trunk side-bend | thorax z axis out of the pelvis's sagittal plane, positive to the right |
//! | trunk twist | axial (swing–twist) rotation of the thorax on the pelvis about z, positive to the left |
//! | neck flexion / side-bend / twist | the head frame relative to the thorax frame, as the trunk (flexion: head z in the thorax x–z plane) |
//! | knee flexion | 180° − included angle hip–knee–ankle (joint origins); unsigned |
//! | upper-arm flexion | shoulder → elbow in the thorax's x–z plane against thorax −z; positive forward, > 90° overhead |
//! | upper-arm abduction | shoulder → elbow out of the thorax's sagittal plane, positive away from the midline |
//! | upper-arm rotation | axial rotation of the upper-arm frame on the thorax, positive internal |
//! | clavicle elevation | sternoclavicular → shoulder elevation in the thorax frame, minus its value at q = 0 |
//! | elbow flexion | 180° − included angle shoulder–elbow–wrist |
//! | pronation | axial rotation of the forearm frame on the elbow frame, positive pronation |
//! | wrist flexion / deviation | hand axis (−z of the hand frame) in the forearm frame: flexion towards the palm, deviation radial |
//!
//! Caveat: upper-arm flexion is a sagittal-plane angle, as specified for this crate; an arm
//! raised purely sideways has no sagittal component below 90° (flexion 0°, scored through the
//! abduction flag) and jumps to 180° above 90°.

use assist_model::{forward_kinematics, update_frame_placements, Data, FrameId, Model, ModelError, Pose};
use nalgebra::{Rotation3, UnitQuaternion, Vector3};
use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::reba::{self, Activity, ArmInputs, Coupling, RebaConfig, RebaError, RebaInputs, RebaResult};

/// Why REBA inputs could not be measured on a model.
#[derive(Debug, Error)]
pub enum RebaAnglesError {
    /// The model lacks a frame the measurement needs (it is not the generated human model).
    #[error("the human model has no frame \"{name}\", which REBA needs: {source}")]
    MissingFrame {
        /// The frame name looked up.
        name: String,
        /// The model's error.
        #[source]
        source: ModelError,
    },
    /// Forward kinematics of the rest configuration (q = 0) failed.
    #[error("forward kinematics of the rest configuration failed: {0}")]
    Model(#[from] ModelError),
    /// The Data does not belong to the model.
    #[error(
        "the Data has {got} frame placements but the model has {expected} frames (use Data::new(model))"
    )]
    DataMismatch {
        /// `model.frames.len()`.
        expected: usize,
        /// `data.t_world_frame.len()`.
        got: usize,
    },
    /// A frame placement is NaN or infinite.
    #[error("frame \"{name}\" has a non-finite world placement (run forward_kinematics with a finite q, then update_frame_placements)")]
    NonFiniteFrame {
        /// Name of the frame.
        name: String,
    },
    /// The measured inputs or the configuration were rejected by the scorer.
    #[error(transparent)]
    Reba(#[from] RebaError),
}

/// What the frames cannot tell: support, load, coupling and activity.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PostureContext {
    /// Sitting, e.g. in a wheelchair (legs 1, no knee addition).
    pub sitting: bool,
    /// Standing on both feet or walking (legs 1); false for one-leg stance or an unstable base (legs 2).
    pub bilateral_support: bool,
    /// Left arm supported, leaning or gravity-assisted (e.g. forearm resting on the table): −1.
    pub left_arm_supported: bool,
    /// Right arm supported, leaning or gravity-assisted: −1.
    pub right_arm_supported: bool,
    /// Load handled, kg.
    pub load_kg: f64,
    /// Shock or rapid build-up of force.
    pub shock: bool,
    /// Hand coupling with the object.
    pub coupling: Coupling,
    /// Activity flags (from the time series).
    pub activity: Activity,
}

impl Default for PostureContext {
    /// Standing on both feet, no support, no load, good coupling, no activity.
    fn default() -> Self {
        Self {
            sitting: false,
            bilateral_support: true,
            left_arm_supported: false,
            right_arm_supported: false,
            load_kg: 0.0,
            shock: false,
            coupling: Coupling::Good,
            activity: Activity::default(),
        }
    }
}

impl PostureContext {
    /// Seated (wheelchair), otherwise as the default.
    pub fn seated() -> Self {
        Self {
            sitting: true,
            ..Self::default()
        }
    }
}

/// Group B angles of one side, degrees (definitions in the module documentation).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct ArmAngles {
    /// Upper-arm flexion in the thorax's sagittal plane against thorax-down; negative = extension.
    pub upper_arm_flexion_deg: f64,
    /// Upper arm out of the thorax's sagittal plane; positive = abduction (away from the midline).
    pub upper_arm_abduction_deg: f64,
    /// Humeral axial rotation on the thorax; positive = internal.
    pub upper_arm_rotation_deg: f64,
    /// Clavicle elevation above its rest direction, in the thorax frame; positive = raised.
    pub clavicle_elevation_deg: f64,
    /// Elbow flexion, 0 = straight.
    pub elbow_flexion_deg: f64,
    /// Forearm pronation from mid-position (thumb forward); negative = supination.
    pub pronation_deg: f64,
    /// Wrist flexion towards the palm; negative = extension.
    pub wrist_flexion_deg: f64,
    /// Wrist deviation; positive = radial, negative = ulnar.
    pub wrist_deviation_deg: f64,
}

/// Every angle the REBA inputs come from, degrees (definitions in the module documentation).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct PostureAngles {
    /// Trunk line (pelvis → C7) against gravity-up in the pelvis's sagittal plane; positive forward.
    pub trunk_flexion_deg: f64,
    /// The thorax's own z axis against gravity-up in the pelvis's sagittal plane (diagnostic only:
    /// the lumbar and thoracic flexions add up here, while the trunk line of `trunk_flexion_deg` is a chord).
    pub thorax_inclination_deg: f64,
    /// Lateral inclination of the thorax on the pelvis; positive to the right.
    pub trunk_side_bend_deg: f64,
    /// Axial rotation of the thorax on the pelvis; positive to the left.
    pub trunk_twist_deg: f64,
    /// Head flexion relative to the thorax; negative = extension.
    pub neck_flexion_deg: f64,
    /// Lateral inclination of the head on the thorax; positive to the right.
    pub neck_side_bend_deg: f64,
    /// Axial rotation of the head on the thorax; positive to the left.
    pub neck_twist_deg: f64,
    /// Left knee flexion (unsigned).
    pub left_knee_flexion_deg: f64,
    /// Right knee flexion (unsigned).
    pub right_knee_flexion_deg: f64,
    /// Left arm.
    pub left: ArmAngles,
    /// Right arm.
    pub right: ArmAngles,
}

impl PostureAngles {
    /// The REBA inputs: flags from the `config` thresholds (strictly greater than the threshold),
    /// the more flexed knee, and the context.
    pub fn reba_inputs(
        &self,
        context: &PostureContext,
        config: &RebaConfig,
    ) -> Result<RebaInputs, RebaError> {
        config.validate()?;
        let arm = |a: &ArmAngles, supported: bool| ArmInputs {
            upper_arm_flexion_deg: a.upper_arm_flexion_deg,
            abducted_or_rotated: a.upper_arm_abduction_deg > config.upper_arm_abduction_deg
                || a.upper_arm_rotation_deg.abs() > config.upper_arm_rotation_deg,
            shoulder_raised: a.clavicle_elevation_deg > config.shoulder_raised_deg,
            arm_supported: supported,
            elbow_flexion_deg: a.elbow_flexion_deg,
            wrist_flexion_deg: a.wrist_flexion_deg,
            wrist_deviated_or_twisted: a.wrist_deviation_deg.abs() > config.wrist_deviation_deg
                || a.pronation_deg.abs() > config.forearm_twist_deg,
        };
        Ok(RebaInputs {
            trunk_flexion_deg: self.trunk_flexion_deg,
            trunk_twisted: self.trunk_twist_deg.abs() > config.trunk_twist_deg,
            trunk_side_bent: self.trunk_side_bend_deg.abs() > config.trunk_side_bend_deg,
            neck_flexion_deg: self.neck_flexion_deg,
            neck_twisted: self.neck_twist_deg.abs() > config.neck_twist_deg,
            neck_side_bent: self.neck_side_bend_deg.abs() > config.neck_side_bend_deg,
            sitting: context.sitting,
            bilateral_support: context.bilateral_support,
            knee_flexion_deg: self.left_knee_flexion_deg.max(self.right_knee_flexion_deg),
            left: arm(&self.left, context.left_arm_supported),
            right: arm(&self.right, context.right_arm_supported),
            load_kg: context.load_kg,
            shock: context.shock,
            coupling: context.coupling,
            activity: context.activity,
        })
    }
}

/// Frames of one side.
#[derive(Debug, Clone, Copy)]
struct SideFrames {
    /// +1 left, −1 right (the generator's sign for mirrored axes).
    sign: f64,
    hip: FrameId,
    knee: FrameId,
    ankle: FrameId,
    sternoclavicular: FrameId,
    shoulder: FrameId,
    upper_arm: FrameId,
    elbow_joint: FrameId,
    elbow_link: FrameId,
    forearm: FrameId,
    wrist: FrameId,
    hand: FrameId,
    /// Sternoclavicular → shoulder at q = 0, thorax coordinates, m.
    clavicle_rest: Vector3<f64>,
}

/// The frames of the human model the measurement uses, looked up once per model.
#[derive(Debug, Clone)]
pub struct HumanFrames {
    frame_count: usize,
    /// Unit gravity-up in world coordinates.
    up: Vector3<f64>,
    pelvis: FrameId,
    thorax: FrameId,
    thorax_top: FrameId,
    head: FrameId,
    left: SideFrames,
    right: SideFrames,
}

impl HumanFrames {
    /// Looks up the frames of `model` (links `pelvis`, `thorax`, `head`, `{l,r}_upper_arm`,
    /// `{l,r}_elbow`, `{l,r}_forearm`, `{l,r}_hand`; joint frames `neck_flexion`,
    /// `{l,r}_{hip,knee,ankle}_flexion`, `{l,r}_clavicle_elevation`, `{l,r}_shoulder_flexion`,
    /// `{l,r}_elbow_flexion`, `{l,r}_wrist_flexion`) and the rest direction of each clavicle.
    /// Gravity-up is −`model.gravity_mps2` (world +z if gravity is zero or not finite).
    pub fn resolve(model: &Model) -> Result<Self, RebaAnglesError> {
        let id = |name: String| {
            model
                .frame_id(&name)
                .map_err(|source| RebaAnglesError::MissingFrame { name, source })
        };
        let side = |p: &str, sign: f64| -> Result<SideFrames, RebaAnglesError> {
            Ok(SideFrames {
                sign,
                hip: id(format!("{p}_hip_flexion"))?,
                knee: id(format!("{p}_knee_flexion"))?,
                ankle: id(format!("{p}_ankle_flexion"))?,
                sternoclavicular: id(format!("{p}_clavicle_elevation"))?,
                shoulder: id(format!("{p}_shoulder_flexion"))?,
                upper_arm: id(format!("{p}_upper_arm"))?,
                elbow_joint: id(format!("{p}_elbow_flexion"))?,
                elbow_link: id(format!("{p}_elbow"))?,
                forearm: id(format!("{p}_forearm"))?,
                wrist: id(format!("{p}_wrist_flexion"))?,
                hand: id(format!("{p}_hand"))?,
                clavicle_rest: Vector3::zeros(),
            })
        };
        let g = model.gravity_mps2;
        let up = if g.iter().all(|v| v.is_finite()) && g.norm() > 0.0 {
            -g / g.norm()
        } else {
            Vector3::z()
        };
        let mut frames = Self {
            frame_count: model.frames.len(),
            up,
            pelvis: id("pelvis".into())?,
            thorax: id("thorax".into())?,
            thorax_top: id("neck_flexion".into())?,
            head: id("head".into())?,
            left: side("l", 1.0)?,
            right: side("r", -1.0)?,
        };
        let mut data = Data::new(model);
        forward_kinematics(model, &mut data, &vec![0.0; model.nq()])?;
        update_frame_placements(model, &mut data);
        let thorax = data.t_world_frame[frames.thorax];
        for s in [&mut frames.left, &mut frames.right] {
            let c = data.t_world_frame[s.shoulder].translation.vector
                - data.t_world_frame[s.sternoclavicular].translation.vector;
            s.clavicle_rest = thorax.rotation.inverse() * c;
        }
        Ok(frames)
    }

    /// Measures every angle on `data` (after `forward_kinematics` and `update_frame_placements` on
    /// the model these frames were resolved from).
    pub fn measure(&self, model: &Model, data: &Data) -> Result<PostureAngles, RebaAnglesError> {
        let got = data.t_world_frame.len();
        if got != self.frame_count || model.frames.len() != self.frame_count {
            return Err(RebaAnglesError::DataMismatch {
                expected: self.frame_count,
                got,
            });
        }
        let pose = |f: FrameId| -> Result<Pose, RebaAnglesError> {
            let p = data.t_world_frame[f];
            let finite = p
                .translation
                .vector
                .iter()
                .chain(p.rotation.matrix().iter())
                .all(|v| v.is_finite());
            if finite {
                Ok(p)
            } else {
                Err(RebaAnglesError::NonFiniteFrame {
                    name: model.frames[f].name.clone(),
                })
            }
        };
        let pelvis = pose(self.pelvis)?;
        let thorax = pose(self.thorax)?;
        let thorax_top = pose(self.thorax_top)?;
        let head = pose(self.head)?;

        // Trunk: against gravity in the pelvis's sagittal plane; side-bend and twist on the pelvis.
        let sagittal_normal = pelvis.rotation * Vector3::y();
        let trunk_line = thorax_top.translation.vector - pelvis.translation.vector;
        let thorax_axis = thorax.rotation * Vector3::z();
        let pelvis_thorax = pelvis.rotation.inverse() * thorax.rotation;
        let (_, trunk_side, trunk_twist) = relative_angles(&pelvis_thorax);
        // Neck: the head frame on the thorax frame.
        let (neck_flexion, neck_side, neck_twist) =
            relative_angles(&(thorax.rotation.inverse() * head.rotation));

        let (left_knee, left) = self.side(&self.left, &thorax, &pose)?;
        let (right_knee, right) = self.side(&self.right, &thorax, &pose)?;
        Ok(PostureAngles {
            trunk_flexion_deg: signed_angle_in_plane(&self.up, &trunk_line, &sagittal_normal).to_degrees(),
            thorax_inclination_deg: signed_angle_in_plane(&self.up, &thorax_axis, &sagittal_normal)
                .to_degrees(),
            trunk_side_bend_deg: trunk_side.to_degrees(),
            trunk_twist_deg: trunk_twist.to_degrees(),
            neck_flexion_deg: neck_flexion.to_degrees(),
            neck_side_bend_deg: neck_side.to_degrees(),
            neck_twist_deg: neck_twist.to_degrees(),
            left_knee_flexion_deg: left_knee,
            right_knee_flexion_deg: right_knee,
            left,
            right,
        })
    }

    /// Knee flexion (degrees) and arm angles of one side.
    fn side(
        &self,
        s: &SideFrames,
        thorax: &Pose,
        pose: &impl Fn(FrameId) -> Result<Pose, RebaAnglesError>,
    ) -> Result<(f64, ArmAngles), RebaAnglesError> {
        let at = |f: FrameId| pose(f).map(|p| p.translation.vector);
        let (hip, knee, ankle) = (at(s.hip)?, at(s.knee)?, at(s.ankle)?);
        let knee_flexion = angle_between(&(knee - hip), &(ankle - knee));

        let to_thorax = thorax.rotation.inverse();
        let (sc, shoulder, elbow, wrist) = (
            at(s.sternoclavicular)?,
            at(s.shoulder)?,
            at(s.elbow_joint)?,
            at(s.wrist)?,
        );
        let upper_arm = to_thorax * (elbow - shoulder);
        let clavicle = to_thorax * (shoulder - sc);
        let humerus = to_thorax * pose(s.upper_arm)?.rotation;
        let forearm = pose(s.forearm)?.rotation;
        let pronation = pose(s.elbow_link)?.rotation.inverse() * forearm;
        // Hand axis (−z of the hand frame) in the forearm frame.
        let hand = (forearm.inverse() * pose(s.hand)?.rotation) * -Vector3::z();
        let arm = ArmAngles {
            upper_arm_flexion_deg: upper_arm.x.atan2(-upper_arm.z).to_degrees(),
            upper_arm_abduction_deg: (s.sign * upper_arm.y)
                .atan2(upper_arm.x.hypot(upper_arm.z))
                .to_degrees(),
            upper_arm_rotation_deg: (-s.sign * twist_about_z(&humerus)).to_degrees(),
            clavicle_elevation_deg: (elevation(&clavicle) - elevation(&s.clavicle_rest)).to_degrees(),
            elbow_flexion_deg: angle_between(&(elbow - shoulder), &(wrist - elbow)).to_degrees(),
            pronation_deg: (-s.sign * twist_about_z(&pronation)).to_degrees(),
            wrist_flexion_deg: (-s.sign * hand.y).atan2(-hand.z).to_degrees(),
            wrist_deviation_deg: hand.x.atan2(hand.y.hypot(hand.z)).to_degrees(),
        };
        Ok((knee_flexion.to_degrees(), arm))
    }
}

/// Measures every angle (see [`HumanFrames::measure`]); looks the frames up on each call.
pub fn posture_angles(model: &Model, data: &Data) -> Result<PostureAngles, RebaAnglesError> {
    HumanFrames::resolve(model)?.measure(model, data)
}

/// REBA inputs of the posture in `data` (after `forward_kinematics` and `update_frame_placements`),
/// with the default [`RebaConfig`] thresholds.
pub fn reba_inputs(
    model: &Model,
    data: &Data,
    context: &PostureContext,
) -> Result<RebaInputs, RebaAnglesError> {
    reba_inputs_with(model, data, context, &RebaConfig::default())
}

/// As [`reba_inputs`], with explicit thresholds.
pub fn reba_inputs_with(
    model: &Model,
    data: &Data,
    context: &PostureContext,
    config: &RebaConfig,
) -> Result<RebaInputs, RebaAnglesError> {
    Ok(posture_angles(model, data)?.reba_inputs(context, config)?)
}

/// Measures and scores the posture in `data`: [`reba_inputs_with`] then [`reba::score`].
pub fn reba_score(
    model: &Model,
    data: &Data,
    context: &PostureContext,
    config: &RebaConfig,
) -> Result<RebaResult, RebaAnglesError> {
    Ok(reba::score(
        &reba_inputs_with(model, data, context, config)?,
        config,
    )?)
}

/// Flexion, side-bend and twist (radians) of a child frame on its parent, from their relative
/// rotation `r` (child axes in parent coordinates): flexion is the child z axis in the parent's
/// x–z plane (positive towards +x), side-bend its inclination out of that plane (positive towards
/// −y, the right), twist the axial part about z (positive to the left).
fn relative_angles(r: &Rotation3<f64>) -> (f64, f64, f64) {
    let z = r * Vector3::z();
    (z.x.atan2(z.z), (-z.y).atan2(z.x.hypot(z.z)), twist_about_z(r))
}

/// Signed angle (radians) from `u` to `v` about the unit normal `n`, both projected on the plane ⟂ `n`.
fn signed_angle_in_plane(u: &Vector3<f64>, v: &Vector3<f64>, n: &Vector3<f64>) -> f64 {
    n.dot(&u.cross(v)).atan2(u.dot(v) - u.dot(n) * v.dot(n))
}

/// Angle (radians, [0, π]) between two vectors; 0 if either is zero.
fn angle_between(a: &Vector3<f64>, b: &Vector3<f64>) -> f64 {
    a.cross(b).norm().atan2(a.dot(b))
}

/// Elevation (radians) of `v` above its frame's x–y plane.
fn elevation(v: &Vector3<f64>) -> f64 {
    v.z.atan2(v.x.hypot(v.y))
}

/// The twist about z of the swing–twist decomposition r = swing · twist(z), radians in (−π, π];
/// 0 where it is undefined (swing of 180°).
fn twist_about_z(r: &Rotation3<f64>) -> f64 {
    let q = UnitQuaternion::from_rotation_matrix(r);
    let t = 2.0 * q.k.atan2(q.w);
    if t > std::f64::consts::PI {
        t - std::f64::consts::TAU
    } else if t <= -std::f64::consts::PI {
        t + std::f64::consts::TAU
    } else {
        t
    }
}
