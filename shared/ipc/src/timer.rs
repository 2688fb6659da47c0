//! A periodic timer for control cycles: a Linux timerfd on CLOCK_MONOTONIC, non-blocking, its
//! descriptor attached to a WaitSet ([`crate::ExternalFd`]). Its expirations keep the period
//! exactly (a WaitSet's own intervals round their timeout up to whole ms and collapse missed
//! periods; `../shared/reference/iceoryx2-0.10-realtime.md` §2), and [`PeriodicTimer::take`]
//! says how many periods passed, so a late wake-up is seen.

use std::os::fd::{AsRawFd, FromRawFd, OwnedFd, RawFd};
use std::time::Duration;

use crate::{IpcError, Result};

/// A timerfd that expires every `period`, the first time one period after its creation.
#[derive(Debug)]
pub struct PeriodicTimer {
    fd: OwnedFd,
    period: Duration,
}

fn timespec(d: Duration) -> libc::timespec {
    libc::timespec {
        tv_sec: d.as_secs() as libc::time_t,
        tv_nsec: d.subsec_nanos() as libc::c_long,
    }
}

impl PeriodicTimer {
    /// A timer of `period` (at least 1 µs).
    pub fn new(period: Duration) -> Result<Self> {
        let flags = libc::TFD_NONBLOCK | libc::TFD_CLOEXEC;
        // SAFETY: timerfd_create has no memory arguments; the result is checked.
        let raw = unsafe { libc::timerfd_create(libc::CLOCK_MONOTONIC, flags) };
        if raw < 0 {
            return Err(IpcError::new(
                "creating a timerfd",
                std::io::Error::last_os_error(),
            ));
        }
        // SAFETY: `raw` is a descriptor we own from here on.
        let fd = unsafe { OwnedFd::from_raw_fd(raw) };
        let mut timer = Self { fd, period };
        timer.set_period(period)?;
        Ok(timer)
    }

    /// The period.
    pub fn period(&self) -> Duration {
        self.period
    }

    /// Re-arms the timer with `period` (at least 1 µs), the next expiry one period from now;
    /// expirations not yet taken are dropped.
    pub fn set_period(&mut self, period: Duration) -> Result<()> {
        let period = period.max(Duration::from_micros(1));
        let spec = libc::itimerspec {
            it_interval: timespec(period),
            it_value: timespec(period),
        };
        // SAFETY: `spec` lives for the call; the old value is not asked for (null).
        let r = unsafe { libc::timerfd_settime(self.fd.as_raw_fd(), 0, &spec, std::ptr::null_mut()) };
        if r < 0 {
            return Err(IpcError::new(
                "re-arming a timerfd",
                std::io::Error::last_os_error(),
            ));
        }
        self.period = period;
        Ok(())
    }

    /// The periods that passed since the last call (0 if none: the read would block). Call it
    /// whenever the timer's descriptor fired: the WaitSet is level-triggered.
    pub fn take(&self) -> u64 {
        let mut expirations = 0u64;
        // SAFETY: reads at most 8 bytes into a u64 that lives for the call.
        let n = unsafe {
            libc::read(
                self.fd.as_raw_fd(),
                (&mut expirations as *mut u64).cast(),
                std::mem::size_of::<u64>(),
            )
        };
        if n == std::mem::size_of::<u64>() as isize {
            expirations
        } else {
            0
        }
    }
}

impl AsRawFd for PeriodicTimer {
    fn as_raw_fd(&self) -> RawFd {
        self.fd.as_raw_fd()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::time::Instant;

    #[test]
    fn a_timer_counts_its_periods() {
        let t = PeriodicTimer::new(Duration::from_millis(5)).unwrap();
        assert_eq!(t.take(), 0, "nothing expired yet");
        let start = Instant::now();
        // Kept: the timer under test counts real time.
        std::thread::sleep(Duration::from_millis(52));
        let n = t.take();
        let expected = (start.elapsed().as_micros() / 5000) as u64;
        assert!(
            n >= 9 && n <= expected + 1,
            "{n} periods after {:?}",
            start.elapsed()
        );
        assert_eq!(t.take(), 0, "taken");
    }

    #[test]
    fn a_new_period_takes_over() {
        let mut t = PeriodicTimer::new(Duration::from_millis(2)).unwrap();
        t.set_period(Duration::from_millis(25)).unwrap();
        assert_eq!(t.period(), Duration::from_millis(25));
        // Kept: as above.
        std::thread::sleep(Duration::from_millis(60));
        let n = t.take();
        assert!((1..=3).contains(&n), "{n} periods of 25 ms in 60 ms");
    }
}
