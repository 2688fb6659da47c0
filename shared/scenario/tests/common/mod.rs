//! Shared helpers of the scenario tests: the calibration folder, loading, solving.
#![allow(dead_code)]

use std::path::PathBuf;

use assist_scenario::{BuildOptions, Scenario};
use assist_tcc::solver::{IterationReport, SolverConfig, TccSolver};

/// Iterations allowed to one solve in the tests.
pub const MAX_ITERATIONS: usize = 600;

pub fn calibration() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../calibration")
}

pub fn load(name: &str) -> Scenario {
    Scenario::load_named(&calibration(), name).unwrap()
}

/// Sensed posture for base sample `i` (seed 7), then the solve with `opts`.
pub fn solve(scn: &Scenario, sample: usize, opts: BuildOptions) -> (TccSolver, IterationReport) {
    let base = scn.sampled_bases(sample + 1, 7)[sample];
    let sensed = scn.sensed_state(&base).unwrap();
    let built = scn.build(&sensed, opts).unwrap();
    let mut solver =
        TccSolver::new(built.problem, built.cost, built.states, SolverConfig::default()).unwrap();
    let report = solver.solve(MAX_ITERATIONS).unwrap();
    (solver, report)
}

pub const NO_INTERVENTION: BuildOptions = BuildOptions {
    interventions: false,
    algorithm1: true,
    alone: false,
};
