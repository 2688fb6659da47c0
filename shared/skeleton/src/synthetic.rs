//! A synthetic Kinect recording from the human model: a scripted motion (configurations at times,
//! linearly interpolated), the model frames of [`crate::retarget::TARGETS`] as the Kinect joints
//! (the unmapped ones placed near their neighbours), moved into the depth-camera frame, in mm, with
//! Gaussian noise; written in the offline_processor JSON schema (the demo's and CI's skeleton
//! stream).

use assist_model::{forward_kinematics, frame_placement, Data, Model, Pose};
use nalgebra::{Point3, UnitQuaternion, Vector3};
use serde_json::{json, Value};

use crate::joints::{joint_index, JOINT_COUNT, JOINT_NAMES};
use crate::retarget::TARGETS;
use crate::SkeletonError;

/// Unmapped joints: placed at a mapped joint plus an offset in the table frame, m.
const NEAR: [(&str, &str, [f64; 3]); 9] = [
    ("HANDTIP_LEFT", "HAND_LEFT", [0.0, 0.0, -0.07]),
    ("THUMB_LEFT", "HAND_LEFT", [0.03, 0.0, -0.03]),
    ("HANDTIP_RIGHT", "HAND_RIGHT", [0.0, 0.0, -0.07]),
    ("THUMB_RIGHT", "HAND_RIGHT", [0.03, 0.0, -0.03]),
    ("NOSE", "HEAD", [0.09, 0.0, 0.0]),
    ("EYE_LEFT", "HEAD", [0.07, 0.03, 0.03]),
    ("EYE_RIGHT", "HEAD", [0.07, -0.03, 0.03]),
    ("EAR_LEFT", "HEAD", [0.0, 0.07, 0.01]),
    ("EAR_RIGHT", "HEAD", [0.0, -0.07, 0.01]),
];

/// A small deterministic Gaussian generator (xorshift + Box–Muller), so the file is reproducible
/// without a dependency.
struct Noise(u64);

impl Noise {
    fn uniform(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        ((self.0 >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    }

    fn gauss(&mut self) -> f64 {
        let (u, v) = (self.uniform(), self.uniform());
        (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
    }
}

/// Writes the recording: `script` is (time s, configuration) in increasing time; frames every
/// 1/`rate_hz` s; `noise_mm` standard deviation per coordinate.
pub fn synthesize(
    model: &Model,
    t_table_camera: &Pose,
    script: &[(f64, Vec<f64>)],
    rate_hz: f64,
    noise_mm: f64,
    seed: u64,
) -> Result<String, SkeletonError> {
    if script.len() < 2 || script.windows(2).any(|w| w[1].0 <= w[0].0) {
        return Err(SkeletonError::Model(
            "the script needs ≥ 2 keyframes in increasing time".into(),
        ));
    }
    let mut data = Data::new(model);
    let mut noise = Noise(seed.max(1));
    let t_camera_table = t_table_camera.inverse();
    let frame_ids: Vec<(usize, usize)> = TARGETS
        .iter()
        .map(|(k, f, _)| {
            Ok((
                joint_index(k).expect("joint"),
                model
                    .frame_id(f)
                    .map_err(|e| SkeletonError::Model(e.to_string()))?,
            ))
        })
        .collect::<Result<_, SkeletonError>>()?;
    let end = script.last().expect("≥ 2 keyframes").0;
    let n = (end * rate_hz).floor() as usize + 1;
    let mut frames = Vec::with_capacity(n);
    let mut q = script[0].1.clone();
    for i in 0..n {
        let t = i as f64 / rate_hz;
        interpolate(script, t, &mut q);
        forward_kinematics(model, &mut data, &q).map_err(|e| SkeletonError::Model(e.to_string()))?;
        let (table, rot) = joint_poses(model, &data, &frame_ids, &t_camera_table);
        let positions: Vec<Value> = table
            .iter()
            .map(|p| {
                let c = (t_camera_table * Point3::from(*p)).coords * 1e3;
                json!([
                    c.x + noise_mm * noise.gauss(),
                    c.y + noise_mm * noise.gauss(),
                    c.z + noise_mm * noise.gauss()
                ])
            })
            .collect();
        let orientations: Vec<Value> = rot.iter().map(|r| json!([r.w, r.i, r.j, r.k])).collect();
        frames.push(json!({
            "bodies": [{"body_id": 1, "joint_orientations": orientations, "joint_positions": positions}],
            "frame_id": i,
            "num_bodies": 1,
            "timestamp_usec": (t * 1e6).round() as u64,
        }));
    }
    let doc = json!({
        "frames": frames,
        "joint_names": JOINT_NAMES,
        "k4abt_sdk_version": "synthetic (assist-skeleton)",
        "source_file": "synthetic",
    });
    serde_json::to_string(&doc).map_err(|e| SkeletonError::Model(e.to_string()))
}

/// Writes into `q` the configuration of `script` at time `t`, s: linear between the keyframes
/// around `t`, held at the first or last keyframe outside the script's span.
fn interpolate(script: &[(f64, Vec<f64>)], t: f64, q: &mut [f64]) {
    let s = script
        .windows(2)
        .find(|w| t <= w[1].0)
        .unwrap_or(&script[script.len() - 2..]);
    let a = ((t - s[0].0) / (s[1].0 - s[0].0)).clamp(0.0, 1.0);
    for (j, v) in q.iter_mut().enumerate() {
        *v = s[0].1[j] + a * (s[1].1[j] - s[0].1[j]);
    }
}

/// Every Kinect joint after forward kinematics in `data`: its position in the table frame, m,
/// and its orientation in the depth-camera frame; `frame_ids` maps Kinect joints to model
/// frames, the unmapped ones are placed by [`NEAR`].
fn joint_poses(
    model: &Model,
    data: &Data,
    frame_ids: &[(usize, usize)],
    t_camera_table: &Pose,
) -> ([Vector3<f64>; JOINT_COUNT], [UnitQuaternion<f64>; JOINT_COUNT]) {
    let mut table = [Vector3::zeros(); JOINT_COUNT];
    let mut rot = [UnitQuaternion::identity(); JOINT_COUNT];
    for &(k, f) in frame_ids {
        let p = frame_placement(model, data, f);
        table[k] = p.translation.vector;
        rot[k] = UnitQuaternion::from_rotation_matrix(&(t_camera_table.rotation * p.rotation));
    }
    for (name, near, off) in NEAR {
        let (k, m) = (
            joint_index(name).expect("joint"),
            joint_index(near).expect("joint"),
        );
        table[k] = table[m] + Vector3::from(off);
        rot[k] = rot[m];
    }
    (table, rot)
}
