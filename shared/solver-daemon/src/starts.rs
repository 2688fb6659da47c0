//! Another start when the robot rejects a goal's target. LM is local: the daemon's coupled solve
//! ends in one basin of the (multi-modal) cost, and nothing in the problem says whether the robot
//! can execute the intervention there (reach, collisions with the person: the robot adapter's
//! planner decides). When the adapter lists the current target of a goal as rejected (RobotState
//! `rejected_goals`), the coupled solve starts again from the next of [`Starts::count`] initial
//! guesses — the study's multistart headings of the intervened objects
//! (`assist_scenario::methods::turn_start`), the joints warm from the current solution — until a
//! converged target is not among the rejected ones, or the starts are used up (then the goals
//! stay not valid and the status says why).

use assist_model::Pose;
use assist_scenario::inputs::same_target;
use assist_scenario::methods::turn_start;
use assist_scenario::{MethodConfig, Scenario};
use assist_tcc::solver::{SolverError, TccSolver};
use assist_tcc::state::KeyframeState;

/// The starts of the coupled solve and the targets the robot rejected.
pub(crate) struct Starts {
    /// The initial guess of start 0 (the scenario's), in which the starts turn the objects.
    initial: Vec<KeyframeState>,
    /// (keyframe, object) of the intervened objects' unknown poses.
    unknowns: Vec<(usize, usize)>,
    /// The start the coupled solve runs from (0 = the scenario's initial guess).
    pub current: usize,
    /// Starts available (1 when no intervened pose is an unknown: nothing to turn).
    pub count: usize,
    /// Targets the robot adapter currently lists as rejected: goal id, `t_table_object`.
    pub rejected: Vec<(u64, Pose)>,
}

impl Starts {
    /// The starts of `coupled` (a solver fresh from the scenario's initial guess).
    pub fn new(scn: &Scenario, coupled: &TccSolver) -> Self {
        let unknowns = scn.intervened_unknowns(&coupled.problem);
        let count = if unknowns.is_empty() {
            1
        } else {
            MethodConfig::default().starts.max(1)
        };
        Self {
            initial: coupled.states().to_vec(),
            unknowns,
            current: 0,
            count,
            rejected: Vec::new(),
        }
    }

    /// The first goal whose target is among the rejected ones: `targets` yields (goal id, target).
    pub fn rejected_goal<'a>(&self, targets: impl IntoIterator<Item = (u64, &'a Pose)>) -> Option<u64> {
        targets.into_iter().find_map(|(id, t)| {
            self.rejected
                .iter()
                .any(|(rid, r)| *rid == id && same_target(r, t))
                .then_some(id)
        })
    }

    /// True if every start has been tried.
    pub fn exhausted(&self) -> bool {
        self.current + 1 >= self.count
    }

    /// The coupled solver of the next start, measured as `measured`, its joints warm from
    /// `current`; `None` when the starts are used up.
    pub fn next(
        &mut self,
        current: &TccSolver,
        measured: &KeyframeState,
    ) -> Result<Option<TccSolver>, SolverError> {
        if self.exhausted() {
            return Ok(None);
        }
        self.current += 1;
        let mut states = self.initial.clone();
        for (st, warm) in states.iter_mut().zip(current.states()) {
            st.human_q.copy_from_slice(&warm.human_q);
            st.robot_q.copy_from_slice(&warm.robot_q);
        }
        turn_start(&mut states, &self.unknowns, self.current, self.count);
        let mut solver = TccSolver::new(
            current.problem.clone(),
            current.cost.clone(),
            states,
            current.config,
        )?;
        solver.set_measurement(measured)?;
        Ok(Some(solver))
    }
}
