//! The one-shot subcommands: detect, calibrate, extrinsics, record.

use std::path::{Path, PathBuf};

use anyhow::{bail, Context, Result};
use assist_model::Pose;
use assist_perception::apriltag::{Detector, DetectorOptions, PoseParams};
use assist_perception::calibrate::{calibrate as fit, Board};
use assist_perception::camera::{GrayImage, Intrinsics};
use assist_perception::pipeline::table_extrinsics;
use assist_perception::recording::{read_pose_toml, write_pose_toml, write_recording, Move, RecordingSpec};
use assist_perception::render::{Degradation, Renderer};
use assist_perception::tags::TagMap;
use assist_world::World;
use nalgebra::{Rotation3, Translation3, Vector3};

fn numbers(text: &str, n: usize, what: &str) -> Result<Vec<f64>> {
    let v: std::result::Result<Vec<f64>, _> = text.split(',').map(|s| s.trim().parse::<f64>()).collect();
    let v = v.with_context(|| format!("{what}: \"{text}\" is not {n} comma-separated numbers"))?;
    if v.len() != n || v.iter().any(|x| !x.is_finite()) {
        bail!("{what}: \"{text}\" is not {n} comma-separated numbers");
    }
    Ok(v)
}

/// `detect`: the tags of one image.
pub fn detect(
    image: &Path,
    json: bool,
    intrinsics: Option<&str>,
    tag_size_m: Option<f64>,
    options: &DetectorOptions,
) -> Result<()> {
    let img = GrayImage::load(image)?;
    let pose = match (intrinsics, tag_size_m) {
        (Some(k), Some(s)) => {
            let k = numbers(k, 4, "--intrinsics")?;
            Some(PoseParams {
                fx: k[0],
                fy: k[1],
                cx: k[2],
                cy: k[3],
                tag_size_m: s,
            })
        }
        (None, None) => None,
        _ => bail!("the pose needs both --intrinsics fx,fy,cx,cy and --tag-size-m"),
    };
    let mut det = Detector::new(options);
    for (d, p) in det.detect(&img.data, img.width, img.height, img.width, pose.as_ref()) {
        if json {
            let mut v = serde_json::json!({
                "id": d.id,
                "hamming": d.hamming,
                "decision_margin": d.decision_margin,
                "corners": d.corners,
                "center": d.center,
            });
            if let Some(p) = p {
                let r: Vec<f64> = (0..3)
                    .flat_map(|i| (0..3).map(move |j| (i, j)))
                    .map(|(i, j)| p.r_camera_tag[(i, j)])
                    .collect();
                v["R"] = serde_json::json!(r);
                v["t"] = serde_json::json!([p.t_camera_tag_m.x, p.t_camera_tag_m.y, p.t_camera_tag_m.z]);
                v["pose_error"] = serde_json::json!(p.error);
            }
            println!("{v}");
        } else {
            print!(
                "tag {:3}  centre ({:8.2}, {:8.2}) px  margin {:6.1}",
                d.id, d.center[0], d.center[1], d.decision_margin
            );
            match p {
                Some(p) => println!(
                    "  t ({:.4}, {:.4}, {:.4}) m",
                    p.t_camera_tag_m.x, p.t_camera_tag_m.y, p.t_camera_tag_m.z
                ),
                None => println!(),
            }
        }
    }
    Ok(())
}

/// `calibrate`: intrinsics from chessboard images.
pub fn calibrate(board: &str, square_m: f64, out: &Path, images: &[PathBuf]) -> Result<()> {
    let (c, r) = board
        .split_once('x')
        .and_then(|(c, r)| Some((c.parse::<u32>().ok()?, r.parse::<u32>().ok()?)))
        .with_context(|| format!("--board \"{board}\" is not COLUMNSxROWS"))?;
    let imgs = images
        .iter()
        .map(GrayImage::load)
        .collect::<std::result::Result<Vec<_>, _>>()?;
    let cal = fit(
        &imgs,
        &Board {
            columns: c,
            rows: r,
            square_m,
        },
    )?;
    cal.intrinsics
        .save(out, &[("rms_px", cal.rms_px), ("views", cal.views_used as f64)])?;
    let k = cal.intrinsics;
    println!(
        "{} of {} views; fx {:.2} fy {:.2} cx {:.2} cy {:.2} px, distortion {:?}, RMS {:.3} px -> {}",
        cal.views_used,
        cal.views_given,
        k.fx,
        k.fy,
        k.cx,
        k.cy,
        k.distortion,
        cal.rms_px,
        out.display()
    );
    Ok(())
}

/// `extrinsics`: the camera's pose from the table's tags in one image.
pub fn extrinsics(calibration: &Path, image: &Path, out: &Path, options: &DetectorOptions) -> Result<()> {
    let camera = Intrinsics::load(calibration.join("camera.yml"))?;
    let map = TagMap::load(calibration.join("tags.toml"), calibration)?;
    let img = GrayImage::load(image)?;
    let (t, tags, rms) = table_extrinsics(&img, options, &map, &camera)?;
    write_pose_toml(
        out,
        &t,
        &format!("from {tags} table tag(s) in {}, RMS {rms:.3} px", image.display()),
    )?;
    println!(
        "camera at ({:.4}, {:.4}, {:.4}) m from {tags} table tag(s), RMS {rms:.3} px -> {}",
        t.translation.x,
        t.translation.y,
        t.translation.z,
        out.display()
    );
    Ok(())
}

fn parse_move(text: &str) -> Result<Move> {
    let err = || format!("--move \"{text}\" is not OBJECT:x,y,yaw_deg@start_s+duration_s");
    let (object, rest) = text.split_once(':').with_context(err)?;
    let (pose, time) = rest.split_once('@').with_context(err)?;
    let (start, dur) = time.split_once('+').with_context(err)?;
    let p = numbers(pose, 3, "--move pose")?;
    Ok(Move {
        object: object.to_owned(),
        to: Pose::from_parts(
            Translation3::new(p[0], p[1], 0.0),
            Rotation3::from_axis_angle(&Vector3::z_axis(), p[2].to_radians()),
        ),
        start_s: start.parse().with_context(err)?,
        duration_s: dur.parse().with_context(err)?,
    })
}

/// `record`: a rendered recording of the scenario's objects from the calibrated camera pose.
pub fn record(
    calibration: &Path,
    scenario: &str,
    out: &Path,
    frames: usize,
    fps: f64,
    moves: &[String],
) -> Result<()> {
    let cell = World::load_named(calibration, scenario)?;
    let camera = Intrinsics::load(calibration.join("camera.yml"))?;
    let map = TagMap::load(calibration.join("tags.toml"), calibration)?;
    let t_table_camera = read_pose_toml(&calibration.join("camera_extrinsics.toml"))?;
    let moves = moves.iter().map(|m| parse_move(m)).collect::<Result<Vec<_>>>()?;
    for m in &moves {
        if cell.object_index(&m.object).is_none() {
            bail!("--move: the scenario has no object \"{}\"", m.object);
        }
    }
    let spec = RecordingSpec {
        t_table_camera,
        objects: cell.named_object_poses(),
        moves,
        fps,
        frames,
        table_half_m: [cell.table.half_x_m, cell.table.half_y_m],
        degrade: Degradation {
            blur_px: 0.8,
            noise_gray: 2.0,
            seed: 1,
        },
    };
    let renderer = Renderer::new(camera, Detector::new(&DetectorOptions::default()).family(), 2);
    write_recording(out, &spec, &renderer, &map)?;
    println!("{frames} frames at {fps} Hz -> {}", out.display());
    Ok(())
}
