//! What every daemon's status reports about its inputs: message counts, rate and age per input
//! ([`InputMeter`]; the age is the newest stamp's when the input is stamped, else the time since
//! its arrival). Percentiles of recent timings come from `assist_stats::Window`.

use std::collections::VecDeque;
use std::time::{Duration, Instant};

use assist_msgs::{InputStatus, Name};

/// Receive statistics of one input (a topic, or a daemon's own source such as camera frames).
#[derive(Debug, Clone)]
pub struct InputMeter {
    /// Name shown in the status.
    pub name: String,
    /// Messages accepted.
    pub received: u64,
    /// Messages rejected.
    pub rejected: u64,
    recent: VecDeque<Instant>,
    /// The newest acquisition stamp accepted, ns since the Unix epoch.
    newest_stamp_ns: Option<u64>,
}

/// Acceptances the rate is computed over.
const RATE_WINDOW: usize = 50;

impl InputMeter {
    /// A meter named `name`.
    pub fn new(name: &str) -> Self {
        Self {
            name: name.to_owned(),
            received: 0,
            rejected: 0,
            recent: VecDeque::with_capacity(RATE_WINDOW + 1),
            newest_stamp_ns: None,
        }
    }

    /// Counts an accepted message acquired at `stamp_ns` (ns since the Unix epoch), now.
    pub fn accept_stamped(&mut self, stamp_ns: u64) {
        self.accept();
        self.newest_stamp_ns = Some(self.newest_stamp_ns.map_or(stamp_ns, |s| s.max(stamp_ns)));
    }

    /// The newest acquisition stamp accepted, ns since the Unix epoch.
    pub fn newest_stamp_ns(&self) -> Option<u64> {
        self.newest_stamp_ns
    }

    /// Age of the newest accepted data: of its stamp when the input is stamped
    /// ([`Self::accept_stamped`]; 0 for a stamp ahead of this clock), else since its arrival.
    pub fn data_age(&self) -> Option<Duration> {
        match self.newest_stamp_ns {
            Some(stamp) => Some(Duration::from_nanos(crate::now_ns().saturating_sub(stamp))),
            None => self.age(),
        }
    }

    /// Counts an accepted message, now.
    pub fn accept(&mut self) {
        self.received += 1;
        self.recent.push_back(Instant::now());
        while self.recent.len() > RATE_WINDOW {
            self.recent.pop_front();
        }
    }

    /// Counts a rejected message.
    pub fn reject(&mut self) {
        self.rejected += 1;
    }

    /// Time since the newest accepted message.
    pub fn age(&self) -> Option<Duration> {
        self.recent.back().map(|t| t.elapsed())
    }

    /// Rate over the last accepted messages, Hz (0 with fewer than two).
    pub fn rate_hz(&self) -> f64 {
        match (self.recent.front(), self.recent.back()) {
            (Some(a), Some(b)) if self.recent.len() > 1 && b > a => {
                (self.recent.len() - 1) as f64 / (*b - *a).as_secs_f64()
            }
            _ => 0.0,
        }
    }

    /// The status entry.
    pub fn status(&self) -> InputStatus {
        InputStatus {
            topic: Name::new(&self.name),
            received: self.received,
            rejected: self.rejected,
            rate_hz: self.rate_hz(),
            last_age_s: self.data_age().map_or(-1.0, |a| a.as_secs_f64()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_meter_counts_and_measures_the_rate() {
        let mut m = InputMeter::new("t");
        assert_eq!((m.rate_hz(), m.status().last_age_s), (0.0, -1.0));
        for _ in 0..5 {
            m.accept();
            // Kept: the meter measures real time between accepts.
            std::thread::sleep(Duration::from_millis(10));
        }
        m.reject();
        let s = m.status();
        assert_eq!((s.received, s.rejected), (5, 1));
        assert!(s.rate_hz > 20.0 && s.rate_hz < 110.0, "{}", s.rate_hz);
    }
}
