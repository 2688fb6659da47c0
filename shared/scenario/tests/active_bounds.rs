//! The multipliers of the active bounds (`TccSolver::active_bounds`) are the optimum's sensitivity
//! to the bounds: relaxing a binding bound by δ lowers the converged cost by about multiplier × δ.

mod common;

use assist_scenario::BuildOptions;
use assist_tcc::solver::{SolverConfig, TccSolver};

/// Relaxation of each tested bound, row units (m).
const DELTA: f64 = 2e-3;

#[test]
fn relaxing_a_binding_bound_lowers_the_cost_by_its_multiplier() {
    let scn = common::load("linear_pour");
    let sensed = scn.sensed_state(&scn.sampled_bases(1, 7)[0]).unwrap();
    let built = scn.build(&sensed, BuildOptions::default()).unwrap();
    let mut solver = TccSolver::new(
        built.problem.clone(),
        built.cost.clone(),
        built.states,
        SolverConfig::default(),
    )
    .unwrap();
    assert!(solver.solve(common::MAX_ITERATIONS).unwrap().converged);
    // The same problem re-solved from its solution: the reference (a re-solve goes on lowering the
    // cost a little past where the first one stopped).
    let resolve = |problem: assist_tcc::problem::Problem, from: &[assist_tcc::state::KeyframeState]| {
        let mut s = TccSolver::new(
            problem,
            built.cost.clone(),
            from.to_vec(),
            SolverConfig::default(),
        )
        .unwrap();
        assert!(s.solve(common::MAX_ITERATIONS).unwrap().converged);
        s.report().cost.total
    };
    let c0 = resolve(built.problem.clone(), solver.states());
    eprintln!("first solve {:.5}, re-solved {c0:.5}", solver.report().cost.total);
    let mut bounds = solver.active_bounds().unwrap();
    bounds.sort_by(|a, b| b.multiplier.total_cmp(&a.multiplier));
    // The three most binding bounds (on this solution all in m: the bottle's height and offset
    // over the glass while pouring, the bottle's distance from the glass).
    let tested: Vec<_> = bounds.iter().take(3).collect();
    assert!(tested.iter().all(|b| b.multiplier > 0.1), "{bounds:?}");
    for bound in tested {
        let mut problem = built.problem.clone();
        let b = problem.blocks.iter().position(|b| b.name == bound.block).unwrap();
        if bound.upper {
            problem.blocks[b].hi[bound.row] += DELTA;
        } else {
            problem.blocks[b].lo[bound.row] -= DELTA;
        }
        // From the first solution: the same basin.
        let drop = c0 - resolve(problem, solver.states());
        let predicted = bound.multiplier * DELTA;
        eprintln!(
            "{}[{}] ({}): multiplier {:.3}, cost drop {drop:.5} against {predicted:.5} predicted",
            bound.block,
            bound.row,
            if bound.upper { "upper" } else { "lower" },
            bound.multiplier
        );
        assert!(
            (drop - predicted).abs() < 0.3 * predicted,
            "{}: drop {drop} vs predicted {predicted}",
            bound.block
        );
    }
}
