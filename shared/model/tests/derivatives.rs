//! Analytic Jacobians and gravity torques against central finite differences.

mod common;

use assist_model::{
    center_of_mass, center_of_mass_jacobian, forward_kinematics, frame_jacobian, frame_placement,
    gravity_torques, Data, Model, Pose,
};
use nalgebra::{Matrix3xX, Vector3};

const H: f64 = 1e-6;

fn placement(model: &Model, data: &mut Data, q: &[f64], frame: usize) -> Pose {
    forward_kinematics(model, data, q).unwrap();
    frame_placement(model, data, frame)
}

/// Rotation vector of r_b · r_aᵀ (small), world axes, from its skew part (acos loses precision there).
fn rotation_delta(a: &Pose, b: &Pose) -> Vector3<f64> {
    let d = (b.rotation * a.rotation.inverse()).into_inner();
    0.5 * Vector3::new(
        d[(2, 1)] - d[(1, 2)],
        d[(0, 2)] - d[(2, 0)],
        d[(1, 0)] - d[(0, 1)],
    )
}

fn check_frame_jacobians(model: &Model, seed: u64) {
    let mut data = Data::new(model);
    let mut jac = data.jacobian_scratch.clone();
    let mut worst = 0.0f64;
    for q in common::random_qs(model, 10, seed) {
        for frame in 0..model.frames.len() {
            forward_kinematics(model, &mut data, &q).unwrap();
            frame_jacobian(model, &data, frame, &mut jac);
            for k in 0..model.nq() {
                let (mut qp, mut qm) = (q.clone(), q.clone());
                qp[k] += H;
                qm[k] -= H;
                let tp = placement(model, &mut data, &qp, frame);
                let tm = placement(model, &mut data, &qm, frame);
                let v = (tp.translation.vector - tm.translation.vector) / (2.0 * H);
                let w = rotation_delta(&tm, &tp) / (2.0 * H);
                for r in 0..3 {
                    worst = worst
                        .max((jac[(r, k)] - v[r]).abs())
                        .max((jac[(r + 3, k)] - w[r]).abs());
                }
            }
        }
    }
    assert!(
        worst < 1e-7,
        "{}: frame Jacobian differs from finite differences by {worst:e}",
        model.name
    );
}

#[test]
fn human_frame_jacobians_match_finite_differences() {
    check_frame_jacobians(&common::human(), 11);
}

#[test]
fn robot_frame_jacobians_match_finite_differences() {
    check_frame_jacobians(&common::robot(), 12);
}

#[test]
fn com_jacobian_and_gravity_match_finite_differences() {
    for model in [common::human(), common::robot()] {
        let mut data = Data::new(&model);
        let mut jc = Matrix3xX::zeros(model.nq());
        let mut tau = vec![0.0; model.nq()];
        let total = model.total_mass_kg();
        let potential = |data: &mut Data, q: &[f64]| {
            forward_kinematics(&model, data, q).unwrap();
            let c = center_of_mass(&model, data);
            -total * model.gravity_mps2.dot(&c)
        };
        for q in common::random_qs(&model, 10, 3) {
            forward_kinematics(&model, &mut data, &q).unwrap();
            center_of_mass(&model, &mut data);
            center_of_mass_jacobian(&model, &data, &mut jc);
            gravity_torques(&model, &data, &mut tau);
            for k in 0..model.nq() {
                let (mut qp, mut qm) = (q.clone(), q.clone());
                qp[k] += H;
                qm[k] -= H;
                forward_kinematics(&model, &mut data, &qp).unwrap();
                let cp = center_of_mass(&model, &mut data);
                forward_kinematics(&model, &mut data, &qm).unwrap();
                let cm = center_of_mass(&model, &mut data);
                let fd = (cp - cm) / (2.0 * H);
                assert!(
                    (jc.column(k) - fd).norm() < 1e-7,
                    "{}: CoM Jacobian column {k}",
                    model.name
                );
                let dudq = (potential(&mut data, &qp) - potential(&mut data, &qm)) / (2.0 * H);
                assert!(
                    (tau[k] - dudq).abs() < 1e-5,
                    "{}: g[{k}] = {} but dU/dq = {dudq}",
                    model.name,
                    tau[k]
                );
            }
        }
    }
}

#[test]
fn static_torque_derivatives_match_finite_differences() {
    use assist_model::{static_torque_derivatives, static_torques, Wrench};
    use nalgebra::DMatrix;
    for model in [common::human(), common::robot()] {
        let mut data = Data::new(&model);
        let frame = ["r_power_grasp", "right_tcp"]
            .iter()
            .find_map(|n| model.frame_id(n).ok())
            .unwrap();
        let head = ["head_com", "left_tcp"]
            .iter()
            .find_map(|n| model.frame_id(n).ok())
            .unwrap();
        let wrenches = [
            (frame, Wrench::force(Vector3::new(0.0, 0.0, -9.81 * 1.5))),
            (
                head,
                Wrench {
                    force_n: Vector3::new(3.0, -2.0, -40.0),
                    moment_nm: Vector3::new(0.5, 1.0, -0.3),
                },
            ),
        ];
        let n = model.nq();
        let mut d = DMatrix::zeros(n, n);
        let torques = |data: &mut Data, q: &[f64]| {
            forward_kinematics(&model, data, q).unwrap();
            center_of_mass(&model, data);
            let mut tau = vec![0.0; n];
            static_torques(&model, data, &wrenches, &mut tau);
            tau
        };
        for q in common::random_qs(&model, 5, 21) {
            torques(&mut data, &q);
            static_torque_derivatives(&model, &data, &wrenches, &mut d);
            for k in 0..n {
                let (mut qp, mut qm) = (q.clone(), q.clone());
                qp[k] += H;
                qm[k] -= H;
                let (tp, tm) = (torques(&mut data, &qp), torques(&mut data, &qm));
                for j in 0..n {
                    let fd = (tp[j] - tm[j]) / (2.0 * H);
                    assert!(
                        (d[(j, k)] - fd).abs() < 1e-5 * (1.0 + fd.abs()),
                        "{}: dτ[{j}]/dq[{k}] = {} vs {fd}",
                        model.name,
                        d[(j, k)]
                    );
                }
            }
        }
    }
}
