//! The generated human model: reproducible, the right size and shape, and profiles that apply.

mod common;

use assist_model::human::generator::{human_urdf, HumanParameters};
use assist_model::human::profile::load_subject;
use assist_model::{forward_kinematics, update_frame_placements, Data};

#[test]
fn regenerating_the_default_subject_gives_the_committed_file() {
    let committed =
        std::fs::read_to_string(common::repo_root().join("calibration/human_1.75m_75kg_male.urdf")).unwrap();
    let params = HumanParameters::default_subject();
    assert_eq!(params.file_name(), "human_1.75m_75kg_male.urdf");
    assert!(human_urdf(&params) == committed, "calibration/human_1.75m_75kg_male.urdf is stale: regenerate it with `assist-models human-urdf --out calibration/human_1.75m_75kg_male.urdf`");
}

#[test]
fn default_subject_has_the_documented_size() {
    let model = common::human();
    assert_eq!(model.nq(), 47, "6 floating base + 41 internal DoF");
    assert!((model.total_mass_kg() - 75.0).abs() < 1e-9);
    let mut data = Data::new(&model);
    forward_kinematics(&model, &mut data, &model.neutral_configuration()).unwrap();
    update_frame_placements(&model, &mut data);
    let z = |n: &str| data.t_world_frame[model.frame_id(n).unwrap()].translation.vector;
    assert!(
        (z("head_top").z - z("r_sole").z - 1.75).abs() < 1e-5,
        "stature is tiled exactly (to the URDF's µm rounding)"
    );
    // Arms hang along the body, symmetric, hands below the hips.
    let (l, r) = (z("l_power_grasp"), z("r_power_grasp"));
    assert!((l.y + r.y).abs() < 1e-12 && l.y > 0.1 && (l.z - r.z).abs() < 1e-12 && l.z < 0.0);
    for name in [
        "l_pinch_grasp",
        "r_pinch_grasp",
        "head_com",
        "eyes",
        "seat_contact",
        "l_heel",
        "r_toe",
    ] {
        model.frame_id(name).unwrap();
    }
}

#[test]
fn every_committed_profile_loads_and_applies_its_impairments() {
    let dir = common::repo_root().join("calibration/subjects");
    let mut names = Vec::new();
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        let subject = load_subject(&path).unwrap_or_else(|e| panic!("{e}"));
        for lj in &subject.profile.locked_joint {
            let j = &subject.model.joints[subject.model.joint_id(&lj.joint).unwrap()];
            assert_eq!(
                j.limits.lower, j.limits.upper,
                "{} locks {}",
                subject.profile.name, lj.joint
            );
        }
        names.push(subject.profile.name.clone());
    }
    names.sort();
    assert_eq!(
        names,
        [
            "back_injury",
            "broken_right_elbow",
            "nominal_cane",
            "weak_left_leg_cane",
            "wheelchair"
        ]
    );
}
