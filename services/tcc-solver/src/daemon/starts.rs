//! Another start when the robot rejects a goal's target. LM is local: the daemon's coupled solve
//! ends in one basin of the (multi-modal) cost, and nothing in the problem says whether the robot
//! can execute the intervention there (reach, collisions with the person: the robot adapter's
//! planner decides). When the adapter lists the current target of a goal as rejected (RobotState
//! `rejected_goals`), the coupled solve starts again from the next of [`Starts::count`] initial
//! guesses — the study's multistart headings of the intervened objects
//! (`assist_scenario::methods::turn_start`), the joints warm from the current solution — until a
//! converged target is not among the rejected ones, or every start has been tried (then the goals
//! stay not valid and the status says why). When the adapter lists no rejection any more (an
//! object moved, so it would plan again), every start may be tried again.

use assist_model::Pose;
use assist_scenario::methods::turn_start;
use assist_scenario::{MethodConfig, Scenario};
use assist_tcc::solver::{SolverError, TccSolver};
use assist_tcc::state::KeyframeState;
use assist_wire::same_target;

/// The starts of the coupled solve and the targets the robot rejected.
pub(super) struct Starts {
    /// The initial guess of start 0 (the scenario's), in which the starts turn the objects.
    initial: Vec<KeyframeState>,
    /// (keyframe, object) of the intervened objects' unknown poses.
    unknowns: Vec<(usize, usize)>,
    /// The start the coupled solve runs from, 0-based (0 = the scenario's initial guess).
    pub current: usize,
    /// Starts tried since the adapter last listed no rejection (the current one included).
    tried: usize,
    /// Starts available (1 when no intervened pose is an unknown: nothing to turn).
    pub count: usize,
    /// Targets the robot adapter currently lists as rejected: goal id, `t_table_object`, and
    /// whether the rejection holds for every heading (a symmetric object).
    rejected: Vec<(u64, Pose, bool)>,
}

impl Starts {
    /// The starts of `coupled`, turning the objects in `initial` (the scenario's built initial
    /// guess, or after a switch the warm states it was built from).
    pub fn new(scn: &Scenario, coupled: &TccSolver, initial: Vec<KeyframeState>) -> Self {
        let unknowns = scn.intervened_unknowns(coupled.problem());
        let count = if unknowns.is_empty() {
            1
        } else {
            MethodConfig::default().starts.max(1)
        };
        Self {
            initial,
            unknowns,
            current: 0,
            tried: 1,
            count,
            rejected: Vec::new(),
        }
    }

    /// The adapter's current rejections (from its newest RobotState); none means every start may
    /// be tried again.
    pub fn set_rejected(&mut self, rejected: Vec<(u64, Pose, bool)>) {
        if rejected.is_empty() {
            self.tried = 1;
        }
        self.rejected = rejected;
    }

    /// The rejections `old` knows (the robot's, by goal id), until the next RobotState.
    pub fn carry_rejected(&mut self, old: &Starts) {
        self.rejected.clone_from(&old.rejected);
    }

    /// The first goal whose target is among the rejected ones: `targets` yields (goal id, target).
    pub fn rejected_goal<'a>(&self, targets: impl IntoIterator<Item = (u64, &'a Pose)>) -> Option<u64> {
        targets.into_iter().find_map(|(id, t)| {
            self.rejected
                .iter()
                .any(|(rid, r, heading_free)| *rid == id && same_target(r, t, *heading_free))
                .then_some(id)
        })
    }

    /// True once the solve has left the scenario's initial guess for another start.
    pub fn restarted(&self) -> bool {
        self.current != 0 || self.tried > 1
    }

    /// True if every start has been tried since the rejections began.
    pub fn exhausted(&self) -> bool {
        self.tried >= self.count
    }

    /// The coupled solver of the next start, measured as `measured`, its joints warm from
    /// `current`; `None` when every start has been tried.
    pub fn next(
        &mut self,
        current: &TccSolver,
        measured: &KeyframeState,
    ) -> Result<Option<TccSolver>, SolverError> {
        if self.exhausted() {
            return Ok(None);
        }
        let start = (self.current + 1) % self.count;
        let mut states = self.initial.clone();
        for (st, warm) in states.iter_mut().zip(current.states()) {
            st.human_q.copy_from_slice(&warm.human_q);
            st.robot_q.copy_from_slice(&warm.robot_q);
        }
        turn_start(&mut states, &self.unknowns, start, self.count);
        // The same problem, cost and tunables (shared, not copied): only the solve starts anew.
        let mut solver = TccSolver::from_model(current.model.clone(), states)?;
        solver.set_measurement(measured)?;
        self.current = start;
        self.tried += 1;
        Ok(Some(solver))
    }
}
