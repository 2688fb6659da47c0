//! The table top, and objects standing on it.

use assist_model::{heading_rad, Pose};
use nalgebra::{Rotation3, Translation3, Vector3};

/// The table top: a rectangle at z = 0 of the table frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Table {
    /// Half extent along x, m.
    pub half_x_m: f64,
    /// Half extent along y, m.
    pub half_y_m: f64,
    /// Height of the floor in the table frame (negative: the table height), m.
    pub floor_z_m: f64,
}

/// A measured object within this height of the table top counts as standing on it, m.
pub const RESTING_HEIGHT_M: f64 = 0.02;
/// A measured object within this tilt of upright counts as standing on the table, rad.
pub const RESTING_TILT_RAD: f64 = 10.0 * std::f64::consts::PI / 180.0;

/// `t_table_object` standing exactly on the table top: z = 0, upright, its heading kept (a released
/// object settles so; the heading is that of the object's x axis, defined while it is not lying on
/// its side).
pub fn on_table_top(t_table_object: &Pose) -> Pose {
    let t = t_table_object.translation;
    Pose::from_parts(
        Translation3::new(t.x, t.y, 0.0),
        Rotation3::from_axis_angle(&Vector3::z_axis(), heading_rad(&t_table_object.rotation)),
    )
}

/// [`on_table_top`] when `t_table_object` is within [`RESTING_HEIGHT_M`] and [`RESTING_TILT_RAD`]
/// of standing there; unchanged otherwise (held, lifted, lying). A camera's millimetres and
/// tenths of a degree would otherwise break the on-table rows of objects nobody moves in the
/// prediction, which the solver cannot change.
pub fn rest_on_table(t_table_object: &Pose) -> Pose {
    let up = t_table_object.rotation * Vector3::z();
    let resting = t_table_object.translation.z.abs() <= RESTING_HEIGHT_M && up.z >= RESTING_TILT_RAD.cos();
    if resting {
        // x is within 10° of horizontal when z is within 10° of vertical, so the heading is defined.
        on_table_top(t_table_object)
    } else {
        *t_table_object
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use assist_model::rotation_angle_between;

    #[test]
    fn objects_near_the_table_top_are_put_on_it_and_others_left_alone() {
        let tilt = Rotation3::from_axis_angle(&Vector3::x_axis(), 0.5f64.to_radians());
        let yaw = Rotation3::from_axis_angle(&Vector3::z_axis(), 0.7);
        let near = Pose::from_parts(Translation3::new(0.1, -0.2, 0.002), yaw * tilt);
        let rested = rest_on_table(&near);
        assert_eq!(rested.translation.vector, Vector3::new(0.1, -0.2, 0.0));
        assert!((rested.rotation * Vector3::z() - Vector3::z()).norm() < 1e-12);
        assert!(
            rotation_angle_between(&rested.rotation, &yaw) < 1e-3,
            "heading kept"
        );
        let lifted = Pose::from_parts(Translation3::new(0.1, -0.2, 0.05), yaw);
        assert_eq!(rest_on_table(&lifted), lifted);
        let tipped = Rotation3::from_axis_angle(&Vector3::x_axis(), 0.5);
        let lying = Pose::from_parts(Translation3::new(0.1, -0.2, 0.0), tipped);
        assert_eq!(rest_on_table(&lying), lying);
    }
}
