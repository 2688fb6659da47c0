//! The adapter's outgoing messages: each started command, the robot's state, and (simulation) the
//! poses of the objects it moved.

use assist_ipc::now_ns;
use assist_model::Pose;
use assist_msgs::{
    Header, Name, ObjectPoses, RejectedGoal, RobotCommand, RobotState, TrajectoryPoint, MAX_GOALS,
    MAX_OBJECTS,
};
use assist_robot::driver::Driver;
use assist_robot::ArmCommand;
use assist_wire::pose_msg;

use crate::adapter::{motion_code, Adapter};

/// The command message (sequence number `seq`) of a driver command that moves `object` to
/// `target`, written into `m` (zeroed: a loaned sample).
pub fn command_msg(m: &mut RobotCommand, cmd: &ArmCommand, object: &str, target: &Pose, seq: u64) {
    m.header = Header::new(seq, now_ns());
    m.goal_id = cmd.goal_id;
    m.object = Name::new(object);
    m.target = pose_msg(target);
    m.arm = cmd.arm.index() as u32;
    if let Some(c) = cmd.contact {
        m.kind = motion_code(c.kind);
        m.contact_start_s = c.start_s;
        m.contact_end_s = c.end_s;
    }
    m.n_points = cmd.points.len().min(m.points.len()) as u32;
    for (d, (t, p, v)) in m.points.iter_mut().zip(&cmd.points) {
        let mut q = [0.0; 7];
        let mut qd = [0.0; 7];
        q.copy_from_slice(&p[..7]);
        qd.copy_from_slice(&v[..7]);
        *d = TrajectoryPoint {
            time_s: *t,
            q,
            qd,
            gripper_m: p[7],
            gripper_mps: v[7],
        };
    }
}

/// The robot's state at control cycle `cycle` (stamped now): joints, mode, the newest executed
/// goals of `done` (oldest first) and the targets the adapter rejected in the world as it is now;
/// written into `st` (zeroed).
pub fn state_msg<D: Driver>(st: &mut RobotState, adapter: &Adapter<D>, done: &[u64], seq: u64, cycle: u64) {
    st.header = Header::from_source(seq, now_ns(), cycle);
    let q = adapter.driver_positions();
    st.nq = q.len() as u32;
    st.q[..q.len()].copy_from_slice(q);
    let a = adapter.status();
    st.mode = a.mode;
    st.goal_id = a.active_goal;
    let recent = &done[done.len().saturating_sub(MAX_GOALS)..];
    st.done_goals[..recent.len()].copy_from_slice(recent);
    st.n_done_goals = recent.len() as u32;
    let rejected = adapter.rejected_targets();
    for (slot, &(id, target, heading_free)) in st.rejected_goals.iter_mut().zip(&rejected) {
        *slot = RejectedGoal {
            id,
            target: pose_msg(&target),
            heading_free: u32::from(heading_free),
            reserved: 0,
        };
    }
    st.n_rejected_goals = rejected.len() as u32;
}

/// The poses of the objects the simulated robot moved (`moved`: object index and
/// `t_table_object`), marked with this process's pid so that the adapter skips its own; written
/// into `m` (zeroed).
pub fn moved_objects_msg(m: &mut ObjectPoses, names: &[String], moved: &[(usize, Pose)], seq: u64) {
    m.header = Header::new(seq, now_ns());
    m.source_pid = std::process::id();
    for (slot, (o, p)) in m.objects.iter_mut().zip(moved.iter().take(MAX_OBJECTS)) {
        slot.name = Name::new(&names[*o]);
        slot.pose = pose_msg(p);
        m.count += 1;
    }
}
