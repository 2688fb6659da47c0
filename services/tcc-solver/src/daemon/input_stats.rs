//! Receive statistics of the daemon's input topics.

use std::time::Duration;

use assist_ipc::{InputMeter, Problems};
use assist_msgs::InputStatus;

/// Receive statistics of one input topic, and whether its deadline passed without a message.
pub(super) struct InputStats {
    /// Counts, rates and the age of the newest message.
    pub meter: InputMeter,
    /// A deadline passed without a message (logged once until the next message).
    pub silent: bool,
}

impl InputStats {
    /// Statistics of `topic`, nothing received.
    pub fn new(topic: &'static str) -> Self {
        Self {
            meter: InputMeter::new(topic),
            silent: false,
        }
    }

    /// The topic's deadline passed without a message: logged once per silence.
    pub fn missed_deadline(&mut self, problems: &Problems, max_age: Duration) {
        if !self.silent {
            self.silent = true;
            problems.log(format_args!(
                "no {} for {:.1} s: inputs stale, goals not valid",
                self.meter.name,
                max_age.as_secs_f64()
            ));
        }
    }

    /// The topic's part of the daemon status.
    pub fn status(&self) -> InputStatus {
        self.meter.status()
    }
}
