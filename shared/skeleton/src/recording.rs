//! A lenient parser of the Azure Kinect `offline_processor` JSON: unknown keys are ignored; only
//! `frames`, `bodies` and `joint_positions` are required. Positions are converted from millimetres
//! to metres (still in the depth-camera frame: +x right, +y down, +z forward). A frame whose bodies
//! are truncated or malformed is skipped with a counted reason; the rest of the file is kept.

use nalgebra::{Quaternion, Vector3};
use serde_json::Value;

use crate::joints::JOINT_COUNT;
use crate::SkeletonError;

/// One tracked body in one frame (depth-camera frame, m).
#[derive(Debug, Clone, PartialEq)]
pub struct Body {
    /// The SDK's persistent body id.
    pub id: u32,
    /// Joint positions, m, depth-camera frame.
    pub positions_m: [Vector3<f64>; JOINT_COUNT],
    /// Absolute joint orientations (`[w, x, y, z]` in the file), when present.
    pub orientations: Option<[Quaternion<f64>; JOINT_COUNT]>,
    /// Confidence per joint (0 none … 3 high), when the file has them (`joint_confidences`).
    pub confidences: Option<[u8; JOINT_COUNT]>,
}

/// One frame of the recording.
#[derive(Debug, Clone, PartialEq)]
pub struct Frame {
    /// Index of the frame in the file.
    pub index: usize,
    /// Device timestamp, µs (not Unix time; the first frame is t0).
    pub timestamp_us: u64,
    /// Tracked bodies.
    pub bodies: Vec<Body>,
}

/// A parsed recording.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Recording {
    /// The usable frames, in file order.
    pub frames: Vec<Frame>,
    /// Frames read from the file (usable or not).
    pub frames_read: usize,
    /// Skipped frames: (index in the file, reason).
    pub skipped: Vec<(usize, String)>,
    /// Gaps between consecutive usable frames longer than 1.5 nominal periods: (time of the frame
    /// after the gap since t0 in s, gap in s).
    pub gaps: Vec<(f64, f64)>,
}

fn vec3(v: &Value) -> Option<Vector3<f64>> {
    let a = v.as_array()?;
    if a.len() != 3 {
        return None;
    }
    Some(Vector3::new(a[0].as_f64()?, a[1].as_f64()?, a[2].as_f64()?))
}

fn quat(v: &Value) -> Option<Quaternion<f64>> {
    let a = v.as_array()?;
    if a.len() != 4 {
        return None;
    }
    Some(Quaternion::new(
        a[0].as_f64()?,
        a[1].as_f64()?,
        a[2].as_f64()?,
        a[3].as_f64()?,
    ))
}

fn body(v: &Value) -> Result<Body, String> {
    let id = v.get("body_id").and_then(Value::as_u64).unwrap_or(0) as u32;
    let positions = v
        .get("joint_positions")
        .and_then(Value::as_array)
        .ok_or("a body has no joint_positions")?;
    if positions.len() != JOINT_COUNT {
        return Err(format!(
            "body {id} has {} joint positions, not {JOINT_COUNT}",
            positions.len()
        ));
    }
    let mut positions_m = [Vector3::zeros(); JOINT_COUNT];
    for (j, p) in positions.iter().enumerate() {
        let p = vec3(p).ok_or_else(|| format!("body {id}, joint {j}: not three numbers"))?;
        if !p.iter().all(|x| x.is_finite()) {
            return Err(format!("body {id}, joint {j}: non-finite position"));
        }
        positions_m[j] = p * 1e-3;
    }
    let orientations = match v.get("joint_orientations").and_then(Value::as_array) {
        Some(a) if a.len() == JOINT_COUNT => {
            let mut o = [Quaternion::identity(); JOINT_COUNT];
            for (j, q) in a.iter().enumerate() {
                o[j] =
                    quat(q).ok_or_else(|| format!("body {id}, joint {j}: orientation not four numbers"))?;
            }
            Some(o)
        }
        Some(a) => {
            return Err(format!(
                "body {id} has {} joint orientations, not {JOINT_COUNT}",
                a.len()
            ))
        }
        None => None,
    };
    let confidences = v
        .get("joint_confidences")
        .and_then(Value::as_array)
        .and_then(|a| {
            (a.len() == JOINT_COUNT).then(|| {
                let mut c = [0u8; JOINT_COUNT];
                for (j, x) in a.iter().enumerate() {
                    c[j] = x.as_u64().unwrap_or(0).min(3) as u8;
                }
                c
            })
        });
    Ok(Body {
        id,
        positions_m,
        orientations,
        confidences,
    })
}

impl Recording {
    /// Parses a file's text; `source_name` appears in errors.
    pub fn parse(text: &str, source_name: &str) -> Result<Self, SkeletonError> {
        let root: Value = serde_json::from_str(text).map_err(|e| SkeletonError::Parse {
            source_name: source_name.to_owned(),
            problem: e.to_string(),
        })?;
        let frames = root
            .get("frames")
            .and_then(Value::as_array)
            .ok_or_else(|| SkeletonError::Parse {
                source_name: source_name.to_owned(),
                problem: "no \"frames\" array".into(),
            })?;
        let mut rec = Recording {
            frames_read: frames.len(),
            ..Default::default()
        };
        for (index, f) in frames.iter().enumerate() {
            let Some(bodies) = f.get("bodies").and_then(Value::as_array) else {
                rec.skipped.push((index, "no \"bodies\" array".into()));
                continue;
            };
            let timestamp_us = f.get("timestamp_usec").and_then(Value::as_u64).unwrap_or(0);
            match bodies.iter().map(body).collect::<Result<Vec<_>, _>>() {
                Ok(bodies) => rec.frames.push(Frame {
                    index,
                    timestamp_us,
                    bodies,
                }),
                Err(e) => rec.skipped.push((index, e)),
            }
        }
        rec.find_gaps();
        Ok(rec)
    }

    /// Reads and parses a file.
    pub fn load(path: impl AsRef<std::path::Path>) -> Result<Self, SkeletonError> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|source| SkeletonError::Io {
            path: path.display().to_string(),
            source,
        })?;
        Self::parse(&text, &path.display().to_string())
    }

    fn find_gaps(&mut self) {
        let mut dts: Vec<u64> = self
            .frames
            .windows(2)
            .map(|w| w[1].timestamp_us.saturating_sub(w[0].timestamp_us))
            .filter(|&d| d > 0)
            .collect();
        if dts.is_empty() {
            return;
        }
        dts.sort_unstable();
        let nominal = dts[dts.len() / 2] as f64;
        let t0 = self.frames[0].timestamp_us;
        self.gaps = self
            .frames
            .windows(2)
            .filter_map(|w| {
                let dt = w[1].timestamp_us.saturating_sub(w[0].timestamp_us) as f64;
                (dt > 1.5 * nominal).then(|| ((w[1].timestamp_us - t0) as f64 * 1e-6, dt * 1e-6))
            })
            .collect();
    }

    /// The body to follow in a frame: `id` if it is there, else the one nearest `point` (camera
    /// frame, m; its pelvis), else the first.
    pub fn select<'a>(frame: &'a Frame, id: Option<u32>, point: Option<&Vector3<f64>>) -> Option<&'a Body> {
        if let Some(b) = id.and_then(|id| frame.bodies.iter().find(|b| b.id == id)) {
            return Some(b);
        }
        match point {
            Some(p) => frame.bodies.iter().min_by(|a, b| {
                (a.positions_m[0] - p)
                    .norm()
                    .total_cmp(&(b.positions_m[0] - p).norm())
            }),
            None => frame.bodies.first(),
        }
    }
}
