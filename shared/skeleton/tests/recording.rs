//! The offline_processor parser on hand-written files (unknown keys, a truncated body, a gap,
//! missing keys) and, when `../shared/data` is present, on the real 90-frame excerpt.

mod data_support;

use assist_skeleton::joints::{joint_index, JOINT_COUNT, PARENTS};
use assist_skeleton::recording::Recording;
use assist_stats::quantile_of;

fn body_json(id: u32, joints: usize, x_mm: f64) -> String {
    let pos: Vec<String> = (0..joints)
        .map(|j| format!("[{}, {}, 2000.0]", x_mm + j as f64, -(j as f64)))
        .collect();
    format!(
        "{{\"body_id\": {id}, \"extra\": 1, \"joint_positions\": [{}]}}",
        pos.join(",")
    )
}

fn file(frames: &[(u64, Vec<String>)]) -> String {
    let f: Vec<String> = frames
        .iter()
        .enumerate()
        .map(|(i, (t, bodies))| {
            format!(
                "{{\"frame_id\": {i}, \"num_bodies\": {}, \"timestamp_usec\": {t}, \"bodies\": [{}]}}",
                bodies.len(),
                bodies.join(",")
            )
        })
        .collect();
    format!(
        "{{\"k4abt_sdk_version\": \"1.1.1\", \"unknown_key\": {{\"a\": 1}}, \"frames\": [{}]}}",
        f.join(",")
    )
}

#[test]
fn parses_leniently_skips_truncated_frames_and_finds_gaps() {
    let text = file(&[
        (1_000_000, vec![body_json(1, 32, 100.0)]),
        (1_033_333, vec![body_json(1, 32, 110.0), body_json(2, 32, -900.0)]),
        (1_066_666, vec![body_json(1, 26, 120.0)]), // truncated: skipped
        (1_100_000, vec![]),
        (1_500_000, vec![body_json(1, 32, 130.0)]), // after a 0.4 s gap
    ]);
    let rec = Recording::parse(&text, "test.json").unwrap();
    assert_eq!(rec.frames_read, 5);
    assert_eq!(rec.frames.len(), 4);
    assert_eq!(rec.skipped.len(), 1);
    assert_eq!(rec.skipped[0].0, 2);
    assert!(
        rec.skipped[0].1.contains("26 joint positions"),
        "{}",
        rec.skipped[0].1
    );
    let b = &rec.frames[0].bodies[0];
    assert!(
        (b.positions_m[0].x - 0.1).abs() < 1e-12 && (b.positions_m[0].z - 2.0).abs() < 1e-12,
        "mm → m"
    );
    assert!(b.orientations.is_none() && b.confidences.is_none());
    assert_eq!(rec.gaps.len(), 1);
    assert!((rec.gaps[0].1 - 0.4).abs() < 1e-6, "{:?}", rec.gaps);
    // Body selection: the persistent id first, else the nearest to a point.
    let two = &rec.frames[1];
    assert_eq!(Recording::select(two, Some(2), None).unwrap().id, 2);
    let near = nalgebra::Vector3::new(-0.9, 0.0, 2.0);
    assert_eq!(Recording::select(two, Some(7), Some(&near)).unwrap().id, 2);
}

#[test]
fn malformed_files_are_errors_naming_the_file() {
    let e = Recording::parse("{\"bodies\": []}", "nofr.json")
        .unwrap_err()
        .to_string();
    assert!(e.contains("nofr.json") && e.contains("frames"), "{e}");
    let e = Recording::parse("{\"frames\": [", "cut.json")
        .unwrap_err()
        .to_string();
    assert!(e.contains("cut.json"), "{e}");
}

#[test]
fn the_hierarchy_is_the_documented_one() {
    assert_eq!(PARENTS[0], None);
    assert_eq!(PARENTS[joint_index("EYE_LEFT").unwrap()], joint_index("HEAD"));
    assert_eq!(PARENTS[joint_index("EAR_RIGHT").unwrap()], joint_index("HEAD"));
    assert_eq!(
        PARENTS[joint_index("THUMB_LEFT").unwrap()],
        joint_index("WRIST_LEFT")
    );
    assert_eq!(PARENTS[joint_index("SPINE_NAVEL").unwrap()], Some(0));
    // A tree: every joint reaches the pelvis.
    for j in 0..JOINT_COUNT {
        let mut k = j;
        let mut steps = 0;
        while let Some(p) = PARENTS[k] {
            k = p;
            steps += 1;
            assert!(steps < JOINT_COUNT);
        }
        assert_eq!(k, 0);
    }
}

/// Fits every body in turn (warm start); returns the used joints' residuals, sorted (m), and the
/// last frame's configuration; `data` holds the last frame's kinematics.
fn residuals(
    r: &assist_skeleton::retarget::Retargeter,
    bodies: &[&assist_skeleton::recording::Body],
    data: &mut assist_model::Data,
) -> (Vec<f64>, Vec<f64>) {
    let mut q = r.initial_guess(bodies[0]);
    let mut all = Vec::new();
    for b in bodies {
        let fit = r.fit(b, &mut q, data).unwrap();
        all.extend(fit.residual_m.iter().copied().filter(|x| x.is_finite()));
    }
    (all, q)
}

#[test]
fn the_real_excerpt_parses_and_retargets() {
    let Some(path) = data_support::real_excerpt() else {
        return;
    };
    let rec = Recording::load(&path).unwrap();
    assert_eq!(rec.frames_read, 90);
    assert_eq!(rec.frames.len(), 90);
    let cal = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../calibration");
    let profile =
        assist_model::human::profile::SubjectProfile::from_file(cal.join("subjects/nominal_cane.toml"))
            .unwrap();
    let bodies: Vec<_> = rec.frames.iter().filter_map(|f| f.bodies.first()).collect();
    let fitted = assist_skeleton::retarget::fitted_subject_model(&profile, &bodies, "test").unwrap();
    let (model, stature_m) = (fitted.model, fitted.stature_m);
    eprintln!("excerpt: segment scales {:?}", fitted.segment_scale);
    assert!((1.3..1.9).contains(&stature_m), "fitted stature {stature_m}");
    let cam = assist_skeleton::camera::KinectCalibration::load(cal.join("kinect.toml")).unwrap();
    let r = assist_skeleton::retarget::Retargeter::new(model, cam.t_table_camera()).unwrap();
    let mut data = assist_model::Data::new(r.model());
    let (all, _) = residuals(&r, &bodies, &mut data);
    let (median, p95) = (quantile_of(&all, 0.5), quantile_of(&all, 0.95));
    eprintln!(
        "excerpt: stature {:.3} m, residual median {:.1} mm, p95 {:.1} mm",
        stature_m,
        median * 1e3,
        p95 * 1e3
    );
    assert!(median < 0.025, "median residual {median} m");
    // The same fit with the stature alone scaled (the table's proportions): per-segment lengths
    // must not fit worse.
    let stature_only = assist_skeleton::retarget::fit_subject(&profile, &bodies, "test", false).unwrap();
    let r0 = assist_skeleton::retarget::Retargeter::new(stature_only.model, cam.t_table_camera()).unwrap();
    let mut data0 = assist_model::Data::new(r0.model());
    let (all0, _) = residuals(&r0, &bodies, &mut data0);
    let (median0, p95_0) = (quantile_of(&all0, 0.5), quantile_of(&all0, 0.95));
    eprintln!(
        "excerpt, stature only: residual median {:.1} mm, p95 {:.1} mm",
        median0 * 1e3,
        p95_0 * 1e3
    );
    assert!(
        median <= median0 + 1e-3,
        "per-segment {median} m against stature-only {median0} m"
    );
    assert!(p95 < 0.08, "p95 residual {p95} m");
    // The pelvis ends up upright in the table frame: the person stands.
    let pelvis = r.model().frame_id("pelvis").unwrap();
    let up = assist_model::frame_placement(r.model(), &data, pelvis).rotation * nalgebra::Vector3::z();
    assert!(
        up.z > 0.7,
        "pelvis z axis {up:?} is not up: check calibration/kinect.toml's axes"
    );
}

#[test]
fn a_synthetic_recording_of_the_model_retargets_onto_the_model() {
    use assist_skeleton::retarget::{segment_scale, Retargeter};
    use assist_skeleton::synthetic::synthesize;
    let (model, cam, q0) = data_support::nominal_subject_standing();
    let mut q1 = q0.clone();
    q1[model.joint_id("r_shoulder_flexion").unwrap()] = 40f64.to_radians();
    q1[model.joint_id("r_elbow_flexion").unwrap()] = 60f64.to_radians();
    q1[model.joint_id("lumbar_flexion").unwrap()] = 15f64.to_radians();
    let text = synthesize(
        &model,
        &cam.t_table_camera(),
        &[(0.0, q0), (1.0, q1)],
        30.0,
        5.0,
        3,
    )
    .unwrap();
    let rec = Recording::parse(&text, "synthetic").unwrap();
    assert_eq!(rec.frames.len(), 31);
    let bodies: Vec<_> = rec.frames.iter().map(|f| &f.bodies[0]).collect();
    let scale = segment_scale(&model, &bodies).unwrap();
    assert!(
        (scale - 1.0).abs() < 0.03,
        "segment scale {scale} for the model's own motion"
    );
    let r = Retargeter::new(model, cam.t_table_camera()).unwrap();
    let mut data = assist_model::Data::new(r.model());
    let (all, q) = residuals(&r, &bodies, &mut data);
    let median = quantile_of(&all, 0.5);
    eprintln!(
        "synthetic: scale {scale:.4}, residual median {:.1} mm (noise 5 mm per axis)",
        median * 1e3
    );
    assert!(median < 0.012, "median residual {median} m");
    let elbow = r.model().joint_id("r_elbow_flexion").unwrap();
    assert!(
        (q[elbow].to_degrees() - 60.0).abs() < 10.0,
        "elbow {}°, scripted 60°",
        q[elbow].to_degrees()
    );
}
