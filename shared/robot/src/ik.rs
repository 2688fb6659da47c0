//! Inverse kinematics of one 7-DoF arm: damped least squares on the TCP pose error (table frame),
//! joints clamped to their limits, and the redundancy used to stay near a preferred posture
//! (null-space gradient). Fixed-size matrices only: no allocation per iteration.

use assist_model::{
    forward_kinematics_subtree, forward_kinematics_with_base, frame_jacobian, frame_placement, Data, Pose,
};
use nalgebra::{Matrix6, Matrix6xX, SMatrix, SVector, Vector3, Vector6};

use crate::arm::{Arm, ArmJoints, Robot};

/// Options of [`solve_ik`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IkOptions {
    /// Iteration cap.
    pub max_iterations: usize,
    /// Converged when the TCP is this close, m ...
    pub tolerance_m: f64,
    /// ... and this close in orientation, rad.
    pub tolerance_rad: f64,
    /// Damping λ of the least squares (m-equivalent).
    pub damping: f64,
    /// Largest joint change per iteration, rad.
    pub max_step_rad: f64,
    /// Gain of the pull toward the preferred posture (in the null space), per iteration.
    pub posture_gain: f64,
}

impl Default for IkOptions {
    fn default() -> Self {
        Self {
            max_iterations: 150,
            tolerance_m: 2e-4,
            tolerance_rad: 2e-3,
            damping: 0.02,
            max_step_rad: 0.25,
            posture_gain: 0.05,
        }
    }
}

/// What [`solve_ik`] reached.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IkResult {
    /// Both tolerances met.
    pub converged: bool,
    /// Iterations used.
    pub iterations: usize,
    /// Final TCP position error, m.
    pub position_error_m: f64,
    /// Final TCP orientation error, rad.
    pub angle_error_rad: f64,
}

/// Reusable workspace of the IK (the robot's [`Data`] and a Jacobian).
#[derive(Debug, Clone)]
pub struct IkData {
    /// Kinematics workspace of the robot model; after a solve it holds the final configuration's
    /// joint placements.
    pub data: Data,
    jacobian: nalgebra::Matrix6xX<f64>,
}

impl IkData {
    /// Allocates the workspace for `robot`.
    pub fn new(robot: &Robot) -> Self {
        Self {
            data: Data::new(&robot.model),
            jacobian: nalgebra::Matrix6xX::zeros(robot.model.nq()),
        }
    }
}

/// Moves the joints of `arm` in the full configuration `q` (model order; other joints untouched)
/// until its TCP is at `t_table_tcp`, staying within limits and near `posture` (7 arm joints, rad).
pub fn solve_ik(
    robot: &Robot,
    arm: Arm,
    ws: &mut IkData,
    t_table_tcp: &Pose,
    posture: &[f64; 7],
    options: &IkOptions,
    q: &mut [f64],
) -> IkResult {
    let a = robot.arm(arm);
    let lim = &a.limits;
    let mut result = IkResult {
        converged: false,
        iterations: 0,
        position_error_m: f64::INFINITY,
        angle_error_rad: f64::INFINITY,
    };
    for it in 0..=options.max_iterations {
        // Only the arm's joints change after the first pass: its subtree is placed again.
        let placed = if it == 0 {
            forward_kinematics_with_base(&robot.model, &mut ws.data, &robot.t_table_robot, q)
        } else {
            forward_kinematics_subtree(&robot.model, &mut ws.data, q, a.joints[0])
        };
        if placed.is_err() {
            return result;
        }
        let t = frame_placement(&robot.model, &ws.data, a.tcp);
        let e_p: Vector3<f64> = t_table_tcp.translation.vector - t.translation.vector;
        let e_r: Vector3<f64> = (t_table_tcp.rotation * t.rotation.inverse()).scaled_axis();
        result.iterations = it;
        result.position_error_m = e_p.norm();
        result.angle_error_rad = e_r.norm();
        if result.position_error_m <= options.tolerance_m && result.angle_error_rad <= options.tolerance_rad {
            result.converged = true;
            return result;
        }
        if it == options.max_iterations {
            break;
        }
        frame_jacobian(&robot.model, &ws.data, a.tcp, &mut ws.jacobian);
        let e = Vector6::new(e_p.x, e_p.y, e_p.z, e_r.x, e_r.y, e_r.z);
        // Null-space pull toward the posture: (I − J⁺J)·k·(posture − q).
        let mut pull = SVector::<f64, 7>::zeros();
        for (c, &jid) in a.joints.iter().enumerate() {
            pull[c] = options.posture_gain * (posture[c] - q[jid]);
        }
        let Some(mut dq) = limited_step(a, &ws.jacobian, &e, &pull, options.damping, q) else {
            return result;
        };
        let largest = dq.amax();
        if largest > options.max_step_rad {
            dq *= options.max_step_rad / largest;
        }
        for (c, &jid) in a.joints.iter().enumerate() {
            q[jid] = (q[jid] + dq[c]).clamp(lim.lower[c], lim.upper[c]);
        }
    }
    result
}

/// The joint step of arm `a` (7 joints, rad) at `q` towards the TCP error `e` (position m, then
/// rotation vector rad, table frame) by least squares damped by `damping` on the TCP Jacobian
/// (`jacobian`, all model joints), plus the posture `pull` projected onto its null space. Active
/// set: a joint at a limit that the step pushes further is frozen (its column removed) and the
/// step recomputed, up to 3 passes. `None` when a Cholesky factorisation fails.
fn limited_step(
    a: &ArmJoints,
    jacobian: &Matrix6xX<f64>,
    e: &Vector6<f64>,
    pull: &SVector<f64, 7>,
    damping: f64,
    q: &[f64],
) -> Option<SVector<f64, 7>> {
    let lim = &a.limits;
    let mut frozen = [false; 7];
    let mut dq = SVector::<f64, 7>::zeros();
    for _pass in 0..3 {
        let mut j = SMatrix::<f64, 6, 7>::zeros();
        for (c, &jid) in a.joints.iter().enumerate() {
            if !frozen[c] {
                j.set_column(c, &jacobian.column(jid));
            }
        }
        let jt = j.transpose();
        let damped: Matrix6<f64> = j * jt + Matrix6::identity() * damping.powi(2);
        let nearly: Matrix6<f64> = j * jt + Matrix6::identity() * 1e-8;
        let (Some(chol), Some(exact)) = (damped.cholesky(), nearly.cholesky()) else {
            return None;
        };
        let mut free_pull = *pull;
        for c in 0..7 {
            if frozen[c] {
                free_pull[c] = 0.0;
            }
        }
        dq = jt * chol.solve(e) + free_pull - jt * exact.solve(&(j * free_pull));
        let mut changed = false;
        for (c, &jid) in a.joints.iter().enumerate() {
            let pushes_out = (q[jid] <= lim.lower[c] + 1e-9 && dq[c] < 0.0)
                || (q[jid] >= lim.upper[c] - 1e-9 && dq[c] > 0.0);
            if pushes_out && !frozen[c] {
                frozen[c] = true;
                changed = true;
            }
        }
        if !changed {
            break;
        }
    }
    Some(dq)
}
