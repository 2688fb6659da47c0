//! Static torques against hand-computed de Leva values
//! (../shared/reference/human-kinect-reba.md §5.2: reference male, 73 kg, 1.741 m, arm horizontal forward).

mod common;

use assist_model::human::anthropometry::Sex;
use assist_model::human::generator::{human_urdf, HumanParameters};
use assist_model::{
    add_wrench_torques, center_of_mass, forward_kinematics, gravity_torques, load_urdf_str, point_jacobian,
    Data, RootJoint, Wrench,
};
use nalgebra::{Point3, Vector3};

/// Shoulder, elbow and wrist flexion torques with `load_kg` at the hand's centre of mass.
fn arm_torques(load_kg: f64) -> [f64; 3] {
    let p = HumanParameters {
        height_m: 1.741,
        mass_kg: 73.0,
        sex: Sex::Male,
        segment_scale: Default::default(),
    };
    let model = load_urdf_str(&human_urdf(&p), "reference male", RootJoint::FloatingBase).unwrap();
    let mut data = Data::new(&model);
    let mut q = model.neutral_configuration();
    q[model.joint_id("r_shoulder_flexion").unwrap()] = 90f64.to_radians();
    forward_kinematics(&model, &mut data, &q).unwrap();
    center_of_mass(&model, &mut data);
    let mut tau = vec![0.0; model.nq()];
    gravity_torques(&model, &data, &mut tau);
    // The load at the hand's centre of mass, as a point force through the point Jacobian.
    let wrist = model.joint_id("r_wrist_deviation").unwrap();
    let hand_com = data.t_world_joint[wrist] * Point3::from(model.joints[wrist].body.com_m);
    let mut jac = data.jacobian_scratch.clone();
    point_jacobian(&model, &data, Some(wrist), &hand_com, &mut jac);
    let force = Vector3::new(0.0, 0.0, -9.81 * load_kg);
    for (k, t) in tau.iter_mut().enumerate() {
        *t -= jac.fixed_view::<3, 1>(0, k).dot(&force);
    }
    ["r_shoulder_flexion", "r_elbow_flexion", "r_wrist_deviation"]
        .map(|j| tau[model.joint_id(j).unwrap()].abs())
}

#[test]
fn arm_horizontal_matches_reference_torques() {
    // (load kg, shoulder, elbow, wrist N·m), rounded to 0.01 N·m in the reference. With the palm facing the
    // midline and the arm forward, the horizontal wrist axis is radial/ulnar deviation, which carries the hand.
    for (load, expected) in [
        (0.0, [10.55, 2.90, 0.30]),
        (1.0, [16.62, 6.20, 0.97]),
        (2.0, [22.69, 9.51, 1.63]),
    ] {
        let got = arm_torques(load);
        for (g, e) in got.iter().zip(expected) {
            assert!(
                (g - e).abs() < 0.015,
                "load {load} kg: torques {got:?}, reference {expected:?}"
            );
        }
    }
}

#[test]
fn wrench_at_frame_equals_extra_point_mass() {
    let model = common::human();
    let mut data = Data::new(&model);
    let frame = model.frame_id("r_power_grasp").unwrap();
    for q in common::random_qs(&model, 5, 9) {
        forward_kinematics(&model, &mut data, &q).unwrap();
        center_of_mass(&model, &mut data);
        let mut with_load = vec![0.0; model.nq()];
        gravity_torques(&model, &data, &mut with_load);
        add_wrench_torques(
            &model,
            &data,
            frame,
            &Wrench::force(Vector3::new(0.0, 0.0, -9.81 * 2.0)),
            &mut with_load,
        );
        // The same 2 kg as mass lumped into the hand body at the frame's position.
        let mut heavy = model.clone();
        let parent = model.frames[frame].parent.unwrap();
        let body = &mut heavy.joints[parent].body;
        let at = model.frames[frame].t_joint_frame.translation.vector;
        *body = body.combined(&assist_model::Inertia {
            mass_kg: 2.0,
            com_m: at,
            inertia_com_kgm2: Default::default(),
        });
        let mut hd = Data::new(&heavy);
        forward_kinematics(&heavy, &mut hd, &q).unwrap();
        center_of_mass(&heavy, &mut hd);
        let mut expected = vec![0.0; model.nq()];
        gravity_torques(&heavy, &hd, &mut expected);
        for (a, b) in with_load.iter().zip(&expected) {
            assert!((a - b).abs() < 1e-9, "load as wrench {a} vs as mass {b}");
        }
    }
}
