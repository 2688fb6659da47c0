//! Receive statistics of the daemon's input topics.

use std::time::Duration;

use assist_ipc::InputMeter;
use assist_msgs::InputStatus;

/// Receive statistics of one input topic, and whether its deadline passed without a message.
pub(crate) struct InputStats {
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

    /// A message was accepted.
    pub fn accept(&mut self) {
        self.silent = false;
        self.meter.accept();
    }

    /// Age of the newest accepted message.
    pub fn age(&self) -> Option<Duration> {
        self.meter.age()
    }

    /// The topic's part of the daemon status.
    pub fn status(&self) -> InputStatus {
        self.meter.status()
    }
}
