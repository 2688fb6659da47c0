//! The assembled problem: row blocks over the keyframes, the variable layout, the fixed sparsity
//! pattern of the Jacobian, and the evaluation of every row's value, error, activity and Jacobian.

use assist_model::Model;
use nalgebra::Matrix6xX;

use crate::graph::{KeyframeGraph, KeyframeId};
use crate::kinematics::KinematicsCache;
use crate::layout::{UnknownMask, VariableLayout};
use crate::linalg::SparseRows;
use crate::rows::{evaluate_block, BlockValue, RowBlock, RowKind};
use crate::site::Site;
use crate::state::KeyframeState;
use assist_world::{Body, World};

/// The problem a solver iterates on.
#[derive(Debug, Clone)]
pub struct Problem {
    /// Models.
    pub world: World,
    /// Keyframes.
    pub graph: KeyframeGraph,
    /// Constraint blocks (tasks and constancies).
    pub blocks: Vec<RowBlock>,
    /// Unknowns.
    pub layout: VariableLayout,
    /// First row of each block.
    pub block_first_row: Vec<usize>,
    pattern: SparseRows,
}

/// Row values of one evaluation.
#[derive(Debug, Clone)]
pub struct RowValues {
    /// Task coordinate y per row.
    pub y: Vec<f64>,
    /// Error `clamp(y, lo, hi) − y` per row.
    pub error: Vec<f64>,
    /// W_r: the block weight for active rows, 0 for inactive ones.
    pub weight: Vec<f64>,
}

/// Scratch of [`Problem::evaluate`].
#[derive(Debug, Clone)]
pub struct EvalWorkspace {
    dense: [Vec<f64>; 3],
    jac_human: Matrix6xX<f64>,
    jac_robot: Matrix6xX<f64>,
    jac_object: Matrix6xX<f64>,
}

fn body_dims(world: &World, body: Body) -> usize {
    match body {
        Body::Object(_) => 6,
        b => world.model(b).nq(),
    }
}

/// Dimensions of `body` that can move `site` (the frame's ancestor joints, all for the CoM).
fn site_dims(world: &World, site: &Site) -> Vec<usize> {
    match site {
        Site::World => vec![],
        Site::HumanCom => (0..world.subject.model.nq()).collect(),
        Site::Frame {
            body: Body::Object(_),
            ..
        } => (0..6).collect(),
        Site::Frame { body, frame, .. } => {
            let model: &Model = world.model(*body);
            let mut dims = Vec::new();
            let mut k = model.frames[*frame].parent;
            while let Some(j) = k {
                dims.push(j);
                k = model.joints[j].parent;
            }
            dims
        }
    }
}

impl Problem {
    /// Builds the layout from `mask` and the Jacobian pattern of `blocks`.
    pub fn new(world: World, graph: KeyframeGraph, blocks: Vec<RowBlock>, mask: &UnknownMask) -> Self {
        let layout = VariableLayout::new(&world, mask);
        let mut rows = Vec::new();
        let mut block_first_row = Vec::new();
        for b in &blocks {
            block_first_row.push(rows.len());
            let mut cols = Vec::new();
            let keyframes: Vec<KeyframeId> = std::iter::once(b.keyframe).chain(b.other).collect();
            for &kf in &keyframes {
                for site in b.kind.sites() {
                    if let Some(body) = site.body() {
                        cols.extend(
                            site_dims(&world, &site)
                                .into_iter()
                                .filter_map(|d| layout.col(kf, body, d)),
                        );
                    }
                }
                if let RowKind::Joint { body, joint } = b.kind {
                    cols.extend(layout.col(kf, body, joint));
                }
            }
            for _ in 0..b.kind.dims() {
                rows.push(cols.clone());
            }
        }
        let pattern = SparseRows::from_pattern(layout.n(), &rows);
        Self {
            world,
            graph,
            blocks,
            layout,
            block_first_row,
            pattern,
        }
    }

    /// Number of rows.
    pub fn n_rows(&self) -> usize {
        self.pattern.nrows()
    }

    /// A Jacobian with the problem's pattern (values zero).
    pub fn jacobian(&self) -> SparseRows {
        self.pattern.clone()
    }

    /// Scratch for [`Self::evaluate`].
    pub fn workspace(&self) -> EvalWorkspace {
        let n = self.layout.n();
        EvalWorkspace {
            dense: [vec![0.0; n], vec![0.0; n], vec![0.0; n]],
            jac_human: Matrix6xX::zeros(self.world.subject.model.nq()),
            jac_robot: Matrix6xX::zeros(self.world.robot.nq()),
            jac_object: Matrix6xX::zeros(6),
        }
    }

    /// Row values for the states (kinematics must be up to date); with `jacobian`, also its values.
    pub fn evaluate(
        &self,
        kin: &KinematicsCache,
        states: &[KeyframeState],
        values: &mut RowValues,
        mut jacobian: Option<&mut SparseRows>,
        ws: &mut EvalWorkspace,
    ) {
        for (bi, block) in self.blocks.iter().enumerate() {
            let bv: BlockValue = evaluate_block(block, &self.world, kin, states);
            let first = self.block_first_row[bi];
            let dims = block.kind.dims();
            for r in 0..dims {
                let (y, lo, hi) = (bv.y[r], block.lo[r], block.hi[r]);
                let row = first + r;
                values.y[row] = y;
                values.error[row] = y.clamp(lo, hi) - y;
                let margin = (0.1 * block.tolerance).min(0.5 * (hi - lo));
                let active = y < lo + margin || y > hi - margin;
                values.weight[row] = if active { block.weight } else { 0.0 };
            }
            if let Some(jac) = jacobian.as_deref_mut() {
                self.scatter(&bv, dims, kin, ws);
                for r in 0..dims {
                    let row = first + r;
                    let (cols, vals) = jac.row_mut(row);
                    for (v, &c) in vals.iter_mut().zip(cols) {
                        *v = ws.dense[r][c];
                        ws.dense[r][c] = 0.0;
                    }
                }
            }
        }
    }

    fn scatter(&self, bv: &BlockValue, dims: usize, kin: &KinematicsCache, ws: &mut EvalWorkspace) {
        for term in bv.terms.iter().flatten() {
            let body = match term.site.body() {
                Some(b) => b,
                None => continue,
            };
            let jac = match body {
                Body::Human => &mut ws.jac_human,
                Body::Robot => &mut ws.jac_robot,
                Body::Object(_) => &mut ws.jac_object,
            };
            kin.site_jacobian(&self.world, term.keyframe, &term.site, jac);
            for d in 0..body_dims(&self.world, body) {
                if let Some(col) = self.layout.col(term.keyframe, body, d) {
                    let jc = jac.column(d);
                    for r in 0..dims {
                        let c = &term.coef[r];
                        ws.dense[r][col] += (0..6).map(|i| c[i] * jc[i]).sum::<f64>();
                    }
                }
            }
        }
        for jt in bv.joints.iter().flatten() {
            if let Some(col) = self.layout.col(jt.keyframe, jt.body, jt.joint) {
                for r in 0..dims {
                    ws.dense[r][col] += jt.coef[r];
                }
            }
        }
    }

    /// Every row's interval `[lo, hi]` (row units), in row order.
    pub fn row_bounds(&self) -> (Vec<f64>, Vec<f64>) {
        let (mut lo, mut hi) = (
            Vec::with_capacity(self.n_rows()),
            Vec::with_capacity(self.n_rows()),
        );
        for block in &self.blocks {
            lo.extend_from_slice(&block.lo[..block.kind.dims()]);
            hi.extend_from_slice(&block.hi[..block.kind.dims()]);
        }
        (lo, hi)
    }

    /// Empty row values.
    pub fn row_values(&self) -> RowValues {
        let m = self.n_rows();
        RowValues {
            y: vec![0.0; m],
            error: vec![0.0; m],
            weight: vec![0.0; m],
        }
    }
}
