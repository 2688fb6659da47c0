//! Loading the daemon's scenario: the scenario, the sensed state, the three solvers (coupled, no
//! intervention, the measurement projector) and a tree's branch belief; a scenario that fails to
//! load (a bad `[belief]` too) is reported in the status and tried again.

use std::path::Path;
use std::time::{Duration, Instant};

use anyhow::Result;
use assist_ipc::{DaemonCore, Problems};
use assist_scenario::{BuildOptions, Scenario};
use assist_tcc::solver::{SolverConfig, TccSolver};
use assist_tcc::state::KeyframeState;

use super::belief::BeliefTrack;

/// The scenario and its solvers, ready for the loop.
pub(super) struct Loaded {
    pub scn: Scenario,
    pub measured: KeyframeState,
    pub coupled: TccSolver,
    pub none: TccSolver,
    pub projector: TccSolver,
    /// The branch belief of a tree scenario (its targets from the coupled solve run to its end
    /// once at the nominal pose).
    pub belief: Option<BeliefTrack>,
}

fn load(calibration: &Path, scenario: &Path, problems: &mut Problems) -> Result<Loaded> {
    let scn = Scenario::load(scenario, calibration)?;
    let measured = scn.sensed_state(&scn.world.t_table_pelvis)?;
    let config = SolverConfig::default();
    let solver = |interventions| -> Result<TccSolver> {
        let b = scn.build(
            &measured,
            BuildOptions {
                interventions,
                ..BuildOptions::default()
            },
        )?;
        Ok(TccSolver::new(b.problem, b.cost, b.states, config)?)
    };
    let (coupled, none) = (solver(true)?, solver(false)?);
    let projector = scn.measurement_projector(&measured)?;
    // A tree's belief needs its targets from a solve; a chain has none.
    let (belief, coupled) = if scn.branching().is_some() {
        let mut first = TccSolver::from_model(coupled.model.clone(), coupled.states().to_vec())?;
        first.solve(SOLVE_ITERATIONS)?;
        let belief = BeliefTrack::new(&scn, first.states(), problems)?;
        // A prior that re-weights the branches: the solve starts where its weights want it
        // (the hedge's basin is not always theirs).
        // A failure here costs only the better start: the solve starts as without a prior.
        let coupled = match belief.as_ref().and_then(BeliefTrack::prior_reweight) {
            Some(w) => match scn.weighted_start(&measured, &first, &w, SOLVE_ITERATIONS) {
                Ok(start) => {
                    problems.log(format_args!(
                        "prior weights {w:.3?}: solving from the best of the hedge and the branches' own optima"
                    ));
                    TccSolver::from_model(coupled.model.clone(), start)?
                }
                Err(e) => {
                    problems.error(
                        "belief prior",
                        format!("the prior's start: {e}; solving from the built one"),
                    );
                    coupled
                }
            },
            None => coupled,
        };
        (belief, coupled)
    } else {
        (None, coupled)
    };
    Ok(Loaded {
        scn,
        measured,
        coupled,
        none,
        projector,
        belief,
    })
}

/// Iterations of the solve the belief's targets come from.
const SOLVE_ITERATIONS: usize = 600;

/// How often a scenario that fails to load is tried again.
const RELOAD_PERIOD: Duration = Duration::from_secs(2);

/// Loads the scenario, trying again every [`RELOAD_PERIOD`] while it fails; meanwhile the status
/// answers degraded with the error (and the count of failed loads), so a broken scenario file is
/// reported and fixed in place rather than crash-looping the daemon. `None`: a signal came first.
pub(super) fn wait_for_scenario(
    core: &DaemonCore,
    problems: &mut Problems,
    calibration: &Path,
    scenario: &Path,
) -> Result<Option<Loaded>> {
    let waitset = core.waitset()?;
    let _status = waitset.attach_notification(&core.status.listener)?;
    let mut fired = Vec::new();
    loop {
        match load(calibration, scenario, problems) {
            Ok(l) => return Ok(Some(l)),
            Err(e) => {
                let message = format!("scenario {}: {e:#}", scenario.display());
                if message != problems.last_error {
                    problems.log(format_args!(
                        "{message}; trying again every {} s",
                        RELOAD_PERIOD.as_secs()
                    ));
                }
                problems.errors += 1;
                problems.last_error = message;
            }
        }
        let until = Instant::now() + RELOAD_PERIOD;
        while Instant::now() < until {
            if !core.wait(&waitset, Some(until), &mut fired)? {
                return Ok(None);
            }
            core.answer_status(problems, |p| p, |_, st| st.degraded = 1)?;
        }
    }
}
