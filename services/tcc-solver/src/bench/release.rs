//! The released-row policies compared ([`assist_tcc::solver::Release`]): the same solves under
//! each, interleaved (sample by sample, policy by policy), counting what each costs and whether it
//! converges.

use std::time::Instant;

use anyhow::Result;
use assist_scenario::{BuildOptions, Scenario};
use assist_tcc::solver::{Release, SolverConfig, TccSolver};
use serde::Serialize;

use super::MAX_ITERATIONS;

/// The policies, in the order of the report.
const POLICIES: [Release; 3] = [Release::EveryIteration, Release::Carried, Release::NextIteration];

/// One scenario under one policy: every sample solved with and without the interventions.
#[derive(Debug, Serialize)]
pub(super) struct PolicyCase {
    scenario: String,
    policy: String,
    solves: usize,
    converged: usize,
    iterations: usize,
    factorisations: usize,
    /// Mean c₂ (the ergonomic cost) of the converged solves.
    c2_mean: f64,
    /// Wall time of all its solves, ms.
    total_ms: f64,
}

/// Solves `samples` base poses (seed 7) of each scenario, with and without its interventions,
/// under every policy.
pub(super) fn compare(scenarios: &[Scenario], samples: usize) -> Result<Vec<PolicyCase>> {
    let mut cases = Vec::new();
    for scn in scenarios {
        let mut row: Vec<PolicyCase> = POLICIES
            .iter()
            .map(|p| PolicyCase {
                scenario: scn.spec.name.clone(),
                policy: format!("{p:?}"),
                solves: 0,
                converged: 0,
                iterations: 0,
                factorisations: 0,
                c2_mean: 0.0,
                total_ms: 0.0,
            })
            .collect();
        for base in scn.sampled_bases(samples, 7) {
            let sensed = scn.sensed_state(&base)?;
            for interventions in [true, false] {
                let opts = BuildOptions {
                    interventions,
                    ..BuildOptions::default()
                };
                for (case, &release) in row.iter_mut().zip(&POLICIES) {
                    let built = scn.build(&sensed, opts)?;
                    let config = SolverConfig {
                        release,
                        ..SolverConfig::default()
                    };
                    let mut solver = TccSolver::new(built.problem, built.cost, built.states, config)?;
                    let t = Instant::now();
                    for _ in 0..MAX_ITERATIONS {
                        let r = solver.iterate()?;
                        case.iterations += 1;
                        case.factorisations += r.factorizations;
                        if r.converged || r.stalled {
                            break;
                        }
                    }
                    case.total_ms += t.elapsed().as_secs_f64() * 1e3;
                    case.solves += 1;
                    let r = solver.report();
                    if r.converged {
                        case.converged += 1;
                        case.c2_mean += r.cost.ergonomic;
                    }
                }
            }
        }
        for c in &mut row {
            c.c2_mean /= c.converged.max(1) as f64;
        }
        cases.extend(row);
    }
    Ok(cases)
}

/// The comparison's Markdown section.
pub(super) fn markdown(cases: &[PolicyCase]) -> String {
    let mut s = String::from(
        "\n## When released rows take effect (`SolverConfig::release`)\n\nThe same solves under each policy, \
         interleaved: every sampled base pose (seed 7) with and without the interventions. EveryIteration decides \
         the released rows afresh each iteration and factorises again whenever it releases one; Carried keeps \
         them from the last iteration and factorises again when the set changes; NextIteration (the default) \
         applies a change from the next iteration on, so an iteration factorises once. Iterations and \
         factorisations are summed over the solves; time relative to Carried in the same run.\n\n\
         | scenario | policy | converged | iterations | factorisations / it. | mean c₂ (converged) | time vs Carried |\n\
         |---|---|---|---|---|---|---|\n",
    );
    for c in cases {
        let carried = cases
            .iter()
            .find(|o| o.scenario == c.scenario && o.policy == "Carried")
            .map_or(f64::NAN, |o| o.total_ms);
        s += &format!(
            "| {} | {} | {}/{} | {} | {:.2} | {:.4} | {:.2} |\n",
            c.scenario,
            c.policy,
            c.converged,
            c.solves,
            c.iterations,
            c.factorisations as f64 / c.iterations.max(1) as f64,
            c.c2_mean,
            c.total_ms / carried
        );
    }
    s
}
