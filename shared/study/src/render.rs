//! A shaded perspective rendering of one predicted keyframe (for the README and the results): a
//! small ray caster over capsules (the person's and the robot's stick figures, the cane),
//! upright cylinders (the objects, from their URDF collision cylinders), boxes (the table) and
//! the floor, with Lambert shading and shadows from one light. World = table frame, m.

use std::path::Path;

use assist_model::{frame_placement, root_collision_cylinder, stick_figure, Pose};
use assist_scenario::Scenario;
use assist_tcc::solver::TccSolver;
use nalgebra::{Point3, Vector3};
use plotters::prelude::*;

use crate::picture::cane_segment;
use crate::StudyError;

/// Something a ray can hit, with its colour (linear RGB 0–1).
enum Shape {
    /// Segment `a`–`b` of radius `r`.
    Capsule {
        a: Vector3<f64>,
        b: Vector3<f64>,
        r: f64,
    },
    /// Upright cylinder: base centre `c` (in `pose`'s frame: the object's), radius, height.
    Cylinder { pose: Pose, r: f64, h: f64 },
    /// Axis-aligned box.
    Box { lo: Vector3<f64>, hi: Vector3<f64> },
    /// The floor z = `z`.
    Floor { z: f64 },
}

struct Item {
    shape: Shape,
    rgb: [f64; 3],
}

/// The nearest hit of the ray `o + t d` (|d| = 1) beyond `t_min`: distance and normal.
fn hit(shape: &Shape, o: &Vector3<f64>, d: &Vector3<f64>, t_min: f64) -> Option<(f64, Vector3<f64>)> {
    match shape {
        Shape::Capsule { a, b, r } => capsule(o, d, a, b, *r, t_min),
        Shape::Cylinder { pose, r, h } => {
            let inv = pose.inverse();
            let (lo, ld) = ((inv * Point3::from(*o)).coords, inv.rotation * d);
            cylinder(&lo, &ld, *r, *h, t_min).map(|(t, n)| (t, pose.rotation * n))
        }
        Shape::Box { lo, hi } => aabb(o, d, lo, hi, t_min),
        Shape::Floor { z } => (d.z.abs() > 1e-9)
            .then(|| (z - o.z) / d.z)
            .filter(|&t| t > t_min)
            .map(|t| (t, Vector3::z())),
    }
}

fn capsule(
    o: &Vector3<f64>,
    d: &Vector3<f64>,
    a: &Vector3<f64>,
    b: &Vector3<f64>,
    r: f64,
    t_min: f64,
) -> Option<(f64, Vector3<f64>)> {
    let ba = b - a;
    let oa = o - a;
    let (baba, bard, baoa) = (ba.dot(&ba), ba.dot(d), ba.dot(&oa));
    let (rdoa, oaoa) = (d.dot(&oa), oa.dot(&oa));
    let qa = baba - bard * bard;
    let qb = baba * rdoa - baoa * bard;
    let qc = baba * oaoa - baoa * baoa - r * r * baba;
    let h = qb * qb - qa * qc;
    if h >= 0.0 && qa.abs() > 1e-12 {
        let t = (-qb - h.sqrt()) / qa;
        let y = baoa + t * bard;
        if y > 0.0 && y < baba && t > t_min {
            let p = o + d * t;
            let n = (p - a - ba * (y / baba)).normalize();
            return Some((t, n));
        }
    }
    // The end spheres.
    [a, b]
        .iter()
        .filter_map(|c| {
            let oc = o - *c;
            let (bq, cq) = (oc.dot(d), oc.dot(&oc) - r * r);
            let disc = bq * bq - cq;
            (disc >= 0.0)
                .then(|| -bq - disc.sqrt())
                .filter(|&t| t > t_min)
                .map(|t| (t, (o + d * t - *c) / r))
        })
        .min_by(|x, y| x.0.total_cmp(&y.0))
}

fn cylinder(o: &Vector3<f64>, d: &Vector3<f64>, r: f64, h: f64, t_min: f64) -> Option<(f64, Vector3<f64>)> {
    let mut best: Option<(f64, Vector3<f64>)> = None;
    let mut keep = |t: f64, n: Vector3<f64>| {
        if t > t_min && best.is_none_or(|b| t < b.0) {
            best = Some((t, n));
        }
    };
    let (a, b, c) = (
        d.x * d.x + d.y * d.y,
        o.x * d.x + o.y * d.y,
        o.x * o.x + o.y * o.y - r * r,
    );
    if a > 1e-12 && b * b - a * c >= 0.0 {
        let t = (-b - (b * b - a * c).sqrt()) / a;
        let z = o.z + t * d.z;
        if (0.0..=h).contains(&z) {
            keep(t, Vector3::new(o.x + t * d.x, o.y + t * d.y, 0.0) / r);
        }
    }
    for (z, n) in [(0.0, -1.0), (h, 1.0)] {
        if d.z.abs() > 1e-12 {
            let t = (z - o.z) / d.z;
            let (x, y) = (o.x + t * d.x, o.y + t * d.y);
            if x * x + y * y <= r * r {
                keep(t, Vector3::new(0.0, 0.0, n));
            }
        }
    }
    best
}

fn aabb(
    o: &Vector3<f64>,
    d: &Vector3<f64>,
    lo: &Vector3<f64>,
    hi: &Vector3<f64>,
    t_min: f64,
) -> Option<(f64, Vector3<f64>)> {
    let (mut t0, mut t1, mut axis) = (f64::NEG_INFINITY, f64::INFINITY, 0);
    for i in 0..3 {
        let inv = 1.0 / d[i];
        let (mut a, mut b) = ((lo[i] - o[i]) * inv, (hi[i] - o[i]) * inv);
        if a > b {
            std::mem::swap(&mut a, &mut b);
        }
        if a > t0 {
            (t0, axis) = (a, i);
        }
        t1 = t1.min(b);
    }
    (t0 <= t1 && t0 > t_min).then(|| {
        let mut n = Vector3::zeros();
        n[axis] = -d[axis].signum();
        (t0, n)
    })
}

/// The scene of keyframe `k`: the person, the robot, the cane, the objects, the table, the floor.
fn scene(scn: &Scenario, solver: &TccSolver, k: usize) -> Result<Vec<Item>, StudyError> {
    let kin = &solver.kinematics().keyframes[k];
    let w = &scn.world;
    let mut items = Vec::new();
    let mut figure = |segments: Vec<[Vector3<f64>; 2]>, r: f64, rgb: [f64; 3]| {
        for [a, b] in segments {
            items.push(Item {
                shape: Shape::Capsule { a, b, r },
                rgb,
            });
        }
    };
    figure(
        stick_figure(&w.subject.model, &kin.human),
        0.035,
        [0.16, 0.35, 0.78],
    );
    figure(stick_figure(&w.robot, &kin.robot), 0.04, [0.59, 0.12, 0.12]);
    figure(
        cane_segment(scn, &kin.human).into_iter().collect(),
        0.012,
        [0.1, 0.1, 0.1],
    );
    let intervened = scn.intervened_objects();
    for (o, obj) in w.objects.iter().enumerate() {
        let (r, h) = root_collision_cylinder(&obj.urdf).map_err(|e| StudyError::Draw {
            path: obj.urdf.display().to_string(),
            message: e.to_string(),
        })?;
        let rgb = if intervened.contains(&o) {
            [0.0, 0.59, 0.35]
        } else {
            [0.9, 0.55, 0.0]
        };
        items.push(Item {
            shape: Shape::Cylinder {
                pose: solver.states()[k].objects[o],
                r,
                h,
            },
            rgb,
        });
    }
    let t = &w.table;
    let wood = [0.47, 0.35, 0.24];
    items.push(Item {
        shape: Shape::Box {
            lo: Vector3::new(-t.half_x_m, -t.half_y_m, -0.04),
            hi: Vector3::new(t.half_x_m, t.half_y_m, 0.0),
        },
        rgb: wood,
    });
    for (sx, sy) in [(-1.0, -1.0), (-1.0, 1.0), (1.0, -1.0), (1.0, 1.0)] {
        let c = Vector3::new(sx * (t.half_x_m - 0.05), sy * (t.half_y_m - 0.05), 0.0);
        items.push(Item {
            shape: Shape::Box {
                lo: c + Vector3::new(-0.025, -0.025, t.floor_z_m),
                hi: c + Vector3::new(0.025, 0.025, -0.04),
            },
            rgb: wood,
        });
    }
    items.push(Item {
        shape: Shape::Floor { z: t.floor_z_m },
        rgb: [0.85, 0.85, 0.85],
    });
    Ok(items)
}

fn nearest(items: &[Item], o: &Vector3<f64>, d: &Vector3<f64>) -> Option<(f64, Vector3<f64>, usize)> {
    items
        .iter()
        .enumerate()
        .filter_map(|(i, it)| hit(&it.shape, o, d, 1e-6).map(|(t, n)| (t, n, i)))
        .min_by(|a, b| a.0.total_cmp(&b.0))
}

/// Writes `<stem>.png` (width × height px): keyframe `k` of `solver` seen from the person's
/// front-left, above the table, lit from above-left with shadows.
pub fn keyframe_render(
    path: &Path,
    scn: &Scenario,
    solver: &TccSolver,
    k: usize,
    (width, height): (u32, u32),
) -> Result<(), StudyError> {
    let items = scene(scn, solver, k)?;
    let human = &scn.world.subject.model;
    let pelvis = human.frame_id("pelvis").map_or(Vector3::zeros(), |f| {
        frame_placement(human, &solver.kinematics().keyframes[k].human, f)
            .translation
            .vector
    });
    let target = Vector3::new(0.5 * pelvis.x, 0.5 * pelvis.y, 0.2);
    let eye = target + Vector3::new(-1.0, -2.3, 1.0);
    let fwd = (target - eye).normalize();
    let right = fwd.cross(&Vector3::z()).normalize();
    let up = right.cross(&fwd);
    let light = Vector3::new(-0.4, -0.3, 1.0).normalize();
    let focal = 1.15 * f64::from(height);
    let err = |message: String| StudyError::Draw {
        path: path.display().to_string(),
        message,
    };
    let root = BitMapBackend::new(path, (width, height)).into_drawing_area();
    for py in 0..height {
        for px in 0..width {
            let (u, v) = (
                f64::from(px) - 0.5 * f64::from(width),
                0.5 * f64::from(height) - f64::from(py),
            );
            let d = (fwd * focal + right * u + up * v).normalize();
            let rgb = match nearest(&items, &eye, &d) {
                None => [0.97, 0.97, 1.0],
                Some((t, n, i)) => {
                    let p = eye + d * t;
                    let n = if n.dot(&d) > 0.0 { -n } else { n };
                    let lit = n.dot(&light).max(0.0);
                    let shadowed = nearest(&items, &(p + n * 1e-4), &light).is_some();
                    let shade = 0.3 + 0.7 * if shadowed { 0.25 * lit } else { lit };
                    items[i].rgb.map(|c| c * shade)
                }
            };
            let [r, g, b] = rgb.map(|c| (255.0 * c.clamp(0.0, 1.0)) as u8);
            root.draw_pixel((px as i32, py as i32), &RGBColor(r, g, b))
                .map_err(|e| err(e.to_string()))?;
        }
    }
    root.present().map_err(|e| err(e.to_string()))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ray_x(y: f64, z: f64) -> (Vector3<f64>, Vector3<f64>) {
        (Vector3::new(-5.0, y, z), Vector3::x())
    }

    /// Each shape is hit where geometry says, with an outward unit normal, and missed beside it.
    #[test]
    fn rays_hit_the_shapes_where_they_are() {
        let (o, d) = ray_x(0.0, 0.5);
        let capsule = Shape::Capsule {
            a: Vector3::new(0.0, 0.0, 0.0),
            b: Vector3::new(0.0, 0.0, 1.0),
            r: 0.1,
        };
        let (t, n) = hit(&capsule, &o, &d, 1e-9).unwrap();
        assert!(
            (t - 4.9).abs() < 1e-12 && (n + Vector3::x()).norm() < 1e-12,
            "{t} {n}"
        );
        // Past the end, the end sphere: 0.05 above the top, hit at x = −√(0.1² − 0.05²).
        let (o2, _) = ray_x(0.0, 1.05);
        let (t, _) = hit(&capsule, &o2, &d, 1e-9).unwrap();
        assert!((t - (5.0 - (0.01f64 - 0.0025).sqrt())).abs() < 1e-12, "{t}");
        assert!(hit(&capsule, &ray_x(0.2, 0.5).0, &d, 1e-9).is_none());

        let cylinder = Shape::Cylinder {
            pose: Pose::from_parts(nalgebra::Translation3::new(1.0, 0.0, 0.0), Default::default()),
            r: 0.05,
            h: 0.2,
        };
        let (t, _) = hit(&cylinder, &ray_x(0.0, 0.1).0, &d, 1e-9).unwrap();
        assert!((t - 5.95).abs() < 1e-12, "{t}");
        assert!(
            hit(&cylinder, &ray_x(0.0, 0.25).0, &d, 1e-9).is_none(),
            "above its top"
        );
        let down = Vector3::new(0.0, 0.0, -1.0);
        let (t, n) = hit(&cylinder, &Vector3::new(1.0, 0.0, 1.0), &down, 1e-9).unwrap();
        assert!(
            (t - 0.8).abs() < 1e-12 && (n - Vector3::z()).norm() < 1e-12,
            "its top cap: {t} {n}"
        );

        let table = Shape::Box {
            lo: Vector3::new(-0.5, -0.5, -0.04),
            hi: Vector3::new(0.5, 0.5, 0.0),
        };
        let (t, n) = hit(&table, &Vector3::new(0.2, 0.1, 2.0), &down, 1e-9).unwrap();
        assert!(
            (t - 2.0).abs() < 1e-12 && (n - Vector3::z()).norm() < 1e-12,
            "{t} {n}"
        );
        let floor = Shape::Floor { z: -0.75 };
        assert!((hit(&floor, &Vector3::new(0.0, 0.0, 1.0), &down, 1e-9).unwrap().0 - 1.75).abs() < 1e-12);
        assert!(hit(&floor, &Vector3::new(0.0, 0.0, 1.0), &Vector3::z(), 1e-9).is_none());
    }
}
