//! Conversions from our types (nalgebra poses in m, times in ns since the Unix epoch) to the
//! Foxglove message types, and the colours of the view.

use assist_model::Pose;
use foxglove::messages::{Color, Point3, Pose as FgPose, Quaternion, Timestamp, Vector3};
use nalgebra::{UnitQuaternion, Vector3 as NaVector3};

/// A Foxglove timestamp of `ns` nanoseconds since the Unix epoch (saturating at 2106).
pub fn timestamp(ns: u64) -> Timestamp {
    let sec = (ns / 1_000_000_000).min(u64::from(u32::MAX)) as u32;
    Timestamp::new(sec, (ns % 1_000_000_000) as u32)
}

/// A vector, m.
pub fn vector(v: &NaVector3<f64>) -> Vector3 {
    Vector3 {
        x: v.x,
        y: v.y,
        z: v.z,
    }
}

/// A point, m.
pub fn point(v: &NaVector3<f64>) -> Point3 {
    Point3 {
        x: v.x,
        y: v.y,
        z: v.z,
    }
}

/// The rotation of a pose as a unit quaternion (Foxglove's default quaternion is all zero, so
/// every orientation is written out).
pub fn quaternion(p: &Pose) -> Quaternion {
    let q = UnitQuaternion::from_rotation_matrix(&p.rotation);
    Quaternion {
        x: q.i,
        y: q.j,
        z: q.k,
        w: q.w,
    }
}

/// A pose (position m, orientation) in its frame.
pub fn pose(p: &Pose) -> FgPose {
    FgPose {
        position: Some(vector(&p.translation.vector)),
        orientation: Some(quaternion(p)),
    }
}

/// An sRGB colour with opacity `a` (0 transparent, 1 opaque).
pub fn color(rgb: [u8; 3], a: f64) -> Color {
    Color {
        r: f64::from(rgb[0]) / 255.0,
        g: f64::from(rgb[1]) / 255.0,
        b: f64::from(rgb[2]) / 255.0,
        a,
    }
}

/// The person (as in the study's pictures).
pub const HUMAN: [u8; 3] = [40, 90, 200];
/// The robot.
pub const ROBOT: [u8; 3] = [150, 30, 30];
/// An object.
pub const OBJECT: [u8; 3] = [230, 140, 0];
/// An intervention: a goal, its target, a planned path.
pub const MOVED: [u8; 3] = [0, 150, 90];
/// The table.
pub const TABLE: [u8; 3] = [120, 90, 60];

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Translation3;

    #[test]
    fn timestamps_split_seconds_and_nanoseconds() {
        let t = timestamp(1_700_000_000_123_456_789);
        assert_eq!((t.sec(), t.nsec()), (1_700_000_000, 123_456_789));
        assert_eq!(t.total_nanos(), 1_700_000_000_123_456_789);
    }

    #[test]
    fn a_pose_keeps_its_position_and_rotation() {
        let p = Pose::from_parts(
            Translation3::new(0.1, -0.2, 0.3),
            nalgebra::Rotation3::from_euler_angles(0.0, 0.0, std::f64::consts::FRAC_PI_2),
        );
        let fp = pose(&p);
        let (v, q) = (fp.position.unwrap(), fp.orientation.unwrap());
        assert_eq!((v.x, v.y, v.z), (0.1, -0.2, 0.3));
        let h = std::f64::consts::FRAC_1_SQRT_2;
        assert!((q.z - h).abs() < 1e-12 && (q.w - h).abs() < 1e-12, "{q:?}");
    }
}
