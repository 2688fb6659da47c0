//! Loading the daemon's scenario: the scenario, the sensed state, the three solvers (coupled, no
//! intervention, the measurement projector) and a tree's branch belief; a scenario that fails to
//! load (a bad `[belief]` too) is reported in the status and tried again.

use std::path::Path;
use std::time::{Duration, Instant};

use anyhow::Result;
use assist_ipc::{DaemonCore, Problems};
use assist_scenario::{BuildOptions, MethodConfig, Scenario};
use assist_tcc::solver::{SolverConfig, TccSolver};
use assist_tcc::state::KeyframeState;

use super::belief::BeliefTrack;

/// The scenario and its solvers, ready for the loop.
pub(super) struct Loaded {
    pub scn: Scenario,
    pub measured: KeyframeState,
    /// The coupled solve's built initial guess, in which restarts turn the intervened objects
    /// (the solve itself may start elsewhere: [`prior_start`]).
    pub initial: Vec<KeyframeState>,
    pub coupled: TccSolver,
    pub none: TccSolver,
    pub projector: TccSolver,
    /// The branch belief of a tree scenario (its targets from the coupled solve's multistart at
    /// the nominal pose, where a tree's coupled solve starts).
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
    let initial = coupled.states().to_vec();
    // A tree's belief needs its targets from a solve; a chain has none.
    let (belief, coupled) = if scn.branching().is_some() {
        let first = scn.hedge(&measured, &MethodConfig::default())?;
        let belief = BeliefTrack::new(&scn, first.states(), problems)?;
        let coupled = match belief.as_ref().and_then(BeliefTrack::prior_reweight) {
            Some(w) => prior_start(&scn, &measured, first, &w, problems),
            None => first,
        };
        (belief, coupled)
    } else {
        (None, coupled)
    };
    Ok(Loaded {
        scn,
        measured,
        initial,
        coupled,
        none,
        projector,
        belief,
    })
}

/// The coupled solve started where a prior's branch weights `w` want it
/// ([`Scenario::weighted_start`] from the hedge `first`, which is its own fallback); a failure
/// costs only the better start (counted and logged).
fn prior_start(
    scn: &Scenario,
    measured: &KeyframeState,
    first: TccSolver,
    w: &[f64],
    problems: &mut Problems,
) -> TccSolver {
    let max_iterations = MethodConfig::default().max_iterations;
    let started = scn
        .weighted_start(measured, &first, w, max_iterations)
        .map_err(anyhow::Error::from)
        .and_then(|found| {
            for (c, e) in &found.failed {
                problems.error("belief prior", format!("the prior's start, candidate {c}: {e}"));
            }
            let from = match found.candidate {
                None => "the hedge (no start converged)".to_string(),
                Some(0) => "the hedge".to_string(),
                Some(c) => format!("branch {}'s own optimum", c - 1),
            };
            problems.log(format_args!("prior weights {w:.3?}: solving from {from}"));
            Ok(TccSolver::from_model(first.model.clone(), found.states)?)
        });
    started.unwrap_or_else(|e| {
        problems.error(
            "belief prior",
            format!("the prior's start: {e:#}; solving from the hedge"),
        );
        first
    })
}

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
