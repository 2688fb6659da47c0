//! The released-row policies compared ([`assist_tcc::solver::Release`]): the same solves under
//! each, interleaved (sample by sample, the policies' order rotated from one solve to the next),
//! counting what each costs and whether it converges.

use std::time::Instant;

use anyhow::Result;
use assist_scenario::{BuildOptions, Scenario};
use assist_tcc::solver::{Release, SolverConfig, TccSolver};
use serde::Serialize;

use super::MAX_ITERATIONS;

/// The policies with their names in the report, in its order.
const POLICIES: [(Release, &str); 3] = [
    (Release::Afresh, "Afresh"),
    (Release::AtOnce, "AtOnce"),
    (Release::NextIteration, "NextIteration"),
];

/// The policy the report's times are relative to.
const REFERENCE: &str = "AtOnce";

/// One scenario under one policy: every sample solved with and without the interventions.
#[derive(Debug, Serialize)]
pub(super) struct PolicyCase {
    scenario: String,
    policy: &'static str,
    solves: usize,
    converged: usize,
    iterations: usize,
    factorizations: usize,
    /// Solves that converged under every policy (the c₂ mean is over these).
    converged_under_all: usize,
    /// Mean c₂ (the ergonomic cost) over the solves that converged under every policy (NaN if
    /// none did).
    c2_mean: f64,
    /// Wall time of all its solves, ms.
    total_ms: f64,
}

/// Solves `samples` base poses (seed 7) of each scenario, with and without its interventions,
/// under every policy.
pub(super) fn compare(scenarios: &[Scenario], samples: usize) -> Result<Vec<PolicyCase>> {
    let mut cases = Vec::new();
    let mut solve = 0;
    for scn in scenarios {
        let mut row: Vec<PolicyCase> = POLICIES
            .iter()
            .map(|&(_, policy)| PolicyCase {
                scenario: scn.spec.name.clone(),
                policy,
                solves: 0,
                converged: 0,
                iterations: 0,
                factorizations: 0,
                converged_under_all: 0,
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
                let mut c2 = [None; POLICIES.len()];
                for k in 0..POLICIES.len() {
                    // Rotated, so that no policy always runs first (or last) after a build.
                    let i = (k + solve) % POLICIES.len();
                    let case = &mut row[i];
                    let built = scn.build(&sensed, opts)?;
                    let config = SolverConfig {
                        release: POLICIES[i].0,
                        ..SolverConfig::default()
                    };
                    let mut solver = TccSolver::new(built.problem, built.cost, built.states, config)?;
                    let t = Instant::now();
                    for _ in 0..MAX_ITERATIONS {
                        let r = solver.iterate()?;
                        case.iterations += 1;
                        case.factorizations += r.factorizations;
                        if r.converged || r.stalled {
                            break;
                        }
                    }
                    case.total_ms += t.elapsed().as_secs_f64() * 1e3;
                    case.solves += 1;
                    let r = solver.report();
                    if r.converged {
                        case.converged += 1;
                        c2[i] = Some(r.cost.ergonomic);
                    }
                }
                solve += 1;
                if c2.iter().all(Option::is_some) {
                    for (case, c) in row.iter_mut().zip(c2.iter().flatten()) {
                        case.converged_under_all += 1;
                        case.c2_mean += c;
                    }
                }
            }
        }
        for c in &mut row {
            c.c2_mean = if c.converged_under_all == 0 {
                f64::NAN
            } else {
                c.c2_mean / c.converged_under_all as f64
            };
        }
        cases.extend(row);
    }
    Ok(cases)
}

/// The comparison's Markdown section.
pub(super) fn markdown(cases: &[PolicyCase]) -> String {
    let mut s = String::from(
        "\n## When released rows take effect (`SolverConfig::release`)\n\nThe same solves under each policy, \
         interleaved (their order rotated from one solve to the next): every sampled base pose (seed 7) with and \
         without the interventions. Afresh decides the released rows afresh each iteration and factorises again \
         whenever it releases one; AtOnce keeps them from the last iteration and factorises again when the set \
         changes; NextIteration (the default) applies a change from the next iteration on, so an iteration \
         factorises once. Iterations and factorisations are summed over the solves; c₂ is the mean over the \
         solves that converged under every policy; time relative to AtOnce in the same run.\n\n\
         | scenario | policy | converged | iterations | factorisations / it. | mean c₂ (converged under all) | time vs AtOnce |\n\
         |---|---|---|---|---|---|---|\n",
    );
    for c in cases {
        let reference = cases
            .iter()
            .find(|o| o.scenario == c.scenario && o.policy == REFERENCE)
            .map_or(f64::NAN, |o| o.total_ms);
        s += &format!(
            "| {} | {} | {}/{} | {} | {:.2} | {:.4} | {:.2} |\n",
            c.scenario,
            c.policy,
            c.converged,
            c.solves,
            c.iterations,
            c.factorizations as f64 / c.iterations.max(1) as f64,
            c.c2_mean,
            c.total_ms / reference
        );
    }
    s
}
