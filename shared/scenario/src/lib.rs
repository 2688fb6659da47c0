//! Scenarios as data (`calibration/scenarios/*.toml`) and their compilation into a TCC problem.
//!
//! - [`spec`]: the file format; [`tasks`]: task macros → row blocks;
//! - [`alone`]: one keyframe alone after the sensed one (the heuristics' first phase);
//! - [`build`]: loading the models, the object motion rules, the paper's Algorithm 1, the unknown
//!   mask, the initial guess and the cost model; [`sensed`]: the sensed posture of keyframe 0 when
//!   no skeleton is available (a small solve that stands the subject at a base pose);
//!   [`links`]: the same-time-slice links across branches, derived from the interventions at a
//!   branching (`[[link]]` overrides); [`synthetic`]: longer chains and wider trees for the
//!   scaling benchmarks; [`branches`]: a tree's branches weighted by a belief or pruned (issue 26).

pub mod alone;
pub mod branches;
pub mod build;
pub mod compile;
pub mod error;
pub mod links;
pub mod methods;
pub mod reach;
pub mod sensed;
pub mod sites;
pub mod spec;
pub mod synthetic;
pub mod tasks;
pub mod variant;
pub mod weighted_start;

pub use branches::Branching;
pub use build::{BuildOptions, Built, Scenario};
pub use compile::topological_order;
pub use error::ScenarioError;
pub use methods::{Method, MethodConfig, MethodOutcome};
