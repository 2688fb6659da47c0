//! The tag map (`calibration/tags.toml`): tag id → object, the tag's pose in the object's frame (from
//! the object's URDF), and its size.

use std::collections::BTreeMap;
use std::path::Path;

use assist_model::{load_urdf_file, Pose, RootJoint};
use nalgebra::Point3;
use serde::Deserialize;

use crate::error::{PerceptionError, Result};

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct TagSpec {
    id: i32,
    object: String,
    frame: String,
    size_m: f64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct TagFile {
    tag: Vec<TagSpec>,
    objects: BTreeMap<String, String>,
}

/// One tag of the map.
#[derive(Debug, Clone, PartialEq)]
pub struct MappedTag {
    /// Tag id (tag36h11).
    pub id: i32,
    /// The object it is on (`table` for the table).
    pub object: String,
    /// Pose of the tag in the object's frame (AprilTag convention: x right, y down, z into the tag).
    pub t_object_tag: Pose,
    /// Edge of the black square, m.
    pub size_m: f64,
}

impl MappedTag {
    /// The four corners in the object's frame, in libapriltag's detection order (tag frame
    /// (−s/2, s/2), (s/2, s/2), (s/2, −s/2), (−s/2, −s/2)), m.
    pub fn corners_in_object(&self) -> [Point3<f64>; 4] {
        let h = 0.5 * self.size_m;
        [(-h, h), (h, h), (h, -h), (-h, -h)].map(|(x, y)| self.t_object_tag * Point3::new(x, y, 0.0))
    }
}

/// The tag map.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct TagMap {
    /// Every tag, by id.
    pub tags: BTreeMap<i32, MappedTag>,
    /// Each object's URDF file.
    pub urdf: BTreeMap<String, std::path::PathBuf>,
}

/// The name of the table in the map (its frame is the table frame).
pub const TABLE: &str = "table";

impl TagMap {
    /// Reads the map and the tag frames of its objects' URDFs (relative to `calibration_dir`).
    pub fn load(path: impl AsRef<Path>, calibration_dir: impl AsRef<Path>) -> Result<Self> {
        let path = path.as_ref();
        let file = path.display().to_string();
        let bad = |message: String| PerceptionError::File {
            file: file.clone(),
            message,
        };
        let text = std::fs::read_to_string(path).map_err(|e| bad(e.to_string()))?;
        let spec: TagFile = toml::from_str(&text).map_err(|e| bad(e.to_string()))?;
        let mut models = BTreeMap::new();
        let mut tags = BTreeMap::new();
        for t in spec.tag {
            if !(t.size_m.is_finite() && t.size_m > 0.0) {
                return Err(bad(format!("tag {}: size_m {} must be positive", t.id, t.size_m)));
            }
            let urdf = spec.objects.get(&t.object).ok_or_else(|| {
                bad(format!(
                    "tag {}: object \"{}\" has no entry in [objects]",
                    t.id, t.object
                ))
            })?;
            if !models.contains_key(&t.object) {
                let m = load_urdf_file(calibration_dir.as_ref().join(urdf), RootJoint::Fixed)
                    .map_err(|e| bad(format!("object {}: {e}", t.object)))?;
                models.insert(t.object.clone(), m);
            }
            let model = &models[&t.object];
            let frame = model
                .frame_id(&t.frame)
                .map_err(|_| bad(format!("tag {}: no frame \"{}\" in {urdf}", t.id, t.frame)))?;
            let mapped = MappedTag {
                id: t.id,
                object: t.object,
                t_object_tag: model.frames[frame].t_joint_frame,
                size_m: t.size_m,
            };
            if tags.insert(t.id, mapped).is_some() {
                return Err(bad(format!("tag {} is listed twice", t.id)));
            }
        }
        let urdf = spec
            .objects
            .iter()
            .map(|(k, v)| (k.clone(), calibration_dir.as_ref().join(v)))
            .collect();
        Ok(Self { tags, urdf })
    }

    /// The objects with tags, without the table.
    pub fn objects(&self) -> Vec<String> {
        let set: std::collections::BTreeSet<&str> = self
            .tags
            .values()
            .map(|t| t.object.as_str())
            .filter(|o| *o != TABLE)
            .collect();
        set.into_iter().map(str::to_owned).collect()
    }
}
