//! Do the Kinect joint orientations help the fit? (issue 7: "orientations where they help").
//!
//! - Synthetic, with ground truth: a recording of the model's own motion in which the rotations
//!   that positions hardly observe (pronation, humeral rotation; head rotation, which the terms
//!   leave out) vary; positions with
//!   10 mm noise, orientations with ~5° noise. Joint-angle errors against the script, positions
//!   only against positions + orientations.
//! - The real excerpt (when `../shared/data` is present): what the orientations do to the position
//!   residual, and how well the model's frames then agree with the measured orientations.

mod data_support;

use assist_model::human::profile::SubjectProfile;
use assist_model::{Data, Model};
use assist_skeleton::calibration::{calibrate, calibrate_targets};
use assist_skeleton::camera::KinectCalibration;
use assist_skeleton::orientation::{DEFAULT_WEIGHT_M_PER_RAD, HEAD_TARGET, ORIENTATION_TARGETS};
use assist_skeleton::recording::{Body, Recording};
use assist_skeleton::retarget::{fitted_subject_model, Retargeter};
use assist_skeleton::synthetic::synthesize;
use nalgebra::{UnitQuaternion, Vector3};

fn calibration() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../calibration")
}

/// Per frame: the fitted configuration, the used joints' position residuals (m) and the
/// orientation residuals (rad).
struct Pass {
    q: Vec<Vec<f64>>,
    position_m: Vec<f64>,
    orientation_rad: Vec<f64>,
}

fn fit_all(r: &Retargeter, bodies: &[&Body]) -> Pass {
    let mut data = Data::new(r.model());
    let mut q = r.initial_guess(bodies[0]);
    let mut pass = Pass {
        q: Vec::new(),
        position_m: Vec::new(),
        orientation_rad: Vec::new(),
    };
    for b in bodies {
        let fit = r.fit(b, &mut q, &mut data).unwrap();
        pass.q.push(q.clone());
        pass.position_m
            .extend(fit.residual_m.iter().copied().filter(|x| x.is_finite()));
        pass.orientation_rad.extend(&fit.orientation_residual_rad);
    }
    pass
}

fn median(v: &[f64]) -> f64 {
    assist_stats::quantile_of(v, 0.5)
}

fn rms(v: impl Iterator<Item = f64>) -> f64 {
    let (s, n) = v.fold((0.0, 0usize), |(s, n), x| (s + x * x, n + 1));
    (s / n as f64).sqrt()
}

/// The orientation residuals of a position-only pass, measured with calibrated terms.
fn orientation_agreement(r: &Retargeter, bodies: &[&Body], pass: &Pass) -> Vec<f64> {
    let terms = r.orientations().expect("calibrated");
    let mut data = Data::new(r.model());
    let mut out = Vec::new();
    for (b, q) in bodies.iter().zip(&pass.q) {
        assist_model::forward_kinematics(r.model(), &mut data, q).unwrap();
        let targets = terms.targets(b, &r.t_table_camera.rotation).unwrap();
        for (&f, t) in terms_frames(r.model()).iter().zip(&targets) {
            let rot = UnitQuaternion::from_rotation_matrix(
                &assist_model::frame_placement(r.model(), &data, f).rotation,
            );
            out.push((t * rot.inverse()).angle());
        }
    }
    out
}

fn terms_frames(model: &Model) -> Vec<assist_model::FrameId> {
    ORIENTATION_TARGETS
        .iter()
        .map(|(_, f)| model.frame_id(f).unwrap())
        .collect()
}

#[test]
fn orientations_recover_the_rotations_positions_do_not_see() {
    let (model, cam, mut base) = data_support::nominal_subject_standing();
    let id = |n: &str| model.joint_id(n).unwrap();
    base[id("r_elbow_flexion")] = 20f64.to_radians();
    base[id("l_elbow_flexion")] = 20f64.to_radians();
    // Keyframes every second: the weakly observed rotations swing, the rest moves a little.
    let weak = [
        "r_pronation",
        "l_pronation",
        "r_shoulder_rotation",
        "l_shoulder_rotation",
        "neck_rotation",
    ];
    let script = swinging_script(&model, &base, &weak);
    let text = synthesize(&model, &cam.t_table_camera(), &script, 15.0, 10.0, 11).unwrap();
    let mut rec = Recording::parse(&text, "synthetic").unwrap();
    add_orientation_noise(&mut rec);
    let bodies: Vec<&Body> = rec.frames.iter().map(|f| &f.bodies[0]).collect();
    let truth = |t: f64, j: usize| {
        let w = script
            .windows(2)
            .find(|w| t <= w[1].0)
            .unwrap_or(&script[script.len() - 2..]);
        let a = ((t - w[0].0) / (w[1].0 - w[0].0)).clamp(0.0, 1.0);
        w[0].1[j] + a * (w[1].1[j] - w[0].1[j])
    };
    let mut r = Retargeter::new(model.clone(), cam.t_table_camera()).unwrap();
    let positions = fit_all(&r, &bodies);
    r.set_orientations(calibrate(&r, &bodies, DEFAULT_WEIGHT_M_PER_RAD).unwrap());
    let both = fit_all(&r, &bodies);
    let times: Vec<f64> = rec.frames.iter().map(|f| f.timestamp_us as f64 * 1e-6).collect();
    let error_deg = |pass: &Pass, name: &str| {
        let j = id(name);
        rms(pass.q.iter().zip(&times).map(|(q, &t)| q[j] - truth(t, j))).to_degrees()
    };
    let internal: Vec<usize> = (0..model.nq())
        .filter(|&j| !model.joints[j].is_floating_base)
        .collect();
    let all_deg = |pass: &Pass| {
        rms(pass
            .q
            .iter()
            .zip(&times)
            .flat_map(|(q, &t)| internal.iter().map(move |&j| q[j] - truth(t, j))))
        .to_degrees()
    };
    for name in weak {
        eprintln!(
            "synthetic {name}: RMS error positions only {:.1}°, with orientations {:.1}°",
            error_deg(&positions, name),
            error_deg(&both, name)
        );
    }
    let (p0, p1) = (
        median(&positions.position_m) * 1e3,
        median(&both.position_m) * 1e3,
    );
    eprintln!(
        "synthetic all joints: RMS error positions only {:.1}°, with orientations {:.1}°; position residual median {p0:.1} → {p1:.1} mm; orientation residual median {:.1}°",
        all_deg(&positions),
        all_deg(&both),
        median(&both.orientation_rad).to_degrees()
    );
    for name in &weak[..4] {
        assert!(
            error_deg(&both, name) < 0.7 * error_deg(&positions, name),
            "{name}: orientations do not reduce the error enough"
        );
    }
    assert!(
        all_deg(&both) < all_deg(&positions),
        "orientations worsen the joint angles overall"
    );
    assert!(
        p1 < p0 + 2.0,
        "orientations cost {p0:.1} → {p1:.1} mm of position residual"
    );
}

#[test]
fn orientations_on_the_real_excerpt() {
    let Some(path) = data_support::real_excerpt() else {
        return;
    };
    let cal = calibration();
    let rec = Recording::load(&path).unwrap();
    let profile = SubjectProfile::from_file(cal.join("subjects/nominal_cane.toml")).unwrap();
    let bodies: Vec<&Body> = rec.frames.iter().filter_map(|f| f.bodies.first()).collect();
    let model = fitted_subject_model(&profile, &bodies, "test").unwrap().model;
    let cam = KinectCalibration::load(cal.join("kinect.toml")).unwrap();
    let mut r = Retargeter::new(model, cam.t_table_camera()).unwrap();
    let positions = fit_all(&r, &bodies);
    r.set_orientations(calibrate(&r, &bodies, DEFAULT_WEIGHT_M_PER_RAD).unwrap());
    let agreement0 = orientation_agreement(&r, &bodies, &positions);
    let both = fit_all(&r, &bodies);
    let (p0, p1) = (
        median(&positions.position_m) * 1e3,
        median(&both.position_m) * 1e3,
    );
    let (o0, o1) = (
        median(&agreement0).to_degrees(),
        median(&both.orientation_rad).to_degrees(),
    );
    // Frame-to-frame change of the weakly observed rotations (jitter: the person moves slowly).
    let model = r.model().clone();
    let jitter = |pass: &Pass, name: &str| {
        let j = model.joint_id(name).unwrap();
        median(
            &pass
                .q
                .windows(2)
                .map(|w| (w[1][j] - w[0][j]).abs())
                .collect::<Vec<_>>(),
        )
        .to_degrees()
    };
    eprintln!("excerpt: position residual median {p0:.1} → {p1:.1} mm");
    for name in [
        "r_pronation",
        "l_pronation",
        "r_shoulder_rotation",
        "l_shoulder_rotation",
        "neck_rotation",
    ] {
        eprintln!(
            "excerpt {name}: median change per frame {:.2}° → {:.2}°",
            jitter(&positions, name),
            jitter(&both, name)
        );
    }
    // An independent check of the hand's rotation: the measured thumb (used neither in the fit nor
    // in the calibration) seen from the hand centre, against the model hand frame's rotation times
    // that direction's mean in it. The orientations must bring the model's hands closer to it.
    for side in ["LEFT", "RIGHT"] {
        let (t0, t1) = (
            thumb_error_deg(&r, &bodies, &positions, side),
            thumb_error_deg(&r, &bodies, &both, side),
        );
        eprintln!("excerpt {side} thumb direction from the hand frame: median error {t0:.1}° → {t1:.1}°");
        assert!(
            t1 < t0,
            "{side}: the thumb direction agrees less with orientations ({t1:.1}° against {t0:.1}°)"
        );
    }
    assert!(p1 < 30.0, "position residual median {p1} mm with orientations");
    eprintln!("excerpt: orientation disagreement after calibration {o0:.1}° (positions-only fit) → {o1:.1}°");
    // Why HEAD is left out: with its orientation the fitted neck rotation jumps frame to frame.
    let mut with_head = ORIENTATION_TARGETS.to_vec();
    with_head.push(HEAD_TARGET);
    r.set_orientations(calibrate_targets(&r, &bodies, DEFAULT_WEIGHT_M_PER_RAD, &with_head).unwrap());
    let head = fit_all(&r, &bodies);
    let (n0, n1) = (jitter(&both, "neck_rotation"), jitter(&head, "neck_rotation"));
    eprintln!("excerpt neck_rotation with HEAD's orientation: median change per frame {n0:.2}° → {n1:.2}°");
    assert!(
        n1 > 5.0 * n0.max(0.1),
        "HEAD's orientation no longer makes the neck jitter: {n0:.2}° → {n1:.2}°"
    );
}

/// Six keyframes a second apart from `base` (rad, the model's order): the i-th of the `weak`
/// joints at its mid-range ± (0.3 + 0.1 i) of its half range, the sign alternating per keyframe;
/// the right shoulder flexed 20° and 10° more per keyframe; the lumbar spine flexed ±5°.
fn swinging_script(model: &Model, base: &[f64], weak: &[&str]) -> Vec<(f64, Vec<f64>)> {
    let id = |n: &str| model.joint_id(n).unwrap();
    (0..6)
        .map(|k| {
            let mut q = base.to_vec();
            let s = if k % 2 == 0 { 1.0 } else { -1.0 };
            for (i, name) in weak.iter().enumerate() {
                let j = id(name);
                let l = model.joints[j].limits;
                let mid = 0.5 * (l.lower + l.upper);
                q[j] = mid + s * (0.3 + 0.1 * i as f64) * (l.upper - l.lower) * 0.5;
            }
            q[id("r_shoulder_flexion")] = (20.0 + 10.0 * k as f64).to_radians();
            q[id("lumbar_flexion")] = (5.0 * s).to_radians();
            (k as f64, q)
        })
        .collect()
}

/// ~5° of orientation noise per joint and frame of the first body (a deterministic rotation
/// vector per frame, applied in the camera frame).
fn add_orientation_noise(rec: &mut Recording) {
    for (i, f) in rec.frames.iter_mut().enumerate() {
        let o = f.bodies[0].orientations.as_mut().unwrap();
        for (j, q) in o.iter_mut().enumerate() {
            let a = (i * 32 + j) as f64;
            let v = Vector3::new((a * 1.7).sin(), (a * 2.3).cos(), (a * 0.7).sin()) * 5f64.to_radians() / 1.2;
            *q = (UnitQuaternion::from_scaled_axis(v) * UnitQuaternion::from_quaternion(*q)).into_inner();
        }
    }
}

/// Median angle between the measured hand-centre → thumb direction and the model hand frame's
/// rotation applied to that direction's mean in the hand frame (over the pass).
fn thumb_error_deg(r: &Retargeter, bodies: &[&Body], pass: &Pass, side: &str) -> f64 {
    use assist_skeleton::joints::joint_index;
    let hand = r
        .model()
        .frame_id(if side == "LEFT" { "l_hand" } else { "r_hand" })
        .unwrap();
    let (kh, kt) = (
        joint_index(&format!("HAND_{side}")).unwrap(),
        joint_index(&format!("THUMB_{side}")).unwrap(),
    );
    let mut data = Data::new(r.model());
    let mut pairs = Vec::new();
    for (b, q) in bodies.iter().zip(&pass.q) {
        assist_model::forward_kinematics(r.model(), &mut data, q).unwrap();
        let t = r.in_table(b);
        let d = (t[kt] - t[kh]).normalize();
        pairs.push((assist_model::frame_placement(r.model(), &data, hand).rotation, d));
    }
    let mean_local = pairs
        .iter()
        .map(|(rot, d)| rot.inverse() * d)
        .sum::<Vector3<f64>>()
        .normalize();
    median(
        &pairs
            .iter()
            .map(|(rot, d)| (rot * mean_local).angle(d))
            .collect::<Vec<_>>(),
    )
    .to_degrees()
}

#[test]
fn a_live_stream_gets_its_orientation_terms_after_the_calibration_window() {
    use assist_skeleton::calibration::{LiveCalibration, CALIBRATION_BODIES};
    let (model, cam, q0) = data_support::nominal_subject_standing();
    let mut q1 = q0.clone();
    q1[model.joint_id("r_pronation").unwrap()] = 0.6;
    q1[model.joint_id("r_elbow_flexion").unwrap()] = 0.8;
    let text = synthesize(
        &model,
        &cam.t_table_camera(),
        &[(0.0, q0), (6.0, q1)],
        30.0,
        5.0,
        5,
    )
    .unwrap();
    let rec = Recording::parse(&text, "synthetic").unwrap();
    assert!(rec.frames.len() > CALIBRATION_BODIES);
    let batch = Retargeter::new(model.clone(), cam.t_table_camera()).unwrap();
    let mut r = Retargeter::new(model, cam.t_table_camera()).unwrap();
    let mut never = LiveCalibration::new(0.0);
    let mut live = LiveCalibration::new(DEFAULT_WEIGHT_M_PER_RAD);
    let mut data = Data::new(r.model());
    let mut q = r.initial_guess(&rec.frames[0].bodies[0]);
    let mut residuals = Vec::new();
    for (i, f) in rec.frames.iter().enumerate() {
        let body = &f.bodies[0];
        assert!(!never.push(&mut r, body).unwrap());
        let now = live.push(&mut r, body).unwrap();
        assert_eq!(now, i + 1 == CALIBRATION_BODIES, "frame {i}");
        assert_eq!(
            r.orientations().is_some(),
            i + 1 >= CALIBRATION_BODIES,
            "frame {i}"
        );
        let fit = r.fit(body, &mut q, &mut data).unwrap();
        assert_eq!(
            fit.orientation_residual_rad.is_empty(),
            i + 1 < CALIBRATION_BODIES
        );
        residuals.extend(fit.orientation_residual_rad.iter().map(|e| e.to_degrees()));
    }
    // One fit per push, summed as it goes: the terms of one call on the same bodies, exactly.
    let window: Vec<_> = rec.frames[..CALIBRATION_BODIES]
        .iter()
        .map(|f| &f.bodies[0])
        .collect();
    let at_once = assist_skeleton::calibration::calibrate(&batch, &window, DEFAULT_WEIGHT_M_PER_RAD).unwrap();
    assert!(at_once.is_some() && r.orientations() == at_once.as_ref());
    // The synthetic orientations are the model's own frames, noise-free: once calibrated the fit
    // agrees with them within what the 5 mm position noise leaves.
    let (m, worst) = (median(&residuals), residuals.iter().copied().fold(0.0, f64::max));
    eprintln!("live calibration: orientation residual median {m:.2}°, worst {worst:.2}°");
    assert!(
        m < 2.0 && worst < 10.0,
        "orientation residual median {m}°, worst {worst}°"
    );
}

/// A stray stream cannot poison the live calibration: bodies 1.5× the subject's size, or with a
/// joint of low confidence, are not taken into the window; and a low-confidence joint does not
/// pull the fit (its wild position changes nothing).
#[test]
fn implausible_or_unconfident_bodies_are_not_learnt_from_and_low_confidence_joints_are_dropped() {
    use assist_skeleton::calibration::{plausible, LiveCalibration};
    let (model, cam, q0) = data_support::nominal_subject_standing();
    let script = [(0.0, q0.clone()), (1.0, q0.clone())];
    let text = synthesize(&model, &cam.t_table_camera(), &script, 30.0, 1.0, 5).unwrap();
    let rec = Recording::parse(&text, "synthetic").unwrap();
    let body = rec.frames[0].bodies[0].clone();
    assert!(plausible(&model, &body), "the subject's own body");
    let mut giant = body.clone();
    let pelvis = giant.positions_m[0];
    for p in giant.positions_m.iter_mut() {
        *p = pelvis + (*p - pelvis) * 1.5;
    }
    assert!(!plausible(&model, &giant), "a body 1.5× the subject's");
    let mut unsure = body.clone();
    let mut conf = [3u8; 32];
    conf[7] = 1;
    unsure.confidences = Some(conf);
    assert!(!plausible(&model, &unsure), "a body with a low-confidence joint");
    let mut r = Retargeter::new(model.clone(), cam.t_table_camera()).unwrap();
    let mut live = LiveCalibration::new(DEFAULT_WEIGHT_M_PER_RAD);
    for _ in 0..200 {
        assert!(!live.push(&mut r, &giant).unwrap() && !live.push(&mut r, &unsure).unwrap());
    }
    assert!(r.orientations().is_none(), "calibrated on implausible bodies");
    // The low-confidence joint (index 7) thrown 1 m away: the fit does not follow it.
    let mut data = Data::new(r.model());
    let (mut q_ref, mut q_wild) = (r.initial_guess(&body), r.initial_guess(&body));
    r.fit(&unsure, &mut q_ref, &mut data).unwrap();
    unsure.positions_m[7].x += 1.0;
    r.fit(&unsure, &mut q_wild, &mut data).unwrap();
    let moved = max_abs_diff(&q_ref, &q_wild);
    assert!(moved < 1e-9, "a dropped joint moved the fit by {moved}");
    let mut trusted = unsure.clone();
    trusted.confidences = None;
    let mut q_pulled = r.initial_guess(&body);
    r.fit(&trusted, &mut q_pulled, &mut data).unwrap();
    let pulled = max_abs_diff(&q_ref, &q_pulled);
    assert!(
        pulled > 1e-3,
        "the same joint, trusted, should pull the fit ({pulled})"
    );
}

/// The largest |a_i − b_i|.
fn max_abs_diff(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max)
}
