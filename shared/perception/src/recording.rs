//! Recorded camera streams as PNG sequences (lossless): `frame_00000.png`, …, `timestamps.txt` (one
//! frame time per line, ns from the start), and for rendered recordings `ground_truth.jsonl` (per
//! frame: time and every object's `t_table_object`) and `camera.toml` (the rendering camera's
//! `t_table_camera`). The renderer writes them; the marker detector replays them.

use std::io::Write;
use std::path::{Path, PathBuf};

use assist_model::Pose;
use nalgebra::{Quaternion, Translation3, UnitQuaternion};

use crate::camera::GrayImage;
use crate::error::{PerceptionError, Result};
use crate::render::{Degradation, RenderScene, Renderer};
use crate::tags::TagMap;

/// A straight move of one object during a recording (the robot's intervention).
#[derive(Debug, Clone, PartialEq)]
pub struct Move {
    /// Object name.
    pub object: String,
    /// Where it ends, `t_table_object`.
    pub to: Pose,
    /// Start time, s.
    pub start_s: f64,
    /// Duration, s (position interpolated linearly, heading by slerp; it stays on the table).
    pub duration_s: f64,
}

/// What to render.
#[derive(Debug, Clone, PartialEq)]
pub struct RecordingSpec {
    /// The camera, `t_table_camera`.
    pub t_table_camera: Pose,
    /// Objects and their poses at the start.
    pub objects: Vec<(String, Pose)>,
    /// Moves.
    pub moves: Vec<Move>,
    /// Frames per second.
    pub fps: f64,
    /// Number of frames.
    pub frames: usize,
    /// Table half extents, m.
    pub table_half_m: [f64; 2],
    /// Blur and noise (the seed advances per frame).
    pub degrade: Degradation,
}

impl RecordingSpec {
    /// The objects' poses at time `t_s`.
    pub fn poses_at(&self, t_s: f64) -> Vec<(String, Pose)> {
        let mut out = self.objects.clone();
        for m in &self.moves {
            if let Some((_, p)) = out.iter_mut().find(|(n, _)| *n == m.object) {
                let s = ((t_s - m.start_s) / m.duration_s.max(1e-9)).clamp(0.0, 1.0);
                let t = p.translation.vector.lerp(&m.to.translation.vector, s);
                let q0 = UnitQuaternion::from_rotation_matrix(&p.rotation);
                let q1 = UnitQuaternion::from_rotation_matrix(&m.to.rotation);
                *p = Pose::from_parts(Translation3::from(t), q0.slerp(&q1, s).to_rotation_matrix());
            }
        }
        out
    }
}

fn pose_json(p: &Pose) -> String {
    let q = UnitQuaternion::from_rotation_matrix(&p.rotation);
    let t = p.translation.vector;
    format!(
        "{{\"position_m\": [{:.6}, {:.6}, {:.6}], \"quaternion_xyzw\": [{:.8}, {:.8}, {:.8}, {:.8}]}}",
        t.x, t.y, t.z, q.i, q.j, q.k, q.w
    )
}

fn io_err(path: &Path, e: impl std::fmt::Display) -> PerceptionError {
    PerceptionError::File {
        file: path.display().to_string(),
        message: e.to_string(),
    }
}

/// Renders `spec` into `dir` (created).
pub fn write_recording(dir: &Path, spec: &RecordingSpec, renderer: &Renderer, map: &TagMap) -> Result<()> {
    std::fs::create_dir_all(dir).map_err(|e| io_err(dir, e))?;
    let mut stamps = String::new();
    let truth_path = dir.join("ground_truth.jsonl");
    let mut truth = std::fs::File::create(&truth_path).map_err(|e| io_err(&truth_path, e))?;
    for k in 0..spec.frames {
        let t_s = k as f64 / spec.fps;
        let poses = spec.poses_at(t_s);
        let scene = RenderScene::from_map(map, &poses, spec.table_half_m)?;
        let mut d = spec.degrade;
        d.seed = d.seed.wrapping_add(k as u64);
        renderer
            .render(&scene, &spec.t_table_camera, &d)
            .save(dir.join(format!("frame_{k:05}.png")))?;
        stamps.push_str(&format!("{}\n", (t_s * 1e9).round() as u64));
        let objects: Vec<String> = poses
            .iter()
            .map(|(n, p)| format!("\"{n}\": {}", pose_json(p)))
            .collect();
        writeln!(
            truth,
            "{{\"frame\": {k}, \"time_s\": {t_s:.6}, \"objects\": {{{}}}}}",
            objects.join(", ")
        )
        .map_err(|e| io_err(&truth_path, e))?;
    }
    let ts = dir.join("timestamps.txt");
    std::fs::write(&ts, stamps).map_err(|e| io_err(&ts, e))?;
    write_pose_toml(
        &dir.join("camera.toml"),
        &spec.t_table_camera,
        "the rendering camera (ground truth)",
    )
}

/// Writes a pose as TOML (`position_m`, `quaternion_xyzw` of `t_table_camera`).
pub fn write_pose_toml(path: &Path, t_table_camera: &Pose, what: &str) -> Result<()> {
    let q = UnitQuaternion::from_rotation_matrix(&t_table_camera.rotation);
    let t = t_table_camera.translation.vector;
    let text = format!(
        "# t_table_camera: {what}. Camera x right, y down, z forward; table frame z up.\nposition_m = [{:.6}, {:.6}, {:.6}]\nquaternion_xyzw = [{:.9}, {:.9}, {:.9}, {:.9}]\n",
        t.x, t.y, t.z, q.i, q.j, q.k, q.w
    );
    std::fs::write(path, text).map_err(|e| io_err(path, e))
}

/// Reads a pose TOML written by [`write_pose_toml`].
pub fn read_pose_toml(path: &Path) -> Result<Pose> {
    #[derive(serde::Deserialize)]
    #[serde(deny_unknown_fields)]
    struct P {
        position_m: [f64; 3],
        quaternion_xyzw: [f64; 4],
    }
    let text = std::fs::read_to_string(path).map_err(|e| io_err(path, e))?;
    let p: P = toml::from_str(&text).map_err(|e| io_err(path, e))?;
    let [x, y, z, w] = p.quaternion_xyzw;
    let q = Quaternion::new(w, x, y, z);
    if (q.norm() - 1.0).abs() > 1e-3 || p.position_m.iter().any(|v| !v.is_finite()) {
        return Err(io_err(path, "not a pose (finite position, unit quaternion)"));
    }
    Ok(Pose::from_parts(
        Translation3::new(p.position_m[0], p.position_m[1], p.position_m[2]),
        UnitQuaternion::from_quaternion(q).to_rotation_matrix(),
    ))
}

/// A PNG sequence with its frame times.
#[derive(Debug, Clone, PartialEq)]
pub struct ImageSequence {
    /// Frames in order, with their times (ns from the start).
    pub frames: Vec<(PathBuf, u64)>,
}

impl ImageSequence {
    /// The `*.png` files of `dir` in name order; times from `timestamps.txt` if present (one per
    /// frame), else 30 Hz.
    pub fn open(dir: &Path) -> Result<Self> {
        let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
            .map_err(|e| io_err(dir, e))?
            .flatten()
            .map(|e| e.path())
            .filter(|p| p.extension().is_some_and(|e| e == "png"))
            .collect();
        files.sort();
        if files.is_empty() {
            return Err(io_err(dir, "no PNG frames"));
        }
        let ts = dir.join("timestamps.txt");
        let times: Vec<u64> = if ts.exists() {
            let text = std::fs::read_to_string(&ts).map_err(|e| io_err(&ts, e))?;
            let v: std::result::Result<Vec<u64>, _> = text
                .lines()
                .filter(|l| !l.trim().is_empty())
                .map(|l| l.trim().parse())
                .collect();
            let v = v.map_err(|e| io_err(&ts, format!("not one integer (ns) per line: {e}")))?;
            if v.len() != files.len() {
                return Err(io_err(
                    &ts,
                    format!("{} times for {} frames", v.len(), files.len()),
                ));
            }
            v
        } else {
            (0..files.len() as u64).map(|k| k * 1_000_000_000 / 30).collect()
        };
        Ok(Self {
            frames: files.into_iter().zip(times).collect(),
        })
    }

    /// Frame `k` as a gray image.
    pub fn frame(&self, k: usize) -> Result<GrayImage> {
        GrayImage::load(&self.frames[k].0)
    }
}
