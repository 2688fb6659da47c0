//! The Tree-Consistent-Constraint (TCC) solver of Stouraitis & Gienger: keyframe trees, task and
//! constancy constraints, and a hierarchical Levenberg–Marquardt iteration whose secondary
//! (assistance) step lies in the null space of the primary (prediction) constraints.
//!
//! So far: the keyframe graph ([`graph`]), the sparse normal-matrix machinery ([`linalg`]) and the
//! hierarchical step ([`step`]); constraints, the variable layout, scenarios and the anytime solver
//! loop are the rest of issue 3.

pub mod graph;
pub mod linalg;
pub mod step;
