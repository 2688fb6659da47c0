//! What the tests share: a small scene (the nominal cane subject, the robot across the table, a
//! bottle and a glass), its sites, and a problem on it built with tcc's own API ([`fixture`], its
//! rows in [`blocks`]).
#![allow(dead_code)]

pub mod blocks;
pub mod fixture;

use std::path::PathBuf;

use assist_model::human::profile::load_subject;
use assist_model::{load_urdf_file, Pose, RootJoint};
use assist_tcc::site::Site;
use assist_world::{Body, Table, World, WorldObject};
use nalgebra::{Translation3, UnitQuaternion, Vector3};

/// The repository's root folder.
pub fn repo_root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// The scene, in the table frame (origin at the table top's centre, z up, m): the floor 0.74 m
/// below, the robot's base on it at x = 0.9 turned by π about z (facing −x, across the table), the
/// robot's home all zeros, both objects and the person's nominal pelvis at the origin (identity
/// poses).
pub fn scene() -> World {
    let root = repo_root();
    let subject = load_subject(root.join("calibration/subjects/nominal_cane.toml")).unwrap();
    let robot = load_urdf_file(
        root.join("calibration/robot/bimanual_iiwa14.urdf"),
        RootJoint::Fixed,
    )
    .unwrap();
    let objects = ["bottle", "glass"]
        .iter()
        .map(|n| {
            let urdf = root.join(format!("calibration/objects/{n}.urdf"));
            WorldObject {
                name: (*n).into(),
                model: load_urdf_file(&urdf, RootJoint::Fixed).unwrap(),
                urdf,
                frames: (*n).into(),
                t_table_object: Pose::identity(),
            }
        })
        .collect();
    World {
        source_name: "the solver tests' scene".into(),
        robot_home: vec![0.0; robot.nq()],
        subject,
        robot,
        t_table_robot: Pose::from_parts(
            Translation3::new(0.9, 0.0, -0.74),
            UnitQuaternion::from_axis_angle(&Vector3::z_axis(), std::f64::consts::PI).to_rotation_matrix(),
        ),
        objects,
        table: Table {
            half_x_m: 0.6,
            half_y_m: 0.4,
            floor_z_m: -0.74,
        },
        t_table_pelvis: Pose::identity(),
    }
}

/// The site of `body`'s frame named `frame` (no offset; the frame's origin and axes).
pub fn site(scene: &World, body: Body, frame: &str) -> Site {
    Site::frame(body, scene.model(body).frame_id(frame).unwrap())
}
