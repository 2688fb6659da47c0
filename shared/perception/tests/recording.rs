//! A rendered pour scene (table, bottle, glass with their tag36h11 tags; distortion, blur, noise)
//! seen from about 1 m: the camera's pose from the table's tags on a view of the empty table (the
//! extrinsic calibration), then each object's pose from its own tags by joint PnP, within 5 mm and
//! 1° of the ground truth, also after the glass moved.

use std::path::PathBuf;

use assist_model::Pose;
use assist_perception::apriltag::{Detector, DetectorOptions};
use assist_perception::camera::Intrinsics;
use assist_perception::objects::estimate_objects;
use assist_perception::render::{look_at, Degradation, RenderScene, Renderer};
use assist_perception::tags::TagMap;
use nalgebra::{Point3, Rotation3, Translation3, Vector3};

fn pose(x: f64, y: f64, yaw_deg: f64) -> Pose {
    Pose::from_parts(
        Translation3::new(x, y, 0.0),
        Rotation3::from_axis_angle(&Vector3::z_axis(), yaw_deg.to_radians()),
    )
}

#[test]
fn object_poses_from_a_rendered_scene_are_within_5_mm_and_1_degree() {
    let cal = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../calibration");
    let camera = Intrinsics::load(cal.join("camera.yml")).unwrap();
    let map = TagMap::load(cal.join("tags.toml"), &cal).unwrap();
    let mut detector = Detector::new(&DetectorOptions::default());
    let renderer = Renderer::new(camera, detector.family(), 2);
    // The camera at the table's +x end, looking down at the scene; the objects about 1 m away.
    let t_table_camera = look_at(&Point3::new(0.55, 0.0, 0.45), &Point3::new(-0.30, 0.0, 0.0));
    let degrade = |seed| Degradation {
        blur_px: 0.8,
        noise_gray: 2.0,
        seed,
    };
    // Extrinsics from the empty table.
    let empty = RenderScene::from_map(&map, &[], [0.6, 0.4]).unwrap();
    let img = renderer.render(&empty, &t_table_camera, &degrade(99));
    let dets: Vec<_> = detector.detect_image(&img);
    let est = estimate_objects(&dets, &map, &camera).unwrap();
    let table = est.table().expect("the table's tags");
    let t_table_camera_est = table.t_camera_object.inverse();
    let dp = (t_table_camera_est.translation.vector - t_table_camera.translation.vector).norm();
    let da = t_table_camera_est
        .rotation
        .angle_to(&t_table_camera.rotation)
        .to_degrees();
    eprintln!(
        "extrinsics from {} table tags: {:.1} mm, {:.2}°",
        table.tags.len(),
        dp * 1e3,
        da
    );
    let mut worst = (0.0f64, 0.0f64);
    // The glass before and after the robot moved it (and turned it); last, both turned a quarter
    // turn, so that only their ±y tags face the camera.
    let scenes = [
        (pose(-0.42, -0.22, 10.0), pose(-0.20, 0.22, 0.0)),
        (pose(-0.42, -0.22, 10.0), pose(-0.05, 0.05, 25.0)),
        (pose(-0.42, -0.22, 95.0), pose(-0.52, -0.14, -101.0)),
    ];
    for (k, (bottle, glass)) in scenes.iter().enumerate() {
        let truth = vec![("bottle".to_owned(), *bottle), ("glass".to_owned(), *glass)];
        let scene = RenderScene::from_map(&map, &truth, [0.6, 0.4]).unwrap();
        let img = renderer.render(&scene, &t_table_camera, &degrade(k as u64));
        let dets: Vec<_> = detector.detect_image(&img);
        let est = estimate_objects(&dets, &map, &camera).unwrap();
        assert!(est.unknown_ids.is_empty());
        for (name, t_true) in &truth {
            let o = est.objects.iter().find(|o| &o.object == name).unwrap_or_else(|| {
                panic!(
                    "frame {k}: {name} not seen (tags {:?})",
                    dets.iter().map(|d| d.id).collect::<Vec<_>>()
                )
            });
            let t_est = t_table_camera_est * o.t_camera_object;
            let dp = (t_est.translation.vector - t_true.translation.vector).norm();
            let da = t_est.rotation.angle_to(&t_true.rotation).to_degrees();
            let range = (t_table_camera.translation.vector - t_true.translation.vector).norm();
            eprintln!(
                "frame {k}: {name} at {range:.2} m from {} tag(s): {:.1} mm, {:.2}°, reprojection {:.2} px",
                o.tags.len(),
                dp * 1e3,
                da,
                o.reprojection_px
            );
            worst = (worst.0.max(dp), worst.1.max(da));
        }
    }
    assert!(
        worst.0 <= 0.005 && worst.1 <= 1.0,
        "worst {:.1} mm, {:.2}°",
        worst.0 * 1e3,
        worst.1
    );
}
