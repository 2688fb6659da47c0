//! What the daemon publishes: the prediction of the published solve, the intervention goals of the
//! coupled one, and its status.

use assist_model::human::profile::Hand;
use assist_msgs::{
    DaemonStatus, Header, InterventionGoal, InterventionGoals, Name, Payload, Prediction, MAX_GOALS,
    MAX_HUMAN_JOINTS, MAX_KEYFRAMES, MAX_OBJECTS, MAX_ROBOT_JOINTS,
};
use assist_wire::pose_msg;

use super::{Daemon, Ports};

impl Daemon {
    /// Publishes the prediction and the goals, each written in place.
    pub(super) fn publish(&mut self, ports: &Ports) {
        let sent = ports
            .prediction
            .publish(|p| self.fill_prediction(p, ports.prediction.next_seq()))
            .and_then(|_| {
                ports
                    .goals
                    .publish(|g| self.fill_goals(g, ports.goals.next_seq()))
            });
        self.problems.count("publish", sent);
    }

    /// The newest measurements' stamp (the header's).
    fn newest_stamp_ns(&self) -> u64 {
        self.inputs.objects_stamp_ns.max(self.inputs.posture_stamp_ns)
    }

    /// The prediction (sequence number `seq`) of the published solve, written into `p` (zeroed).
    pub(super) fn fill_prediction(&self, p: &mut Prediction, seq: u64) {
        let s = self.solver(self.published());
        p.header = Header::new(seq, self.newest_stamp_ns());
        p.inputs = self.inputs;
        p.iteration = self.iterations;
        let kfs = s.problem().graph.keyframes();
        let st0 = &s.states()[0];
        p.n_keyframes = kfs.len().min(MAX_KEYFRAMES) as u32;
        p.nq = st0.human_q.len().min(MAX_HUMAN_JOINTS) as u32;
        p.robot_nq = st0.robot_q.len().min(MAX_ROBOT_JOINTS) as u32;
        p.n_objects = st0.objects.len().min(MAX_OBJECTS) as u32;
        p.max_error_ratio = s.report().max_error_ratio;
        p.c2 = s.report().cost.ergonomic;
        let weights = &s.cost().ergonomic.weights;
        for (k, (kf, m)) in kfs.iter().zip(p.keyframes.iter_mut()).enumerate() {
            let st = &s.states()[k];
            m.name = Name::new(&kf.name);
            m.parent = kf.parent.map_or(u32::MAX, |x| x as u32);
            m.branch = kf.branch;
            for (d, v) in m.human_q.iter_mut().zip(&st.human_q) {
                *d = *v;
            }
            for (d, v) in m.robot_q.iter_mut().zip(&st.robot_q) {
                *d = *v;
            }
            for (d, v) in m.objects.iter_mut().zip(&st.objects) {
                *d = pose_msg(v);
            }
            m.c2 = s.ergonomic_terms()[k].weighted(weights);
            m.weight = s.cost().keyframe_weight[k];
        }
    }

    /// The intervention goals (sequence number `seq`) of the coupled solve, written into `g`
    /// (zeroed).
    pub(super) fn fill_goals(&self, g: &mut InterventionGoals, seq: u64) {
        let s = &self.coupled;
        let valid = self.goals_valid();
        let gain = self.none.report().cost.ergonomic - s.report().cost.ergonomic;
        g.header = Header::new(seq, self.newest_stamp_ns());
        g.inputs = self.inputs;
        let goals = self
            .scn
            .interventions
            .iter()
            .zip(&self.goal_ids)
            .zip(&self.goal_keyframes);
        for (i, ((&(o, k, arm), &id), &k_full)) in goals.take(MAX_GOALS).enumerate() {
            let done = self.done.contains(&id);
            // The belief's rules: not for an object the person may be reaching for, not inside an
            // undecided branch.
            let allowed = self.belief.as_ref().is_none_or(|b| b.allows(o, k_full));
            g.goals[i] = InterventionGoal {
                id,
                object: Name::new(&self.names[o]),
                // A done goal: where the robot put the object.
                target: pose_msg(if done {
                    &self.measured.objects[o]
                } else {
                    &s.states()[k].objects[o]
                }),
                before_keyframe: Name::new(&s.problem().graph.keyframes()[k].name),
                arm: u32::from(arm == Hand::Right),
                valid: u32::from(valid && !done && allowed),
                done: u32::from(done),
                expected_gain: if done { 0.0 } else { gain },
            };
            g.count += 1;
        }
    }
}

impl Daemon {
    /// The daemon's part of its status (the skeleton fills pid, uptime, errors and the last
    /// error).
    pub(super) fn status(&self, st: &mut DaemonStatus) {
        st.n_inputs = 2;
        st.inputs[0] = self.objects_in.status();
        st.inputs[1] = self.posture_in.status();
        let published = self.published();
        let report = self.solver(published).report();
        // Degraded: stale inputs, a prediction that has not converged or misses its constraints, or
        // a target the robot rejected with no start left.
        let rejected_for_good = published == 0 && self.starts.exhausted() && self.rejected_goal().is_some();
        st.degraded = u32::from(
            !(self.fresh() && self.settled[published] && report.max_error_ratio <= 1.0) || rejected_for_good,
        );
        let mut goals = InterventionGoals::zeroed();
        self.fill_goals(&mut goals, 0);
        st.goals_valid = goals.goals[..goals.count as usize]
            .iter()
            .filter(|g| g.valid == 1)
            .count() as u32;
        st.iterations = self.iterations;
        [st.iteration_ms_p50, st.iteration_ms_p99] = self.iteration_ms.percentiles([0.5, 0.99]);
        st.c2 = report.cost.ergonomic;
        st.max_error_ratio = report.max_error_ratio;
        st.goals = goals.goals;
        st.n_goals = goals.count;
        st.start = self.starts.current as u32;
        if let Some(b) = &self.belief {
            b.status(&mut st.belief);
        }
    }
}
