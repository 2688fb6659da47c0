//! Recording the live traffic to MCAP and replaying it as input. [`json`] turns each payload into
//! JSON (and the sensor payloads back), [`file`] writes and reads the MCAP file, [`live`] is the
//! iceoryx2 side: a recorder subscribed to every topic, a replayer publishing the recorded
//! ObjectPoses and HumanPosture at their recorded times (the daemons downstream — solver, robot
//! adapter — take them as their input).

pub mod file;
pub mod json;
pub mod live;

pub use file::{read_inputs, read_messages, McapRecorder, Recorded, RecordedInput, TimedInput};
pub use live::{record, replay, RecordOptions, RecordSummary, ReplayOptions};
