//! The robot command adapter: intervention goals to motions of the bimanual robot.
//!
//! - [`adapter`]: the goal logic without IPC (queue, preemption, one execution per goal,
//!   rejections with reasons, e-stop);
//! - [`daemon`]: `robot-adapter run`, its WaitSet loop; `messages`: what it publishes;
//! - [`journal`]: the executed goals kept across restarts;
//! - [`planner_thread`]: plans computed beside the daemon's loop;
//! - [`bench`]: `robot-adapter bench`, plan time on random and recorded goals.

pub mod adapter;
pub mod bench;
pub mod daemon;
pub mod journal;
mod messages;
pub mod planner_thread;

pub use daemon::{run, AdapterOptions, DriverChoice};
