//! The publication rate limit (`DaemonOptions::max_rate_hz`): a token bucket that refills at
//! `rate_hz` tokens per second and holds at most [`CAPACITY`]. A publication for a new measurement
//! needs one token, one for a mere change of the solution the whole bucket, so that a change never
//! takes the token the next measurement's publication needs. Over any window of T seconds at most
//! `CAPACITY + rate_hz · T` publications go out, and a measurement's publication waits only when
//! another measurement's went out within the last 1 / `rate_hz` s.

use std::time::Instant;

use assist_ipc::TokenBucket;

/// Tokens the bucket holds at most.
pub const CAPACITY: f64 = 2.0;

/// What a publication is for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Cause {
    /// The published solve has iterated on a new measurement (frame → goal latency).
    Measurement,
    /// The solution changed since the last publication.
    Change,
}

impl Cause {
    fn tokens(self) -> f64 {
        match self {
            Cause::Measurement => 1.0,
            Cause::Change => CAPACITY,
        }
    }
}

/// The bucket.
#[derive(Debug, Clone)]
pub struct PublishBudget {
    bucket: TokenBucket,
}

impl PublishBudget {
    /// A full bucket at `now`, refilling at `rate_hz` (at least 0.1 Hz).
    pub fn new(rate_hz: f64, now: Instant) -> Self {
        Self {
            bucket: TokenBucket::new(rate_hz.max(0.1), CAPACITY, now),
        }
    }

    /// When a publication for `cause` may go out: `now` if it may now.
    pub fn ready_at(&self, cause: Cause, now: Instant) -> Instant {
        self.bucket.ready_at(cause.tokens(), now)
    }

    /// Spends a publication's token at `now` (call only when [`Self::ready_at`] is `now` or
    /// earlier).
    pub fn take(&mut self, now: Instant) {
        self.bucket.take(now);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Publishes as fast as the bucket lets `causes` (cycled) go for `seconds`; returns the
    /// times, s from the start.
    fn publish_all(causes: &[Cause], seconds: f64) -> Vec<f64> {
        let t0 = Instant::now();
        let mut budget = PublishBudget::new(100.0, t0);
        let (mut now, mut out) = (t0, Vec::new());
        for cause in causes.iter().cycle() {
            now = budget.ready_at(*cause, now);
            if now.duration_since(t0).as_secs_f64() > seconds {
                break;
            }
            budget.take(now);
            out.push(now.duration_since(t0).as_secs_f64());
        }
        out
    }

    #[test]
    fn no_window_holds_more_than_the_rate_and_the_burst() {
        for causes in [
            &[Cause::Change][..],
            &[Cause::Measurement],
            &[Cause::Measurement, Cause::Change, Cause::Change],
        ] {
            let times = publish_all(causes, 2.0);
            for (i, &t) in times.iter().enumerate() {
                let within = times[i..].iter().take_while(|&&u| u - t < 0.5).count();
                assert!(
                    within as f64 <= CAPACITY + 50.0 + 1e-9,
                    "{causes:?}: {within} in 0.5 s"
                );
            }
            assert!(times.len() >= 195, "{causes:?}: only {} in 2 s", times.len());
        }
    }

    #[test]
    fn a_change_leaves_the_next_measurement_its_token() {
        let t0 = Instant::now();
        let mut budget = PublishBudget::new(100.0, t0);
        assert_eq!(budget.ready_at(Cause::Change, t0), t0);
        budget.take(t0);
        // Right after a change, a measurement goes out at once, a second change waits 10 ms.
        assert_eq!(budget.ready_at(Cause::Measurement, t0), t0);
        let change = budget
            .ready_at(Cause::Change, t0)
            .duration_since(t0)
            .as_secs_f64();
        assert!((change - 0.01).abs() < 1e-9, "{change}");
        budget.take(t0);
        // After the measurement too: the next measurement waits 10 ms, a change 20 ms.
        let m = budget
            .ready_at(Cause::Measurement, t0)
            .duration_since(t0)
            .as_secs_f64();
        let c = budget
            .ready_at(Cause::Change, t0)
            .duration_since(t0)
            .as_secs_f64();
        assert!((m - 0.01).abs() < 1e-9 && (c - 0.02).abs() < 1e-9, "{m} {c}");
    }
}
