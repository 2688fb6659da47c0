//! The Kinect's device clock mapped onto the host's realtime clock: a frame's acquisition time on
//! the host is its device timestamp plus an offset. The offset of one frame is its arrival time
//! minus its device time, which is the true offset plus the transport's delay; the smallest over a
//! window is the best estimate (the delay's floor), and the window lets the estimate follow a slow
//! drift of the two clocks. A device restart (the offset jumping by more than a second) starts
//! the window anew.

use std::collections::VecDeque;

/// Frames the offset's minimum is taken over (10 s at the Kinect's 30 Hz).
pub const OFFSET_WINDOW: usize = 300;
/// An offset this far from the current estimate means the device clock restarted, ns.
pub const RESTART_JUMP_NS: i128 = 1_000_000_000;

/// The mapping (see the module documentation).
#[derive(Debug, Clone, Default)]
pub struct DeviceClock {
    /// Recent offsets (host ns − device ns), oldest first.
    offsets: VecDeque<i128>,
}

impl DeviceClock {
    /// No frame seen yet.
    pub fn new() -> Self {
        Self::default()
    }

    /// The host time (ns since the Unix epoch) at which a frame stamped `device_us` (µs on the
    /// device's clock) was acquired, given that it arrived at `arrival_ns` (host ns); updates the
    /// estimate with this frame. Never later than the arrival.
    pub fn acquired_ns(&mut self, device_us: u64, arrival_ns: u64) -> u64 {
        let offset = i128::from(arrival_ns) - i128::from(device_us) * 1000;
        let current = self.offsets.iter().copied().min();
        if current.is_some_and(|c| (offset - c).abs() > RESTART_JUMP_NS) {
            self.offsets.clear();
        }
        self.offsets.push_back(offset);
        while self.offsets.len() > OFFSET_WINDOW {
            self.offsets.pop_front();
        }
        let best = self.offsets.iter().copied().min().unwrap_or(offset);
        let host = i128::from(device_us) * 1000 + best;
        host.clamp(0, i128::from(arrival_ns)) as u64
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_delay_floor_is_found_and_a_restart_resets_it() {
        let mut c = DeviceClock::new();
        // True offset 5 s; transport delays 8, 3, 12 ms.
        let true_offset = 5_000_000_000u64;
        let frame = |c: &mut DeviceClock, device_us: u64, delay_ms: u64| {
            c.acquired_ns(device_us, device_us * 1000 + true_offset + delay_ms * 1_000_000)
        };
        assert_eq!(
            frame(&mut c, 1_000_000, 8),
            1_000_000_000 + true_offset + 8_000_000
        );
        assert_eq!(
            frame(&mut c, 1_033_000, 3),
            1_033_000_000 + true_offset + 3_000_000
        );
        // A slower frame is stamped with the floor found so far, not its own delay.
        assert_eq!(
            frame(&mut c, 1_066_000, 12),
            1_066_000_000 + true_offset + 3_000_000
        );
        // The device restarts (its clock back near 0): the estimate starts again from this frame.
        let arrival = 1_100_000_000 + true_offset;
        assert_eq!(c.acquired_ns(10_000, arrival), arrival);
        assert_eq!(c.acquired_ns(43_000, arrival + 35_000_000), arrival + 33_000_000);
    }
}
