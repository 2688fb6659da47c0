//! Per-segment length factors: the scaled segments' joint-to-joint lengths change by their factor,
//! the others and the sole-to-ankle height do not (to the URDF text's 1 µm).

use assist_model::human::generator::{human_urdf, HumanParameters, SegmentScale};
use assist_model::{
    forward_kinematics, frame_placement, load_urdf_str, update_frame_placements, Data, Model, RootJoint,
};

fn lengths(segment_scale: SegmentScale) -> (Model, Vec<f64>) {
    let p = HumanParameters {
        segment_scale,
        ..HumanParameters::default_subject()
    };
    let model = load_urdf_str(&human_urdf(&p), "test", RootJoint::FloatingBase).unwrap();
    let mut data = Data::new(&model);
    forward_kinematics(&model, &mut data, &model.neutral_configuration()).unwrap();
    update_frame_placements(&model, &mut data);
    let at = |f: &str| {
        frame_placement(&model, &data, model.frame_id(f).unwrap())
            .translation
            .vector
    };
    let d = |a: &str, b: &str| (at(a) - at(b)).norm();
    let v = vec![
        d("r_upper_arm", "r_forearm"),
        d("r_forearm", "r_hand"),
        d("r_thigh", "r_shank"),
        d("r_shank", "r_foot"),
        d("l_upper_arm", "l_forearm"),
        (at("r_foot") - at("r_sole")).z,
    ];
    (model, v)
}

#[test]
fn scaled_segments_change_by_their_factor_and_nothing_else() {
    let (_, base) = lengths(SegmentScale::default());
    let (_, scaled) = lengths(SegmentScale {
        upper_arm: 1.1,
        thigh: 0.9,
        ..SegmentScale::default()
    });
    assert!(
        (scaled[0] / base[0] - 1.1).abs() < 1e-5,
        "upper arm {} / {}",
        scaled[0],
        base[0]
    );
    assert!((scaled[4] / base[4] - 1.1).abs() < 1e-5, "both sides");
    assert!((scaled[2] / base[2] - 0.9).abs() < 1e-5, "thigh");
    for i in [1, 3, 5] {
        assert!(
            (scaled[i] - base[i]).abs() < 1e-6,
            "unscaled length {i}: {} vs {}",
            scaled[i],
            base[i]
        );
    }
}
