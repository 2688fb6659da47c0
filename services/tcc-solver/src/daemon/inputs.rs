//! What the daemon receives: object poses and postures (checked, stamped, then measured), the
//! robot's state (executed goals, rejected targets), and inputs that fell silent.

use std::time::Duration;

use assist_ipc::{now_ns, receive_checked, TopicSubscriber};
use assist_msgs::services;
use assist_msgs::{HumanPosture, ObjectPoses, RobotState};
use assist_wire::{check_object_poses, check_posture, check_robot_state, check_stamp};
use assist_world::rest_on_table;

use super::{Daemon, Fresh};

impl Daemon {
    pub(super) fn on_objects(&mut self, sub: &TopicSubscriber<ObjectPoses>) {
        let max_age = self.max_age_ns();
        let (names, measured, stamps) = (&self.names, &mut self.measured, &mut self.inputs);
        let (mut changed, stamp_before) = (false, stamps.objects_stamp_ns);
        let n = receive_checked(
            sub,
            services::OBJECT_POSES,
            &mut self.objects_in.meter,
            &mut self.problems,
            |m| {
                check_stamp("ObjectPoses", &m.header, now_ns(), max_age)?;
                check_object_poses(m, names).map(|poses| Some((poses, m.header)))
            },
            |_, (poses, header)| {
                for (o, p) in poses {
                    let resting = rest_on_table(&p);
                    // The same pose again (an object the robot reports at rest) is no new
                    // measurement: the solve goes on undisturbed.
                    changed |= measured.objects[o] != resting;
                    measured.objects[o] = resting;
                }
                if header.stamp_ns >= stamps.objects_stamp_ns {
                    stamps.objects_stamp_ns = header.stamp_ns;
                    stamps.objects_source_seq = header.source_seq;
                }
            },
        );
        if n > 0 {
            self.objects_in.silent = false;
        }
        self.measurement_pending |= changed;
        // The same poses measured again (a still scene) confirm what is published: it goes out
        // again at once with the newer stamp (the goals stay fresh), the solves undisturbed.
        let confirmed = !changed && self.inputs.objects_stamp_ns > stamp_before;
        if confirmed && self.publishing == Fresh::Published {
            self.dirty = true;
            self.publishing = Fresh::Solved;
        }
    }

    pub(super) fn on_posture(&mut self, sub: &TopicSubscriber<HumanPosture>) {
        let (nq, max_age) = (self.scn.world.subject.model.nq(), self.max_age_ns());
        let mut postures = Vec::new();
        let n = receive_checked(
            sub,
            services::HUMAN_POSTURE,
            &mut self.posture_in.meter,
            &mut self.problems,
            |m| {
                check_stamp("HumanPosture", &m.header, now_ns(), max_age)?;
                // A repeated publication of the same fit (the same Kinect frame) is not a new
                // measurement.
                let newest = match &self.projection {
                    Some(p) => p.stamp_ns().max(self.inputs.posture_stamp_ns),
                    None => self.inputs.posture_stamp_ns,
                };
                if m.header.stamp_ns == newest && m.header.stamp_ns != 0 {
                    return Ok(None);
                }
                check_posture(m, nq).map(|q| Some((q, m.header)))
            },
            |_, p| postures.push(p),
        );
        // Only the newest enters (it replaces one still being projected).
        if let Some((q, header)) = postures.into_iter().max_by_key(|(_, h)| h.stamp_ns) {
            if let Some(b) = &mut self.belief {
                b.observe(header.stamp_ns, &q);
            }
            self.start_projection(q, header);
        }
        if n > 0 {
            self.posture_in.silent = false;
        }
    }

    pub(super) fn on_robot(&mut self, sub: &TopicSubscriber<RobotState>) {
        let mut newly_done = Vec::new();
        let max_age = self.max_age_ns();
        let (starts, exhausted) = (&mut self.starts, &mut self.starts_exhausted);
        let rejected_before = self.robot_in.rejected;
        receive_checked(
            sub,
            services::ROBOT_STATE,
            &mut self.robot_in,
            &mut self.problems,
            |m| {
                check_stamp("RobotState", &m.header, now_ns(), max_age)?;
                check_robot_state(m).map(Some)
            },
            |_, (done, rejected)| {
                newly_done.extend(done);
                starts.set_rejected(rejected);
                if *exhausted && !starts.exhausted() {
                    *exhausted = false;
                }
            },
        );
        // A bad RobotState is an error of the robot adapter, not only a rejected input.
        self.problems.errors += self.robot_in.rejected - rejected_before;
        for id in newly_done {
            if self.goal_ids().any(|g| g == id) && self.done.insert(id) {
                self.problems.log(format_args!(
                    "goal {id} executed by the robot; predicting without it from now on"
                ));
                self.measurement_pending = true;
            }
        }
    }

    /// Input `which` (ObjectPoses, HumanPosture) was silent for the allowed age: logged once per
    /// silence; the goals go invalid, so the next publication says so.
    pub(super) fn on_silence(&mut self, objects: bool, max_age: Duration) {
        let stats = if objects {
            &mut self.objects_in
        } else {
            &mut self.posture_in
        };
        stats.missed_deadline(&self.problems, max_age);
        self.dirty = true;
    }
}
