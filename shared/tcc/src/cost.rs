//! The secondary cost `c = w₁ c₁ + w₂ c₂` and its gradient over the unknowns:
//!
//! - `c₁` (motion): `Σ_k Σ_d W_d (x_k,d − x_parent(k),d)²` over the human and robot joints, plus a
//!   joint-limit barrier on the human joints (zero in the inner `BARRIER_FREE_RATIO` of each range,
//!   quadratic towards and beyond the limits);
//! - `c₂` (ergonomics): the probability-weighted sum over the predicted keyframes of the subject's
//!   posture, static effort and spine loading ([`assist_ergonomics::objectives`]).

use assist_ergonomics::objectives::{
    ErgonomicObjective, ErgonomicTerms, ObjectiveData, LIMIT_VIOLATION_WEIGHT,
};

use crate::kinematics::KinematicsCache;
use crate::problem::Problem;
use crate::state::KeyframeState;
use assist_world::Body;

/// Fraction of each human joint range (centred) free of the barrier.
pub const BARRIER_FREE_RATIO: f64 = 0.9;

/// Weights and per-keyframe probabilities of the secondary cost.
#[derive(Debug, Clone)]
pub struct CostModel {
    /// Weight of the motion term c₁.
    pub w_motion: f64,
    /// Weight of the ergonomic term c₂.
    pub w_ergonomic: f64,
    /// Weight of the joint-limit barrier inside c₁.
    pub w_barrier: f64,
    /// The subject's ergonomic objectives.
    pub ergonomic: ErgonomicObjective,
    /// Weight of each keyframe in c₂ (its branch probability; 0 for keyframe 0).
    pub keyframe_weight: Vec<f64>,
}

/// Value of the cost, split into its parts.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct CostValue {
    /// `w₁ c₁ + w₂ c₂`.
    pub total: f64,
    /// c₁.
    pub motion: f64,
    /// c₂.
    pub ergonomic: f64,
}

/// Workspace of [`CostModel::evaluate`].
///
/// The gradient is `∇(w₁ c₁) + S ∇(w₂ c₂)`: c₁ reaches every unknown, c₂ only the columns the
/// layout selects (S, the paper's A). Its two levels are kept apart too, for the paper's
/// hierarchy (`crate::config::Hierarchy::Paper`): `primary_gradient` and `secondary_gradient`.
#[derive(Debug, Clone)]
pub struct CostData {
    od: ObjectiveData,
    human_gradient: Vec<f64>,
    /// `∇(w₁ c₁)` per column (cost per rad or m), filled with the gradient.
    pub primary_gradient: Vec<f64>,
    /// `∇(w₂ c₂)` per column, every human column (no selection), filled with the gradient.
    pub secondary_gradient: Vec<f64>,
    /// Gauss–Newton diagonal of the cost's Hessian per column (motion, barrier and posture terms;
    /// the load terms are left out), filled with the gradient. The solver uses it as the metric of
    /// the secondary step, which makes that step a projected diagonal Newton step.
    pub curvature: Vec<f64>,
    /// Ergonomic terms of each keyframe of the last evaluation.
    pub terms: Vec<ErgonomicTerms>,
}

impl CostModel {
    /// Workspace for `problem`.
    pub fn data(&self, problem: &Problem) -> CostData {
        let model = &problem.world.subject.model;
        CostData {
            od: self.ergonomic.data(model),
            human_gradient: vec![0.0; model.nq()],
            primary_gradient: vec![0.0; problem.layout.n()],
            secondary_gradient: vec![0.0; problem.layout.n()],
            curvature: vec![0.0; problem.layout.n()],
            terms: vec![ErgonomicTerms::default(); problem.graph.len()],
        }
    }

    /// The cost at `states` (kinematics up to date); with `gradient` (len n), its gradient over the
    /// unknowns. Does not allocate.
    pub fn evaluate(
        &self,
        problem: &Problem,
        kin: &KinematicsCache,
        states: &[KeyframeState],
        cd: &mut CostData,
        mut gradient: Option<&mut [f64]>,
    ) -> CostValue {
        if let Some(g) = gradient.as_deref_mut() {
            g.fill(0.0);
            cd.curvature.fill(0.0);
            cd.primary_gradient.fill(0.0);
            cd.secondary_gradient.fill(0.0);
        }
        let mut value = CostValue::default();
        for k in 1..problem.graph.len() {
            self.add_motion(problem, states, k, cd, gradient.as_deref_mut(), &mut value);
            self.add_barrier(problem, states, k, cd, gradient.as_deref_mut(), &mut value);
            self.add_ergonomic(problem, kin, states, k, cd, gradient.as_deref_mut(), &mut value);
        }
        value.total = self.w_motion * value.motion + self.w_ergonomic * value.ergonomic;
        value
    }

    /// c₁'s motion term of edge `parent(k) → k`: the metric-weighted squared change of every
    /// human and robot joint that is an unknown in either keyframe.
    fn add_motion(
        &self,
        problem: &Problem,
        states: &[KeyframeState],
        k: usize,
        cd: &mut CostData,
        mut gradient: Option<&mut [f64]>,
        value: &mut CostValue,
    ) {
        let layout = &problem.layout;
        let parent = problem.graph.parent(k).expect("only keyframe 0 is a root");
        for (body, model, q, qp) in [
            (
                Body::Human,
                &problem.world.subject.model,
                &states[k].human_q,
                &states[parent].human_q,
            ),
            (
                Body::Robot,
                &problem.world.robot,
                &states[k].robot_q,
                &states[parent].robot_q,
            ),
        ] {
            for j in 0..model.nq() {
                let (ck, cp) = (layout.col(k, body, j), layout.col(parent, body, j));
                if ck.is_none() && cp.is_none() {
                    continue;
                }
                let w = layout.metric[ck.or(cp).expect("one is some")];
                let d = q[j] - qp[j];
                value.motion += w * d * d;
                if let Some(g) = gradient.as_deref_mut() {
                    let slope = self.w_motion * 2.0 * w * d;
                    if let Some(c) = ck {
                        g[c] += slope;
                        cd.primary_gradient[c] += slope;
                        cd.curvature[c] += self.w_motion * 2.0 * w;
                    }
                    if let Some(c) = cp {
                        g[c] -= slope;
                        cd.primary_gradient[c] -= slope;
                        cd.curvature[c] += self.w_motion * 2.0 * w;
                    }
                }
            }
        }
    }

    /// c₁'s joint-limit barrier of keyframe `k`: quadratic in how far each unknown human joint is
    /// past the free middle [`BARRIER_FREE_RATIO`] of its range.
    fn add_barrier(
        &self,
        problem: &Problem,
        states: &[KeyframeState],
        k: usize,
        cd: &mut CostData,
        mut gradient: Option<&mut [f64]>,
        value: &mut CostValue,
    ) {
        let human = &problem.world.subject.model;
        for j in 0..human.nq() {
            let Some(c) = problem.layout.col(k, Body::Human, j) else {
                continue;
            };
            let l = human.joints[j].limits;
            if !l.range().is_finite() {
                continue;
            }
            let half = 0.5 * l.range();
            let mid = 0.5 * (l.upper + l.lower);
            let border = BARRIER_FREE_RATIO * half;
            let scale = ((1.0 - BARRIER_FREE_RATIO) * half).max(1e-3);
            let over = (states[k].human_q[j] - mid).abs() - border;
            if over > 0.0 {
                let u = over / scale;
                value.motion += self.w_barrier * u * u;
                if let Some(g) = gradient.as_deref_mut() {
                    let slope = self.w_motion * self.w_barrier * 2.0 * u / scale
                        * (states[k].human_q[j] - mid).signum();
                    g[c] += slope;
                    cd.primary_gradient[c] += slope;
                    cd.curvature[c] += self.w_motion * self.w_barrier * 2.0 / (scale * scale);
                }
            }
        }
    }

    /// c₂ of keyframe `k` weighted by its probability, and its gradient on the selected human
    /// dimensions (with the posture term's curvature).
    #[allow(clippy::too_many_arguments)]
    fn add_ergonomic(
        &self,
        problem: &Problem,
        kin: &KinematicsCache,
        states: &[KeyframeState],
        k: usize,
        cd: &mut CostData,
        gradient: Option<&mut [f64]>,
        value: &mut CostValue,
    ) {
        let p = self.keyframe_weight[k];
        if p == 0.0 {
            return;
        }
        let (layout, human) = (&problem.layout, &problem.world.subject.model);
        cd.human_gradient.fill(0.0);
        let want_grad = gradient.is_some();
        let terms = self.ergonomic.evaluate(
            human,
            &kin.keyframes[k].human,
            &states[k].human_q,
            &mut cd.od,
            want_grad.then_some((&mut cd.human_gradient[..], p * self.w_ergonomic)),
        );
        cd.terms[k] = terms;
        value.ergonomic += p * terms.weighted(&self.ergonomic.weights);
        let Some(g) = gradient else {
            return;
        };
        let posture = 2.0 * p * self.w_ergonomic * self.ergonomic.weights.posture;
        for (j, gj) in cd.human_gradient.iter().enumerate() {
            let Some(c) = layout.col(k, Body::Human, j) else {
                continue;
            };
            cd.secondary_gradient[c] += gj;
            if layout.selected[c] {
                g[c] += gj;
                let joint = &human.joints[j];
                if !joint.is_floating_base {
                    let q = states[k].human_q[j];
                    let outside = q < joint.limits.lower || q > joint.limits.upper;
                    cd.curvature[c] += posture
                        * if outside {
                            1.0 + LIMIT_VIOLATION_WEIGHT
                        } else {
                            1.0
                        };
                }
            }
        }
    }
}
