//! The angle between two rotations: finite for equal ones (where a bare `acos` of the trace can be
//! NaN) and the turn itself otherwise.

use assist_model::rotation_angle_between;
use nalgebra::{Rotation3, UnitQuaternion, Vector3};

#[test]
fn equal_rotations_are_zero_apart_and_a_turn_is_its_angle() {
    let mut nan_without_clamp = 0;
    for i in 0..200 {
        let t = i as f64 * 0.37;
        let r = Rotation3::from_euler_angles(t.sin() * 3.0, t.cos() * 1.4, t * 0.9);
        // Through a quaternion (as in a message) and back: equal up to rounding.
        let back = UnitQuaternion::from_rotation_matrix(&r).to_rotation_matrix();
        let a = rotation_angle_between(&r, &back);
        assert!(a.is_finite() && a < 1e-7, "sample {i}: {a}");
        nan_without_clamp += usize::from(r.angle_to(&back).is_nan());
        let axis = Vector3::new(t.cos(), t.sin(), 0.5).normalize();
        let turn = r * Rotation3::from_axis_angle(&nalgebra::Unit::new_normalize(axis), 0.3);
        assert!(
            (rotation_angle_between(&r, &turn) - 0.3).abs() < 1e-9,
            "sample {i}"
        );
    }
    eprintln!("nalgebra's angle_to was NaN on {nan_without_clamp} of 200 round trips");
}
