//! `assistctl estop [--release]`: the latched e-stop ([`assist_ipc::EstopLatch`]).
//!
//! Halt: the e-stop event first (every robot adapter halts at once), then the latch (on disk, so
//! that an adapter started later, or restarted after a crash, comes up halted), then the
//! acknowledgement: the robot adapter's status says halted and latched. Release: the latch is
//! removed (with who released it in its history), then the release event, then the
//! acknowledgement: the adapter says neither halted nor latched. Without an acknowledgement within
//! the timeout the command says so and [`run`] returns false (the binary exits 2).

use std::time::{Duration, Instant};

use anyhow::{Context, Result};
use assist_ipc::{latch, notify_event, query_status, Domain, EstopLatch, TopicSubscriber};
use assist_msgs::services::{self, daemons};
use assist_msgs::{robot_mode, DaemonStatus, RobotState};

/// Halts (or with `release`, releases) and waits at most `timeout` for a robot adapter to
/// acknowledge; `reason` goes to the history. True when acknowledged.
pub fn run(domain: &Domain, release: bool, reason: &str, timeout: Duration) -> Result<bool> {
    let node = domain.node(&format!("assistctl-{}", std::process::id()))?;
    // The adapter publishes RobotState in every control cycle, after taking the event: the wake-up
    // to ask its status again (subscribed before the event is sent).
    let robot_state = TopicSubscriber::<RobotState>::new(&node, services::ROBOT_STATE)?;
    let latch = EstopLatch::of(domain);
    let who = if reason.is_empty() {
        format!("assistctl, {}", latch::who())
    } else {
        format!("assistctl, {}: {reason}", latch::who())
    };
    let woken = if release {
        let was = latch
            .release(&who)
            .with_context(|| format!("releasing the e-stop latch {}", latch.path().display()))?;
        if !was {
            println!("e-stop: the latch {} was not set", latch.path().display());
        }
        notify_event(&node, services::ESTOP, services::ESTOP_RELEASE)?
    } else {
        let woken = notify_event(&node, services::ESTOP, services::ESTOP_HALT)?;
        latch
            .set(&who)
            .with_context(|| format!("latching the e-stop in {}", latch.path().display()))?;
        woken
    };
    let acked = acknowledged(
        timeout,
        |t| query_status(&node, daemons::ROBOT_ADAPTER, t),
        |s| {
            let halted = s.robot.mode == robot_mode::HALTED && s.robot.estop_latched == 1;
            let free = s.robot.mode != robot_mode::HALTED && s.robot.estop_latched == 0;
            if release {
                free
            } else {
                halted
            }
        },
        |t| robot_state.wait_drain(t, |_| {}).map(|_| ()),
    )?;
    let what = if release { "released" } else { "halted" };
    match acked {
        Some(s) => println!(
            "e-stop {what}: acknowledged by robot-adapter (pid {}); latch {}",
            s.pid,
            latch.path().display()
        ),
        None if release => eprintln!(
            "e-stop: the latch {} is released, but no robot adapter acknowledged the release within \
             {timeout:?} (event sent to {woken} listener(s))",
            latch.path().display()
        ),
        None => eprintln!(
            "e-stop: LATCHED in {}, but no robot adapter acknowledged the halt within {timeout:?} \
             (event sent to {woken} listener(s)); an adapter that starts stays halted",
            latch.path().display()
        ),
    }
    Ok(acked.is_some())
}

/// Queries the robot adapter's status (`query`, with a timeout) until `ok` holds (at most
/// `timeout`), waiting between queries for the adapter's next RobotState (`next`, with a timeout).
fn acknowledged(
    timeout: Duration,
    query: impl Fn(Duration) -> assist_ipc::Result<Option<DaemonStatus>>,
    ok: impl Fn(&DaemonStatus) -> bool,
    next: impl Fn(Duration) -> assist_ipc::Result<()>,
) -> Result<Option<DaemonStatus>> {
    let start = Instant::now();
    loop {
        let left = timeout.saturating_sub(start.elapsed());
        if let Some(s) = query(left.min(Duration::from_millis(200)))? {
            if ok(&s) {
                return Ok(Some(s));
            }
        }
        if start.elapsed() >= timeout {
            return Ok(None);
        }
        // The adapter answered but has not yet taken the event (it does within one control cycle,
        // then publishes RobotState).
        next(
            timeout
                .saturating_sub(start.elapsed())
                .min(Duration::from_millis(200)),
        )?;
    }
}
