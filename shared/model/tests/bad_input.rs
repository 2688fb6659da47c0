//! Bad input gets an error naming the source, the element and the problem; nothing panics.

mod common;

use assist_model::human::profile::SubjectProfile;
use assist_model::{forward_kinematics, load_urdf_file, load_urdf_str, Data, ModelError, RootJoint};

fn urdf_error(text: &str) -> String {
    load_urdf_str(text, "test.urdf", RootJoint::Fixed)
        .expect_err("must be rejected")
        .to_string()
}

const LINKS: &str = r#"<link name="a"/><link name="b"/>"#;

fn joint(extra: &str, axis: &str) -> String {
    format!(
        r#"<robot name="r">{LINKS}<joint name="j" type="revolute"><parent link="a"/><child link="b"/>
        <axis xyz="{axis}"/><limit lower="-1" upper="1" effort="1" velocity="1"/>{extra}</joint></robot>"#
    )
}

#[test]
fn malformed_xml_names_the_file() {
    let e = urdf_error("<robot name=\"r\"><link name=\"a\"></robot>");
    assert!(e.starts_with("test.urdf: malformed URDF"), "{e}");
}

#[test]
fn missing_link_is_named() {
    let e = urdf_error(
        r#"<robot name="r"><link name="a"/><joint name="j" type="fixed"><parent link="a"/><child link="ghost"/></joint></robot>"#,
    );
    assert_eq!(e, "test.urdf: joint \"j\": child link \"ghost\" does not exist");
}

#[test]
fn missing_parent_is_named() {
    let e = urdf_error(
        r#"<robot name="r"><link name="a"/><joint name="j" type="fixed"><parent link="nobody"/><child link="a"/></joint></robot>"#,
    );
    assert_eq!(e, "test.urdf: joint \"j\": parent link \"nobody\" does not exist");
}

#[test]
fn zero_axis_is_rejected() {
    let e = urdf_error(&joint("", "0 0 0"));
    assert!(
        e.contains("joint \"j\": axis [0.0, 0.0, 0.0] has zero length"),
        "{e}"
    );
}

#[test]
fn inverted_limits_are_rejected() {
    let text = joint("", "0 0 1").replace(r#"lower="-1" upper="1""#, r#"lower="1" upper="-1""#);
    assert!(urdf_error(&text).contains("joint \"j\": limit lower 1 > upper -1"));
}

#[test]
fn two_parents_and_cycles_are_rejected() {
    let two = r#"<robot name="r"><link name="a"/><link name="b"/><link name="c"/>
        <joint name="j1" type="fixed"><parent link="a"/><child link="c"/></joint>
        <joint name="j2" type="fixed"><parent link="b"/><child link="c"/></joint></robot>"#;
    assert!(urdf_error(two).contains("child link \"c\" already has parent joint \"j1\""));
    let cycle = r#"<robot name="r"><link name="a"/><link name="b"/>
        <joint name="j1" type="fixed"><parent link="a"/><child link="b"/></joint>
        <joint name="j2" type="fixed"><parent link="b"/><child link="a"/></joint></robot>"#;
    assert!(urdf_error(cycle).contains("has no root link"));
}

#[test]
fn unsupported_joint_type_is_named() {
    let text = joint("", "0 0 1").replace("revolute", "planar");
    assert!(urdf_error(&text).contains("joint \"j\": type Planar is not supported"));
}

#[test]
fn negative_mass_is_rejected() {
    let text = r#"<robot name="r"><link name="a"><inertial><mass value="-1"/>
        <inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link></robot>"#;
    assert!(urdf_error(text).contains("link \"a\": mass -1 kg is negative"));
}

#[test]
fn missing_file_is_named() {
    let e = load_urdf_file("/nonexistent/robot.urdf", RootJoint::Fixed)
        .unwrap_err()
        .to_string();
    assert!(e.starts_with("/nonexistent/robot.urdf: cannot read"), "{e}");
}

#[test]
fn nan_and_wrong_length_configurations_are_rejected() {
    let model = common::robot();
    let mut data = Data::new(&model);
    let mut q = model.neutral_configuration();
    q[3] = f64::NAN;
    match forward_kinematics(&model, &mut data, &q) {
        Err(ModelError::NonFiniteConfiguration { index: 3, joint, .. }) => {
            assert_eq!(joint, model.joints[3].name)
        }
        other => panic!("expected NonFiniteConfiguration, got {other:?}"),
    }
    let e = forward_kinematics(&model, &mut data, &q[..5])
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("has 5 entries") && e.contains("18 degrees of freedom"),
        "{e}"
    );
}

const PROFILE: &str = r#"
name = "p"
description = "d"
height_m = 1.75
mass_kg = 75.0
sex = "male"
[weights]
posture = 1.0
static_effort = 0.001
spine_loading = 0.001
"#;

#[test]
fn profile_with_unknown_joint_is_named() {
    let text = format!("{PROFILE}\n[[locked_joint]]\njoint = \"r_ebow\"\nangle_deg = 90.0\n");
    let e = SubjectProfile::from_toml(&text, "bad.toml")
        .unwrap()
        .build("bad.toml")
        .unwrap_err()
        .to_string();
    assert_eq!(
        e,
        "bad.toml: locked_joint \"r_ebow\": no such joint in the human model"
    );
}

#[test]
fn profile_with_unknown_key_or_bad_values_is_rejected() {
    let unknown = format!("{PROFILE}\nwingspan_m = 2.0\n");
    let e = SubjectProfile::from_toml(&unknown, "bad.toml")
        .unwrap_err()
        .to_string();
    assert!(
        e.starts_with("bad.toml: subject profile:") && e.contains("wingspan_m"),
        "{e}"
    );
    let tall = PROFILE.replace("height_m = 1.75", "height_m = 17.5");
    let e = SubjectProfile::from_toml(&tall, "bad.toml")
        .unwrap_err()
        .to_string();
    assert_eq!(e, "bad.toml: height_m: 17.5 m is outside 1.0–2.3 m");
    let range =
        format!("{PROFILE}\n[[range]]\njoint = \"r_knee_flexion\"\nlower_deg = 50.0\nupper_deg = 10.0\n");
    let e = SubjectProfile::from_toml(&range, "bad.toml")
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("range \"r_knee_flexion\": lower 50° > upper 10°"),
        "{e}"
    );
}
