//! Constraint rows: task coordinates `y = g(x_k)` of one keyframe and their Jacobians, written as
//! coefficients on the twists `[v; ω]` (world axes) of the sites involved; constancy rows are the same
//! coordinates at two keyframes, `g(x_i) − g(x_j)`.
//!
//! Every kind keeps minimal coordinates: a position is 1–3 components in a chosen frame, an axis
//! relation is one cosine, a distance is one scalar.

use nalgebra::{Matrix3, Vector3};

use crate::graph::KeyframeId;
use crate::kinematics::KinematicsCache;
use crate::site::Site;
use crate::state::KeyframeState;
use assist_world::{Body, World};

/// What a row block measures (at one keyframe).
#[derive(Debug, Clone, PartialEq)]
pub enum RowKind {
    /// `y = R_frameᵀ (p_a − p_b)`, the selected axes (m).
    Position {
        /// Measured point.
        a: Site,
        /// Reference point.
        b: Site,
        /// Frame whose axes express the difference.
        frame: Site,
        /// Which of x, y, z.
        axes: [bool; 3],
    },
    /// `y = (R_a u_a) · (R_b u_b)`, the cosine of the angle between two axes (unit vectors in the sites'
    /// frames; `b = World` for a fixed direction).
    AxisCosine {
        /// First site.
        a: Site,
        /// Axis in a's frame.
        axis_a: Vector3<f64>,
        /// Second site.
        b: Site,
        /// Axis in b's frame.
        axis_b: Vector3<f64>,
    },
    /// Azimuth of an axis of a in b's frame, `y = atan2(u_y, u_x)` with `u = R_bᵀ R_a axis_a` (rad,
    /// in (−π, π]; together with [`RowKind::AxisCosine`] against b's z, the axis's polar angles).
    /// Undefined where the axis is along b's z. Intervals and constancies must not straddle ±π.
    AxisAzimuth {
        /// Site whose axis is measured.
        a: Site,
        /// Axis in a's frame.
        axis_a: Vector3<f64>,
        /// Reference site (`World` for the table frame).
        b: Site,
    },
    /// `y = |p_a − p_b|` (m).
    Distance {
        /// First point.
        a: Site,
        /// Second point.
        b: Site,
    },
    /// `y = q_joint` of a body (rad or m).
    Joint {
        /// Human or robot.
        body: Body,
        /// Joint index.
        joint: usize,
    },
    /// Static balance: the feet's centre of pressure when the cane carries `cane_force_n`,
    /// `(W·c − F·p_tip)/(W − F) − (p_left + p_right)/2`, x and y in world axes (m).
    Balance {
        /// Cane tip (ignored when the force is 0).
        cane_tip: Site,
        /// Left and right sole.
        feet: [Site; 2],
        /// Upward force through the cane, N.
        cane_force_n: f64,
    },
    /// Constancy of the orientation of a relative to b between two keyframes:
    /// `vee(asym(R_rel,i R_rel,jᵀ))` with `R_rel = R_bᵀ R_a` (≈ the rotation vector, rad). Only as
    /// a constancy block.
    RelativeRotation {
        /// Rotating site.
        a: Site,
        /// Reference site.
        b: Site,
    },
}

impl RowKind {
    /// Number of scalar rows.
    pub fn dims(&self) -> usize {
        match self {
            RowKind::Position { axes, .. } => axes.iter().filter(|&&a| a).count(),
            RowKind::AxisCosine { .. }
            | RowKind::AxisAzimuth { .. }
            | RowKind::Distance { .. }
            | RowKind::Joint { .. } => 1,
            RowKind::Balance { .. } => 2,
            RowKind::RelativeRotation { .. } => 3,
        }
    }

    /// The sites the kind depends on.
    pub fn sites(&self) -> Vec<Site> {
        match self {
            RowKind::Position { a, b, frame, .. } => vec![*a, *b, *frame],
            RowKind::AxisCosine { a, b, .. }
            | RowKind::AxisAzimuth { a, b, .. }
            | RowKind::Distance { a, b }
            | RowKind::RelativeRotation { a, b } => {
                vec![*a, *b]
            }
            RowKind::Joint { .. } => vec![],
            RowKind::Balance { cane_tip, feet, .. } => vec![Site::HumanCom, *cane_tip, feet[0], feet[1]],
        }
    }
}

/// A block of rows with an interval per row.
#[derive(Debug, Clone, PartialEq)]
pub struct RowBlock {
    /// Human-readable name (scenario task name and keyframe).
    pub name: String,
    /// What is measured.
    pub kind: RowKind,
    /// Keyframe i.
    pub keyframe: KeyframeId,
    /// For a constancy block, keyframe j: the rows are `g(x_i) − g(x_j)`.
    pub other: Option<KeyframeId>,
    /// Lower bound per row.
    pub lo: Vec<f64>,
    /// Upper bound per row.
    pub hi: Vec<f64>,
    /// Row weight (W_r for active rows).
    pub weight: f64,
    /// Tolerance per row at convergence (1 mm for lengths, the cosine of 0.5° for angles, ...).
    pub tolerance: f64,
}

/// One Jacobian term of a block: `dy[r] += coef[r] · twist(site at keyframe)` for r < dims.
#[derive(Debug, Clone, Copy)]
pub struct Term {
    /// Keyframe of the site.
    pub keyframe: KeyframeId,
    /// The site.
    pub site: Site,
    /// Coefficient rows on `[v; ω]`.
    pub coef: [[f64; 6]; 3],
}

/// A joint term: `dy[r] += coef[r] · dq_joint`.
#[derive(Debug, Clone, Copy)]
pub struct JointTerm {
    /// Keyframe.
    pub keyframe: KeyframeId,
    /// Body.
    pub body: Body,
    /// Joint.
    pub joint: usize,
    /// Coefficient per row.
    pub coef: [f64; 3],
}

/// Value and Jacobian terms of a block (fixed capacity: no allocation).
#[derive(Debug, Clone)]
pub struct BlockValue {
    /// Values, `dims` used.
    pub y: [f64; 3],
    /// Terms, `n_terms` used.
    pub terms: [Option<Term>; 8],
    /// Joint terms (two for a joint constancy).
    pub joints: [Option<JointTerm>; 2],
}

impl BlockValue {
    fn new() -> Self {
        Self {
            y: [0.0; 3],
            terms: [None; 8],
            joints: [None; 2],
        }
    }

    fn push(&mut self, keyframe: KeyframeId, site: Site, coef: [[f64; 6]; 3]) {
        if site == Site::World {
            return;
        }
        let slot = self
            .terms
            .iter_mut()
            .find(|t| t.is_none())
            .expect("at most 8 terms per block");
        *slot = Some(Term { keyframe, site, coef });
    }
}

fn lin(rows: &[Vector3<f64>]) -> [[f64; 6]; 3] {
    let mut c = [[0.0; 6]; 3];
    for (r, v) in rows.iter().enumerate() {
        c[r][..3].copy_from_slice(v.as_slice());
    }
    c
}

fn ang(rows: &[Vector3<f64>]) -> [[f64; 6]; 3] {
    let mut c = [[0.0; 6]; 3];
    for (r, v) in rows.iter().enumerate() {
        c[r][3..].copy_from_slice(v.as_slice());
    }
    c
}

fn scaled(c: [[f64; 6]; 3], s: f64) -> [[f64; 6]; 3] {
    c.map(|row| row.map(|v| v * s))
}

/// `vee(asym(M)) = ½ (M₃₂ − M₂₃, M₁₃ − M₃₁, M₂₁ − M₁₂)`.
fn vee_asym(m: &Matrix3<f64>) -> Vector3<f64> {
    0.5 * Vector3::new(
        m[(2, 1)] - m[(1, 2)],
        m[(0, 2)] - m[(2, 0)],
        m[(1, 0)] - m[(0, 1)],
    )
}

/// Evaluates the kind at keyframe `kf` (sign +1) or as the subtracted side of a constancy (sign −1),
/// accumulating into `out`.
fn evaluate_kind(
    kind: &RowKind,
    world: &World,
    kin: &KinematicsCache,
    states: &[KeyframeState],
    kf: KeyframeId,
    sign: f64,
    out: &mut BlockValue,
) {
    let at = At { world, kin, kf, sign };
    match kind {
        RowKind::Position { a, b, frame, axes } => at.position(a, b, frame, axes, out),
        RowKind::AxisCosine { a, axis_a, b, axis_b } => at.axis_cosine(a, axis_a, b, axis_b, out),
        RowKind::AxisAzimuth { a, axis_a, b } => at.axis_azimuth(a, axis_a, b, out),
        RowKind::Distance { a, b } => at.distance(a, b, out),
        RowKind::Joint { body, joint } => {
            out.y[0] += sign * KinematicsCache::joint_value(states, kf, *body, *joint);
            let term = JointTerm {
                keyframe: kf,
                body: *body,
                joint: *joint,
                coef: [sign, 0.0, 0.0],
            };
            let slot = out
                .joints
                .iter_mut()
                .find(|t| t.is_none())
                .expect("at most two joint terms");
            *slot = Some(term);
        }
        RowKind::Balance {
            cane_tip,
            feet,
            cane_force_n,
        } => at.balance(cane_tip, feet, *cane_force_n, out),
        RowKind::RelativeRotation { .. } => unreachable!("evaluated as a pair in evaluate_block"),
    }
}

/// One side of a block's evaluation: keyframe `kf` of `world`, entering with `sign`.
struct At<'a> {
    world: &'a World,
    kin: &'a KinematicsCache,
    kf: KeyframeId,
    sign: f64,
}

impl At<'_> {
    fn pose(&self, s: &Site) -> (Vector3<f64>, Matrix3<f64>) {
        self.kin.site_pose(self.world, self.kf, s)
    }

    /// `R_frameᵀ (p_a − p_b)` on the chosen axes.
    fn position(&self, a: &Site, b: &Site, frame: &Site, axes: &[bool; 3], out: &mut BlockValue) {
        let (kf, sign) = (self.kf, self.sign);
        let ((pa, _), (pb, _), (_, rf)) = (self.pose(a), self.pose(b), self.pose(frame));
        let d = pa - pb;
        let y = rf.transpose() * d;
        let rt = rf.transpose();
        let dc = rt * d.cross_matrix();
        let mut r = 0;
        let (mut ca, mut cf) = ([Vector3::zeros(); 3], [Vector3::zeros(); 3]);
        for axis in 0..3 {
            if axes[axis] {
                out.y[r] += sign * y[axis];
                ca[r] = rt.row(axis).transpose();
                cf[r] = dc.row(axis).transpose();
                r += 1;
            }
        }
        out.push(kf, *a, scaled(lin(&ca[..r]), sign));
        out.push(kf, *b, scaled(lin(&ca[..r]), -sign));
        out.push(kf, *frame, scaled(ang(&cf[..r]), sign));
    }

    /// `(R_a axis_a) · (R_b axis_b)`.
    fn axis_cosine(
        &self,
        a: &Site,
        axis_a: &Vector3<f64>,
        b: &Site,
        axis_b: &Vector3<f64>,
        out: &mut BlockValue,
    ) {
        let (kf, sign) = (self.kf, self.sign);
        let ((_, ra), (_, rb)) = (self.pose(a), self.pose(b));
        let (u, v) = (ra * axis_a, rb * axis_b);
        out.y[0] += sign * u.dot(&v);
        out.push(kf, *a, scaled(ang(&[u.cross(&v)]), sign));
        out.push(kf, *b, scaled(ang(&[v.cross(&u)]), sign));
    }

    /// The azimuth of `R_a axis_a` in b's frame.
    fn axis_azimuth(&self, a: &Site, axis_a: &Vector3<f64>, b: &Site, out: &mut BlockValue) {
        let (kf, sign) = (self.kf, self.sign);
        let ((_, ra), (_, rb)) = (self.pose(a), self.pose(b));
        let w = ra * axis_a;
        let u = rb.transpose() * w;
        let r2 = (u.x * u.x + u.y * u.y).max(1e-12);
        out.y[0] += sign * u.y.atan2(u.x);
        // dφ = cᵀ du_b with c = (−u_y, u_x, 0)/r², du_b = R_bᵀ ((ω_a − ω_b) × w).
        let c = rb * Vector3::new(-u.y / r2, u.x / r2, 0.0);
        let k = w.cross(&c);
        out.push(kf, *a, scaled(ang(&[k]), sign));
        out.push(kf, *b, scaled(ang(&[k]), -sign));
    }

    /// `‖p_a − p_b‖`.
    fn distance(&self, a: &Site, b: &Site, out: &mut BlockValue) {
        let (kf, sign) = (self.kf, self.sign);
        let d = self.pose(a).0 - self.pose(b).0;
        let len = d.norm().max(1e-12);
        out.y[0] += sign * len;
        let n = d / len;
        out.push(kf, *a, scaled(lin(&[n]), sign));
        out.push(kf, *b, scaled(lin(&[n]), -sign));
    }

    /// The centre of pressure (x, y, table frame) relative to the middle of the feet, with the
    /// cane carrying `cane_force_n` of the weight.
    fn balance(&self, cane_tip: &Site, feet: &[Site; 2], cane_force_n: f64, out: &mut BlockValue) {
        let (kf, sign) = (self.kf, self.sign);
        let w = self.world.subject.model.total_mass_kg() * 9.81;
        let f = cane_force_n;
        let (c, tip, l, r) = (
            self.pose(&Site::HumanCom).0,
            self.pose(cane_tip).0,
            self.pose(&feet[0]).0,
            self.pose(&feet[1]).0,
        );
        let cop = (c * w - tip * f) / (w - f) - (l + r) * 0.5;
        out.y[0] += sign * cop.x;
        out.y[1] += sign * cop.y;
        let (ex, ey) = (Vector3::x(), Vector3::y());
        out.push(kf, Site::HumanCom, scaled(lin(&[ex, ey]), sign * w / (w - f)));
        if f != 0.0 {
            out.push(kf, *cane_tip, scaled(lin(&[ex, ey]), -sign * f / (w - f)));
        }
        out.push(kf, feet[0], scaled(lin(&[ex, ey]), -sign * 0.5));
        out.push(kf, feet[1], scaled(lin(&[ex, ey]), -sign * 0.5));
    }
}

/// Value and Jacobian terms of a block.
pub fn evaluate_block(
    block: &RowBlock,
    world: &World,
    kin: &KinematicsCache,
    states: &[KeyframeState],
) -> BlockValue {
    let mut out = BlockValue::new();
    if let RowKind::RelativeRotation { a, b } = &block.kind {
        let j = block.other.expect("a relative rotation is a constancy block");
        let i = block.keyframe;
        let (ra_i, rb_i) = (kin.site_pose(world, i, a).1, kin.site_pose(world, i, b).1);
        let (ra_j, rb_j) = (kin.site_pose(world, j, a).1, kin.site_pose(world, j, b).1);
        let (rel_i, rel_j) = (rb_i.transpose() * ra_i, rb_j.transpose() * ra_j);
        let m = rel_i * rel_j.transpose();
        let y = vee_asym(&m);
        out.y.copy_from_slice(y.as_slice());
        // dy = L(M)(ω_i − M ω_j), ω = R_bᵀ (ω_a − ω_b), L(M)_k = vee(asym(e_k^ M)).
        let mut l = Matrix3::zeros();
        for k in 0..3 {
            let mut e = Vector3::zeros();
            e[k] = 1.0;
            l.set_column(k, &vee_asym(&(e.cross_matrix() * m)));
        }
        let ci = l * rb_i.transpose();
        let cj = -(l * m * rb_j.transpose());
        let rows = |c: &Matrix3<f64>| [c.row(0).transpose(), c.row(1).transpose(), c.row(2).transpose()];
        out.push(i, *a, ang(&rows(&ci)));
        out.push(i, *b, ang(&rows(&-ci)));
        out.push(j, *a, ang(&rows(&cj)));
        out.push(j, *b, ang(&rows(&-cj)));
        return out;
    }
    evaluate_kind(&block.kind, world, kin, states, block.keyframe, 1.0, &mut out);
    if let Some(j) = block.other {
        evaluate_kind(&block.kind, world, kin, states, j, -1.0, &mut out);
    }
    out
}
