//! The secondary (ergonomic) objectives of the TCC solver, with analytic gradients, on the human
//! model's configuration q (rad, floating base first):
//!
//! - **posture**: `Σ (q_j − q_pref,j)²` over the internal joints, plus `10 · Σ v_j²` for the amount
//!   `v_j` (rad) by which a joint leaves its range (rad²);
//! - **static effort**: `Σ (τ_j / s_j)²` over the internal joints, `τ = −J_handᵀ F`, for a given
//!   load at the right hand (N·m)², with `s_j` the joint's capacity relative to a healthy one (the
//!   profile's `weak_joint.capacity_scale`, 1 elsewhere); at weak leg joints of a standing subject
//!   τ also holds the feet's share of the body weight ([`crate::stance`]), so a weak left knee
//!   moves the weight to the right leg;
//! - **spine loading**: `Σ τ_j²` over the lumbar and thoracic joints for a given load at the head
//!   (N·m)².
//!
//! As in the paper and in Rcs's static-effort task, the torques are those of the given load only
//! (not the body's own weight): the hand load penalises stretching the arm, the head load bending.
//! The one exception is a weak leg joint, whose impairment is carrying the body. For a subject
//! without weak joints the static effort is the paper's. The weighted sum uses the subject
//! profile's weights.

use assist_model::human::profile::{ObjectiveWeights, Subject};
use assist_model::{add_wrench_torque_derivatives, add_wrench_torques, FrameId, JointId, Model, Wrench};
use nalgebra::{DMatrix, Vector3};

use crate::stance::{Stance, StanceData};

/// Joints of the spine-loading term.
pub const SPINE_JOINTS: [&str; 6] = [
    "lumbar_flexion",
    "lumbar_lateral",
    "lumbar_rotation",
    "thoracic_flexion",
    "thoracic_lateral",
    "thoracic_rotation",
];

/// Weight of the joint-limit violation inside the posture term.
pub const LIMIT_VIOLATION_WEIGHT: f64 = 10.0;

/// The three ergonomic terms of one keyframe.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ErgonomicTerms {
    /// Posture term, rad².
    pub posture: f64,
    /// Static effort, (N·m)².
    pub static_effort: f64,
    /// Spine loading, (N·m)².
    pub spine_loading: f64,
}

impl ErgonomicTerms {
    /// The weighted sum.
    pub fn weighted(&self, w: &ObjectiveWeights) -> f64 {
        w.posture * self.posture + w.static_effort * self.static_effort + w.spine_loading * self.spine_loading
    }
}

/// Immutable description of the objectives for one subject.
#[derive(Debug, Clone)]
pub struct ErgonomicObjective {
    preferred_q: Vec<f64>,
    internal: Vec<JointId>,
    spine: Vec<JointId>,
    hand: FrameId,
    hand_load: Wrench,
    head: FrameId,
    head_load: Wrench,
    /// Torque capacity per joint relative to a healthy one (1, or the profile's weak-joint scale).
    capacity: Vec<f64>,
    /// The body weight on weak legs (a standing subject with a weak leg joint).
    stance: Option<Stance>,
    /// Weights of the three terms (from the subject profile).
    pub weights: ObjectiveWeights,
}

/// Mutable workspace of [`ErgonomicObjective::evaluate`].
#[derive(Debug, Clone)]
pub struct ObjectiveData {
    tau: Vec<f64>,
    dtau: DMatrix<f64>,
    stance: Option<StanceData>,
}

impl ErgonomicObjective {
    /// Objectives for `subject` with `hand_load_kg` at `r_power_grasp` and `head_load_kg` at `head_com`.
    pub fn new(subject: &Subject, hand_load_kg: f64, head_load_kg: f64) -> assist_model::Result<Self> {
        let m = &subject.model;
        let spine = SPINE_JOINTS
            .iter()
            .map(|n| m.joint_id(n))
            .collect::<assist_model::Result<_>>()?;
        let down = |kg: f64| Wrench::force(Vector3::new(0.0, 0.0, -9.81 * kg));
        let mut capacity = vec![1.0; m.nq()];
        for weak in &subject.profile.weak_joint {
            capacity[m.joint_id(&weak.joint)?] = weak.capacity_scale;
        }
        Ok(Self {
            stance: Stance::new(subject, &capacity)?,
            capacity,
            preferred_q: subject.preferred_q.clone(),
            internal: (0..m.nq()).filter(|&j| !m.joints[j].is_floating_base).collect(),
            spine,
            hand: m.frame_id("r_power_grasp")?,
            hand_load: down(hand_load_kg),
            head: m.frame_id("head_com")?,
            head_load: down(head_load_kg),
            weights: subject.profile.weights,
        })
    }

    /// Replaces the preferred posture (rad, one entry per joint of the model; the floating base is
    /// ignored). The paper takes the sensed posture as the preferred one.
    pub fn with_preferred_posture(mut self, preferred_q: &[f64]) -> Self {
        self.preferred_q.copy_from_slice(preferred_q);
        self
    }

    /// The preferred posture, rad.
    pub fn preferred_posture(&self) -> &[f64] {
        &self.preferred_q
    }

    /// Workspace for `model`.
    pub fn data(&self, model: &Model) -> ObjectiveData {
        ObjectiveData {
            tau: vec![0.0; model.nq()],
            dtau: DMatrix::zeros(model.nq(), model.nq()),
            stance: self.stance.as_ref().map(|s| s.data(model)),
        }
    }

    /// The body weight on weak legs, if the subject stands with a weak leg joint.
    pub fn stance(&self) -> Option<&Stance> {
        self.stance.as_ref()
    }

    /// The terms at q, and if `gradient` is given, adds `scale · ∇(weighted sum)` into it (len nq).
    /// `data` must hold forward kinematics and [`assist_model::center_of_mass`] at q. Does not
    /// allocate.
    pub fn evaluate(
        &self,
        model: &Model,
        data: &assist_model::Data,
        q: &[f64],
        od: &mut ObjectiveData,
        gradient: Option<(&mut [f64], f64)>,
    ) -> ErgonomicTerms {
        let mut terms = ErgonomicTerms::default();
        let mut grad = gradient;
        for &j in &self.internal {
            let d = q[j] - self.preferred_q[j];
            let l = model.joints[j].limits;
            let v = if q[j] > l.upper {
                q[j] - l.upper
            } else if q[j] < l.lower {
                q[j] - l.lower
            } else {
                0.0
            };
            terms.posture += d * d + LIMIT_VIOLATION_WEIGHT * v * v;
            if let Some((g, s)) = grad.as_mut() {
                g[j] += *s * self.weights.posture * 2.0 * (d + LIMIT_VIOLATION_WEIGHT * v);
            }
        }
        terms.static_effort = self.static_effort(model, data, od, &mut grad);
        terms.spine_loading = self.load_term(
            model,
            data,
            self.head,
            &self.head_load,
            &self.spine,
            od,
            &mut grad,
            self.weights.spine_loading,
        );
        terms
    }

    /// `Σ (τ_j / s_j)²` over the internal joints for the hand load and, at weak leg joints, the
    /// feet's share of the body weight; its weighted gradient.
    fn static_effort(
        &self,
        model: &Model,
        data: &assist_model::Data,
        od: &mut ObjectiveData,
        grad: &mut Option<(&mut [f64], f64)>,
    ) -> f64 {
        let want = grad.is_some();
        self.load_torques(model, data, self.hand, &self.hand_load, od, want);
        if let (Some(stance), Some(sd)) = (&self.stance, od.stance.as_mut()) {
            let dtau = want.then_some(&mut od.dtau);
            stance.add_torques(model, data, sd, &mut od.tau, dtau);
        }
        torque_sum(
            od,
            &self.internal,
            Some(&self.capacity),
            grad,
            self.weights.static_effort,
        )
    }

    /// `Σ τ_j²` over `joints` for `τ = −Jᵀ F` of one load, and its weighted gradient.
    #[allow(clippy::too_many_arguments)]
    fn load_term(
        &self,
        model: &Model,
        data: &assist_model::Data,
        frame: FrameId,
        load: &Wrench,
        joints: &[JointId],
        od: &mut ObjectiveData,
        grad: &mut Option<(&mut [f64], f64)>,
        weight: f64,
    ) -> f64 {
        self.load_torques(model, data, frame, load, od, grad.is_some());
        torque_sum(od, joints, None, grad, weight)
    }

    /// `τ = −Jᵀ F` of one load into `od.tau`, with `derivatives` its derivatives into `od.dtau`.
    fn load_torques(
        &self,
        model: &Model,
        data: &assist_model::Data,
        frame: FrameId,
        load: &Wrench,
        od: &mut ObjectiveData,
        derivatives: bool,
    ) {
        od.tau.fill(0.0);
        add_wrench_torques(model, data, frame, load, &mut od.tau);
        if derivatives {
            od.dtau.fill(0.0);
            add_wrench_torque_derivatives(model, data, frame, load, &mut od.dtau);
        }
    }
}

/// `Σ (τ_j / s_j)²` over `joints` of `od.tau` (s_j from `capacity`, 1 without), and `weight` times
/// its gradient (from `od.dtau`) into `grad`.
fn torque_sum(
    od: &ObjectiveData,
    joints: &[JointId],
    capacity: Option<&[f64]>,
    grad: &mut Option<(&mut [f64], f64)>,
    weight: f64,
) -> f64 {
    let scale = |j: JointId| capacity.map_or(1.0, |c| 1.0 / (c[j] * c[j]));
    let value = joints.iter().map(|&j| od.tau[j] * od.tau[j] * scale(j)).sum();
    if let Some((g, s)) = grad.as_mut() {
        for &j in joints {
            let c = *s * weight * 2.0 * od.tau[j] * scale(j);
            if c != 0.0 {
                for (k, gk) in g.iter_mut().enumerate() {
                    *gk += c * od.dtau[(j, k)];
                }
            }
        }
    }
    value
}
