//! Task macros → row blocks of one keyframe. Each block says whether the paper's Algorithm 1 may turn
//! it into a constancy when the same task stands in the parent keyframe (`chained`): relations that
//! persist physically (a grasp, feet or a cane tip on the floor, an object resting on the table) are
//! chained; ones that merely hold at that instant (balance, pouring, clearances) are not.
//!
//! A chained block may have an unbounded interval: it then constrains nothing by itself, but
//! repeated along a chain it becomes "this quantity does not change" (the feet stay where they are).

use std::f64::consts::FRAC_1_SQRT_2;

use assist_tcc::graph::KeyframeId;
use assist_tcc::rows::{RowBlock, RowKind};
use assist_tcc::scene::{Body, Site};
use nalgebra::Vector3;

use crate::error::ScenarioError;
pub use crate::sites::Sites;
use crate::spec::{Grip, TaskSpec};

/// Tolerance of length rows at convergence, m.
pub const LENGTH_TOLERANCE_M: f64 = 1e-3;
/// Tolerance of cosine rows at convergence: about 0.25° at 90° (dimensionless).
pub const COSINE_TOLERANCE: f64 = 0.0044;
/// Tolerance of rotation-vector rows, rad (0.5°).
pub const ROTATION_TOLERANCE_RAD: f64 = 0.5 * std::f64::consts::PI / 180.0;
/// Half size of the support box the centre of pressure must stay in (x, y), m.
pub const SUPPORT_HALF_M: [f64; 2] = [0.06, 0.08];
/// Margin between an object's centre and the table edge, m.
pub const TABLE_EDGE_MARGIN_M: f64 = 0.08;

/// One expanded block with its Algorithm 1 metadata.
#[derive(Debug, Clone)]
pub struct Task {
    /// The rows (at the keyframe it was expanded for; `other` is None).
    pub block: RowBlock,
    /// Whether Algorithm 1 may chain it.
    pub chained: bool,
    /// Objects the task relates (a chain across an intervention edge of one of them is not made).
    pub objects: Vec<usize>,
    /// Whether a human site is involved.
    pub human: bool,
}

/// Collects the blocks of one keyframe's tasks.
pub(crate) struct Out<'a> {
    pub(crate) kf: KeyframeId,
    pub(crate) name: &'a str,
    pub(crate) tasks: Vec<Task>,
}

impl Out<'_> {
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn push(
        &mut self,
        label: &str,
        kind: RowKind,
        lo: Vec<f64>,
        hi: Vec<f64>,
        tolerance: f64,
        chained: bool,
        objects: Vec<usize>,
    ) -> Result<(), ScenarioError> {
        let name = format!("{}:{label}", self.name);
        for (l, h) in lo.iter().zip(&hi) {
            if l.is_nan() || h.is_nan() || l > h {
                return Err(ScenarioError::InfeasibleInterval {
                    task: name,
                    lo: *l,
                    hi: *h,
                });
            }
        }
        let human = kind.sites().iter().any(|s| s.body() == Some(Body::Human))
            || matches!(
                kind,
                RowKind::Joint {
                    body: Body::Human,
                    ..
                }
            );
        self.tasks.push(Task {
            block: RowBlock {
                name,
                kind,
                keyframe: self.kf,
                other: None,
                lo,
                hi,
                weight: 1.0,
                tolerance,
            },
            chained,
            objects,
            human,
        });
        Ok(())
    }
}

impl Out<'_> {
    /// A chained row with an unbounded interval: constrains nothing by itself, and along a chain
    /// (Algorithm 1) makes the quantity constant.
    fn anchor(&mut self, label: &str, kind: RowKind, tolerance: f64) -> Result<(), ScenarioError> {
        let d = kind.dims();
        self.push(label, kind, vec![-INF; d], vec![INF; d], tolerance, true, vec![])
    }

    /// Rows equal to `value` (every dimension).
    fn equal(
        &mut self,
        label: &str,
        kind: RowKind,
        value: f64,
        tolerance: f64,
        chained: bool,
        objects: Vec<usize>,
    ) -> Result<(), ScenarioError> {
        let d = kind.dims();
        self.push(
            label,
            kind,
            vec![value; d],
            vec![value; d],
            tolerance,
            chained,
            objects,
        )
    }
}

pub(crate) fn position(a: Site, b: Site, frame: Site, axes: [bool; 3]) -> RowKind {
    RowKind::Position { a, b, frame, axes }
}

pub(crate) fn cosine(a: Site, axis_a: Vector3<f64>, b: Site, axis_b: Vector3<f64>) -> RowKind {
    RowKind::AxisCosine { a, axis_a, b, axis_b }
}

pub(crate) const XYZ: [bool; 3] = [true, true, true];
const XY: [bool; 3] = [true, true, false];
const X: [bool; 3] = [true, false, false];
const Z: [bool; 3] = [false, false, true];
const INF: f64 = f64::INFINITY;

fn joint_id(sites: &Sites, joint: &str, ctx: &str) -> Result<usize, ScenarioError> {
    sites
        .scene
        .subject
        .model
        .joint_id(joint)
        .map_err(|_| ScenarioError::UnknownName {
            what: "joint",
            name: joint.to_owned(),
            context: ctx.to_owned(),
        })
}

/// Expands the tasks of keyframe `kf` (named `kf_name`) into blocks.
pub fn expand(
    sites: &Sites,
    kf: KeyframeId,
    kf_name: &str,
    specs: &[TaskSpec],
) -> Result<Vec<Task>, ScenarioError> {
    let mut out = Out {
        kf,
        name: kf_name,
        tasks: Vec::new(),
    };
    let floor = sites.scene.table.floor_z_m;
    let (ex, ey, ez) = (Vector3::x(), Vector3::y(), Vector3::z());
    for spec in specs {
        let ctx = format!("keyframe \"{kf_name}\", task {spec:?}");
        match spec {
            TaskSpec::Stand => {
                for side in ["l", "r"] {
                    let sole = sites.human(&format!("{side}_sole"), &ctx)?;
                    let w = Site::World;
                    out.equal(
                        &format!("{side}_sole_floor"),
                        position(sole, w, w, Z),
                        floor,
                        LENGTH_TOLERANCE_M,
                        true,
                        vec![],
                    )?;
                    out.anchor(
                        &format!("{side}_sole_xy"),
                        position(sole, w, w, XY),
                        LENGTH_TOLERANCE_M,
                    )?;
                    out.equal(
                        &format!("{side}_sole_flat_x"),
                        cosine(sole, ez, w, ex),
                        0.0,
                        COSINE_TOLERANCE,
                        true,
                        vec![],
                    )?;
                    out.equal(
                        &format!("{side}_sole_flat_y"),
                        cosine(sole, ez, w, ey),
                        0.0,
                        COSINE_TOLERANCE,
                        true,
                        vec![],
                    )?;
                    out.anchor(
                        &format!("{side}_sole_heading"),
                        cosine(sole, ex, w, ey),
                        COSINE_TOLERANCE,
                    )?;
                }
            }
            TaskSpec::Seat => {
                let h = sites.seat_height_m.ok_or_else(|| ScenarioError::Invalid {
                    context: ctx.clone(),
                    problem: "the task needs a wheelchair, but the subject profile has none".into(),
                })?;
                let seat = sites.human("seat_contact", &ctx)?;
                let pelvis = sites.human("pelvis", &ctx)?;
                let w = Site::World;
                let z = floor + h;
                out.equal(
                    "seat_height",
                    position(seat, w, w, Z),
                    z,
                    LENGTH_TOLERANCE_M,
                    true,
                    vec![],
                )?;
                out.anchor("seat_xy", position(seat, w, w, XY), LENGTH_TOLERANCE_M)?;
                out.anchor("seat_heading", cosine(pelvis, ex, w, ey), COSINE_TOLERANCE)?;
                out.equal(
                    "seat_level_x",
                    cosine(pelvis, ey, w, ez),
                    0.0,
                    COSINE_TOLERANCE,
                    true,
                    vec![],
                )?;
                // The pelvis sits on the seat: its pitch stays what it was (chained).
                out.anchor("seat_pitch", cosine(pelvis, ez, w, ex), COSINE_TOLERANCE)?;
            }
            TaskSpec::Cane => {
                let (tip, _) = sites.cane_tip(&ctx)?;
                let Site::Frame { body, frame, .. } = tip else {
                    unreachable!()
                };
                let grip = Site::frame(body, frame);
                let w = Site::World;
                out.equal(
                    "cane_tip_floor",
                    position(tip, w, w, Z),
                    floor,
                    LENGTH_TOLERANCE_M,
                    true,
                    vec![],
                )?;
                out.anchor("cane_tip_xy", position(tip, w, w, XY), LENGTH_TOLERANCE_M)?;
                let cos15 = 15f64.to_radians().cos();
                let hand = sites.cane.map(|c| c.0).expect("cane_tip checked the cane");
                let up = -Sites::cane_shaft(hand);
                out.push(
                    "cane_upright",
                    cosine(grip, up, w, ez),
                    vec![cos15],
                    vec![1.0],
                    COSINE_TOLERANCE,
                    false,
                    vec![],
                )?;
            }
            TaskSpec::Balance => {
                let (cane_tip, force) = match sites.cane {
                    Some(_) => sites.cane_tip(&ctx)?,
                    None => (Site::World, 0.0),
                };
                let feet = [sites.human("l_sole", &ctx)?, sites.human("r_sole", &ctx)?];
                let [hx, hy] = SUPPORT_HALF_M;
                let kind = RowKind::Balance {
                    cane_tip,
                    feet,
                    cane_force_n: force,
                };
                out.push(
                    "balance",
                    kind,
                    vec![-hx, -hy],
                    vec![hx, hy],
                    LENGTH_TOLERANCE_M,
                    false,
                    vec![],
                )?;
            }
            TaskSpec::Grasp { hand, object, grip } => {
                let o = sites.object(object, &ctx)?;
                let p = hand.prefix();
                let (hand_site, obj_site) = match grip {
                    Grip::Power => {
                        let obj = sites
                            .object_frame(o, "grasp", &ctx)
                            .or_else(|_| sites.object_frame(o, "power_grasp", &ctx))?;
                        (sites.human(&format!("{p}_power_grasp"), &ctx)?, obj)
                    }
                    Grip::Pinch => (
                        sites.human(&format!("{p}_pinch_grasp"), &ctx)?,
                        sites.object_frame(o, "handle", &ctx)?,
                    ),
                };
                let label = format!("grasp_{p}_{object}");
                // Along the object's axis the grip may sit ±2 cm; across it, exactly on the axis.
                out.push(
                    &format!("{label}_position"),
                    position(hand_site, obj_site, obj_site, XYZ),
                    vec![0.0, 0.0, -0.02],
                    vec![0.0, 0.0, 0.02],
                    LENGTH_TOLERANCE_M,
                    true,
                    vec![o],
                )?;
                out.equal(
                    &format!("{label}_axis_x"),
                    cosine(hand_site, ez, obj_site, ex),
                    0.0,
                    COSINE_TOLERANCE,
                    true,
                    vec![o],
                )?;
                out.equal(
                    &format!("{label}_axis_y"),
                    cosine(hand_site, ez, obj_site, ey),
                    0.0,
                    COSINE_TOLERANCE,
                    true,
                    vec![o],
                )?;
                out.push(
                    &format!("{label}_axis_up"),
                    cosine(hand_site, ez, obj_site, ez),
                    vec![0.5],
                    vec![1.0],
                    COSINE_TOLERANCE,
                    true,
                    vec![o],
                )?;
                let has_handle = sites.object_frame(o, "handle", &ctx).is_ok();
                match grip {
                    // The handle away from the palm, so that the other hand can take it.
                    Grip::Power if has_handle => out.push(
                        &format!("{label}_handle_free"),
                        cosine(hand_site, ex, obj_site, ex),
                        vec![0.3],
                        vec![1.0],
                        COSINE_TOLERANCE,
                        true,
                        vec![o],
                    )?,
                    // The hand comes to the handle from outside.
                    Grip::Pinch => out.push(
                        &format!("{label}_from_outside"),
                        cosine(hand_site, ex, obj_site, ex),
                        vec![-1.0],
                        vec![-0.3],
                        COSINE_TOLERANCE,
                        true,
                        vec![o],
                    )?,
                    Grip::Power => {}
                }
            }
            TaskSpec::OnTable { object } => {
                let o = sites.object(object, &ctx)?;
                let root = sites.object_frame(o, "", &ctx)?;
                let w = Site::World;
                let t = sites.scene.table;
                let (mx, my) = (t.half_x_m - TABLE_EDGE_MARGIN_M, t.half_y_m - TABLE_EDGE_MARGIN_M);
                out.equal(
                    &format!("{object}_on_table"),
                    position(root, w, w, Z),
                    0.0,
                    LENGTH_TOLERANCE_M,
                    true,
                    vec![o],
                )?;
                out.equal(
                    &format!("{object}_upright_x"),
                    cosine(root, ez, w, ex),
                    0.0,
                    COSINE_TOLERANCE,
                    true,
                    vec![o],
                )?;
                out.equal(
                    &format!("{object}_upright_y"),
                    cosine(root, ez, w, ey),
                    0.0,
                    COSINE_TOLERANCE,
                    true,
                    vec![o],
                )?;
                out.push(
                    &format!("{object}_inside_table"),
                    position(root, w, w, XY),
                    vec![-mx, -my],
                    vec![mx, my],
                    LENGTH_TOLERANCE_M,
                    true,
                    vec![o],
                )?;
            }
            TaskSpec::Pour { object, into } => {
                let (a, b) = (sites.object(object, &ctx)?, sites.object(into, &ctx)?);
                let spout = sites.object_frame(a, "spout", &ctx)?;
                let rim = sites.object_frame(b, "rim", &ctx)?;
                let root = sites.object_frame(a, "", &ctx)?;
                let w = Site::World;
                out.push(
                    &format!("pour_{object}_over_{into}"),
                    position(spout, rim, w, XY),
                    vec![-0.015; 2],
                    vec![0.015; 2],
                    LENGTH_TOLERANCE_M,
                    false,
                    vec![a, b],
                )?;
                out.push(
                    &format!("pour_{object}_height"),
                    position(spout, rim, w, Z),
                    vec![0.03],
                    vec![0.10],
                    LENGTH_TOLERANCE_M,
                    false,
                    vec![a, b],
                )?;
                out.push(
                    &format!("pour_{object}_tilt"),
                    cosine(root, ez, w, ez),
                    vec![-FRAC_1_SQRT_2],
                    vec![0.0],
                    COSINE_TOLERANCE,
                    false,
                    vec![a],
                )?;
            }
            TaskSpec::Lift { object, min_m } => {
                let o = sites.object(object, &ctx)?;
                let root = sites.object_frame(o, "", &ctx)?;
                out.push(
                    &format!("{object}_lifted"),
                    position(root, Site::World, Site::World, Z),
                    vec![*min_m],
                    vec![INF],
                    LENGTH_TOLERANCE_M,
                    false,
                    vec![o],
                )?;
            }
            TaskSpec::Apart { a, b, min_m } => {
                let (ia, ib) = (sites.object(a, &ctx)?, sites.object(b, &ctx)?);
                let kind = RowKind::Distance {
                    a: sites.object_frame(ia, "", &ctx)?,
                    b: sites.object_frame(ib, "", &ctx)?,
                };
                out.push(
                    &format!("{a}_apart_from_{b}"),
                    kind,
                    vec![*min_m],
                    vec![INF],
                    LENGTH_TOLERANCE_M,
                    false,
                    vec![ia, ib],
                )?;
            }
            TaskSpec::KeepOut { frames, margin_m } => {
                let edge = -sites.scene.table.half_x_m - margin_m;
                for f in frames {
                    let s = sites.human(f, &ctx)?;
                    out.push(
                        &format!("{f}_behind_table_edge"),
                        position(s, Site::World, Site::World, X),
                        vec![-INF],
                        vec![edge],
                        LENGTH_TOLERANCE_M,
                        false,
                        vec![],
                    )?;
                }
            }
            TaskSpec::Clear {
                frames,
                objects,
                min_m,
            } => {
                for f in frames {
                    let s = sites.human(f, &ctx)?;
                    for name in objects {
                        let o = sites.object(name, &ctx)?;
                        let centre = sites
                            .object_frame(o, "grasp", &ctx)
                            .or_else(|_| sites.object_frame(o, "power_grasp", &ctx))?;
                        let kind = RowKind::Distance { a: s, b: centre };
                        out.push(
                            &format!("{f}_clear_of_{name}"),
                            kind,
                            vec![*min_m],
                            vec![INF],
                            LENGTH_TOLERANCE_M,
                            false,
                            vec![o],
                        )?;
                    }
                }
            }
            TaskSpec::HoldJoints { joints } => {
                for joint in joints {
                    let j = joint_id(sites, joint, &ctx)?;
                    let kind = RowKind::Joint {
                        body: Body::Human,
                        joint: j,
                    };
                    out.anchor(&format!("{joint}_held"), kind, ROTATION_TOLERANCE_RAD)?;
                }
            }
            TaskSpec::Joint {
                joint,
                lo_deg,
                hi_deg,
            } => {
                let j = joint_id(sites, joint, &ctx)?;
                let kind = RowKind::Joint {
                    body: Body::Human,
                    joint: j,
                };
                out.push(
                    &format!("{joint}_range"),
                    kind,
                    vec![lo_deg.to_radians()],
                    vec![hi_deg.to_radians()],
                    ROTATION_TOLERANCE_RAD,
                    false,
                    vec![],
                )?;
            }
        }
    }
    Ok(out.tasks)
}
