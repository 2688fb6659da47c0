//! `tcc-solver work`: a fixed amount of solver work on a synthetic chain, for counting its machine
//! instructions and cache misses from outside (`scripts/solver_work.py` runs it under valgrind's
//! cachegrind). Wall time on this shared machine is noisy and includes the memory hierarchy; the
//! instruction count per unknown keyframe says whether the work itself grows linearly.

use std::path::Path;

use anyhow::{ensure, Result};
use assist_scenario::{synthetic, BuildOptions, Scenario};
use assist_tcc::solver::{SolverConfig, TccSolver};

use crate::bench::PartCase;

/// What to run after building the chain's problem (0 of either builds only: the baseline that
/// is subtracted).
#[derive(Debug, Clone, Copy)]
pub enum Work {
    /// `n` unit iterations (one of each part: kinematics, rows and Jacobian, cost and gradient, H
    /// assembly, numeric factorisation, one solve) at the initial guess.
    Units(usize),
    /// One solve from the initial guess until convergence, a stall or this many iterations.
    Solve(usize),
}

/// Builds the linear pour repeated as a chain of `keyframes` keyframes (its first sampled base
/// pose, seed 7) and runs `work`; prints one line `keyframes=… unknowns=… iterations=…`.
pub fn run(calibration: &Path, keyframes: usize, work: Work) -> Result<()> {
    ensure!(
        keyframes >= 2,
        "--keyframes must be at least 2 (the sensed keyframe and one more)"
    );
    let linear = Scenario::load_named(calibration, "linear_pour")?;
    let scn = Scenario::from_spec(
        synthetic::chain(&linear.spec, keyframes),
        &format!("chain of {keyframes}"),
        calibration,
    )?;
    let (unknowns, iterations) = match work {
        Work::Units(n) => {
            let mut case = PartCase::new(&scn)?;
            for _ in 0..n {
                case.unit()?;
            }
            (case.unknowns(), 0)
        }
        Work::Solve(max_iterations) => {
            let sensed = scn.sensed_state(&scn.sampled_bases(1, 7)[0])?;
            let built = scn.build(&sensed, BuildOptions::default())?;
            let mut solver =
                TccSolver::new(built.problem, built.cost, built.states, SolverConfig::default())?;
            let iterations = if max_iterations > 0 {
                solver.solve(max_iterations)?.iteration
            } else {
                0
            };
            (solver.problem().layout.n(), iterations)
        }
    };
    println!("keyframes={keyframes} unknowns={unknowns} iterations={iterations}");
    Ok(())
}
