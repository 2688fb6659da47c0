//! Solver variants compared on the same solves: the released-row policies
//! ([`assist_tcc::solver::Release`]) and the hierarchies ([`assist_tcc::solver::Hierarchy`]).
//! Every sample is solved under each variant, interleaved (the variants' order rotated from one
//! solve to the next), counting what each costs and whether it converges.

use std::time::Instant;

use anyhow::Result;
use assist_scenario::{BuildOptions, Scenario};
use assist_stats::quantile_of;
use assist_tcc::solver::{Hierarchy, Release, SolverConfig, TccSolver};
use serde::Serialize;

use super::MAX_ITERATIONS;

/// The release policies' names in the reports.
pub(super) fn policy_name(release: Release) -> &'static str {
    match release {
        Release::Afresh => "Afresh",
        Release::AtOnce => "AtOnce",
        Release::NextIteration => "NextIteration",
    }
}

/// The release policies, in the report's order (the other tunables the defaults).
pub(super) fn policies() -> Vec<SolverConfig> {
    [Release::Afresh, Release::AtOnce, Release::NextIteration]
        .map(|release| SolverConfig {
            release,
            ..SolverConfig::default()
        })
        .to_vec()
}

/// The hierarchies, in the report's order (the other tunables the defaults).
pub(super) fn hierarchies() -> Vec<SolverConfig> {
    Hierarchy::ALL
        .map(|hierarchy| SolverConfig {
            hierarchy,
            ..SolverConfig::default()
        })
        .to_vec()
}

/// One scenario under one variant: every sample solved with and without the interventions.
#[derive(Debug, Serialize)]
pub(super) struct VariantCase {
    scenario: String,
    /// The release policy.
    policy: &'static str,
    /// The hierarchy.
    hierarchy: &'static str,
    solves: usize,
    converged: usize,
    iterations: usize,
    factorizations: usize,
    /// Solves that converged under every variant (the means are over these).
    converged_under_all: usize,
    /// Mean c₂ (the ergonomic cost) over the solves that converged under every variant (NaN if
    /// none did).
    c2_mean: f64,
    /// Mean c₁ (motion and joint-limit barrier) over the same solves.
    c1_mean: f64,
    /// Each of those solves' iterations, in solve order.
    iterations_per_solve: Vec<usize>,
    /// Wall time of all its solves, ms.
    total_ms: f64,
}

impl VariantCase {
    fn new(scenario: &str, config: &SolverConfig) -> Self {
        Self {
            scenario: scenario.to_owned(),
            policy: policy_name(config.release),
            hierarchy: config.hierarchy.name(),
            solves: 0,
            converged: 0,
            iterations: 0,
            factorizations: 0,
            converged_under_all: 0,
            c2_mean: 0.0,
            c1_mean: 0.0,
            iterations_per_solve: Vec::new(),
            total_ms: 0.0,
        }
    }
}

/// Solves `samples` base poses (seed 7) of each scenario, with and without its interventions,
/// under every variant.
pub(super) fn compare(
    scenarios: &[Scenario],
    samples: usize,
    variants: &[SolverConfig],
) -> Result<Vec<VariantCase>> {
    let mut cases = Vec::new();
    let mut solve = 0;
    for scn in scenarios {
        let mut row: Vec<VariantCase> = variants
            .iter()
            .map(|c| VariantCase::new(&scn.spec.name, c))
            .collect();
        for base in scn.sampled_bases(samples, 7) {
            let sensed = scn.sensed_state(&base)?;
            for interventions in [true, false] {
                let opts = BuildOptions {
                    interventions,
                    ..BuildOptions::default()
                };
                let mut ends = vec![None; variants.len()];
                for k in 0..variants.len() {
                    // Rotated, so that no variant always runs first (or last) after a build.
                    let i = (k + solve) % variants.len();
                    ends[i] = solve_one(scn, &sensed, opts, variants[i], &mut row[i])?;
                }
                solve += 1;
                if ends.iter().all(Option::is_some) {
                    for (case, end) in row.iter_mut().zip(ends.iter().flatten()) {
                        case.converged_under_all += 1;
                        case.c2_mean += end.0;
                        case.c1_mean += end.1;
                        case.iterations_per_solve.push(end.2);
                    }
                }
            }
        }
        for c in &mut row {
            let n = c.converged_under_all as f64;
            (c.c2_mean, c.c1_mean) = if n == 0.0 {
                (f64::NAN, f64::NAN)
            } else {
                (c.c2_mean / n, c.c1_mean / n)
            };
        }
        cases.extend(row);
    }
    Ok(cases)
}

/// One solve under `config`, counted into `case`; (c₂, c₁, iterations) if it converged.
fn solve_one(
    scn: &Scenario,
    sensed: &assist_tcc::state::KeyframeState,
    opts: BuildOptions,
    config: SolverConfig,
    case: &mut VariantCase,
) -> Result<Option<(f64, f64, usize)>> {
    let built = scn.build(sensed, opts)?;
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
    Ok(r.converged.then(|| {
        case.converged += 1;
        (r.cost.ergonomic, r.cost.motion, r.iteration)
    }))
}

/// The policies' Markdown section (times relative to AtOnce).
pub(super) fn policies_markdown(cases: &[VariantCase]) -> String {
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
        let reference = reference_ms(cases, c, |o| o.policy == "AtOnce");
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

/// The hierarchies' Markdown section (times relative to the projected one).
pub(super) fn hierarchies_markdown(cases: &[VariantCase]) -> String {
    let mut s = String::from(
        "\n## The hierarchies (`SolverConfig::hierarchy`, `shared/tcc/README.md`)\n\nThe same solves under each, \
         interleaved as above. projected (the default): c₁ and the selected c₂ both projected into the null space \
         of the active rows; paper: eq. 8, c₁ re-projected into the rows' targets of the prediction term and the \
         selection A applied after the projector. Iterations: median over the solves that converged under both \
         (and their sum over every solve); c₁ and c₂ means over the same solves; time relative to projected in the \
         same run.\n\n\
         | scenario | hierarchy | converged | iterations (median; sum over all solves) | mean c₂ | mean c₁ | time vs projected |\n\
         |---|---|---|---|---|---|---|\n",
    );
    for c in cases {
        let reference = reference_ms(cases, c, |o| o.hierarchy == Hierarchy::Projected.name());
        let its: Vec<f64> = c.iterations_per_solve.iter().map(|&i| i as f64).collect();
        let median = quantile_of(&its, 0.5);
        s += &format!(
            "| {} | {} | {}/{} | {median:.1}; {} | {:.4} | {:.4} | {:.2} |\n",
            c.scenario,
            c.hierarchy,
            c.converged,
            c.solves,
            c.iterations,
            c.c2_mean,
            c.c1_mean,
            c.total_ms / reference
        );
    }
    s
}

/// The total time of the case of `c`'s scenario that `is_reference` picks (NaN if none).
fn reference_ms(cases: &[VariantCase], c: &VariantCase, is_reference: impl Fn(&VariantCase) -> bool) -> f64 {
    cases
        .iter()
        .find(|o| o.scenario == c.scenario && is_reference(o))
        .map_or(f64::NAN, |o| o.total_ms)
}
