//! The daemons' status: what `assistctl status` asks (a [`StatusQuery`]) and each daemon answers
//! (a [`DaemonStatus`] with its inputs and its own part).

use iceoryx2::prelude::ZeroCopySend;

use crate::{Header, InterventionGoal, Name, MAX_BRANCHES, MAX_GOALS, MAX_STATUS_INPUTS};

/// The solver's branch belief (issue 26), part of its [`DaemonStatus`]: which branch of the
/// scenario's first branching the person is taking.
#[derive(Debug, Clone, Copy, Default, PartialEq, ZeroCopySend)]
#[repr(C)]
pub struct BeliefStatus {
    /// Branches (0: the scenario is a chain, no belief).
    pub n_branches: u32,
    /// 1 once the person's motion began (the evidence counts from then on).
    pub onset: u32,
    /// The branch every other has been pruned against (`u32::MAX`: undecided).
    pub decided: u32,
    /// 1 while a branch is pruned from the solved problem.
    pub pruned: u32,
    /// Each branch's first keyframe.
    pub names: [Name; MAX_BRANCHES],
    /// The belief now, per branch.
    pub belief: [f64; MAX_BRANCHES],
    /// The branch weights the coupled solve uses now.
    pub weights: [f64; MAX_BRANCHES],
    /// Runs in which this person took each branch before (the prior's counts).
    pub taken_before: [u32; MAX_BRANCHES],
}

/// The robot adapter's part of its [`DaemonStatus`].
#[derive(Debug, Clone, Copy, Default, PartialEq, ZeroCopySend)]
#[repr(C)]
pub struct RobotAdapterStatus {
    /// One of [`crate::robot_mode`].
    pub mode: u32,
    /// Goals waiting (planned or not).
    pub queued: u32,
    /// Goal being executed (0 if none).
    pub active_goal: u64,
    /// Goals executed to the end.
    pub completed: u64,
    /// Goals rejected (off the table, out of reach, unknown object, ...); the reason of the last
    /// one is in `last_error`.
    pub rejected: u64,
    /// Queued goals replaced by a newer goal for the same object before they started.
    pub preempted: u64,
    /// Goals whose object was already at the target.
    pub satisfied: u64,
    /// Motions stopped before their end (e-stop, watchdog, separation, a restart mid-motion):
    /// never executed again.
    pub aborted: u64,
    /// Median plan time, ms.
    pub plan_ms_p50: f64,
    /// Longest plan time, ms.
    pub plan_ms_max: f64,
    /// 1 while the e-stop is latched (persistent, released only by `assistctl estop --release`).
    pub estop_latched: u32,
    /// 1 while the person is unknown (no posture, a stale one, or no prediction): no motion starts.
    pub person_unknown: u32,
    /// Motions aborted by the watchdog (a late control cycle or a stale input).
    pub watchdog_trips: u64,
    /// Protective stops for separation (the arm held still because the person was too close).
    pub separation_stops: u64,
    /// Separation between the moving arm and the person at the last control cycle, m (negative:
    /// the capsules overlap; NaN: no motion).
    pub separation_m: f64,
    /// Smallest separation during motions since the start, m (NaN: none yet).
    pub separation_min_m: f64,
    /// Speed scale of the running motion, 0..=1 (1 when none runs).
    pub speed_scale: f64,
    /// The moving arm's fastest point's speed at full scale, measured, m/s (NaN: not measured).
    pub arm_full_speed_mps: f64,
}

/// A status request.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, ZeroCopySend)]
#[type_name("assist::StatusQuery")]
#[repr(C)]
pub struct StatusQuery {
    /// Echoed in the response.
    pub request_id: u64,
}

/// One input of a daemon, as its status reports it.
#[derive(Debug, Clone, Copy, Default, PartialEq, ZeroCopySend)]
#[repr(C)]
pub struct InputStatus {
    /// Topic name.
    pub topic: Name,
    /// Messages accepted.
    pub received: u64,
    /// Messages rejected (wrong schema, NaN, unknown names, ...).
    pub rejected: u64,
    /// Rate over the last seconds, Hz.
    pub rate_hz: f64,
    /// Age of the newest accepted data, s: of its acquisition stamp for a stamped topic, else since
    /// its arrival (negative: none yet).
    pub last_age_s: f64,
}

/// The marker detector's part of its [`DaemonStatus`].
#[derive(Debug, Clone, Copy, Default, PartialEq, ZeroCopySend)]
#[repr(C)]
pub struct MarkerDetectorStatus {
    /// Frames processed.
    pub frames: u64,
    /// Frames that could not be read or processed.
    pub frames_failed: u64,
    /// Detections of tag ids not in the tag map.
    pub unknown_tags: u64,
    /// Median frame-to-publish latency (acquisition to ObjectPoses sent), ms.
    pub latency_ms_p50: f64,
    /// 99th percentile of that latency, ms.
    pub latency_ms_p99: f64,
    /// Median detection time per frame, ms.
    pub detect_ms_p50: f64,
    /// Objects in the newest ObjectPoses.
    pub objects_seen: u32,
    /// 1 if the camera's pose came from the table's tags in the newest frame (else extrinsics).
    pub camera_from_table_tags: u32,
    /// Frames searched whole (with tracking, the rest were searched around the last tags).
    pub full_frames: u64,
    /// Frames a camera device gave that a newer one replaced before the daemon took them (it
    /// fell behind the camera's rate).
    pub frames_dropped: u64,
}

/// A daemon's answer to a [`StatusQuery`].
#[derive(Debug, Clone, Copy, ZeroCopySend)]
#[type_name("assist::DaemonStatus")]
#[repr(C)]
pub struct DaemonStatus {
    /// Header.
    pub header: Header,
    /// The query's id.
    pub request_id: u64,
    /// Daemon name.
    pub daemon: Name,
    /// Process id.
    pub pid: u32,
    /// 1 if degraded (stale inputs, no valid goals).
    pub degraded: u32,
    /// Seconds since start.
    pub uptime_s: f64,
    /// CPU time the process used since start (user + system, all threads), s.
    pub cpu_s: f64,
    /// Valid entries of `inputs`.
    pub n_inputs: u32,
    /// Valid goals currently published.
    pub goals_valid: u32,
    /// The inputs.
    pub inputs: [InputStatus; MAX_STATUS_INPUTS],
    /// Solver iterations so far.
    pub iterations: u64,
    /// Median iteration time, ms.
    pub iteration_ms_p50: f64,
    /// 99th percentile iteration time, ms.
    pub iteration_ms_p99: f64,
    /// Errors counted (failed solves, publish failures).
    pub errors: u64,
    /// c₂ of the current prediction.
    pub c2: f64,
    /// Largest row error relative to its tolerance.
    pub max_error_ratio: f64,
    /// The last error or rejection, truncated.
    pub last_error: [u8; 128],
    /// Goals currently published (solver only; `n_goals` valid).
    pub goals: [InterventionGoal; MAX_GOALS],
    /// Valid entries of `goals`.
    pub n_goals: u32,
    /// Solver only: the start its coupled solve runs from, 0-based (0 = the scenario's initial
    /// guess; it moves on when the robot adapter rejects a converged target).
    pub start: u32,
    /// REBA score of the newest sensed posture (skeleton adapter; 0 if not applicable).
    pub reba: f64,
    /// Robot adapter only (zero elsewhere).
    pub robot: RobotAdapterStatus,
    /// Marker detector only (zero elsewhere).
    pub marker: MarkerDetectorStatus,
    /// Solver only: the branch belief (zero elsewhere).
    pub belief: BeliefStatus,
}
