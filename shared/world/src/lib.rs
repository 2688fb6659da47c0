//! The cell a user describes, loaded from `calibration/`: the subject (the person's model with
//! impairments applied), the bimanual robot with its placement `t_table_robot` and home
//! configuration, the movable objects with their URDFs (grasp, rim, tag frames) and initial
//! poses, the table, and where the person stands. Every process that must agree on the cell reads
//! it here: the solver's scenario compiler, the robot's planner and adapter, the marker detector's
//! simulated camera. None of them needs the task compiler for it.
//!
//! The cell is the world part of a scenario file (`calibration/scenarios/*.toml`: the keys of
//! [`WORLD_KEYS`]; the other keys describe the tasks); a variant file (`extends = "<base>"`) has its
//! base's cell.
//!
//! Frames: the table frame (origin at the centre of the table top, z up, x along the long side, the
//! person on the −x side facing +x). Lengths in metres, angles in radians in memory and degrees in
//! the file.
//!
//! - [`spec`]: the file's cell keys as parsed; [`World`] (in `world`): the loaded models;
//! - [`table`]: the table top and the rule that puts an object measured standing on it exactly on
//!   it; [`placement`]: the person's nominal posture on the floor or the seat.

mod error;
pub mod placement;
pub mod spec;
pub mod table;
mod world;

pub use error::WorldError;
pub use spec::{planar_pose, PlanarPose, WorldSpec, WORLD_KEYS};
pub use table::{on_table_top, rest_on_table, Table, RESTING_HEIGHT_M, RESTING_TILT_RAD};
pub use world::{scenario_file, Body, World, WorldObject};
