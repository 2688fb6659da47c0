//! Rigid transforms, inertias and wrenches shared by the algorithms.
//!
//! `Pose` is `nalgebra::IsometryMatrix3<f64>`: a rotation matrix and a translation, in metres.
//! A pose named `t_a_b` maps coordinates in frame b to frame a (`p_a = t_a_b * p_b`).

use nalgebra::{IsometryMatrix3, Matrix3, Rotation3, Translation3, Vector3};

/// A rigid transform (rotation matrix + translation in metres).
pub type Pose = IsometryMatrix3<f64>;

/// Builds a pose from a URDF `xyz` (m) and `rpy` (rad, fixed-axis roll-pitch-yaw: R = Rz(y)·Ry(p)·Rx(r)).
pub fn pose_from_xyz_rpy(xyz: [f64; 3], rpy: [f64; 3]) -> Pose {
    Pose::from_parts(
        Translation3::new(xyz[0], xyz[1], xyz[2]),
        Rotation3::from_euler_angles(rpy[0], rpy[1], rpy[2]),
    )
}

/// Angle of the rotation taking `a` to `b`, rad in [0, π]. Its cosine (from the trace) is clamped:
/// rounding can put the cosine of equal rotations just above 1, where nalgebra's
/// `Rotation3::angle` (a bare `acos`) is NaN.
pub fn rotation_angle_between(a: &Rotation3<f64>, b: &Rotation3<f64>) -> f64 {
    let cos = ((a.rotation_to(b).matrix().trace() - 1.0) / 2.0).clamp(-1.0, 1.0);
    cos.acos()
}

/// Heading of a rotation about the z axis of its parent frame, rad in (−π, π]: the azimuth of the
/// rotated x axis (`atan2(x_y, x_x)` with `x = R x̂`). For an upright object in the table frame,
/// the angle it is turned by about the vertical.
pub fn heading_rad(rotation: &Rotation3<f64>) -> f64 {
    let x = rotation * Vector3::x();
    x.y.atan2(x.x)
}

/// Rotation by `angle_rad` about the unit axis `axis` (Rodrigues), without normalising.
#[inline]
pub fn rotation_about(axis: &Vector3<f64>, angle_rad: f64) -> Rotation3<f64> {
    let (s, c) = angle_rad.sin_cos();
    let t = 1.0 - c;
    let (x, y, z) = (axis.x, axis.y, axis.z);
    Rotation3::from_matrix_unchecked(Matrix3::new(
        t * x * x + c,
        t * x * y - s * z,
        t * x * z + s * y,
        t * x * y + s * z,
        t * y * y + c,
        t * y * z - s * x,
        t * x * z - s * y,
        t * y * z + s * x,
        t * z * z + c,
    ))
}

/// Mass properties of a rigid body: mass (kg), centre of mass (m) and rotational inertia about the
/// centre of mass (kg·m²), both expressed in the body's reference frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Inertia {
    /// Mass in kg.
    pub mass_kg: f64,
    /// Centre of mass in the reference frame, m.
    pub com_m: Vector3<f64>,
    /// Inertia tensor about the centre of mass, axes of the reference frame, kg·m².
    pub inertia_com_kgm2: Matrix3<f64>,
}

impl Inertia {
    /// A massless body.
    pub fn zero() -> Self {
        Self {
            mass_kg: 0.0,
            com_m: Vector3::zeros(),
            inertia_com_kgm2: Matrix3::zeros(),
        }
    }

    /// The same body expressed in another frame: `t_new_old` maps the old reference frame into the new one.
    pub fn transformed(&self, t_new_old: &Pose) -> Self {
        let r = t_new_old.rotation.matrix();
        Self {
            mass_kg: self.mass_kg,
            com_m: t_new_old
                .transform_point(&nalgebra::Point3::from(self.com_m))
                .coords,
            inertia_com_kgm2: r * self.inertia_com_kgm2 * r.transpose(),
        }
    }

    /// The lumped body of two bodies expressed in the same frame (parallel-axis theorem).
    pub fn combined(&self, other: &Inertia) -> Self {
        let mass = self.mass_kg + other.mass_kg;
        if mass <= 0.0 {
            return Self::zero();
        }
        let com = (self.com_m * self.mass_kg + other.com_m * other.mass_kg) / mass;
        let shift = |b: &Inertia| {
            let d = b.com_m - com;
            b.inertia_com_kgm2 + (Matrix3::identity() * d.norm_squared() - d * d.transpose()) * b.mass_kg
        };
        Self {
            mass_kg: mass,
            com_m: com,
            inertia_com_kgm2: shift(self) + shift(other),
        }
    }
}

/// A wrench applied by the environment to a body, world-aligned, at a frame's origin:
/// force in N and moment in N·m.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Wrench {
    /// Force on the body, world axes, N.
    pub force_n: Vector3<f64>,
    /// Moment on the body about the frame origin, world axes, N·m.
    pub moment_nm: Vector3<f64>,
}

impl Wrench {
    /// A pure force (N, world axes) at the frame origin.
    pub fn force(force_n: Vector3<f64>) -> Self {
        Self {
            force_n,
            moment_nm: Vector3::zeros(),
        }
    }
}
