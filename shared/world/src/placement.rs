//! The person's nominal posture: the subject's neutral configuration with the pelvis at a base pose,
//! standing on the floor (the lower sole on it) or sitting on the wheelchair's seat. The solver
//! refines it into the sensed keyframe's posture (cane on the floor, balance); the robot's planner
//! uses it as the person where no sensed posture is at hand (its bench).

use assist_model::{forward_kinematics, frame_placement, update_frame_placements, Data, Pose};

use crate::error::WorldError;
use crate::world::World;

impl World {
    /// The neutral posture with the pelvis at `base` (x, y and heading of `t_table_pelvis`; z is
    /// found from the floor, or from the seat when `seated` and the subject has a wheelchair),
    /// locked joints at their angles.
    pub fn placed_posture(&self, base: &Pose, seated: bool) -> Result<Vec<f64>, WorldError> {
        let model = &self.subject.model;
        let err = |source| WorldError::Model {
            source_name: self.source_name.clone(),
            source,
        };
        let mut q = model.neutral_configuration();
        let (roll, pitch, yaw) = base.rotation.euler_angles();
        for (name, v) in [
            ("base_px", base.translation.x),
            ("base_py", base.translation.y),
            ("base_pz", 0.0),
            ("base_rz", yaw),
            ("base_ry", pitch),
            ("base_rx", roll),
        ] {
            q[model.joint_id(name).map_err(err)?] = v;
        }
        let mut data = Data::new(model);
        forward_kinematics(model, &mut data, &q).map_err(err)?;
        update_frame_placements(model, &mut data);
        let z_of = |data: &Data, name: &str| -> Result<f64, WorldError> {
            Ok(frame_placement(model, data, model.frame_id(name).map_err(err)?)
                .translation
                .z)
        };
        let floor = self.table.floor_z_m;
        let shift = match &self.subject.profile.wheelchair {
            Some(w) if seated => floor + w.seat_height_m - z_of(&data, "seat_contact")?,
            _ => floor - z_of(&data, "l_sole")?.min(z_of(&data, "r_sole")?),
        };
        q[model.joint_id("base_pz").map_err(err)?] = shift;
        Ok(q)
    }
}
