//! Task macros → row blocks of one keyframe. Each block says whether the paper's Algorithm 1 may turn
//! it into a constancy when the same task stands in the parent keyframe (`chained`), by one rule
//! ([`chaining`]): every task is, except the relations that merely hold at an instant (balance,
//! pouring, clearances, …), listed there with their reasons.
//!
//! A chained block may have an unbounded interval: it then constrains nothing by itself, but
//! repeated along a chain it becomes "this quantity does not change" (the feet stay where they are).

use assist_tcc::graph::KeyframeId;
use assist_tcc::rows::{RowBlock, RowKind};
use assist_tcc::site::Site;
use assist_world::Body;
use nalgebra::Vector3;

use crate::error::ScenarioError;
pub use crate::sites::Sites;
use crate::spec::TaskSpec;

mod body;
pub mod chaining;
mod objects;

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
    /// How much Algorithm 1's constancy of it lets each row change between the keyframe and its
    /// parent (the rows' unit; the scenario's `shift_m`, `slip_m`); 0: not at all (the paper's
    /// equality, and the parent's copy of the task is dropped as implied).
    pub constancy_bound: f64,
    /// Objects the task relates (a chain across an intervention edge of one of them is not made).
    pub objects: Vec<usize>,
    /// Whether a human site is involved.
    pub human: bool,
}

/// Collects the blocks of one keyframe's tasks.
pub(crate) struct Out<'a> {
    pub(crate) kf: KeyframeId,
    /// The kind of the task being expanded (its `task = "…"`: [`chaining`] decides by it).
    pub(crate) task: &'static str,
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
        objects: Vec<usize>,
    ) -> Result<(), ScenarioError> {
        let name = format!("{}:{label}", self.name);
        let chained = chaining::chained(self.task, label);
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
            constancy_bound: 0.0,
            objects,
            human,
        });
        Ok(())
    }

    /// The last pushed task's constancy may change by up to `bound` per edge (see
    /// [`Task::constancy_bound`]).
    pub(crate) fn bound_last(&mut self, bound: f64) {
        if let Some(t) = self.tasks.last_mut() {
            t.constancy_bound = bound;
        }
    }
}

impl Out<'_> {
    /// A chained row with an unbounded interval: constrains nothing by itself, and along a chain
    /// (Algorithm 1) makes the quantity constant.
    fn anchor(&mut self, label: &str, kind: RowKind, tolerance: f64) -> Result<(), ScenarioError> {
        let d = kind.dims();
        self.push(label, kind, vec![-INF; d], vec![INF; d], tolerance, vec![])
    }

    /// Rows equal to `value` (every dimension).
    fn equal(
        &mut self,
        label: &str,
        kind: RowKind,
        value: f64,
        tolerance: f64,
        objects: Vec<usize>,
    ) -> Result<(), ScenarioError> {
        let d = kind.dims();
        self.push(label, kind, vec![value; d], vec![value; d], tolerance, objects)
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
        .world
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
/// A bounded constancy's bound `value` (named `what`), checked: finite and ≥ 0.
fn bound(value: f64, what: &str, ctx: &str) -> Result<f64, ScenarioError> {
    if value.is_finite() && value >= 0.0 {
        Ok(value)
    } else {
        Err(ScenarioError::Invalid {
            context: ctx.to_owned(),
            problem: format!("{what} {value} is not a finite length ≥ 0"),
        })
    }
}

pub fn expand(
    sites: &Sites,
    kf: KeyframeId,
    kf_name: &str,
    specs: &[TaskSpec],
) -> Result<Vec<Task>, ScenarioError> {
    let mut out = Out {
        kf,
        task: "",
        name: kf_name,
        tasks: Vec::new(),
    };
    for spec in specs {
        out.task = spec.kind();
        let ctx = format!("keyframe \"{kf_name}\", task {spec:?}");
        match spec {
            TaskSpec::Stand { shift_m } => {
                body::stand(&mut out, sites, &ctx, bound(*shift_m, "shift_m", &ctx)?)?
            }
            TaskSpec::Seat => body::seat(&mut out, sites, &ctx)?,
            TaskSpec::Cane => body::cane(&mut out, sites, &ctx)?,
            TaskSpec::Balance => body::balance(&mut out, sites, &ctx)?,
            TaskSpec::Grasp {
                hand,
                object,
                grip,
                slip_m,
            } => {
                let slip_m = bound(*slip_m, "slip_m", &ctx)?;
                objects::grasp(&mut out, sites, &ctx, *hand, object, *grip, slip_m)?
            }
            TaskSpec::OnTable { object } => objects::on_table(&mut out, sites, &ctx, object)?,
            TaskSpec::Pour { object, into } => objects::pour(&mut out, sites, &ctx, object, into)?,
            TaskSpec::Lift { object, min_m } => objects::lift(&mut out, sites, &ctx, object, *min_m)?,
            TaskSpec::Apart { a, b, min_m } => objects::apart(&mut out, sites, &ctx, a, b, *min_m)?,
            TaskSpec::KeepOut { frames, margin_m } => {
                body::keep_out(&mut out, sites, &ctx, frames, *margin_m)?
            }
            TaskSpec::Clear {
                frames,
                objects,
                min_m,
            } => objects::clear(&mut out, sites, &ctx, frames, objects, *min_m)?,
            TaskSpec::HoldJoints { joints } => body::hold_joints(&mut out, sites, &ctx, joints)?,
            TaskSpec::Joint {
                joint,
                lo_deg,
                hi_deg,
            } => body::joint(&mut out, sites, &ctx, joint, *lo_deg, *hi_deg)?,
        }
    }
    Ok(out.tasks)
}
