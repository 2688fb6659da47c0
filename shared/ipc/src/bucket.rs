//! [`TokenBucket`]: a rate limit over time, for what a daemon accepts or sends (the skeleton
//! adapter's UDP frames, the solver's publications).

use std::time::{Duration, Instant};

/// Tokens refilled at `rate_hz` per second up to `capacity`; an action spends one. Over any window
/// of T seconds at most `capacity + rate_hz · T` actions pass.
#[derive(Debug, Clone)]
pub struct TokenBucket {
    rate_hz: f64,
    capacity: f64,
    tokens: f64,
    at: Instant,
}

impl TokenBucket {
    /// A full bucket at `now`.
    pub fn new(rate_hz: f64, capacity: f64, now: Instant) -> Self {
        Self {
            rate_hz,
            capacity,
            tokens: capacity,
            at: now,
        }
    }

    /// The tokens at `now`.
    pub fn tokens(&self, now: Instant) -> f64 {
        let elapsed = now.saturating_duration_since(self.at).as_secs_f64();
        (self.tokens + elapsed * self.rate_hz).min(self.capacity)
    }

    /// When the bucket holds `need` tokens: `now` if it does now.
    pub fn ready_at(&self, need: f64, now: Instant) -> Instant {
        let missing = need - self.tokens(now);
        if missing <= 0.0 {
            now
        } else {
            now + Duration::from_secs_f64(missing / self.rate_hz)
        }
    }

    /// Spends a token at `now` if there is one; whether it did.
    pub fn take(&mut self, now: Instant) -> bool {
        let tokens = self.tokens(now);
        self.at = now;
        let ok = tokens >= 1.0;
        self.tokens = if ok { tokens - 1.0 } else { tokens };
        ok
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn takes_what_it_holds_and_refills_at_its_rate() {
        let t0 = Instant::now();
        let mut b = TokenBucket::new(10.0, 2.0, t0);
        assert!(b.take(t0) && b.take(t0) && !b.take(t0));
        assert_eq!(b.ready_at(1.0, t0), t0 + Duration::from_millis(100));
        assert!(!b.take(t0 + Duration::from_millis(99)));
        assert!(b.take(t0 + Duration::from_millis(101)));
        // Never more than the capacity, however long it rests.
        assert!((b.tokens(t0 + Duration::from_secs(60)) - 2.0).abs() < 1e-12);
    }
}
