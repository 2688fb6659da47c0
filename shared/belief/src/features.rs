//! The evidence's coordinates: table-frame positions of a few frames of the human model.

use assist_model::{forward_kinematics, frame_placement, Data, FrameId, Model};

/// The frames whose positions are the evidence; `values` writes them, x y z per frame (m, table
/// frame), into a buffer of [`Features::len`].
#[derive(Debug, Clone)]
pub struct Features {
    frames: Vec<FrameId>,
}

impl Features {
    /// The frames `names` of `model`; an error names one that it lacks.
    pub fn new(model: &Model, names: &[String]) -> Result<Self, String> {
        let frames = names
            .iter()
            .map(|n| {
                model
                    .frame_id(n)
                    .map_err(|e| format!("belief frame \"{n}\": {e}"))
            })
            .collect::<Result<_, _>>()?;
        Ok(Self { frames })
    }

    /// Coordinates: 3 per frame.
    pub fn len(&self) -> usize {
        3 * self.frames.len()
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.frames.is_empty()
    }

    /// The frames' positions in configuration `q` (the model's root at the table origin) into
    /// `out` (`len()` values); `data` is the model's workspace. Does not allocate.
    pub fn values(&self, model: &Model, data: &mut Data, q: &[f64], out: &mut [f64]) -> Result<(), String> {
        forward_kinematics(model, data, q).map_err(|e| e.to_string())?;
        for (f, xyz) in self.frames.iter().zip(out.chunks_exact_mut(3)) {
            let p = frame_placement(model, data, *f).translation.vector;
            xyz.copy_from_slice(p.as_slice());
        }
        Ok(())
    }
}
