//! Each measured posture projected onto the sensed keyframe's tasks (feet on the floor, cane tip
//! down, balance: a retargeted skeleton meets them only within its fit residual), one projector
//! iteration per turn of the loop, taking turns with the solves' iterations: a camera frame that
//! arrives meanwhile enters the solves and reaches the goals at once, not after the projection's
//! up to [`PROJECTION_ITERATIONS`] iterations (~30 ms). The projected posture enters the solves
//! (and its stamp what is published) when the projection converges, stalls or runs out of
//! iterations.

use assist_msgs::Header;

use super::{Daemon, PROJECTION_ITERATIONS};

/// A measured posture being projected.
#[derive(Debug, Clone, Copy)]
pub(super) struct Projection {
    /// The posture's header (its stamp and source sequence number enter with it).
    header: Header,
    /// Projector iterations done on it.
    iterations: usize,
}

impl Projection {
    /// The stamp of the posture being projected, ns.
    pub(super) fn stamp_ns(&self) -> u64 {
        self.header.stamp_ns
    }
}

impl Daemon {
    /// Starts projecting the measured posture `q` (stamped by `header`), warm-started from the
    /// last projection; it replaces one still being projected unless that one is newer. A posture the
    /// projector refuses enters as measured, reported.
    pub(super) fn start_projection(&mut self, q: Vec<f64>, header: Header) {
        if self
            .projection
            .is_some_and(|p| p.header.stamp_ns > header.stamp_ns)
        {
            return;
        }
        let mut m = self.measured.clone();
        m.human_q = q;
        match self.projector.set_measurement(&m) {
            Ok(()) => {
                self.projection = Some(Projection {
                    header,
                    iterations: 0,
                })
            }
            Err(e) => {
                self.problems.errors += 1;
                self.problems
                    .report(format!("projecting the measured posture failed: {e}"));
                self.projection = None;
                self.enter_posture(m.human_q, header);
            }
        }
    }

    /// One projector iteration on the posture being projected; the posture enters once the
    /// projection has converged, stalled or used its iterations. A posture the tasks cannot be met
    /// near enters as projected so far, reported (once per run of such postures).
    pub(super) fn project_step(&mut self) {
        let Some(mut p) = self.projection.take() else {
            return;
        };
        let r = match self.projector.iterate() {
            Ok(r) => r,
            Err(e) => {
                self.problems.errors += 1;
                self.problems
                    .report(format!("projecting the measured posture failed: {e}"));
                // Keyframe 0 holds the posture as measured.
                let q = self.projector.states()[0].human_q.clone();
                self.enter_posture(q, p.header);
                return;
            }
        };
        p.iterations += 1;
        if !(r.converged || r.stalled || p.iterations >= PROJECTION_ITERATIONS) {
            self.projection = Some(p);
            return;
        }
        if r.max_error_ratio <= 1.0 {
            self.projection_failing = false;
        } else {
            if !self.projection_failing {
                self.problems.report(format!(
                    "the measured posture is {:.1}× a tolerance away from the sensed keyframe's \
                     tasks after {} iterations",
                    r.max_error_ratio, p.iterations
                ));
            }
            self.projection_failing = true;
        }
        let q = self.projector.states()[1].human_q.clone();
        self.enter_posture(q, p.header);
    }

    /// The posture `q` (stamped by `header`) becomes the measurement of the solves' next
    /// iteration.
    fn enter_posture(&mut self, q: Vec<f64>, header: Header) {
        self.measured.human_q = q;
        if header.stamp_ns >= self.inputs.posture_stamp_ns {
            self.inputs.posture_stamp_ns = header.stamp_ns;
            self.inputs.posture_source_seq = header.source_seq;
        }
        self.measurement_pending = true;
    }
}
