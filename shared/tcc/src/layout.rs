//! The global variable layout: which dimensions of which keyframe are unknowns, their columns, the
//! variable metric W and the selection S of the secondary step.
//!
//! Per keyframe k ≥ 1: the human joints (floating base first), the robot joints, and 6 dimensions per
//! object (`δp` in m, then `δθ` in rad, world axes; the pose is updated as `p ← p + δp`,
//! `R ← exp(δθ)·R`). Keyframe 0 is the measurement: constants. Dimensions that must not move are
//! constants too (SOLVER.md): a projected step moves every unknown coupled to a moving one.

use crate::graph::KeyframeId;
use assist_world::{Body, World};

/// What one column is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Column {
    /// Keyframe.
    pub keyframe: KeyframeId,
    /// Body.
    pub body: Body,
    /// Dimension within the body (joint index, or 0..6 for objects).
    pub dim: usize,
}

/// Which dimensions are unknowns (input of [`VariableLayout::new`]), indexed `[keyframe]`.
#[derive(Debug, Clone, PartialEq)]
pub struct UnknownMask {
    /// `[kf][joint]`: human joint is an unknown.
    pub human: Vec<Vec<bool>>,
    /// `[kf]`: every robot joint is an unknown.
    pub robot: Vec<bool>,
    /// `[kf][object]`: the object's pose is unknown.
    pub objects: Vec<Vec<bool>>,
    /// `[kf][object]`: the object's dimensions are in the selection S (an intervention).
    pub objects_selected: Vec<Vec<bool>>,
}

/// The layout: columns, metric, selection.
#[derive(Debug, Clone)]
pub struct VariableLayout {
    human: Vec<Vec<Option<usize>>>,
    robot: Vec<Vec<Option<usize>>>,
    objects: Vec<Vec<Option<usize>>>,
    /// What each column is.
    pub columns: Vec<Column>,
    /// Diagonal of the variable metric W per column (joints: 1/range; positions: 1/m; rotations).
    pub metric: Vec<f64>,
    /// Selection S of the secondary gradient per column.
    pub selected: Vec<bool>,
}

/// Metric of an object's rotation dimensions, per rad (a 0.2 m lever arm).
pub const OBJECT_ROTATION_METRIC: f64 = 0.04;

impl VariableLayout {
    /// Assigns columns keyframe by keyframe (human, robot, objects). Keyframe 0 has none.
    pub fn new(world: &World, mask: &UnknownMask) -> Self {
        let n_kf = mask.human.len();
        let mut layout = Self {
            human: vec![Vec::new(); n_kf],
            robot: vec![Vec::new(); n_kf],
            objects: vec![Vec::new(); n_kf],
            columns: Vec::new(),
            metric: Vec::new(),
            selected: Vec::new(),
        };
        let joint_metric = |m: &assist_model::Model, j: usize| {
            let joint = &m.joints[j];
            let range = joint.limits.range();
            if range.is_finite() {
                1.0 / range.max(0.1)
            } else if joint.kind == assist_model::JointKind::Prismatic {
                1.0
            } else {
                1.0 / std::f64::consts::PI
            }
        };
        for k in 0..n_kf {
            let human = &world.subject.model;
            for j in 0..human.nq() {
                let col = (k > 0 && mask.human[k][j])
                    .then(|| layout.push(k, Body::Human, j, joint_metric(human, j), true));
                layout.human[k].push(col);
            }
            for j in 0..world.robot.nq() {
                let col = (k > 0 && mask.robot[k])
                    .then(|| layout.push(k, Body::Robot, j, joint_metric(&world.robot, j), false));
                layout.robot[k].push(col);
            }
            for o in 0..world.objects.len() {
                let col = (k > 0 && mask.objects[k][o]).then(|| {
                    let first = layout.columns.len();
                    for d in 0..6 {
                        let w = if d < 3 { 1.0 } else { OBJECT_ROTATION_METRIC };
                        layout.push(k, Body::Object(o), d, w, mask.objects_selected[k][o]);
                    }
                    first
                });
                layout.objects[k].push(col);
            }
        }
        layout
    }

    fn push(&mut self, keyframe: KeyframeId, body: Body, dim: usize, metric: f64, selected: bool) -> usize {
        self.columns.push(Column { keyframe, body, dim });
        self.metric.push(metric);
        self.selected.push(selected);
        self.columns.len() - 1
    }

    /// Number of unknowns.
    pub fn n(&self) -> usize {
        self.columns.len()
    }

    /// Column of a dimension, `None` if it is a constant.
    #[inline]
    pub fn col(&self, keyframe: KeyframeId, body: Body, dim: usize) -> Option<usize> {
        match body {
            Body::Human => self.human[keyframe][dim],
            Body::Robot => self.robot[keyframe][dim],
            Body::Object(o) => self.objects[keyframe][o].map(|c| c + dim),
        }
    }
}
