//! The daemon's solving: a new measurement applied to both solves, one iteration at a time of the solve that needs it, and
//! another start when the robot rejects a converged target.

use std::time::Instant;

use assist_tcc::solver::TccSolver;

use super::Daemon;

impl Daemon {
    /// Goals may be executed: fresh inputs, a feasible prediction, and both solves (coupled and the
    /// no-intervention reference of the expected gain) have converged at least once. A goal the
    /// robot has done is not valid any more.
    pub(super) fn goals_valid(&self) -> bool {
        self.fresh()
            && self.settled[0]
            && self.settled[1]
            && self.coupled.report().max_error_ratio <= 1.0
            && self.rejected_goal().is_none()
    }

    /// A goal (not done) whose current target the robot adapter lists as rejected.
    pub(super) fn rejected_goal(&self) -> Option<u64> {
        let states = self.coupled.states();
        let targets = self
            .scn
            .interventions
            .iter()
            .zip(self.goal_ids())
            .filter(|(_, id)| !self.done.contains(id))
            .map(|(&(o, k, _), id)| (id, &states[k].objects[o]));
        self.starts.rejected_goal(targets)
    }

    /// Once the coupled solve has converged to a target the robot rejected, or a restarted solve
    /// stalls before converging (its start leads nowhere feasible): the next start (or, with none
    /// left, the goals stay not valid and the status says so). True if the coupled solve changed.
    pub(super) fn restart_if_rejected(&mut self) -> bool {
        let why = match self.rejected_goal() {
            Some(id) if self.settled[0] => format!("goal {id}: the robot rejected its target"),
            _ if self.starts.restarted() && !self.settled[0] && self.coupled.report().stalled => {
                format!("start {}: infeasible (stalled)", self.starts.current)
            }
            _ => return false,
        };
        match self.starts.next(&self.coupled, &self.measured) {
            Ok(Some(solver)) => {
                self.coupled = solver;
                self.settled[0] = false;
                self.next_iteration = Instant::now();
                self.problems.report(format!(
                    "{why}; solving again from start {} (of 0–{}: the intervened objects turned by {:.0}°)",
                    self.starts.current,
                    self.starts.count - 1,
                    360.0 * self.starts.current as f64 / self.starts.count as f64
                ));
            }
            Ok(None) => {
                if !self.starts_exhausted {
                    self.starts_exhausted = true;
                    self.problems.report(format!(
                        "{why}; every start (0–{}) rejected by the robot or infeasible: no \
                         executable intervention",
                        self.starts.count - 1
                    ));
                }
            }
            Err(e) => {
                self.problems.errors += 1;
                self.problems
                    .report(format!("{why}; restarting the solve failed: {e}"));
            }
        }
        true
    }

    /// Every intervention has been executed by the robot: the published prediction is then the
    /// no-intervention one (the objects stay where they now are).
    pub(super) fn all_done(&self) -> bool {
        self.goal_ids().all(|id| self.done.contains(&id))
    }

    /// Goal id of each intervention of the solved scenario (see [`super::goal_ids`]).
    pub(super) fn goal_ids(&self) -> impl Iterator<Item = u64> + '_ {
        self.goal_ids.iter().copied()
    }

    /// The solve whose prediction is published (0 coupled, 1 no intervention).
    pub(super) fn published(&self) -> usize {
        usize::from(self.all_done())
    }

    pub(super) fn solver(&self, which: usize) -> &TccSolver {
        if which == 0 {
            &self.coupled
        } else {
            &self.none
        }
    }

    fn solver_mut(&mut self, which: usize) -> &mut TccSolver {
        if which == 0 {
            &mut self.coupled
        } else {
            &mut self.none
        }
    }

    /// Both inputs' newest data were acquired within the allowed age (by their stamps).
    pub(super) fn fresh(&self) -> bool {
        let max = self.opts.max_input_age;
        let fresh = |s: &super::input_stats::InputStats| s.meter.data_age().is_some_and(|a| a <= max);
        fresh(&self.objects_in) && fresh(&self.posture_in)
    }

    /// The measurement into both solves.
    pub(super) fn apply_measurement(&mut self) {
        for solver in [&mut self.coupled, &mut self.none] {
            if let Err(e) = solver.set_measurement(&self.measured) {
                self.problems.errors += 1;
                self.problems.log(format_args!("measurement refused: {e}"));
            }
        }
    }

    /// Marks the solves that have converged as settled and logs a stall of the published one
    /// (once per stall: the row that keeps the prediction infeasible).
    pub(super) fn observe_solves(&mut self) {
        let published = self.published();
        for which in 0..2 {
            let r = self.solver(which).report();
            if r.converged {
                self.settled[which] = true;
            }
            if which != published {
                continue;
            }
            if r.stalled && !self.stall_logged {
                self.stall_logged = true;
                let worst = self
                    .solver(which)
                    .worst_row()
                    .map(|(n, r)| format!("{n} at {r:.1}× its tolerance"))
                    .unwrap_or_default();
                self.problems.report(format!(
                    "the prediction is infeasible (stalled): worst row {worst}"
                ));
            } else if !r.stalled {
                self.stall_logged = false;
            }
        }
    }

    /// Solve `which` needs iterations: it has neither converged nor stalled (the coupled one only
    /// while its prediction is the published one).
    pub(super) fn needs(&self, which: usize) -> bool {
        let r = self.solver(which).report();
        !(r.converged || r.stalled) && (which == 1 || self.published() == 0)
    }

    /// Some solve needs iterations.
    pub(super) fn working(&self) -> bool {
        self.needs(0) || self.needs(1)
    }

    /// One iteration of a solve that needs one (of every four turns three go to the coupled solve
    /// when both do, as the ticks shared them before); true if the solution or its convergence
    /// changed.
    pub(super) fn iterate_next(&mut self) -> bool {
        let which = match (self.needs(0), self.needs(1)) {
            (true, true) => usize::from(self.turns % 4 == 3),
            (true, false) => 0,
            (false, true) => 1,
            (false, false) => return false,
        };
        self.turns += 1;
        let was = self.solver(which).report();
        let t = Instant::now();
        let r = match self.solver_mut(which).iterate() {
            Ok(r) => r,
            Err(e) => {
                self.problems.errors += 1;
                self.problems
                    .report(format!("solve failed: {e}; restarting from the measurement"));
                let m = self.measured.clone();
                let _ = self.solver_mut(which).set_measurement(&m);
                return true;
            }
        };
        if which == self.published() {
            self.iterations += 1;
            self.iteration_ms.push(t.elapsed().as_secs_f64() * 1e3);
        }
        if which == 0 && r.converged && !was.converged && r.max_error_ratio <= 1.0 {
            if let Some(b) = self.belief.as_mut() {
                if let Err(e) = b.retarget(self.coupled.states()) {
                    self.problems.error("belief", format!("belief targets: {e:#}"));
                }
            }
        }
        r.accepted || r.converged != was.converged || r.stalled != was.stalled
    }
}
