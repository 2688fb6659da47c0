//! REBA scoring (Hignett & McAtamney, Applied Ergonomics 31 (2000) 201–205).
//!
//! [`score`] turns [`RebaInputs`] (segment angles in degrees and posture flags) into a
//! [`RebaResult`] carrying every intermediate score: Group A (trunk, neck, legs → Table A, + load →
//! Score A), Group B per side (upper arm, lower arm, wrist → Table B, + coupling → Score B), Table C
//! per side, the worse side, + activity → REBA 1–15, and the action level.
//!
//! # Angles
//! All angles are in degrees, measured from the neutral standing posture (arms hanging):
//! - trunk flexion: the trunk line against gravity-up in the pelvis's sagittal plane, positive forward;
//! - neck flexion: the head relative to the thorax, in the thorax's sagittal plane, positive forward;
//! - upper-arm flexion: the upper arm against the thorax's down axis, in the thorax's sagittal plane,
//!   positive forward;
//! - lower-arm (elbow) flexion: 180° minus the included shoulder–elbow–wrist angle;
//! - wrist flexion: the hand relative to the forearm, positive towards the palm;
//! - knee flexion: 180° minus the included hip–knee–ankle angle.
//!
//! Negative flexion is extension.
//! # Boundaries (one rule for every band)
//! The published ranges are closed intervals; a value on an endpoint shared by two published
//! ranges falls in the **less severe** one; `> x` and `< x` are strict. Concretely:
//! trunk 20° → 2, 60° → 3, −20° → 2; neck 20° → 1; upper arm ±20° → 1, 45° → 2, 90° → 3;
//! lower arm 60° and 100° → 1; wrist ±15° → 1; knee 30° and 60° → +1 (30–60° is a published range,
//! below 30° is not); load 5 kg and 10 kg → +1.
//!
//! # Choices the standard leaves open (see [`RebaConfig`])
//! Trunk "upright" and neck "extension" need a measurement tolerance; the twist, side-bend,
//! abduction, rotation, shoulder-raise and wrist-deviation flags need angle thresholds. The original
//! paper has a single +1 for "twisted or side-flexed" (trunk and neck) and a single +1 for "abducted
//! or rotated" (upper arm); this module follows the paper, and clamps every segment score to its
//! published range so that no combination of flags leaves the tables.

use serde::{Deserialize, Serialize};
use thiserror::Error;

/// Table A: `TABLE_A[trunk - 1][neck - 1][legs - 1]`, trunk 1–5, neck 1–3, legs 1–4 (as published).
pub const TABLE_A: [[[u8; 4]; 3]; 5] = [
    [[1, 2, 3, 4], [1, 2, 3, 4], [3, 3, 5, 6]],
    [[2, 3, 4, 5], [3, 4, 5, 6], [4, 5, 6, 7]],
    [[2, 4, 5, 6], [4, 5, 6, 7], [5, 6, 7, 8]],
    [[3, 5, 6, 7], [5, 6, 7, 8], [6, 7, 8, 9]],
    [[4, 6, 7, 8], [6, 7, 8, 9], [7, 8, 9, 9]],
];

/// Table B: `TABLE_B[upper_arm - 1][lower_arm - 1][wrist - 1]`, upper arm 1–6, lower arm 1–2, wrist 1–3.
pub const TABLE_B: [[[u8; 3]; 2]; 6] = [
    [[1, 2, 2], [1, 2, 3]],
    [[1, 2, 3], [2, 3, 4]],
    [[3, 4, 5], [4, 5, 5]],
    [[4, 5, 5], [5, 6, 7]],
    [[6, 7, 8], [7, 8, 8]],
    [[7, 8, 8], [8, 9, 9]],
];

/// Table C: `TABLE_C[score_a - 1][score_b - 1]`, Score A 1–12, Score B 1–12.
pub const TABLE_C: [[u8; 12]; 12] = [
    [1, 1, 1, 2, 3, 3, 4, 5, 6, 7, 7, 7],
    [1, 2, 2, 3, 4, 4, 5, 6, 6, 7, 7, 8],
    [2, 3, 3, 3, 4, 5, 6, 7, 7, 8, 8, 8],
    [3, 4, 4, 4, 5, 6, 7, 8, 8, 9, 9, 9],
    [4, 4, 4, 5, 6, 7, 8, 8, 9, 9, 9, 9],
    [6, 6, 6, 7, 8, 8, 9, 9, 10, 10, 10, 10],
    [7, 7, 7, 8, 9, 9, 9, 10, 10, 11, 11, 11],
    [8, 8, 8, 9, 10, 10, 10, 10, 10, 11, 11, 11],
    [9, 9, 9, 10, 10, 10, 11, 11, 11, 12, 12, 12],
    [10, 10, 10, 11, 11, 11, 11, 12, 12, 12, 12, 12],
    [11, 11, 11, 11, 12, 12, 12, 12, 12, 12, 12, 12],
    [12, 12, 12, 12, 12, 12, 12, 12, 12, 12, 12, 12],
];

/// An input or configuration value REBA cannot score.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum RebaError {
    /// An angle or the load is NaN or infinite.
    #[error("REBA input `{input}` is not finite: {value}")]
    NonFinite {
        /// Name of the input, e.g. `right.upper_arm_flexion_deg`.
        input: &'static str,
        /// The offending value.
        value: f64,
    },
    /// The load is negative.
    #[error("REBA input `load_kg` is negative: {value} kg")]
    NegativeLoad {
        /// The offending value, kg.
        value: f64,
    },
    /// A [`RebaConfig`] threshold is NaN, infinite, negative or above 90°.
    #[error("REBA config `{name}` must be a finite angle in [0, 90] degrees, got {value}")]
    InvalidConfig {
        /// Name of the field.
        name: &'static str,
        /// The offending value.
        value: f64,
    },
}

/// Quality of the hand coupling with the object (REBA coupling score 0–3, added to Table B).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum Coupling {
    /// Well-fitting handle and a mid-range power grip (+0).
    #[default]
    Good,
    /// Hand hold acceptable but not ideal, or coupling acceptable via another body part (+1).
    Fair,
    /// Hand hold not acceptable although possible (+2).
    Poor,
    /// Awkward, unsafe grip, no handles; coupling unacceptable using other body parts (+3).
    Unacceptable,
}

impl Coupling {
    /// The coupling score, 0–3 (the variants' order).
    pub fn score(self) -> u8 {
        self as u8
    }
}

/// REBA activity flags; each adds +1 to Table C (0–3 in all).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct Activity {
    /// One or more body parts are static, held for more than 1 minute.
    pub static_posture: bool,
    /// Repeated small-range actions, more than 4 per minute (not walking).
    pub repeated: bool,
    /// The action causes rapid large-range changes in posture or an unstable base.
    pub rapid_changes: bool,
}

impl Activity {
    /// The activity score, 0–3.
    pub fn score(self) -> u8 {
        u8::from(self.static_posture) + u8::from(self.repeated) + u8::from(self.rapid_changes)
    }
}

/// Body side.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Side {
    /// The subject's left.
    Left,
    /// The subject's right.
    Right,
}

/// Group B inputs for one side. Angles in degrees (see the module documentation for the frames).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct ArmInputs {
    /// Upper-arm flexion in the thorax's sagittal plane, degrees; negative = extension.
    pub upper_arm_flexion_deg: f64,
    /// Upper arm abducted or (axially) rotated: +1.
    pub abducted_or_rotated: bool,
    /// Shoulder raised (shrugged): +1.
    pub shoulder_raised: bool,
    /// Arm supported, person leaning, or the posture is gravity-assisted: −1.
    pub arm_supported: bool,
    /// Lower-arm (elbow) flexion, degrees; 0 = straight.
    pub elbow_flexion_deg: f64,
    /// Wrist flexion, degrees; negative = extension (the score uses the magnitude).
    pub wrist_flexion_deg: f64,
    /// Wrist deviated (radial/ulnar) or twisted (forearm near its pronation/supination end range): +1.
    pub wrist_deviated_or_twisted: bool,
}

/// Everything REBA scores for one posture. Angles in degrees.
///
/// The default is the neutral standing posture on both feet: every angle 0 (so elbows straight,
/// lower arm 2), no flags, no load, good coupling, no activity.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RebaInputs {
    /// Trunk flexion against gravity-up in the pelvis's sagittal plane, degrees; negative = extension.
    pub trunk_flexion_deg: f64,
    /// Trunk twisted (axial rotation of the thorax on the pelvis): +1 (shared with side-bent).
    pub trunk_twisted: bool,
    /// Trunk side-bent (lateral flexion): +1 (shared with twisted).
    pub trunk_side_bent: bool,
    /// Neck flexion (head relative to the thorax), degrees; negative = extension.
    pub neck_flexion_deg: f64,
    /// Neck twisted: +1 (shared with side-bent).
    pub neck_twisted: bool,
    /// Neck side-bent: +1 (shared with twisted).
    pub neck_side_bent: bool,
    /// Sitting (e.g. in a wheelchair): legs score 1 and no knee addition.
    pub sitting: bool,
    /// Bilateral weight bearing (both feet) or walking: legs score 1; otherwise 2 (one-leg stance,
    /// feather weight bearing, unstable posture).
    pub bilateral_support: bool,
    /// Knee flexion of the more flexed knee, degrees.
    pub knee_flexion_deg: f64,
    /// Left-side Group B inputs.
    pub left: ArmInputs,
    /// Right-side Group B inputs.
    pub right: ArmInputs,
    /// Load or force handled, kg (≥ 0).
    pub load_kg: f64,
    /// Shock or rapid build-up of force: +1 to Score A.
    pub shock: bool,
    /// Hand coupling.
    pub coupling: Coupling,
    /// Activity flags.
    pub activity: Activity,
}

impl Default for RebaInputs {
    fn default() -> Self {
        Self {
            trunk_flexion_deg: 0.0,
            trunk_twisted: false,
            trunk_side_bent: false,
            neck_flexion_deg: 0.0,
            neck_twisted: false,
            neck_side_bent: false,
            sitting: false,
            bilateral_support: true,
            knee_flexion_deg: 0.0,
            left: ArmInputs::default(),
            right: ArmInputs::default(),
            load_kg: 0.0,
            shock: false,
            coupling: Coupling::Good,
            activity: Activity::default(),
        }
    }
}

/// Numeric choices the REBA standard leaves open. All in degrees, each in [0, 90].
///
/// The scorer uses only the two tolerances; the thresholds turn measured angles into the posture
/// flags of [`RebaInputs`] (see `crate::reba_angles`). A flag is set when the magnitude is strictly
/// greater than its threshold.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RebaConfig {
    /// Trunk is "upright" (score 1) when |flexion| ≤ this. Default 5°: the Azure-Kinect REBA scripts'
    /// choice, above the few degrees of noise of a skeleton tracker (implementations use 0°, 1° or 5°).
    pub trunk_upright_tolerance_deg: f64,
    /// Neck extension up to this is still neutral (REBA scores any extension 2). Default 5°, the same
    /// measurement tolerance as the trunk's, so that a numerically neutral head does not score 2.
    pub neck_extension_tolerance_deg: f64,
    /// Trunk twisted when |thorax axial rotation on the pelvis| > this. Default 15° (Kinect REBA
    /// scripts use 15–20°; the lower end, because the table-top trunk rotates little).
    pub trunk_twist_deg: f64,
    /// Trunk side-bent when |lateral inclination of the thorax on the pelvis| > this. Default 10°
    /// (implementations use 5–10°; the upper end, to stay above tracker noise).
    pub trunk_side_bend_deg: f64,
    /// Neck twisted when |head axial rotation on the thorax| > this. Default 15°, as the trunk.
    pub neck_twist_deg: f64,
    /// Neck side-bent when |lateral inclination of the head on the thorax| > this. Default 10°, as the trunk.
    pub neck_side_bend_deg: f64,
    /// Upper arm abducted when it leaves the thorax's sagittal plane, away from the midline, by more
    /// than this. Default 20° (the common choice quoted in the reference).
    pub upper_arm_abduction_deg: f64,
    /// Upper arm rotated when |humeral axial rotation| > this. Default 45°, about half the shoulder's
    /// internal (70°) and external (90°) rotation range (AAOS).
    pub upper_arm_rotation_deg: f64,
    /// Shoulder raised when the clavicle is elevated above its rest direction by more than this.
    /// Default 15°, half the model's 30° elevation range (≈ 4 cm at the acromion).
    pub shoulder_raised_deg: f64,
    /// Wrist deviated when |radial/ulnar deviation| > this. Default 10°, half the radial range (20°).
    pub wrist_deviation_deg: f64,
    /// Wrist twisted when |forearm pronation/supination from mid-position| > this ("near end range").
    /// Default 60°, three quarters of the 80° range (AAOS).
    pub forearm_twist_deg: f64,
}

impl Default for RebaConfig {
    fn default() -> Self {
        Self {
            trunk_upright_tolerance_deg: 5.0,
            neck_extension_tolerance_deg: 5.0,
            trunk_twist_deg: 15.0,
            trunk_side_bend_deg: 10.0,
            neck_twist_deg: 15.0,
            neck_side_bend_deg: 10.0,
            upper_arm_abduction_deg: 20.0,
            upper_arm_rotation_deg: 45.0,
            shoulder_raised_deg: 15.0,
            wrist_deviation_deg: 10.0,
            forearm_twist_deg: 60.0,
        }
    }
}

impl RebaConfig {
    /// Checks that every field is a finite angle in [0, 90] degrees.
    pub fn validate(&self) -> Result<(), RebaError> {
        let fields = [
            ("trunk_upright_tolerance_deg", self.trunk_upright_tolerance_deg),
            ("neck_extension_tolerance_deg", self.neck_extension_tolerance_deg),
            ("trunk_twist_deg", self.trunk_twist_deg),
            ("trunk_side_bend_deg", self.trunk_side_bend_deg),
            ("neck_twist_deg", self.neck_twist_deg),
            ("neck_side_bend_deg", self.neck_side_bend_deg),
            ("upper_arm_abduction_deg", self.upper_arm_abduction_deg),
            ("upper_arm_rotation_deg", self.upper_arm_rotation_deg),
            ("shoulder_raised_deg", self.shoulder_raised_deg),
            ("wrist_deviation_deg", self.wrist_deviation_deg),
            ("forearm_twist_deg", self.forearm_twist_deg),
        ];
        for (name, value) in fields {
            if !(0.0..=90.0).contains(&value) {
                return Err(RebaError::InvalidConfig { name, value });
            }
        }
        Ok(())
    }
}

/// Group B scores of one side.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct ArmResult {
    /// Upper-arm score with adjustments, 1–6.
    pub upper_arm: u8,
    /// Lower-arm score, 1–2.
    pub lower_arm: u8,
    /// Wrist score with adjustment, 1–3.
    pub wrist: u8,
    /// Table B value, 1–9.
    pub table_b: u8,
    /// Table B + coupling, 1–12.
    pub score_b: u8,
    /// Table C value for (Score A, this side's Score B), 1–12.
    pub table_c: u8,
}

/// REBA risk level (one per action level).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum RiskLevel {
    /// REBA 1, action level 0.
    Negligible,
    /// REBA 2–3, action level 1.
    Low,
    /// REBA 4–7, action level 2.
    Medium,
    /// REBA 8–10, action level 3.
    High,
    /// REBA 11–15, action level 4.
    VeryHigh,
}

impl RiskLevel {
    /// The risk level of a final REBA score (values outside 1–15 are clamped).
    pub fn from_reba(reba: u8) -> Self {
        match reba {
            0..=1 => RiskLevel::Negligible,
            2..=3 => RiskLevel::Low,
            4..=7 => RiskLevel::Medium,
            8..=10 => RiskLevel::High,
            _ => RiskLevel::VeryHigh,
        }
    }

    /// The action level, 0–4.
    pub fn action_level(self) -> u8 {
        self as u8
    }

    /// The published risk and action, e.g. `"medium risk: action necessary"`.
    pub fn text(self) -> &'static str {
        match self {
            RiskLevel::Negligible => "negligible risk: no action necessary",
            RiskLevel::Low => "low risk: action may be necessary",
            RiskLevel::Medium => "medium risk: action necessary",
            RiskLevel::High => "high risk: action necessary soon",
            RiskLevel::VeryHigh => "very high risk: action necessary now",
        }
    }
}

/// Every intermediate score of a REBA assessment.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct RebaResult {
    /// Trunk score with adjustment, 1–5.
    pub trunk: u8,
    /// Neck score with adjustment, 1–3.
    pub neck: u8,
    /// Legs score with knee addition, 1–4.
    pub legs: u8,
    /// Table A value, 1–9.
    pub table_a: u8,
    /// Load/force score including shock, 0–3.
    pub load: u8,
    /// Table A + load, 1–12.
    pub score_a: u8,
    /// Coupling score, 0–3 (the same for both sides).
    pub coupling: u8,
    /// Left-side Group B and Table C.
    pub left: ArmResult,
    /// Right-side Group B and Table C.
    pub right: ArmResult,
    /// The side with the higher Score B (so the higher Table C); the right on a tie.
    pub worse_side: Side,
    /// Table C of the worse side, 1–12.
    pub table_c: u8,
    /// Activity score, 0–3.
    pub activity: u8,
    /// Final REBA score, Table C + activity, 1–15.
    pub reba: u8,
    /// Action level, 0–4.
    pub action_level: u8,
    /// Risk level (see [`RiskLevel::text`]).
    pub risk: RiskLevel,
}

impl RebaResult {
    /// Group B scores of the worse side.
    pub fn worse_arm(&self) -> &ArmResult {
        match self.worse_side {
            Side::Left => &self.left,
            Side::Right => &self.right,
        }
    }
}

/// Trunk score 1–5. Upright (|flexion| ≤ `upright_tolerance_deg`) → 1; up to 20° flexion or 20°
/// extension → 2; (20°, 60°] flexion or beyond 20° extension → 3; beyond 60° flexion → 4;
/// +1 if twisted or side-bent.
pub fn trunk_score(flexion_deg: f64, twisted_or_side_bent: bool, upright_tolerance_deg: f64) -> u8 {
    let base = if flexion_deg.abs() <= upright_tolerance_deg {
        1
    } else if (-20.0..=20.0).contains(&flexion_deg) {
        2
    } else if flexion_deg < -20.0 || flexion_deg <= 60.0 {
        3
    } else {
        4
    };
    (base + u8::from(twisted_or_side_bent)).clamp(1, 5)
}

/// Neck score 1–3. Flexion in [−`extension_tolerance_deg`, 20°] → 1; beyond 20° flexion or in
/// extension → 2; +1 if twisted or side-bent.
pub fn neck_score(flexion_deg: f64, twisted_or_side_bent: bool, extension_tolerance_deg: f64) -> u8 {
    let base = 1 + u8::from(!(-extension_tolerance_deg..=20.0).contains(&flexion_deg));
    (base + u8::from(twisted_or_side_bent)).clamp(1, 3)
}

/// Legs score 1–4. Sitting or bilateral support → 1, otherwise 2; when not sitting, knee flexion in
/// [30°, 60°] adds 1 and beyond 60° adds 2.
pub fn legs_score(sitting: bool, bilateral_support: bool, knee_flexion_deg: f64) -> u8 {
    let base = if sitting || bilateral_support { 1 } else { 2 };
    // 30° itself adds 1 (30–60° is the published range); 60° adds 1, beyond it 2.
    let knee = u8::from(knee_flexion_deg >= 30.0) + u8::from(knee_flexion_deg > 60.0);
    (base + if sitting { 0 } else { knee }).clamp(1, 4)
}

/// Load/force score 0–3. Below 5 kg → 0; [5, 10] kg → 1; above 10 kg → 2; +1 for shock or a
/// rapid build-up of force.
pub fn load_score(load_kg: f64, shock: bool) -> u8 {
    u8::from(load_kg >= 5.0) + u8::from(load_kg > 10.0) + u8::from(shock)
}

/// Upper-arm score 1–6. [−20°, 20°] → 1; beyond 20° extension or (20°, 45°] flexion → 2;
/// (45°, 90°] → 3; beyond 90° → 4; +1 abducted or rotated, +1 shoulder raised, −1 supported,
/// leaning or gravity-assisted; at least 1.
pub fn upper_arm_score(flexion_deg: f64, abducted_or_rotated: bool, raised: bool, supported: bool) -> u8 {
    let base: i8 = if (-20.0..=20.0).contains(&flexion_deg) {
        1
    } else if flexion_deg < -20.0 || flexion_deg <= 45.0 {
        2
    } else if flexion_deg <= 90.0 {
        3
    } else {
        4
    };
    let adjusted = base + i8::from(abducted_or_rotated) + i8::from(raised) - i8::from(supported);
    adjusted.clamp(1, 6) as u8
}

/// Lower-arm score 1–2. Elbow flexion in [60°, 100°] → 1, otherwise 2.
pub fn lower_arm_score(elbow_flexion_deg: f64) -> u8 {
    1 + u8::from(!(60.0..=100.0).contains(&elbow_flexion_deg))
}

/// Wrist score 1–3. |flexion/extension| ≤ 15° → 1, otherwise 2; +1 if deviated or twisted.
pub fn wrist_score(flexion_deg: f64, deviated_or_twisted: bool) -> u8 {
    let base = if flexion_deg.abs() <= 15.0 { 1 } else { 2 };
    (base + u8::from(deviated_or_twisted)).clamp(1, 3)
}

/// Table A for (trunk 1–5, neck 1–3, legs 1–4); out-of-range scores are clamped into range.
pub fn table_a(trunk: u8, neck: u8, legs: u8) -> u8 {
    TABLE_A[index(trunk, 5)][index(neck, 3)][index(legs, 4)]
}

/// Table B for (upper arm 1–6, lower arm 1–2, wrist 1–3); out-of-range scores are clamped into range.
pub fn table_b(upper_arm: u8, lower_arm: u8, wrist: u8) -> u8 {
    TABLE_B[index(upper_arm, 6)][index(lower_arm, 2)][index(wrist, 3)]
}

/// Table C for (Score A 1–12, Score B 1–12); out-of-range scores are clamped into range.
pub fn table_c(score_a: u8, score_b: u8) -> u8 {
    TABLE_C[index(score_a, 12)][index(score_b, 12)]
}

/// Zero-based table index of a 1-based score, clamped to `1..=max`.
fn index(score: u8, max: u8) -> usize {
    usize::from(score.clamp(1, max) - 1)
}

/// Scores one posture. Fails on a NaN or infinite angle or load (naming the input), a negative
/// load, or an invalid `config`; never panics.
pub fn score(inputs: &RebaInputs, config: &RebaConfig) -> Result<RebaResult, RebaError> {
    config.validate()?;
    validate(inputs)?;
    let trunk = trunk_score(
        inputs.trunk_flexion_deg,
        inputs.trunk_twisted || inputs.trunk_side_bent,
        config.trunk_upright_tolerance_deg,
    );
    let neck = neck_score(
        inputs.neck_flexion_deg,
        inputs.neck_twisted || inputs.neck_side_bent,
        config.neck_extension_tolerance_deg,
    );
    let legs = legs_score(inputs.sitting, inputs.bilateral_support, inputs.knee_flexion_deg);
    let table_a = table_a(trunk, neck, legs);
    let load = load_score(inputs.load_kg, inputs.shock);
    let score_a = (table_a + load).clamp(1, 12);
    let coupling = inputs.coupling.score();
    let left = arm(&inputs.left, coupling, score_a);
    let right = arm(&inputs.right, coupling, score_a);
    let (worse_side, table_c) = if left.score_b > right.score_b {
        (Side::Left, left.table_c)
    } else {
        (Side::Right, right.table_c)
    };
    let activity = inputs.activity.score();
    let reba = (table_c + activity).clamp(1, 15);
    let risk = RiskLevel::from_reba(reba);
    Ok(RebaResult {
        trunk,
        neck,
        legs,
        table_a,
        load,
        score_a,
        coupling,
        left,
        right,
        worse_side,
        table_c,
        activity,
        reba,
        action_level: risk.action_level(),
        risk,
    })
}

/// Group B and Table C of one side.
fn arm(a: &ArmInputs, coupling: u8, score_a: u8) -> ArmResult {
    let (flexion, abducted, raised) = (a.upper_arm_flexion_deg, a.abducted_or_rotated, a.shoulder_raised);
    let upper_arm = upper_arm_score(flexion, abducted, raised, a.arm_supported);
    let lower_arm = lower_arm_score(a.elbow_flexion_deg);
    let wrist = wrist_score(a.wrist_flexion_deg, a.wrist_deviated_or_twisted);
    let table_b = table_b(upper_arm, lower_arm, wrist);
    let score_b = (table_b + coupling).clamp(1, 12);
    ArmResult {
        upper_arm,
        lower_arm,
        wrist,
        table_b,
        score_b,
        table_c: table_c(score_a, score_b),
    }
}

/// Rejects NaN or infinite angles and loads, and negative loads.
fn validate(i: &RebaInputs) -> Result<(), RebaError> {
    let values = [
        ("trunk_flexion_deg", i.trunk_flexion_deg),
        ("neck_flexion_deg", i.neck_flexion_deg),
        ("knee_flexion_deg", i.knee_flexion_deg),
        ("left.upper_arm_flexion_deg", i.left.upper_arm_flexion_deg),
        ("left.elbow_flexion_deg", i.left.elbow_flexion_deg),
        ("left.wrist_flexion_deg", i.left.wrist_flexion_deg),
        ("right.upper_arm_flexion_deg", i.right.upper_arm_flexion_deg),
        ("right.elbow_flexion_deg", i.right.elbow_flexion_deg),
        ("right.wrist_flexion_deg", i.right.wrist_flexion_deg),
        ("load_kg", i.load_kg),
    ];
    for (input, value) in values {
        if !value.is_finite() {
            return Err(RebaError::NonFinite { input, value });
        }
    }
    if i.load_kg < 0.0 {
        return Err(RebaError::NegativeLoad { value: i.load_kg });
    }
    Ok(())
}
