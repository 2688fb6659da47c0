//! Thread priorities beside the event loops: background work (the robot's planner) yields the CPU
//! to the loops that carry a sensor frame to a goal (on the robot PC's few cores they compete).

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
}
