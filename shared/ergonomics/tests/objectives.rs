//! Gradients of the ergonomic objectives against central finite differences, and what a weak leg
//! joint adds to the static effort.

use std::path::PathBuf;

use assist_ergonomics::objectives::ErgonomicObjective;
use assist_ergonomics::stance::Stance;
use assist_model::human::profile::load_subject;
use assist_model::{center_of_mass, forward_kinematics, Data, Model};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

#[test]
fn objective_gradient_matches_finite_differences() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..");
    for profile in ["nominal_cane", "back_injury", "weak_left_leg_cane"] {
        let subject = load_subject(root.join(format!("calibration/subjects/{profile}.toml"))).unwrap();
        let model = &subject.model;
        let objective = ErgonomicObjective::new(&subject, 1.0, 5.0).unwrap();
        let mut od = objective.data(model);
        let mut data = Data::new(model);
        let mut rng = ChaCha8Rng::seed_from_u64(4);
        let cost = |data: &mut Data, od: &mut _, q: &[f64]| {
            forward_kinematics(model, data, q).unwrap();
            center_of_mass(model, data);
            objective
                .evaluate(model, data, q, od, None)
                .weighted(&objective.weights)
        };
        for _ in 0..5 {
            // Random postures, one joint (thoracic_lateral) pushed beyond its limits to exercise the
            // violation term; for the weak leg, postures near standing instead, so that the weight's
            // split between the feet moves with q.
            let mut q = if let Some(stance) = objective.stance() {
                near_standing(model, stance, &mut data, &mut rng)
            } else {
                model.random_configuration(|| rng.random::<f64>())
            };
            if objective.stance().is_none() {
                q[10] += 0.5;
            }
            let mut grad = vec![0.0; model.nq()];
            forward_kinematics(model, &mut data, &q).unwrap();
            center_of_mass(model, &mut data);
            if let Some(stance) = objective.stance() {
                let [left, right] = stance.sole_forces_n(model, &data);
                assert!(
                    left > 0.0 && right > 0.0,
                    "{profile}: the split is clamped ({left}, {right})"
                );
            }
            let terms = objective.evaluate(model, &data, &q, &mut od, Some((&mut grad, 1.0)));
            assert!(terms.static_effort > 0.0 && terms.posture > 0.0);
            for k in 0..model.nq() {
                let h = 1e-6;
                let (mut qp, mut qm) = (q.clone(), q.clone());
                qp[k] += h;
                qm[k] -= h;
                let fd = (cost(&mut data, &mut od, &qp) - cost(&mut data, &mut od, &qm)) / (2.0 * h);
                assert!(
                    (grad[k] - fd).abs() < 1e-5 * (1.0 + fd.abs()),
                    "{profile}: d/dq[{k}] = {} vs {fd}",
                    grad[k]
                );
            }
        }
    }
}

/// Every internal joint within ±0.1 rad of zero (the model's standing posture), the floating base
/// at zero, then the trunk bent sideways (lumbar_lateral, by bisection) until the feet carry the
/// weight half and half, so that the split moves with q (the cane on the left unloads the left
/// foot: upright, with the knees bent 0.4 rad, the left sole carries 39 of the 491 N on the feet).
fn near_standing(model: &Model, stance: &Stance, data: &mut Data, rng: &mut ChaCha8Rng) -> Vec<f64> {
    let lateral = model.joint_id("lumbar_lateral").unwrap();
    let mut q: Vec<f64> = model
        .joints
        .iter()
        .map(|j| {
            if j.is_floating_base {
                0.0
            } else {
                rng.random_range(-0.1..0.1)
            }
        })
        .collect();
    let (mut lo, mut hi) = (-0.5, 0.5);
    for _ in 0..40 {
        q[lateral] = 0.5 * (lo + hi);
        forward_kinematics(model, data, &q).unwrap();
        center_of_mass(model, data);
        let [left, right] = stance.sole_forces_n(model, data);
        // Bending towards +lumbar_lateral moves the weight off the left foot.
        if left > right {
            lo = q[lateral];
        } else {
            hi = q[lateral];
        }
    }
    q
}

#[test]
fn a_weak_knee_holds_its_share_of_the_weight_relative_to_its_capacity() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..");
    let subject = load_subject(root.join("calibration/subjects/weak_left_leg_cane.toml")).unwrap();
    let model = &subject.model;
    let objective = ErgonomicObjective::new(&subject, 1.0, 5.0).unwrap();
    let stance = objective
        .stance()
        .expect("a standing subject with weak leg joints");
    let knee = model.joint_id("l_knee_flexion").unwrap();
    assert!(stance.joints.contains(&knee));
    // The healthy subject (nominal_cane) has no weak joint: no stance term, the paper's effort.
    let healthy = load_subject(root.join("calibration/subjects/nominal_cane.toml")).unwrap();
    assert!(ErgonomicObjective::new(&healthy, 1.0, 5.0)
        .unwrap()
        .stance()
        .is_none());
    let mut data = Data::new(model);
    let mut od = objective.data(model);
    let mut effort_and_left = |q: &[f64]| {
        forward_kinematics(model, &mut data, q).unwrap();
        center_of_mass(model, &mut data);
        let effort = objective.evaluate(model, &data, q, &mut od, None).static_effort;
        (effort, stance.sole_forces_n(model, &data))
    };
    // Knees bent 0.4 rad: the weight's torque at the knee grows with the weight on that foot.
    let mut q = vec![0.0; model.nq()];
    for name in ["l_knee_flexion", "r_knee_flexion"] {
        q[model.joint_id(name).unwrap()] = 0.4;
    }
    let (effort0, [left0, right0]) = effort_and_left(&q);
    let weight = model.total_mass_kg() * 9.81 - subject.profile.cane.as_ref().unwrap().support_force_n;
    assert!(
        (left0 + right0 - weight).abs() < 1e-9 * weight,
        "{left0} + {right0} vs {weight}"
    );
    // The trunk bent sideways one way and the other: the weight moves between the feet, and the
    // static effort follows the weight on the weak (left) leg.
    let lateral = model.joint_id("lumbar_lateral").unwrap();
    let mut bent = |angle: f64| {
        let mut qb = q.clone();
        qb[lateral] = angle;
        effort_and_left(&qb)
    };
    let ((effort_a, [left_a, _]), (effort_b, [left_b, _])) = (bent(0.2), bent(-0.2));
    eprintln!(
        "left sole {left_a:.1} / {left0:.1} / {left_b:.1} N, static effort {effort_a:.1} / {effort0:.1} / \
         {effort_b:.1} (N·m)² (bent +0.2 / upright / bent −0.2 rad)"
    );
    assert!((left_a - left_b).abs() > 20.0, "{left_a} vs {left_b}");
    assert_eq!(
        left_a > left_b,
        effort_a > effort_b,
        "the effort does not follow the left leg's weight"
    );
}
