//! Forward kinematics of one subtree (an arm, while the rest stands still) places its joints
//! exactly as a full pass does, and leaves every other joint alone.

mod common;

use assist_model::{forward_kinematics_subtree, forward_kinematics_with_base, pose_from_xyz_rpy, Data};

#[test]
fn subtree_kinematics_equals_a_full_pass_bit_for_bit() {
    let model = common::human();
    let base = pose_from_xyz_rpy([0.3, -0.2, 0.9], [0.1, -0.2, 0.7]);
    let qs = common::random_qs(&model, 6, 21);
    let mut checked = 0;
    for first in 0..model.nq() {
        let end = model.joints[first].subtree_end;
        if end - first < 3 || model.joints[first].is_floating_base {
            continue;
        }
        for pair in qs.windows(2) {
            let (q0, q1) = (&pair[0], &pair[1]);
            // q1 within the subtree, q0 elsewhere.
            let mut q = q0.clone();
            q[first..end].copy_from_slice(&q1[first..end]);
            let mut data = Data::new(&model);
            forward_kinematics_with_base(&model, &mut data, &base, q0).unwrap();
            let before = data.t_world_joint.clone();
            forward_kinematics_subtree(&model, &mut data, &q, first).unwrap();
            let mut full = Data::new(&model);
            forward_kinematics_with_base(&model, &mut full, &base, &q).unwrap();
            for (j, t) in data.t_world_joint.iter().enumerate() {
                assert_eq!(*t, full.t_world_joint[j], "joint {j} (subtree of {first})");
                assert_eq!(data.axis_world[j], full.axis_world[j], "axis of joint {j}");
                if !(first..end).contains(&j) {
                    assert_eq!(*t, before[j], "joint {j} outside the subtree moved");
                }
            }
            checked += 1;
        }
    }
    assert!(checked >= 10, "only {checked} subtrees checked");
    let mut data = Data::new(&model);
    assert!(
        forward_kinematics_subtree(&model, &mut data, &qs[0][..3], 7).is_err(),
        "a short q is refused"
    );
}
