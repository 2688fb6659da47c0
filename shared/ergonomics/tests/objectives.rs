//! Gradients of the ergonomic objectives against central finite differences.

use std::path::PathBuf;

use assist_ergonomics::objectives::ErgonomicObjective;
use assist_model::human::profile::load_subject;
use assist_model::{forward_kinematics, Data};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

#[test]
fn objective_gradient_matches_finite_differences() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..");
    for profile in ["nominal_cane", "back_injury"] {
        let subject = load_subject(root.join(format!("calibration/subjects/{profile}.toml"))).unwrap();
        let model = &subject.model;
        let objective = ErgonomicObjective::new(&subject, 1.0, 5.0).unwrap();
        let mut od = objective.data(model);
        let mut data = Data::new(model);
        let mut rng = ChaCha8Rng::seed_from_u64(4);
        let cost = |data: &mut Data, od: &mut _, q: &[f64]| {
            forward_kinematics(model, data, q).unwrap();
            objective
                .evaluate(model, data, q, od, None)
                .weighted(&objective.weights)
        };
        for _ in 0..5 {
            // Random postures, some joints pushed beyond their limits to exercise the violation term.
            let mut q = model.random_configuration(|| rng.random::<f64>());
            q[10] += 0.5;
            let mut grad = vec![0.0; model.nq()];
            forward_kinematics(model, &mut data, &q).unwrap();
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
