//! REBA inputs measured on the default human model (calibration/human_1.75m_75kg_male.urdf).

use assist_ergonomics::reba::{score, RebaConfig, Side};
use assist_ergonomics::reba_angles::{
    posture_angles, reba_inputs, reba_score, HumanFrames, PostureAngles, PostureContext, RebaAnglesError,
};
use assist_model::{
    forward_kinematics, load_urdf_file, load_urdf_str, update_frame_placements, Data, Model, RootJoint,
};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn human() -> Model {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../calibration/human_1.75m_75kg_male.urdf"
    );
    let model = load_urdf_file(path, RootJoint::FloatingBase).unwrap();
    assert_eq!(model.nq(), 47);
    model
}

/// Forward kinematics of q = 0 with the named joints set (degrees for revolute joints, m for base_p*).
fn posture(model: &Model, joints: &[(&str, f64)]) -> Data {
    let mut q = vec![0.0; model.nq()];
    for &(name, value) in joints {
        let id = model.joint_id(name).unwrap();
        q[id] = if name.starts_with("base_p") {
            value
        } else {
            value.to_radians()
        };
    }
    let mut data = Data::new(model);
    forward_kinematics(model, &mut data, &q).unwrap();
    update_frame_placements(model, &mut data);
    data
}

fn angles(model: &Model, joints: &[(&str, f64)]) -> PostureAngles {
    posture_angles(model, &posture(model, joints)).unwrap()
}

fn close(a: f64, b: f64, tol: f64, what: &str) {
    assert!((a - b).abs() <= tol, "{what}: {a} vs {b}");
}

#[test]
fn neutral_standing_is_reba_1() {
    let model = human();
    let data = posture(&model, &[]);
    let a = posture_angles(&model, &data).unwrap();
    for (what, v) in [
        ("trunk", a.trunk_flexion_deg),
        ("trunk side", a.trunk_side_bend_deg),
        ("trunk twist", a.trunk_twist_deg),
        ("neck", a.neck_flexion_deg),
        ("knee", a.left_knee_flexion_deg.max(a.right_knee_flexion_deg)),
    ] {
        close(v, 0.0, 1e-9, what);
    }
    for arm in [a.left, a.right] {
        for v in [
            arm.upper_arm_flexion_deg,
            arm.upper_arm_abduction_deg,
            arm.upper_arm_rotation_deg,
            arm.clavicle_elevation_deg,
            arm.elbow_flexion_deg,
            arm.pronation_deg,
            arm.wrist_flexion_deg,
            arm.wrist_deviation_deg,
        ] {
            close(v, 0.0, 1e-9, "arm");
        }
    }
    let r = reba_score(&model, &data, &PostureContext::default(), &RebaConfig::default()).unwrap();
    assert_eq!((r.trunk, r.neck, r.legs), (1, 1, 1));
    for arm in [r.left, r.right] {
        assert_eq!(
            (arm.upper_arm, arm.lower_arm, arm.wrist),
            (1, 2, 1),
            "arms hanging, elbows straight"
        );
    }
    assert_eq!(r.reba, 1);
}

/// The trunk line is the chord pelvis origin → C7, so two 25° spine bends give the chord's angle
/// (≈ 29°, not 50°: the lower trunk, from the hips to the lumbar joint, stays vertical), while the
/// thorax itself is inclined by exactly 50°.
#[test]
fn spine_flexion_is_measured_against_gravity_on_the_trunk_line() {
    let model = human();
    let a = angles(&model, &[("lumbar_flexion", 25.0), ("thoracic_flexion", 25.0)]);
    let z = |joint: &str| {
        model.joints[model.joint_id(joint).unwrap()]
            .t_parent_joint
            .translation
            .z
    };
    let (lower, middle, upper) = (z("lumbar_flexion"), z("thoracic_flexion"), z("neck_flexion"));
    let (s, c) = (|d: f64| d.to_radians().sin(), |d: f64| d.to_radians().cos());
    let chord = (middle * s(25.0) + upper * s(50.0)).atan2(lower + middle * c(25.0) + upper * c(50.0));
    close(a.trunk_flexion_deg, chord.to_degrees(), 1e-9, "trunk chord");
    close(a.trunk_flexion_deg, 29.1, 0.1, "trunk chord value");
    close(a.thorax_inclination_deg, 50.0, 1e-9, "thorax axis");
    close(a.trunk_twist_deg, 0.0, 1e-9, "twist");
    close(a.neck_flexion_deg, 0.0, 1e-9, "neck on thorax");
    let r = score(
        &a.reba_inputs(&PostureContext::default(), &RebaConfig::default())
            .unwrap(),
        &RebaConfig::default(),
    )
    .unwrap();
    assert_eq!(r.trunk, 3);
    // Bending at the hips (pelvis pitch) adds in full: 29° + 35° > 60°.
    let b = angles(
        &model,
        &[
            ("base_ry", 35.0),
            ("lumbar_flexion", 25.0),
            ("thoracic_flexion", 25.0),
        ],
    );
    close(
        b.trunk_flexion_deg,
        chord.to_degrees() + 35.0,
        1e-9,
        "pitched pelvis",
    );
    let r = score(
        &b.reba_inputs(&PostureContext::default(), &RebaConfig::default())
            .unwrap(),
        &RebaConfig::default(),
    )
    .unwrap();
    assert_eq!(r.trunk, 4);
}

#[test]
fn whole_body_rotation_changes_trunk_flexion_by_the_pitch_only() {
    let model = human();
    for spine in [0.0, 25.0] {
        let bent = [
            ("lumbar_flexion", spine),
            ("thoracic_flexion", spine),
            ("neck_flexion", 10.0),
        ];
        let upright = angles(&model, &bent);
        let mut moved = bent.to_vec();
        moved.extend([
            ("base_px", 0.3),
            ("base_py", -1.2),
            ("base_pz", 0.9),
            ("base_rz", 40.0),
            ("base_ry", 7.0),
        ]);
        let m = angles(&model, &moved);
        close(
            m.trunk_flexion_deg - upright.trunk_flexion_deg,
            7.0,
            1e-9,
            "pitch adds to trunk flexion",
        );
        close(
            m.thorax_inclination_deg - upright.thorax_inclination_deg,
            7.0,
            1e-9,
            "thorax",
        );
        // Relative measures do not see the base.
        close(m.neck_flexion_deg, upright.neck_flexion_deg, 1e-9, "neck");
        close(m.trunk_twist_deg, upright.trunk_twist_deg, 1e-9, "twist");
        close(
            m.trunk_side_bend_deg,
            upright.trunk_side_bend_deg,
            1e-9,
            "side bend",
        );
        close(
            m.right.upper_arm_flexion_deg,
            upright.right.upper_arm_flexion_deg,
            1e-9,
            "arm on thorax",
        );
        // Yaw alone changes nothing.
        let mut yawed = bent.to_vec();
        yawed.push(("base_rz", -130.0));
        close(
            angles(&model, &yawed).trunk_flexion_deg,
            upright.trunk_flexion_deg,
            1e-9,
            "yaw",
        );
    }
    // Leaning back with the whole body is trunk extension.
    close(
        angles(&model, &[("base_ry", -12.0)]).trunk_flexion_deg,
        -12.0,
        1e-9,
        "extension",
    );
}

#[test]
fn right_shoulder_flexion_100_gives_upper_arm_4_on_the_right() {
    let model = human();
    let data = posture(&model, &[("r_shoulder_flexion", 100.0)]);
    let a = posture_angles(&model, &data).unwrap();
    close(a.right.upper_arm_flexion_deg, 100.0, 1e-9, "right flexion");
    close(a.right.upper_arm_abduction_deg, 0.0, 1e-9, "right abduction");
    close(a.left.upper_arm_flexion_deg, 0.0, 1e-9, "left flexion");
    let r = reba_score(&model, &data, &PostureContext::default(), &RebaConfig::default()).unwrap();
    assert_eq!(
        (r.right.upper_arm, r.left.upper_arm, r.worse_side),
        (4, 1, Side::Right)
    );
    let a = angles(&model, &[("l_shoulder_flexion", -30.0)]);
    close(a.left.upper_arm_flexion_deg, -30.0, 1e-9, "left extension");
}

#[test]
fn elbow_90_gives_lower_arm_1() {
    let model = human();
    let data = posture(&model, &[("l_elbow_flexion", 90.0), ("r_elbow_flexion", 90.0)]);
    let a = posture_angles(&model, &data).unwrap();
    close(a.left.elbow_flexion_deg, 90.0, 1e-9, "left elbow");
    close(a.right.elbow_flexion_deg, 90.0, 1e-9, "right elbow");
    let r = reba_score(&model, &data, &PostureContext::default(), &RebaConfig::default()).unwrap();
    assert_eq!((r.left.lower_arm, r.right.lower_arm), (1, 1));
    assert_eq!(r.reba, 1);
}

/// Each joint alone is measured exactly, with the generator's signs, on both sides.
#[test]
fn single_joints_are_measured_exactly() {
    let model = human();
    let a = angles(&model, &[("thoracic_rotation", 20.0)]);
    close(a.trunk_twist_deg, 20.0, 1e-9, "twist left");
    let a = angles(&model, &[("lumbar_lateral", 15.0)]);
    close(a.trunk_side_bend_deg, 15.0, 1e-9, "side bend right");
    let a = angles(&model, &[("neck_flexion", 15.0), ("head_flexion", 10.0)]);
    close(a.neck_flexion_deg, 25.0, 1e-9, "neck + head flexion");
    let a = angles(&model, &[("neck_lateral", -12.0), ("neck_rotation", 30.0)]);
    close(a.neck_side_bend_deg, -12.0, 1e-9, "neck side bend");
    close(a.neck_twist_deg, 30.0, 1e-9, "neck twist");
    for p in ["l", "r"] {
        let j = |n: &str| format!("{p}_{n}");
        let arm = |a: &PostureAngles| if p == "l" { a.left } else { a.right };
        let knee = |a: &PostureAngles| {
            if p == "l" {
                a.left_knee_flexion_deg
            } else {
                a.right_knee_flexion_deg
            }
        };
        let a = angles(&model, &[(&j("shoulder_abduction"), 30.0)]);
        close(arm(&a).upper_arm_abduction_deg, 30.0, 1e-9, "abduction");
        close(arm(&a).upper_arm_flexion_deg, 0.0, 1e-9, "no flexion");
        let a = angles(&model, &[(&j("shoulder_rotation"), 50.0)]);
        close(arm(&a).upper_arm_rotation_deg, 50.0, 1e-9, "internal rotation");
        let a = angles(
            &model,
            &[
                (&j("clavicle_elevation"), 20.0),
                (&j("clavicle_protraction"), 10.0),
            ],
        );
        close(arm(&a).clavicle_elevation_deg, 20.0, 0.5, "clavicle elevation");
        let a = angles(&model, &[(&j("pronation"), 70.0), (&j("elbow_flexion"), 90.0)]);
        close(arm(&a).pronation_deg, 70.0, 1e-9, "pronation");
        let a = angles(
            &model,
            &[
                (&j("wrist_flexion"), 30.0),
                (&j("wrist_deviation"), -20.0),
                (&j("pronation"), -40.0),
            ],
        );
        close(arm(&a).wrist_flexion_deg, 30.0, 1e-9, "wrist flexion");
        close(arm(&a).wrist_deviation_deg, -20.0, 1e-9, "ulnar deviation");
        close(arm(&a).pronation_deg, -40.0, 1e-9, "supination");
        let a = angles(&model, &[(&j("knee_flexion"), 45.0), (&j("hip_flexion"), 20.0)]);
        close(knee(&a), 45.0, 1e-9, "knee");
    }
}

#[test]
fn flags_and_context_reach_the_score() {
    let model = human();
    let cfg = RebaConfig::default();
    let data = posture(
        &model,
        &[
            ("thoracic_rotation", 20.0),
            ("neck_flexion", -10.0),
            ("l_shoulder_abduction", 30.0),
            ("l_clavicle_elevation", 20.0),
            ("l_elbow_flexion", 80.0),
            ("r_elbow_flexion", 80.0),
            ("r_pronation", 70.0),
            ("l_knee_flexion", 70.0),
        ],
    );
    let i = reba_inputs(&model, &data, &PostureContext::default()).unwrap();
    assert!(i.trunk_twisted && !i.trunk_side_bent && !i.neck_twisted);
    assert!(i.left.abducted_or_rotated && i.left.shoulder_raised && !i.left.wrist_deviated_or_twisted);
    assert!(!i.right.abducted_or_rotated && i.right.wrist_deviated_or_twisted);
    let r = score(&i, &cfg).unwrap();
    assert_eq!(
        (r.trunk, r.neck, r.legs),
        (2, 2, 3),
        "twisted upright trunk, neck in extension, knee > 60°"
    );
    assert_eq!((r.left.upper_arm, r.right.wrist), (3, 2));
    let seated = PostureContext {
        left_arm_supported: true,
        ..PostureContext::seated()
    };
    let r = reba_score(&model, &data, &seated, &cfg).unwrap();
    assert_eq!(
        (r.legs, r.left.upper_arm),
        (1, 2),
        "sitting: no knee addition; supported arm −1"
    );
}

#[test]
fn bad_data_and_models_are_errors() {
    let model = human();
    let mut data = posture(&model, &[]);
    let thorax = model.frame_id("thorax").unwrap();
    data.t_world_frame[thorax].translation.vector.x = f64::NAN;
    match posture_angles(&model, &data) {
        Err(RebaAnglesError::NonFiniteFrame { name }) => assert_eq!(name, "thorax"),
        other => panic!("{other:?}"),
    }
    let mut data = posture(&model, &[]);
    let head = model.frame_id("head").unwrap();
    data.t_world_frame[head] = nalgebra::IsometryMatrix3::from_parts(
        nalgebra::Translation3::new(0.0, 0.0, 1.0),
        nalgebra::Rotation3::from_matrix_unchecked(nalgebra::Matrix3::from_element(f64::NAN)),
    );
    assert!(matches!(
        posture_angles(&model, &data),
        Err(RebaAnglesError::NonFiniteFrame { .. })
    ));

    let urdf = r#"<robot name="stick"><link name="pelvis"/><link name="thorax"/>
        <joint name="j" type="revolute"><parent link="pelvis"/><child link="thorax"/><axis xyz="0 1 0"/>
        <limit lower="-1" upper="1" effort="1" velocity="1"/></joint></robot>"#;
    let stick = load_urdf_str(urdf, "<string>", RootJoint::Fixed).unwrap();
    match HumanFrames::resolve(&stick) {
        Err(e @ RebaAnglesError::MissingFrame { .. }) => assert!(e.to_string().contains("neck_flexion")),
        other => panic!("{other:?}"),
    }
    let frames = HumanFrames::resolve(&model).unwrap();
    assert!(matches!(
        frames.measure(&model, &Data::new(&stick)),
        Err(RebaAnglesError::DataMismatch { .. })
    ));
    let bad_cfg = RebaConfig {
        wrist_deviation_deg: f64::NAN,
        ..RebaConfig::default()
    };
    assert!(matches!(
        reba_score(
            &model,
            &posture(&model, &[]),
            &PostureContext::default(),
            &bad_cfg
        ),
        Err(RebaAnglesError::Reba(_))
    ));
    let nan_load = PostureContext {
        load_kg: f64::NAN,
        ..PostureContext::default()
    };
    let e = reba_score(&model, &posture(&model, &[]), &nan_load, &RebaConfig::default()).unwrap_err();
    assert!(e.to_string().contains("load_kg"), "{e}");
}

/// Random configurations within the joint limits, and with a random floating base: always a score.
#[test]
fn random_configurations_always_score() {
    let model = human();
    let frames = HumanFrames::resolve(&model).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let mut data = Data::new(&model);
    let mut seen = [false; 16];
    for _ in 0..2000 {
        let mut q = model.random_configuration(|| rng.random::<f64>());
        q[4] = rng.random_range(-1.2..1.2); // base pitch away from the ±90° singularity
        forward_kinematics(&model, &mut data, &q).unwrap();
        update_frame_placements(&model, &mut data);
        let a = frames.measure(&model, &data).unwrap();
        let i = a
            .reba_inputs(&PostureContext::default(), &RebaConfig::default())
            .unwrap();
        let r = score(&i, &RebaConfig::default()).unwrap();
        assert!((1..=15).contains(&r.reba));
        seen[usize::from(r.reba)] = true;
    }
    assert!(seen.iter().filter(|s| **s).count() >= 5, "{seen:?}");
}
