//! The planner thread: plans are computed beside the daemon's loop, so that no plan delays the
//! e-stop, the control cycle or the status. Jobs go in over a channel; each outcome comes back
//! over another and wakes the daemon's WaitSet through a socket pair (its read end is attached
//! as an external descriptor).

use std::io::{ErrorKind, Read, Write};
use std::os::unix::net::UnixStream;
use std::sync::mpsc::{channel, Receiver, Sender};
use std::thread::JoinHandle;

use anyhow::{Context, Result};
use assist_robot::{Planner, PlannerData};

use crate::adapter::{PlanJob, PlanOutcome};

/// The planner thread's nice value (the daemon's loop keeps the process's).
const PLANNER_NICE: i32 = 10;

/// The planner thread and its two channels.
pub struct PlannerThread {
    jobs: Option<Sender<PlanJob>>,
    outcomes: Receiver<PlanOutcome>,
    /// Readable when an outcome is waiting (one byte per outcome).
    wake: UnixStream,
    handle: Option<JoinHandle<()>>,
}

impl PlannerThread {
    /// Starts the thread with its own copy of `planner`.
    pub fn spawn(planner: Planner) -> Result<Self> {
        let (jobs, job_rx) = channel::<PlanJob>();
        let (outcome_tx, outcomes) = channel();
        let (wake, mut ring) = UnixStream::pair().context("the planner thread's wake-up socket")?;
        wake.set_nonblocking(true)?;
        let handle = std::thread::Builder::new()
            .name("planner".into())
            .spawn(move || {
                // Planning is background work: the camera's and the solver's loops go first.
                if let Err(e) = assist_ipc::priority::lower_this_thread(PLANNER_NICE) {
                    tracing::warn!("the planner thread keeps its priority: {e}");
                }
                let mut ws = PlannerData::new(&planner);
                // Ends when the daemon drops its sender (or stops listening).
                while let Ok(job) = job_rx.recv() {
                    if outcome_tx.send(job.plan(&planner, &mut ws)).is_err() || ring.write_all(&[1]).is_err()
                    {
                        break;
                    }
                }
            })
            .context("starting the planner thread")?;
        Ok(Self {
            jobs: Some(jobs),
            outcomes,
            wake,
            handle: Some(handle),
        })
    }

    /// The descriptor that is readable while an outcome waits (for the WaitSet).
    pub fn wake_source(&self) -> &UnixStream {
        &self.wake
    }

    /// Hands `job` to the thread; an error if the thread is gone.
    pub fn submit(&self, job: PlanJob) -> Result<()> {
        self.jobs
            .as_ref()
            .context("the planner thread was stopped")?
            .send(job)
            .ok()
            .context("the planner thread is gone (it panicked)")
    }

    /// The outcomes waiting, oldest first (the wake-up bytes read until the socket would block).
    pub fn take_outcomes(&self) -> Vec<PlanOutcome> {
        let mut buf = [0u8; 64];
        loop {
            match (&self.wake).read(&mut buf) {
                Ok(n) if n > 0 => continue,
                Err(e) if e.kind() == ErrorKind::Interrupted => continue,
                _ => break,
            }
        }
        self.outcomes.try_iter().collect()
    }
}

impl Drop for PlannerThread {
    /// Stops the thread after the plan it is computing, if any.
    fn drop(&mut self) {
        self.jobs.take();
        if let Some(h) = self.handle.take() {
            let _ = h.join();
        }
    }
}
