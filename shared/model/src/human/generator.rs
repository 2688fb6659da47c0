//! Writes a human URDF from stature, mass and sex (de Leva 1996), 41 internal DoF.
//!
//! # Layout and conventions
//! Standing upright, arms hanging with the palms towards the thighs, at q = 0. Segment frames follow
//! Xsens: x forward, y to the subject's left, z up. The root link is `pelvis`, its origin at the
//! midpoint of the hip joint centres (MIDH); load the model with [`crate::RootJoint::FloatingBase`]
//! for a free-standing person or fix the pelvis for a seated one. Joints (every multi-DoF joint is a
//! chain of revolute joints through massless links):
//! - spine: `lumbar_{flexion,lateral,rotation}` at the navel (OMPH), `thoracic_{...}` at the xiphion,
//!   `neck_{flexion,lateral,rotation}` at C7, `head_{flexion,lateral}` at C1 (mid-gonion height);
//! - per side `l_`/`r_`: `clavicle_{elevation,protraction}`, `shoulder_{flexion,abduction,rotation}`,
//!   `elbow_flexion`, `pronation`, `wrist_{flexion,deviation}`, `hip_{flexion,abduction,rotation}`,
//!   `knee_flexion`, `ankle_{flexion,inversion}`.
//!
//! Signs: positive is flexion (spine and neck forward, shoulder and hip forward, elbow and knee bent,
//! wrist towards the palm, ankle dorsiflexion), abduction (away from the midline), internal rotation,
//! pronation, radial deviation, inversion, clavicle elevation and protraction; spine lateral bending
//! is positive to the right and axial rotation positive to the left.
//!
//! Frames: `{l,r}_power_grasp` (z along the grasped cylinder's axis, towards the thumb; x the palm
//! normal, pointing into the object), `{l,r}_pinch_grasp` (same axes, between thumb and index tips),
//! `{l,r}_sole` (under the ankle, z up), `{l,r}_heel`, `{l,r}_toe`, `head_com`, `head_top`, `eyes`,
//! `seat_contact` (under the ischial tuberosities).
//!
//! Stature is tiled exactly: the ankle height is what remains of the stature after the shank, thigh,
//! trunk (MIDH → C7) and head (C7 → vertex), because de Leva's segment lengths end at landmarks that
//! do not stack to the stature.

use std::fmt::Write;

use nalgebra::{Matrix3, Rotation3, Vector3};

use super::anthropometry::{Segment, SegmentTable, Sex};

/// Lengths of single segments relative to the stature-scaled de Leva table (1 = the table's
/// proportions): a subject fitted to a measured skeleton has its own limb proportions.
#[derive(Debug, Clone, Copy, PartialEq, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SegmentScale {
    /// Upper arm (shoulder–elbow), both sides.
    pub upper_arm: f64,
    /// Forearm (elbow–wrist), both sides.
    pub forearm: f64,
    /// Thigh (hip–knee), both sides.
    pub thigh: f64,
    /// Shank (knee–ankle), both sides.
    pub shank: f64,
    /// Trunk (lower, middle and upper trunk together: hip centre to C7).
    pub trunk: f64,
}

impl Default for SegmentScale {
    fn default() -> Self {
        Self {
            upper_arm: 1.0,
            forearm: 1.0,
            thigh: 1.0,
            shank: 1.0,
            trunk: 1.0,
        }
    }
}

/// Subject anthropometry that determines the generated model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HumanParameters {
    /// Stature, m (of the table's proportions: with segment scales ≠ 1 the model's own stature
    /// differs by the changed lengths).
    pub height_m: f64,
    /// Body mass, kg.
    pub mass_kg: f64,
    /// Selects de Leva's male or female table.
    pub sex: Sex,
    /// Per-segment length factors.
    pub segment_scale: SegmentScale,
}

impl HumanParameters {
    /// The project's default subject: 1.75 m, 75 kg, male.
    pub fn default_subject() -> Self {
        Self {
            height_m: 1.75,
            mass_kg: 75.0,
            sex: Sex::Male,
            segment_scale: SegmentScale::default(),
        }
    }

    /// File name of the generated URDF, e.g. `human_1.75m_75kg_male.urdf`.
    pub fn file_name(&self) -> String {
        format!(
            "human_{:.2}m_{:.0}kg_{}.urdf",
            self.height_m,
            self.mass_kg,
            self.sex.as_str()
        )
    }
}

/// Joint range and torque capacity, degrees and N·m for a 75 kg subject (scaled by mass).
struct Dof {
    name: String,
    axis: Vector3<f64>,
    lower_deg: f64,
    upper_deg: f64,
    effort_nm_75kg: f64,
}

fn dof(name: &str, axis: [f64; 3], lower_deg: f64, upper_deg: f64, effort: f64) -> Dof {
    Dof {
        name: name.to_owned(),
        axis: Vector3::from(axis),
        lower_deg,
        upper_deg,
        effort_nm_75kg: effort,
    }
}

/// URDF text for the subject. Deterministic: the same parameters give the same bytes.
pub fn human_urdf(p: &HumanParameters) -> String {
    Writer::new(p).write()
}

struct Writer {
    p: HumanParameters,
    /// The table with the per-segment factors applied.
    t: SegmentTable,
    /// The table's own proportions (the ankle height comes from them).
    nominal: SegmentTable,
    scale: f64,
    out: String,
}

impl Writer {
    fn new(p: &HumanParameters) -> Self {
        let nominal = SegmentTable::de_leva(p.sex);
        let mut t = nominal;
        let f = p.segment_scale;
        t.upper_arm.length_m *= f.upper_arm;
        t.forearm.length_m *= f.forearm;
        t.thigh.length_m *= f.thigh;
        t.shank.length_m *= f.shank;
        for s in [&mut t.lower_trunk, &mut t.middle_trunk, &mut t.upper_trunk] {
            s.length_m *= f.trunk;
        }
        Self {
            p: *p,
            t,
            nominal,
            scale: p.height_m / p.sex.reference_stature_m(),
            out: String::new(),
        }
    }

    fn len(&self, s: &Segment) -> f64 {
        s.length_m * self.scale
    }

    /// The whole URDF: header, trunk, head, the frames on them, then per side the arm and the
    /// leg; consumes the writer.
    fn write(mut self) -> String {
        let k = self.scale;
        self.header();
        self.trunk();
        self.head();
        self.frame(
            "pelvis",
            "seat_contact",
            Vector3::new(-0.03 * k, 0.0, -0.085 * k),
            Matrix3::identity(),
        );
        for side in [Side::Left, Side::Right] {
            self.arm(side, self.t.upper_trunk_suprasternale_m * k);
            self.leg(side);
        }
        self.out.push_str("</robot>\n");
        self.out
    }

    /// The XML declaration, the comment with the subject's parameters and the `<robot>` tag.
    fn header(&mut self) {
        let p = self.p;
        let _ = writeln!(
            self.out,
            "<?xml version=\"1.0\"?>\n<!-- Generated by assist-models human-urdf: height {:.3} m, mass {:.2} kg, sex {}.\n     de Leva (1996) segment parameters; Xsens axes (x forward, y left, z up); see assist_model::human::generator. -->\n<robot name=\"human\">",
            p.height_m,
            p.mass_kg,
            p.sex.as_str()
        );
    }

    /// The trunk: `pelvis` (lower trunk, origin at MIDH), the lumbar joints at OMPH, `abdomen`
    /// (middle trunk), the thoracic joints at the xiphion, `thorax` (upper trunk) and the neck
    /// joints at C7, ending in the `neck` link (written by [`Self::head`]).
    fn trunk(&mut self) {
        let t = self.t;
        let (lt, mt, ut) = (
            self.len(&t.lower_trunk),
            self.len(&t.middle_trunk),
            self.len(&t.upper_trunk),
        );
        // Trunk: pelvis (lower trunk, proximal endpoint OMPH above the origin).
        self.link_segment(
            "pelvis",
            &t.lower_trunk,
            Vector3::new(0.0, 0.0, lt * (1.0 - t.lower_trunk.com_fraction)),
            Axis::Z,
        );
        self.chain(
            "pelvis",
            Vector3::new(0.0, 0.0, lt),
            &[
                dof("lumbar_flexion", [0.0, 1.0, 0.0], -12.5, 40.0, 180.0),
                dof("lumbar_lateral", [1.0, 0.0, 0.0], -17.5, 17.5, 150.0),
                dof("lumbar_rotation", [0.0, 0.0, 1.0], -22.5, 22.5, 80.0),
            ],
            "abdomen",
        );
        self.link_segment(
            "abdomen",
            &t.middle_trunk,
            Vector3::new(0.0, 0.0, mt * (1.0 - t.middle_trunk.com_fraction)),
            Axis::Z,
        );
        self.chain(
            "abdomen",
            Vector3::new(0.0, 0.0, mt),
            &[
                dof("thoracic_flexion", [0.0, 1.0, 0.0], -12.5, 40.0, 180.0),
                dof("thoracic_lateral", [1.0, 0.0, 0.0], -17.5, 17.5, 150.0),
                dof("thoracic_rotation", [0.0, 0.0, 1.0], -22.5, 22.5, 80.0),
            ],
            "thorax",
        );
        self.link_segment(
            "thorax",
            &t.upper_trunk,
            Vector3::new(0.0, 0.0, ut * (1.0 - t.upper_trunk.com_fraction)),
            Axis::Z,
        );
        self.chain(
            "thorax",
            Vector3::new(0.0, 0.0, ut),
            &[
                dof("neck_flexion", [0.0, 1.0, 0.0], -30.0, 30.0, 30.0),
                dof("neck_lateral", [1.0, 0.0, 0.0], -30.0, 30.0, 25.0),
                dof("neck_rotation", [0.0, 0.0, 1.0], -60.0, 60.0, 15.0),
            ],
            "neck",
        );
    }

    /// The massless `neck` link, the head joints at C1 (mid-gonion height above C7), the `head`
    /// link and its frames `head_com`, `head_top` and `eyes`.
    fn head(&mut self) {
        let (t, k) = (self.t, self.scale);
        let hd = self.len(&t.head);
        let c1_above_c7 = hd - t.head_vertex_to_gonion_m * k;
        self.link_massless("neck");
        self.chain(
            "neck",
            Vector3::new(0.0, 0.0, c1_above_c7),
            &[
                dof("head_flexion", [0.0, 1.0, 0.0], -15.0, 15.0, 20.0),
                dof("head_lateral", [1.0, 0.0, 0.0], -15.0, 15.0, 15.0),
            ],
            "head",
        );
        let head_com = Vector3::new(0.0, 0.0, hd * (1.0 - t.head.com_fraction) - c1_above_c7);
        self.link_segment("head", &t.head, head_com, Axis::Z);
        self.frame("head", "head_com", head_com, Matrix3::identity());
        self.frame(
            "head",
            "head_top",
            Vector3::new(0.0, 0.0, hd - c1_above_c7),
            Matrix3::identity(),
        );
        self.frame(
            "head",
            "eyes",
            Vector3::new(0.08 * k, 0.0, 0.5 * (hd - c1_above_c7)),
            Matrix3::identity(),
        );
    }

    /// One arm on the thorax, the sternoclavicular joint `sc_height_on_thorax` m above the
    /// thorax's origin: clavicle and upper arm, forearm, then the hand with its grasp frames.
    fn arm(&mut self, side: Side, sc_height_on_thorax: f64) {
        self.upper_arm(side, sc_height_on_thorax);
        self.forearm(side);
        self.hand(side);
    }

    /// The clavicle joints (at the sternoclavicular joint, `sc_height_on_thorax` m up the
    /// thorax), the massless clavicle link, the shoulder joints and the upper arm link.
    fn upper_arm(&mut self, side: Side, sc_height_on_thorax: f64) {
        let (t, s) = (self.t, side.sign());
        let h = self.p.height_m;
        let n = |j: &str| format!("{}_{j}", side.prefix());
        let ua = self.len(&t.upper_arm);
        self.chain(
            "thorax",
            Vector3::new(0.0, s * 0.012 * h, sc_height_on_thorax),
            &[
                dof(&n("clavicle_elevation"), [s, 0.0, 0.0], -10.0, 30.0, 50.0),
                dof(&n("clavicle_protraction"), [0.0, 0.0, -s], -20.0, 20.0, 50.0),
            ],
            &n("clavicle"),
        );
        self.link_massless(&n("clavicle"));
        self.chain(
            &n("clavicle"),
            Vector3::new(0.0, s * 0.090 * h, -0.017 * h),
            &[
                dof(&n("shoulder_flexion"), [0.0, -1.0, 0.0], -60.0, 180.0, 70.0),
                dof(&n("shoulder_abduction"), [s, 0.0, 0.0], -30.0, 180.0, 60.0),
                dof(&n("shoulder_rotation"), [0.0, 0.0, -s], -90.0, 70.0, 40.0),
            ],
            &n("upper_arm"),
        );
        self.link_segment(
            &n("upper_arm"),
            &t.upper_arm,
            Vector3::new(0.0, 0.0, -ua * t.upper_arm.com_fraction),
            Axis::Z,
        );
    }

    /// The elbow joint at the end of the upper arm, the massless elbow link, the pronation
    /// joint, the forearm link and the wrist joints at its end.
    fn forearm(&mut self, side: Side) {
        let (t, s) = (self.t, side.sign());
        let n = |j: &str| format!("{}_{j}", side.prefix());
        let (ua, fa) = (self.len(&t.upper_arm), self.len(&t.forearm));
        self.chain(
            &n("upper_arm"),
            Vector3::new(0.0, 0.0, -ua),
            &[dof(&n("elbow_flexion"), [0.0, -1.0, 0.0], 0.0, 150.0, 70.0)],
            &n("elbow"),
        );
        self.link_massless(&n("elbow"));
        self.chain(
            &n("elbow"),
            Vector3::zeros(),
            &[dof(&n("pronation"), [0.0, 0.0, -s], -80.0, 80.0, 10.0)],
            &n("forearm"),
        );
        self.link_segment(
            &n("forearm"),
            &t.forearm,
            Vector3::new(0.0, 0.0, -fa * t.forearm.com_fraction),
            Axis::Z,
        );
        self.chain(
            &n("forearm"),
            Vector3::new(0.0, 0.0, -fa),
            &[
                dof(&n("wrist_flexion"), [-s, 0.0, 0.0], -70.0, 80.0, 15.0),
                dof(&n("wrist_deviation"), [0.0, -1.0, 0.0], -30.0, 20.0, 15.0),
            ],
            &n("hand"),
        );
    }

    /// The hand link and its power and pinch grasp frames.
    fn hand(&mut self, side: Side) {
        let (t, k, s) = (self.t, self.scale, side.sign());
        let n = |j: &str| format!("{}_{j}", side.prefix());
        let hand = self.len(&t.hand);
        self.link_segment(
            &n("hand"),
            &t.hand,
            Vector3::new(0.0, 0.0, -hand * t.hand.com_fraction),
            Axis::Z,
        );
        // Grasp frames: z towards the thumb (hand +x), x = palm normal (medial, -s·y).
        let x_g = Vector3::new(0.0, -s, 0.0);
        let z_g = Vector3::x();
        let r_grasp = Matrix3::from_columns(&[x_g, z_g.cross(&x_g), z_g]);
        let finger = t.hand_to_fingertip_m * k;
        self.frame(
            &n("hand"),
            &n("power_grasp"),
            Vector3::new(0.0, -s * 0.025 * k, -0.45 * finger),
            r_grasp,
        );
        self.frame(
            &n("hand"),
            &n("pinch_grasp"),
            Vector3::new(0.03 * k, -s * 0.015 * k, -0.80 * finger),
            r_grasp,
        );
    }

    fn leg(&mut self, side: Side) {
        let (t, s) = (self.t, side.sign());
        let h = self.p.height_m;
        let n = |j: &str| format!("{}_{j}", side.prefix());
        let (th, sh, ft) = (self.len(&t.thigh), self.len(&t.shank), self.len(&t.foot));
        // The ankle's height above the sole is the table's (stature-scaled), whatever the limbs.
        let n0 = self.nominal;
        let ankle_height = h
            - self.len(&n0.shank)
            - self.len(&n0.thigh)
            - self.len(&n0.lower_trunk)
            - self.len(&n0.middle_trunk)
            - self.len(&n0.upper_trunk)
            - self.len(&n0.head);
        self.chain(
            "pelvis",
            Vector3::new(0.0, s * 0.052 * h, 0.0),
            &[
                dof(&n("hip_flexion"), [0.0, -1.0, 0.0], -30.0, 120.0, 150.0),
                dof(&n("hip_abduction"), [s, 0.0, 0.0], -30.0, 45.0, 120.0),
                dof(&n("hip_rotation"), [0.0, 0.0, -s], -45.0, 45.0, 60.0),
            ],
            &n("thigh"),
        );
        self.link_segment(
            &n("thigh"),
            &t.thigh,
            Vector3::new(0.0, 0.0, -th * t.thigh.com_fraction),
            Axis::Z,
        );
        self.chain(
            &n("thigh"),
            Vector3::new(0.0, 0.0, -th),
            &[dof(&n("knee_flexion"), [0.0, 1.0, 0.0], 0.0, 135.0, 180.0)],
            &n("shank"),
        );
        self.link_segment(
            &n("shank"),
            &t.shank,
            Vector3::new(0.0, 0.0, -sh * t.shank.com_fraction),
            Axis::Z,
        );
        self.chain(
            &n("shank"),
            Vector3::new(0.0, 0.0, -sh),
            &[
                dof(&n("ankle_flexion"), [0.0, -1.0, 0.0], -50.0, 20.0, 120.0),
                dof(&n("ankle_inversion"), [-s, 0.0, 0.0], -15.0, 35.0, 40.0),
            ],
            &n("foot"),
        );
        let heel_x = -0.2 * ft;
        self.link_segment(
            &n("foot"),
            &t.foot,
            Vector3::new(heel_x + ft * t.foot.com_fraction, 0.0, -0.5 * ankle_height),
            Axis::X,
        );
        for (name, x) in [("sole", 0.0), ("heel", heel_x), ("toe", heel_x + ft)] {
            self.frame(
                &n("foot"),
                &n(name),
                Vector3::new(x, 0.0, -ankle_height),
                Matrix3::identity(),
            );
        }
    }

    /// Revolute joints at `origin` in `parent`, chained through massless links, ending in `child`.
    fn chain(&mut self, parent: &str, origin: Vector3<f64>, dofs: &[Dof], child: &str) {
        let mass_scale = self.p.mass_kg / 75.0;
        let mut from = parent.to_owned();
        for (i, d) in dofs.iter().enumerate() {
            let to = if i + 1 == dofs.len() {
                child.to_owned()
            } else {
                format!("{}_link", d.name)
            };
            if i + 1 != dofs.len() {
                self.link_massless(&to);
            }
            let o = if i == 0 { origin } else { Vector3::zeros() };
            let _ = writeln!(
                self.out,
                "  <joint name=\"{}\" type=\"revolute\">\n    <parent link=\"{from}\"/>\n    <child link=\"{to}\"/>\n    <origin xyz=\"{}\" rpy=\"0 0 0\"/>\n    <axis xyz=\"{}\"/>\n    <limit lower=\"{:.6}\" upper=\"{:.6}\" effort=\"{:.3}\" velocity=\"5.0\"/>\n  </joint>",
                d.name,
                v3(&o),
                v3(&d.axis),
                d.lower_deg.to_radians(),
                d.upper_deg.to_radians(),
                d.effort_nm_75kg * mass_scale,
            );
            from = to;
        }
    }

    fn link_massless(&mut self, name: &str) {
        let _ = writeln!(self.out, "  <link name=\"{name}\"/>");
    }

    /// A link carrying a de Leva segment; `long` is the segment's longitudinal axis.
    fn link_segment(&mut self, name: &str, s: &Segment, com: Vector3<f64>, long: Axis) {
        let mass = s.mass_fraction * self.p.mass_kg;
        let l = self.len(s);
        let i = |r: f64| mass * (r * l) * (r * l);
        let (ixx, iyy, izz) = match long {
            Axis::Z => (i(s.r_sagittal), i(s.r_transverse), i(s.r_longitudinal)),
            Axis::X => (i(s.r_longitudinal), i(s.r_transverse), i(s.r_sagittal)),
        };
        let _ = writeln!(
            self.out,
            "  <link name=\"{name}\">\n    <inertial>\n      <origin xyz=\"{}\" rpy=\"0 0 0\"/>\n      <mass value=\"{mass:.6}\"/>\n      <inertia ixx=\"{ixx:.8}\" ixy=\"0\" ixz=\"0\" iyy=\"{iyy:.8}\" iyz=\"0\" izz=\"{izz:.8}\"/>\n    </inertial>\n  </link>",
            v3(&com)
        );
    }

    /// A massless frame link fixed to `parent`.
    fn frame(&mut self, parent: &str, name: &str, origin: Vector3<f64>, rotation: Matrix3<f64>) {
        let (r, p, y) = Rotation3::from_matrix_unchecked(rotation).euler_angles();
        self.link_massless(name);
        let _ = writeln!(
            self.out,
            "  <joint name=\"{name}_joint\" type=\"fixed\">\n    <parent link=\"{parent}\"/>\n    <child link=\"{name}\"/>\n    <origin xyz=\"{}\" rpy=\"{}\"/>\n  </joint>",
            v3(&origin),
            v3(&Vector3::new(r, p, y))
        );
    }
}

#[derive(Clone, Copy)]
enum Axis {
    X,
    Z,
}

#[derive(Clone, Copy)]
enum Side {
    Left,
    Right,
}

impl Side {
    fn sign(self) -> f64 {
        match self {
            Side::Left => 1.0,
            Side::Right => -1.0,
        }
    }
    fn prefix(self) -> &'static str {
        match self {
            Side::Left => "l",
            Side::Right => "r",
        }
    }
}

fn v3(v: &Vector3<f64>) -> String {
    let f = |x: f64| {
        let s = format!("{x:.6}");
        if s == "-0.000000" {
            "0.000000".to_owned()
        } else {
            s
        }
    };
    format!("{} {} {}", f(v.x), f(v.y), f(v.z))
}
