//! Thread priorities beside the event loops: background work (the robot's planner) yields the CPU
//! to the loops that carry a sensor frame to a goal (on the robot PC's few cores they compete);
//! and the realtime configuration of a robot PC, for the IPC bench to measure: SCHED_FIFO and a
//! CPU wake-up latency request (PM QoS), which keeps idle cores from halting (on this VM a halted
//! vCPU takes ~40 µs to wake, more than the whole IPC budget).

use std::io::Write;

/// Sets the calling thread's nice value to `nice` (0–19, absolute; higher is lower priority),
/// only for this thread (Linux applies `setpriority(PRIO_PROCESS, tid)` to one thread). Under
/// SCHED_FIFO (the systemd units) the thread keeps the process's realtime priority: the call
/// then changes nothing until the policy is the default one.
pub fn lower_this_thread(nice: i32) -> std::io::Result<()> {
    // SAFETY: gettid takes no arguments and cannot fail.
    let tid = unsafe { libc::gettid() };
    let nice = nice.clamp(0, 19);
    // SAFETY: plain syscall on this thread's id; no memory is passed.
    let r = unsafe { libc::setpriority(libc::PRIO_PROCESS, tid as libc::id_t, nice) };
    if r == 0 {
        Ok(())
    } else {
        Err(std::io::Error::last_os_error())
    }
}

/// Puts the calling thread under SCHED_FIFO at `priority` (1–99), or back under the default
/// scheduler with `None`. Processes it starts afterwards inherit the policy. Needs CAP_SYS_NICE.
pub fn set_this_thread_fifo(priority: Option<i32>) -> std::io::Result<()> {
    let (policy, p) = match priority {
        Some(p) => (libc::SCHED_FIFO, p.clamp(1, 99)),
        None => (libc::SCHED_OTHER, 0),
    };
    let param = libc::sched_param { sched_priority: p };
    // SAFETY: pid 0 is the calling thread; `param` outlives the call.
    let r = unsafe { libc::sched_setscheduler(0, policy, &param) };
    if r == 0 {
        Ok(())
    } else {
        Err(std::io::Error::last_os_error())
    }
}

/// A held PM QoS request on `/dev/cpu_dma_latency`: while it lives, no core enters an idle state
/// whose wake-up takes longer than the requested µs (0: idle cores poll instead of halting). The
/// request ends when it is dropped (the file closed).
pub struct CpuLatencyRequest {
    _file: std::fs::File,
    /// The requested wake-up latency, µs.
    pub latency_us: i32,
}

impl CpuLatencyRequest {
    /// Requests a wake-up latency of at most `latency_us` (≥ 0) µs. Needs write access to
    /// `/dev/cpu_dma_latency` (root).
    pub fn hold(latency_us: i32) -> std::io::Result<Self> {
        let latency_us = latency_us.max(0);
        let mut file = std::fs::OpenOptions::new()
            .write(true)
            .open("/dev/cpu_dma_latency")?;
        file.write_all(&latency_us.to_ne_bytes())?;
        Ok(Self {
            _file: file,
            latency_us,
        })
    }
}

#[cfg(test)]
mod tests {
    /// The thread's nice value changes, the other threads' does not.
    #[test]
    fn only_the_calling_thread_is_lowered() {
        let nice_of = |tid: libc::pid_t| {
            let stat = std::fs::read_to_string(format!("/proc/self/task/{tid}/stat")).unwrap();
            // Field 19 (nice), counted after the command name's closing parenthesis.
            let rest = &stat[stat.rfind(')').unwrap() + 2..];
            rest.split(' ').nth(16).unwrap().parse::<i32>().unwrap()
        };
        // SAFETY: gettid cannot fail.
        let main_tid = unsafe { libc::gettid() };
        let before = nice_of(main_tid);
        if before > 7 {
            eprintln!("SKIPPED: this process runs at nice {before} already");
            return;
        }
        let lowered = std::thread::spawn(move || {
            super::lower_this_thread(7).unwrap();
            // SAFETY: gettid cannot fail.
            let tid = unsafe { libc::gettid() };
            nice_of(tid)
        })
        .join()
        .unwrap();
        assert_eq!(lowered, 7);
        assert_eq!(nice_of(main_tid), before);
    }

    /// The policy field of a thread's stat (field 41: 0 SCHED_OTHER, 1 SCHED_FIFO).
    fn policy_of(tid: libc::pid_t) -> u32 {
        let stat = std::fs::read_to_string(format!("/proc/self/task/{tid}/stat")).unwrap();
        let rest = &stat[stat.rfind(')').unwrap() + 2..];
        rest.split(' ').nth(38).unwrap().parse().unwrap()
    }

    /// A thread goes under SCHED_FIFO and back (skipped without CAP_SYS_NICE).
    #[test]
    fn a_thread_goes_under_fifo_and_back() {
        let policies = std::thread::spawn(|| -> std::io::Result<(u32, u32)> {
            // SAFETY: gettid cannot fail.
            let tid = unsafe { libc::gettid() };
            super::set_this_thread_fifo(Some(10))?;
            let fifo = policy_of(tid);
            super::set_this_thread_fifo(None).unwrap();
            Ok((fifo, policy_of(tid)))
        })
        .join()
        .unwrap();
        match policies {
            Ok((fifo, other)) => assert_eq!((fifo, other), (1, 0)),
            Err(e) => eprintln!("SKIPPED: SCHED_FIFO not permitted here: {e}"),
        }
    }

    /// While a request is held the kernel's target is the requested latency; dropped, it is what
    /// it was (skipped without write access to /dev/cpu_dma_latency).
    #[test]
    fn a_latency_request_holds_until_dropped() {
        let target = || -> i32 {
            let bytes = std::fs::read("/dev/cpu_dma_latency").unwrap();
            i32::from_ne_bytes(bytes[..4].try_into().unwrap())
        };
        let before = match std::fs::read("/dev/cpu_dma_latency") {
            Ok(_) => target(),
            Err(e) => return eprintln!("SKIPPED: /dev/cpu_dma_latency not readable: {e}"),
        };
        let held = match super::CpuLatencyRequest::hold(0) {
            Ok(h) => h,
            Err(e) => return eprintln!("SKIPPED: /dev/cpu_dma_latency not writable: {e}"),
        };
        assert_eq!((held.latency_us, target()), (0, 0));
        drop(held);
        assert_eq!(target(), before);
    }
}
