//! Recordings of the live traffic and their replay as input. [`json`] turns each payload into
//! JSON (and the sensor payloads back), [`file`] reads a recording's messages (written by
//! `assist-viz`), [`live`] replays the recorded ObjectPoses and HumanPosture at their recorded
//! times (the daemons downstream — solver, robot adapter — take them as their input).

pub mod file;
pub mod json;
pub mod live;

pub use file::{read_inputs, read_messages, Recorded, RecordedInput, TimedInput};
pub use live::{replay, ReplayOptions};
