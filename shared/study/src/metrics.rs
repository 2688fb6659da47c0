//! The study's metrics of a predicted keyframe, as the paper reports them: REBA − 1 (0 is the best
//! posture), static effort and spine loading (N·m)² from the subject's objectives, and the joint-limit
//! violation (rad, summed over the joints beyond their range).

use assist_ergonomics::reba::RebaConfig;
use assist_ergonomics::reba_angles::reba_score;
use assist_model::{center_of_mass, forward_kinematics, update_frame_placements, Data};
use assist_scenario::Scenario;
use assist_tcc::solver::TccSolver;

/// The four metrics, in the order of the paper's figures.
pub const METRICS: [&str; 4] = [
    "reba_minus_1",
    "static_effort_nm2",
    "spine_loading_nm2",
    "joint_limit_violation_rad",
];

/// Metric values of one keyframe (or their mean over keyframes).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Metrics {
    /// REBA − 1.
    pub reba_minus_1: f64,
    /// Σ τ² of the right-hand load, (N·m)².
    pub static_effort_nm2: f64,
    /// Σ τ² over the spine joints of the head load, (N·m)².
    pub spine_loading_nm2: f64,
    /// Σ over the joints of the distance beyond the range, rad.
    pub joint_limit_violation_rad: f64,
}

impl Metrics {
    /// Values in the order of [`METRICS`].
    pub fn values(&self) -> [f64; 4] {
        [
            self.reba_minus_1,
            self.static_effort_nm2,
            self.spine_loading_nm2,
            self.joint_limit_violation_rad,
        ]
    }
}

/// Metrics of keyframe `k` of the solver's solution.
pub fn keyframe_metrics(scn: &Scenario, solver: &TccSolver, k: usize) -> Result<Metrics, String> {
    let model = &scn.world.subject.model;
    let q = &solver.states()[k].human_q;
    let mut data = Data::new(model);
    forward_kinematics(model, &mut data, q).map_err(|e| e.to_string())?;
    update_frame_placements(model, &mut data);
    center_of_mass(model, &mut data);
    let context = scn.reba_context();
    let reba = reba_score(model, &data, &context, &RebaConfig::default()).map_err(|e| e.to_string())?;
    let mut od = solver.cost().ergonomic.data(model);
    let terms = solver.cost().ergonomic.evaluate(model, &data, q, &mut od, None);
    let violation = model
        .joints
        .iter()
        .zip(q)
        .filter(|(j, _)| !j.is_floating_base)
        .map(|(j, &v)| (v - j.limits.upper).max(j.limits.lower - v).max(0.0))
        .sum();
    Ok(Metrics {
        reba_minus_1: f64::from(reba.reba) - 1.0,
        static_effort_nm2: terms.static_effort,
        spine_loading_nm2: terms.spine_loading,
        joint_limit_violation_rad: violation,
    })
}

/// Mean of the metrics over the scenario's evaluated keyframes.
pub fn solution_metrics(scn: &Scenario, solver: &TccSolver) -> Result<Metrics, String> {
    let mut sum = Metrics::default();
    for &k in &scn.evaluated {
        let m = keyframe_metrics(scn, solver, k)?;
        sum.reba_minus_1 += m.reba_minus_1;
        sum.static_effort_nm2 += m.static_effort_nm2;
        sum.spine_loading_nm2 += m.spine_loading_nm2;
        sum.joint_limit_violation_rad += m.joint_limit_violation_rad;
    }
    let n = scn.evaluated.len() as f64;
    Ok(Metrics {
        reba_minus_1: sum.reba_minus_1 / n,
        static_effort_nm2: sum.static_effort_nm2 / n,
        spine_loading_nm2: sum.spine_loading_nm2 / n,
        joint_limit_violation_rad: sum.joint_limit_violation_rad / n,
    })
}
