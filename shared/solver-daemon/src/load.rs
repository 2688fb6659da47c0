//! Loading the daemon's scenario: the scenario, the sensed state and the three solvers (coupled,
//! no intervention, the measurement projector); a scenario that fails to load is reported in the
//! status and tried again.

use std::path::Path;
use std::time::{Duration, Instant};

use anyhow::Result;
use assist_ipc::{status_reply, Ipc, StatusServer};
use assist_msgs::fixed_text;
use assist_msgs::services::daemons;
use assist_scenario::{BuildOptions, Scenario};
use assist_tcc::solver::{SolverConfig, TccSolver};
use assist_tcc::state::KeyframeState;

/// The scenario and its solvers, ready for the loop.
/// The scenario and its solvers.
pub(crate) struct Loaded {
    pub scn: Scenario,
    pub measured: KeyframeState,
    pub coupled: TccSolver,
    pub none: TccSolver,
    pub projector: TccSolver,
}

fn load(calibration: &Path, scenario: &Path) -> Result<Loaded> {
    let scn = Scenario::load(scenario, calibration)?;
    let base = assist_scenario::build::planar_pose(&scn.spec.human.base);
    let measured = scn.sensed_state(&base)?;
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
    Ok(Loaded {
        scn,
        measured,
        coupled,
        none,
        projector,
    })
}

/// How often a scenario that fails to load is tried again.
const RELOAD_PERIOD: Duration = Duration::from_secs(2);

/// Loads the scenario, trying again every [`RELOAD_PERIOD`] while it fails; meanwhile the status
/// answers degraded with the error (and the count of failed loads), so a broken scenario file is
/// reported and fixed in place rather than crash-looping the daemon. `None`: a signal came first.
pub(crate) fn wait_for_scenario(
    node: &iceoryx2::prelude::Node<Ipc>,
    status: &StatusServer,
    calibration: &Path,
    scenario: &Path,
) -> Result<Option<Loaded>> {
    let started = Instant::now();
    let (mut errors, mut last_error) = (0u64, String::new());
    loop {
        match load(calibration, scenario) {
            Ok(l) => return Ok(Some(l)),
            Err(e) => {
                let message = format!("scenario {}: {e:#}", scenario.display());
                if message != last_error {
                    eprintln!(
                        "tcc-solver: {message}; trying again every {} s",
                        RELOAD_PERIOD.as_secs()
                    );
                }
                errors += 1;
                last_error = message;
            }
        }
        let until = Instant::now() + RELOAD_PERIOD;
        while Instant::now() < until {
            if node.wait(Duration::from_millis(50)).is_err() {
                return Ok(None);
            }
            status.serve(|rid| {
                let mut st = status_reply(daemons::TCC_SOLVER, rid, started);
                st.degraded = 1;
                st.errors = errors;
                st.last_error = fixed_text(&last_error);
                st
            })?;
        }
    }
}
