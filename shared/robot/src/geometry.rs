//! Collision primitives: capsules (segments with a radius) and the table top as a box. Distances
//! are between surfaces, m (negative: penetration).

use nalgebra::{Point3, Vector3};

/// A segment `a`–`b` swept by a sphere of `radius_m`; table frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Capsule {
    /// One end of the axis, m.
    pub a: Point3<f64>,
    /// The other end, m.
    pub b: Point3<f64>,
    /// Radius, m.
    pub radius_m: f64,
}

impl Capsule {
    /// A sphere that contains the capsule: (centre, radius m).
    pub fn bounding_sphere(&self) -> (Point3<f64>, f64) {
        (
            nalgebra::center(&self.a, &self.b),
            0.5 * (self.b - self.a).norm() + self.radius_m,
        )
    }

    /// A lower bound of [`Self::distance`] from bounding spheres (cheap broad phase).
    pub fn distance_lower_bound(&self, sphere: &(Point3<f64>, f64)) -> f64 {
        let (c, r) = self.bounding_sphere();
        (c - sphere.0).norm() - r - sphere.1
    }

    /// Surface distance to another capsule, m.
    pub fn distance(&self, other: &Capsule) -> f64 {
        segment_distance(&self.a, &self.b, &other.a, &other.b) - self.radius_m - other.radius_m
    }
}

/// Closest distance between segments p1–q1 and p2–q2 (Ericson, Real-Time Collision Detection 5.1.9).
pub fn segment_distance(p1: &Point3<f64>, q1: &Point3<f64>, p2: &Point3<f64>, q2: &Point3<f64>) -> f64 {
    let d1 = q1 - p1;
    let d2 = q2 - p2;
    let r = p1 - p2;
    let a = d1.norm_squared();
    let e = d2.norm_squared();
    let f = d2.dot(&r);
    let eps = 1e-12;
    let (s, t) = if a <= eps && e <= eps {
        (0.0, 0.0)
    } else if a <= eps {
        (0.0, (f / e).clamp(0.0, 1.0))
    } else {
        let c = d1.dot(&r);
        if e <= eps {
            ((-c / a).clamp(0.0, 1.0), 0.0)
        } else {
            let b = d1.dot(&d2);
            let denom = a * e - b * b;
            let mut s = if denom > eps {
                ((b * f - c * e) / denom).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let mut t = (b * s + f) / e;
            if t < 0.0 {
                t = 0.0;
                s = (-c / a).clamp(0.0, 1.0);
            } else if t > 1.0 {
                t = 1.0;
                s = ((b - c) / a).clamp(0.0, 1.0);
            }
            (s, t)
        }
    };
    ((p1 + d1 * s) - (p2 + d2 * t)).norm()
}

/// The table top: the box |x| ≤ half_x, |y| ≤ half_y, −thickness ≤ z ≤ 0 of the table frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TableTop {
    /// Half extent along x, m.
    pub half_x_m: f64,
    /// Half extent along y, m.
    pub half_y_m: f64,
    /// Thickness below z = 0, m.
    pub thickness_m: f64,
}

impl TableTop {
    /// Distance from a point to the box, m (0 inside).
    pub fn point_distance(&self, p: &Point3<f64>) -> f64 {
        let c = Vector3::new(0.0, 0.0, -0.5 * self.thickness_m);
        let h = Vector3::new(self.half_x_m, self.half_y_m, 0.5 * self.thickness_m);
        let d = (p.coords - c).abs() - h;
        d.map(|v| v.max(0.0)).norm()
    }

    /// Surface distance from a capsule to the box, m (≤ −radius when the axis enters the box).
    pub fn capsule_distance(&self, c: &Capsule) -> f64 {
        segment_minimum(|p| self.point_distance(p), c) - c.radius_m
    }

    /// A lower bound of [`Self::capsule_distance`]: the capsule's height above the top, or its
    /// distance beyond the edges (cheap broad phase; may be ≤ 0 when the capsule is near).
    pub fn capsule_distance_lower_bound(&self, c: &Capsule) -> f64 {
        let above = c.a.z.min(c.b.z);
        let outside_x = c.a.x.abs().min(c.b.x.abs()) - self.half_x_m;
        let outside_y = c.a.y.abs().min(c.b.y.abs()) - self.half_y_m;
        let same_side_x = c.a.x * c.b.x > 0.0;
        let same_side_y = c.a.y * c.b.y > 0.0;
        let mut bound = above;
        if same_side_x {
            bound = bound.max(outside_x);
        }
        if same_side_y {
            bound = bound.max(outside_y);
        }
        bound - c.radius_m
    }
}

/// An upright-in-its-frame cylinder: radius, height above its base, and pose (base centre, z = axis).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cylinder {
    /// Base centre and axis (z), table frame.
    pub t_table_cylinder: nalgebra::Isometry3<f64>,
    /// Radius, m.
    pub radius_m: f64,
    /// Height, m.
    pub height_m: f64,
}

impl Cylinder {
    /// Distance from a point to the solid cylinder, m (0 inside).
    pub fn point_distance(&self, p: &Point3<f64>) -> f64 {
        let l = self.t_table_cylinder.inverse_transform_point(p);
        let radial = (l.x.hypot(l.y) - self.radius_m).max(0.0);
        let axial = (l.z - self.height_m).max(-l.z).max(0.0);
        radial.hypot(axial)
    }

    /// Surface distance from a capsule to the cylinder, m (≤ −radius when the axis enters it).
    pub fn capsule_distance(&self, c: &Capsule) -> f64 {
        segment_minimum(|p| self.point_distance(p), c) - c.radius_m
    }
}

/// Minimum of a convex function of the point along a capsule's axis (distance to a convex set is
/// convex along a segment), by golden-section search plus both ends.
fn segment_minimum(f: impl Fn(&Point3<f64>) -> f64, c: &Capsule) -> f64 {
    let at = |t: f64| f(&(c.a + (c.b - c.a) * t));
    let g = 0.5 * (5f64.sqrt() - 1.0);
    let (mut lo, mut hi) = (0.0f64, 1.0f64);
    let mut x1 = hi - g * (hi - lo);
    let mut x2 = lo + g * (hi - lo);
    let (mut f1, mut f2) = (at(x1), at(x2));
    for _ in 0..40 {
        if f1 <= f2 {
            hi = x2;
            x2 = x1;
            f2 = f1;
            x1 = hi - g * (hi - lo);
            f1 = at(x1);
        } else {
            lo = x1;
            x1 = x2;
            f1 = f2;
            x2 = lo + g * (hi - lo);
            f2 = at(x2);
        }
    }
    at(0.0).min(at(1.0)).min(f1.min(f2))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn segment_distances_match_hand_computed_cases() {
        let o = Point3::origin();
        let x = Point3::new(1.0, 0.0, 0.0);
        // Crossing segments 0.5 apart in z.
        let d = segment_distance(&o, &x, &Point3::new(0.5, -1.0, 0.5), &Point3::new(0.5, 1.0, 0.5));
        assert!((d - 0.5).abs() < 1e-12);
        // Parallel, offset 0.2.
        let d = segment_distance(&o, &x, &Point3::new(0.0, 0.2, 0.0), &Point3::new(1.0, 0.2, 0.0));
        assert!((d - 0.2).abs() < 1e-12);
        // Collinear, gap 1.
        let d = segment_distance(&o, &x, &Point3::new(2.0, 0.0, 0.0), &Point3::new(3.0, 0.0, 0.0));
        assert!((d - 1.0).abs() < 1e-12);
        // Degenerate: point to segment.
        let d = segment_distance(&Point3::new(0.5, 0.3, 0.0), &Point3::new(0.5, 0.3, 0.0), &o, &x);
        assert!((d - 0.3).abs() < 1e-12);
    }

    #[test]
    fn table_distance_of_capsules() {
        let t = TableTop {
            half_x_m: 0.6,
            half_y_m: 0.4,
            thickness_m: 0.04,
        };
        // A horizontal capsule 0.1 above the top, radius 0.05: 0.05 clearance.
        let c = Capsule {
            a: Point3::new(-0.2, 0.0, 0.1),
            b: Point3::new(0.2, 0.0, 0.1),
            radius_m: 0.05,
        };
        assert!((t.capsule_distance(&c) - 0.05).abs() < 1e-9);
        // A slanted capsule whose lowest point is its end beyond the edge.
        let c = Capsule {
            a: Point3::new(0.0, 0.7, 0.5),
            b: Point3::new(0.0, 0.5, 0.1),
            radius_m: 0.0,
        };
        assert!((t.capsule_distance(&c) - (0.1f64.powi(2) + 0.1f64.powi(2)).sqrt()).abs() < 1e-6);
        // Through the top.
        let c = Capsule {
            a: Point3::new(0.0, 0.0, 0.1),
            b: Point3::new(0.0, 0.0, -0.02),
            radius_m: 0.01,
        };
        assert!(t.capsule_distance(&c) <= -0.01 + 1e-9);
    }

    #[test]
    fn cylinder_distance_of_capsules() {
        let cyl = Cylinder {
            t_table_cylinder: nalgebra::Isometry3::translation(0.1, 0.0, 0.0),
            radius_m: 0.04,
            height_m: 0.1,
        };
        // Beside the wall, 0.06 from the axis: 0.02 from the surface, minus the radius 0.01.
        let side = Capsule {
            a: Point3::new(0.16, -0.1, 0.05),
            b: Point3::new(0.16, 0.1, 0.05),
            radius_m: 0.01,
        };
        assert!((cyl.capsule_distance(&side) - 0.01).abs() < 1e-9);
        // Diagonally off the top rim: (0.03, 0.04) from the edge.
        let corner = Capsule {
            a: Point3::new(0.17, 0.0, 0.14),
            b: Point3::new(0.17, 0.0, 0.14),
            radius_m: 0.0,
        };
        assert!((cyl.capsule_distance(&corner) - 0.05).abs() < 1e-9);
    }
}
