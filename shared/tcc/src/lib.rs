//! The Tree-Consistent-Constraint (TCC) solver of Stouraitis & Gienger: keyframe trees, task and
//! constancy constraints, and a hierarchical Levenberg–Marquardt iteration whose secondary
//! (assistance) step lies in the null space of the primary (prediction) constraints.
//!
//! - [`graph`]: the keyframe tree; [`site`]: points and frames on the cell's bodies
//!   ([`assist_world::World`]); [`layout`]: unknowns, metric and
//!   selection; [`state`]: keyframe configurations and the manifold update; [`kinematics`]: site
//!   poses and twists; [`rows`]: constraint rows and their Jacobians; [`problem`]: assembly of the
//!   sparse system; [`linalg`] and [`step`]: the sparse normal matrix and the hierarchical step;
//!   [`measure`]: merit and error ratios of a solution; `release`: interval rows resting at a bound
//!   released while the cost pulls them inwards, carried between iterations.

pub mod config;
pub mod cost;
pub mod dense;
pub mod graph;
pub mod kinematics;
pub mod layout;
pub mod linalg;
pub mod measure;
pub mod problem;
mod release;
pub mod rows;
pub mod site;
pub mod solver;
pub mod state;
pub mod step;
