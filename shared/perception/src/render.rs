//! A renderer of tagged table scenes through a pinhole camera with Brown–Conrady distortion: the
//! table top, the objects as cylinders, and flat tag36h11 plates (real bit patterns, white border)
//! at the tags' frames; supersampled, then blurred and noised. For recordings with ground truth.

use assist_model::Pose;
use nalgebra::{Point3, Vector3};

use crate::apriltag::TagFamily;
use crate::camera::{GrayImage, Intrinsics};
use crate::error::{PerceptionError, Result};
use crate::tags::{TagMap, TABLE};

/// A tag plate to draw.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TagPlate {
    /// Tag id (its code in the family).
    pub id: usize,
    /// `t_table_tag` (x right, y down, z into the tag).
    pub t_table_tag: Pose,
    /// Edge of the black square, m.
    pub size_m: f64,
}

/// An upright cylinder to draw.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CylinderBody {
    /// `t_table_object` (base centre, z up).
    pub t_table_object: Pose,
    /// Radius, m.
    pub radius_m: f64,
    /// Height, m.
    pub height_m: f64,
    /// Gray level.
    pub gray: u8,
}

/// Everything to draw, table frame.
#[derive(Debug, Clone, PartialEq)]
pub struct RenderScene {
    /// Table half extents, m (top at z = 0).
    pub table_half_m: [f64; 2],
    /// Table gray level.
    pub table_gray: u8,
    /// Background gray level (floor, walls).
    pub background_gray: u8,
    /// Objects.
    pub cylinders: Vec<CylinderBody>,
    /// Tags.
    pub tags: Vec<TagPlate>,
}

impl RenderScene {
    /// The scene of a tag map: the table (`table_half_m`) and every object of `poses` (name,
    /// `t_table_object`) as its URDF's collision cylinder with its tags.
    pub fn from_map(map: &TagMap, poses: &[(String, Pose)], table_half_m: [f64; 2]) -> Result<Self> {
        let mut scene = Self {
            table_half_m,
            table_gray: 150,
            background_gray: 60,
            cylinders: Vec::new(),
            tags: Vec::new(),
        };
        let table = (TABLE.to_owned(), Pose::identity());
        for (name, pose) in poses.iter().chain(std::iter::once(&table)) {
            if name != TABLE {
                let urdf = map.urdf.get(name).ok_or_else(|| {
                    PerceptionError::Insufficient(format!(
                        "object \"{name}\" is not in the tag map's [objects]"
                    ))
                })?;
                let (radius_m, height_m) =
                    assist_model::root_collision_cylinder(urdf).map_err(|e| PerceptionError::File {
                        file: urdf.display().to_string(),
                        message: e.to_string(),
                    })?;
                scene.cylinders.push(CylinderBody {
                    t_table_object: *pose,
                    radius_m,
                    height_m,
                    gray: 110,
                });
            }
            for t in map.tags.values().filter(|t| &t.object == name) {
                scene.tags.push(TagPlate {
                    id: t.id as usize,
                    t_table_tag: pose * t.t_object_tag,
                    size_m: t.size_m,
                });
            }
        }
        Ok(scene)
    }
}

/// Image degradations.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Degradation {
    /// Gaussian blur sigma, px (0 = none).
    pub blur_px: f64,
    /// Gaussian noise sigma, gray levels.
    pub noise_gray: f64,
    /// Seed of the noise.
    pub seed: u64,
}

/// A camera's rays, precomputed (supersampled grid), and the tag family.
pub struct Renderer {
    camera: Intrinsics,
    family: TagFamily,
    supersample: usize,
    rays: Vec<Vector3<f64>>,
}

/// Undistorts a pixel to normalized camera coordinates (fixed-point iteration of the forward model).
pub fn undistort(camera: &Intrinsics, u: f64, v: f64) -> (f64, f64) {
    let [k1, k2, p1, p2, k3] = camera.distortion;
    let xd = (u - camera.cx) / camera.fx;
    let yd = (v - camera.cy) / camera.fy;
    let (mut x, mut y) = (xd, yd);
    for _ in 0..50 {
        let r2 = x * x + y * y;
        let radial = 1.0 + r2 * (k1 + r2 * (k2 + r2 * k3));
        let dx = 2.0 * p1 * x * y + p2 * (r2 + 2.0 * x * x);
        let dy = p1 * (r2 + 2.0 * y * y) + 2.0 * p2 * x * y;
        x = (xd - dx) / radial;
        y = (yd - dy) / radial;
    }
    (x, y)
}

impl Renderer {
    /// A renderer for `camera`, drawing `family`'s codes, with `supersample`² samples per pixel.
    /// Families with a reversed border (white inside the black square) are not drawn correctly and
    /// are refused.
    pub fn new(camera: Intrinsics, family: TagFamily, supersample: usize) -> Self {
        assert!(
            !family.reversed_border,
            "the renderer draws families with a black border (tag36h11), not reversed ones"
        );
        let s = supersample.max(1);
        let (w, h) = (camera.width as usize * s, camera.height as usize * s);
        let mut rays = Vec::with_capacity(w * h);
        for j in 0..h {
            for i in 0..w {
                let u = (i as f64 + 0.5) / s as f64 - 0.5;
                let v = (j as f64 + 0.5) / s as f64 - 0.5;
                let (x, y) = undistort(&camera, u, v);
                rays.push(Vector3::new(x, y, 1.0).normalize());
            }
        }
        Self {
            camera,
            family,
            supersample: s,
            rays,
        }
    }

    /// Gray level of a tag plate at tag-frame coordinates (x, y), m; `None` outside the plate.
    fn tag_gray(&self, tag: &TagPlate, x: f64, y: f64) -> Option<u8> {
        let f = &self.family;
        let cell = tag.size_m / f.width_at_border as f64;
        let total = f.total_width as f64;
        let cx = x / cell + 0.5 * total;
        let cy = y / cell + 0.5 * total;
        if !(0.0..total).contains(&cx) || !(0.0..total).contains(&cy) {
            return None;
        }
        let (col, row) = (cx as u32, cy as u32);
        // libapriltag's apriltag_to_image: white outer ring, black border, data bits inside.
        let ring = |k: u32| k == 0 || k == f.total_width - 1;
        if ring(col) || ring(row) {
            return Some(255);
        }
        let border_start = (f.total_width - f.width_at_border) / 2;
        let code = f.codes[tag.id];
        let n = f.bit_x.len();
        for b in 0..n {
            if f.bit_x[b] + border_start == col && f.bit_y[b] + border_start == row {
                return Some(if code & (1u64 << (n - b - 1)) != 0 { 255 } else { 0 });
            }
        }
        Some(0)
    }

    /// Renders `scene` seen from `t_table_camera` (camera x right, y down, z forward).
    pub fn render(&self, scene: &RenderScene, t_table_camera: &Pose, degrade: &Degradation) -> GrayImage {
        let s = self.supersample;
        let (w, h) = (self.camera.width as usize, self.camera.height as usize);
        let o = Point3::from(t_table_camera.translation.vector);
        let tags: Vec<(Pose, &TagPlate)> = scene.tags.iter().map(|t| (t.t_table_tag.inverse(), t)).collect();
        let cyls: Vec<(Pose, &CylinderBody)> = scene
            .cylinders
            .iter()
            .map(|c| (c.t_table_object.inverse(), c))
            .collect();
        let mut acc = vec![0f64; w * h];
        for (k, ray_c) in self.rays.iter().enumerate() {
            let d = t_table_camera.rotation * ray_c;
            let mut best = (f64::INFINITY, scene.background_gray);
            // Table top z = 0, seen from above.
            if d.z < 0.0 && o.z > 0.0 {
                let t = -o.z / d.z;
                let p = o + d * t;
                if p.x.abs() <= scene.table_half_m[0] && p.y.abs() <= scene.table_half_m[1] && t < best.0 {
                    best = (t, scene.table_gray);
                }
            }
            for (inv, c) in &cyls {
                let lo = inv * o;
                let ld = inv.rotation * d;
                let a = ld.x * ld.x + ld.y * ld.y;
                let b = 2.0 * (lo.x * ld.x + lo.y * ld.y);
                let cc = lo.x * lo.x + lo.y * lo.y - c.radius_m * c.radius_m;
                let disc = b * b - 4.0 * a * cc;
                if a > 1e-12 && disc >= 0.0 {
                    let t = (-b - disc.sqrt()) / (2.0 * a);
                    let z = lo.z + ld.z * t;
                    if t > 0.0 && (0.0..=c.height_m).contains(&z) && t < best.0 {
                        // Lambert-like shading by the surface normal against the view ray.
                        let n = Vector3::new(lo.x + ld.x * t, lo.y + ld.y * t, 0.0).normalize();
                        let shade = 0.55 + 0.45 * (-n.dot(&ld)).clamp(0.0, 1.0);
                        best = (t, (c.gray as f64 * shade) as u8);
                    }
                }
            }
            for (inv, tag) in &tags {
                let lo = inv * o;
                let ld = inv.rotation * d;
                // The plate's front faces −z (z points into the tag).
                if ld.z <= 1e-12 {
                    continue;
                }
                // A hair (1 µm) in front of the surface it is stuck on, so that it wins the depth test.
                let t = -(lo.z + 1e-6) / ld.z;
                if t <= 0.0 || t >= best.0 {
                    continue;
                }
                if let Some(g) = self.tag_gray(tag, lo.x + ld.x * t, lo.y + ld.y * t) {
                    best = (t, g);
                }
            }
            let (i, j) = ((k % (w * s)) / s, (k / (w * s)) / s);
            acc[j * w + i] += best.1 as f64;
        }
        let n = (s * s) as f64;
        let mut img: Vec<f64> = acc.iter().map(|v| v / n).collect();
        if degrade.blur_px > 0.0 {
            img = blur(&img, w, h, degrade.blur_px);
        }
        let mut rng = SplitMix(degrade.seed);
        let data = img
            .iter()
            .map(|v| {
                (v + degrade.noise_gray * rng.gaussian())
                    .round()
                    .clamp(0.0, 255.0) as u8
            })
            .collect();
        GrayImage {
            width: w,
            height: h,
            data,
        }
    }
}

/// Separable Gaussian blur (radius 3σ, edges clamped).
fn blur(img: &[f64], w: usize, h: usize, sigma: f64) -> Vec<f64> {
    let r = (3.0 * sigma).ceil() as isize;
    let kernel: Vec<f64> = (-r..=r)
        .map(|x| (-(x * x) as f64 / (2.0 * sigma * sigma)).exp())
        .collect();
    let sum: f64 = kernel.iter().sum();
    let kernel: Vec<f64> = kernel.iter().map(|k| k / sum).collect();
    let pass = |src: &[f64], horizontal: bool| -> Vec<f64> {
        let mut out = vec![0.0; w * h];
        for y in 0..h as isize {
            for x in 0..w as isize {
                let mut acc = 0.0;
                for (k, kv) in kernel.iter().enumerate() {
                    let o = k as isize - r;
                    let (sx, sy) = if horizontal {
                        ((x + o).clamp(0, w as isize - 1), y)
                    } else {
                        (x, (y + o).clamp(0, h as isize - 1))
                    };
                    acc += kv * src[sy as usize * w + sx as usize];
                }
                out[y as usize * w + x as usize] = acc;
            }
        }
        out
    };
    pass(&pass(img, true), false)
}

/// A small seeded generator (SplitMix64) with Box–Muller normals.
struct SplitMix(u64);

impl SplitMix {
    fn next_f64(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }

    fn gaussian(&mut self) -> f64 {
        let u1 = self.next_f64().max(1e-300);
        let u2 = self.next_f64();
        (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
    }
}

/// The camera pose (`t_table_camera`: x right, y down, z forward) of a camera at `eye` looking at
/// `target` (table frame, m), the image's "up" toward +z of the table.
pub fn look_at(eye: &Point3<f64>, target: &Point3<f64>) -> Pose {
    let z = (target - eye).normalize();
    let x = z.cross(&Vector3::z()).normalize();
    let y = z.cross(&x);
    Pose::from_parts(
        nalgebra::Translation3::from(eye.coords),
        nalgebra::Rotation3::from_basis_unchecked(&[x, y, z]),
    )
}
