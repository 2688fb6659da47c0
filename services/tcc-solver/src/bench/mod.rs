//! The solver benchmark (issue 3): per case, the per-iteration time (median, p90 over every
//! iteration of every sample), the time and iterations to converge (median over samples), the
//! problem size; the chains' scaling in keyframes, the parts of an iteration
//! ([`parts`]), the release policies and the hierarchies compared ([`variants`]). Writes
//! `solver.json` (one object per case), `solver_parts.json`, `solver_release.json`,
//! `solver_hierarchy.json` and `solver.md`.

use std::path::Path;
use std::time::Instant;

use anyhow::{Context, Result};
use assist_scenario::{synthetic, BuildOptions, Scenario};
use assist_stats::{quantile_of, Spread};
use assist_tcc::solver::{Hierarchy, SolverConfig, TccSolver};
use serde::Serialize;

mod parts;
mod variants;

pub(crate) use parts::PartCase;

/// Iteration limit per solve in the benchmark.
const MAX_ITERATIONS: usize = 800;

#[derive(Debug, Serialize)]
struct Case {
    scenario: String,
    backend: &'static str,
    /// `SolverConfig::hierarchy`: "projected" or "paper".
    hierarchy: &'static str,
    keyframes: usize,
    branches: usize,
    variables: usize,
    rows: usize,
    active_rows: usize,
    samples: usize,
    converged: usize,
    /// Mean over every iteration of every sample (total time / iterations).
    iteration_ms_mean: f64,
    iteration_ms_p10: f64,
    iteration_ms_median: f64,
    iteration_ms_p90: f64,
    convergence_ms_min: f64,
    convergence_ms_median: f64,
    convergence_ms_max: f64,
    iterations_to_converge: f64,
    trials_per_iteration: f64,
    evaluations_per_iteration: f64,
    factorizations_per_iteration: f64,
    /// Each sample's median iteration time, in sample order (the chains' samples are interleaved,
    /// so sample s of every chain ran under the same load).
    iteration_ms_median_per_sample: Vec<f64>,
}

/// The timings of one case, sample by sample (so that cases can be measured interleaved).
struct Measurement<'a> {
    scn: &'a Scenario,
    dense: bool,
    hierarchy: Hierarchy,
    bases: Vec<assist_model::Pose>,
    next: usize,
    iteration_ms: Vec<f64>,
    sample_median_ms: Vec<f64>,
    convergence_ms: Vec<f64>,
    iterations: Vec<f64>,
    active: Vec<f64>,
    converged: usize,
    counts: [usize; 4],
    size: (usize, usize, usize, usize),
}

impl<'a> Measurement<'a> {
    fn new(scn: &'a Scenario, samples: usize, dense: bool, hierarchy: Hierarchy) -> Self {
        Self {
            scn,
            dense,
            hierarchy,
            bases: scn.sampled_bases(samples, 7),
            next: 0,
            iteration_ms: Vec::new(),
            sample_median_ms: Vec::new(),
            convergence_ms: Vec::new(),
            iterations: Vec::new(),
            active: Vec::new(),
            converged: 0,
            counts: [0; 4],
            size: (0, 0, 0, 0),
        }
    }

    /// Solves the next sample, timing every iteration.
    fn sample(&mut self) -> Result<()> {
        let base = self.bases[self.next];
        self.next += 1;
        let sensed = self.scn.sensed_state(&base)?;
        let built = self.scn.build(&sensed, BuildOptions::default())?;
        let config = SolverConfig {
            dense: self.dense,
            hierarchy: self.hierarchy,
            ..SolverConfig::default()
        };
        let p = &built.problem;
        self.size = (p.graph.len(), p.graph.branch_count(), p.layout.n(), p.n_rows());
        let mut solver = TccSolver::new(built.problem, built.cost, built.states, config)?;
        let mut total = 0.0;
        let first = self.iteration_ms.len();
        for _ in 0..MAX_ITERATIONS {
            let t = Instant::now();
            let r = solver.iterate()?;
            let ms = t.elapsed().as_secs_f64() * 1e3;
            self.iteration_ms.push(ms);
            for (c, v) in self
                .counts
                .iter_mut()
                .zip([r.trials, r.evaluations, r.factorizations, 1])
            {
                *c += v;
            }
            total += ms;
            if r.converged || r.stalled {
                break;
            }
        }
        self.sample_median_ms
            .push(quantile_of(&self.iteration_ms[first..], 0.5));
        let r = solver.report();
        if r.converged {
            self.converged += 1;
            self.convergence_ms.push(total);
            self.iterations.push(r.iteration as f64);
        }
        self.active
            .push(solver.row_values().weight.iter().filter(|&&w| w > 0.0).count() as f64);
        Ok(())
    }

    fn done(&self) -> bool {
        self.next == self.bases.len()
    }

    fn case(self) -> Case {
        let [trials, evals, facts, iters] = self.counts.map(|c| c as f64);
        let iters = iters.max(1.0);
        Case {
            scenario: self.scn.spec.name.clone(),
            backend: if self.dense { "dense" } else { "sparse" },
            hierarchy: self.hierarchy.name(),
            keyframes: self.size.0,
            branches: self.size.1,
            variables: self.size.2,
            rows: self.size.3,
            active_rows: quantile_of(&self.active, 0.5) as usize,
            samples: self.bases.len(),
            converged: self.converged,
            iteration_ms_mean: self.iteration_ms.iter().sum::<f64>() / iters,
            iteration_ms_p10: quantile_of(&self.iteration_ms, 0.1),
            iteration_ms_median: quantile_of(&self.iteration_ms, 0.5),
            iteration_ms_p90: quantile_of(&self.iteration_ms, 0.9),
            convergence_ms_min: quantile_of(&self.convergence_ms, 0.0),
            convergence_ms_median: quantile_of(&self.convergence_ms, 0.5),
            convergence_ms_max: quantile_of(&self.convergence_ms, 1.0),
            iterations_to_converge: quantile_of(&self.iterations, 0.5),
            trials_per_iteration: trials / iters,
            evaluations_per_iteration: evals / iters,
            factorizations_per_iteration: facts / iters,
            iteration_ms_median_per_sample: self.sample_median_ms,
        }
    }
}

/// Every sample of one case in turn.
fn measure(scn: &Scenario, samples: usize, dense: bool, hierarchy: Hierarchy) -> Result<Case> {
    let mut m = Measurement::new(scn, samples, dense, hierarchy);
    while !m.done() {
        m.sample()?;
    }
    Ok(m.case())
}

/// The samples of several cases interleaved (sample 0 of each, then sample 1 of each, …), so that
/// load on the machine hits every case alike.
fn measure_interleaved(scns: &[Scenario], samples: usize) -> Result<Vec<Case>> {
    let mut ms: Vec<Measurement> = scns
        .iter()
        .map(|s| Measurement::new(s, samples, false, Hierarchy::Projected))
        .collect();
    for _ in 0..samples {
        for m in &mut ms {
            m.sample()?;
        }
    }
    Ok(ms.into_iter().map(Measurement::case).collect())
}

/// Runs every case and writes the reports.
pub fn run(calibration: &Path, out: &Path, samples: usize, synthetic_samples: usize) -> Result<()> {
    let load = |name: &str| Scenario::load_named(calibration, name);
    let mut cases = Vec::new();
    // The paper's four under each hierarchy, the dense backend, 4 chains, 3 trees, the long tree.
    let total = Hierarchy::ALL.len() * 4 + 1 + 4 + 3 + 1;
    let mut push = |c: Case| {
        let done = cases.len() + 1;
        eprintln!(
            "{} {done:2}/{total} {:24} {:6} {:9} kf {:3} br {} n {:5}: iteration {:.3} ms (p90 {:.3}), converge {:.1} ms in {} iterations ({}/{}), {:.2} trials/iteration",
            assist_stats::progress_bar(done as f64 / total as f64),
            c.scenario, c.backend, c.hierarchy, c.keyframes, c.branches, c.variables, c.iteration_ms_median, c.iteration_ms_p90,
            c.convergence_ms_median, c.iterations_to_converge, c.converged, c.samples, c.trials_per_iteration
        );
        cases.push(c);
    };
    let paper = ["linear_pour", "tree_mug", "divergent_tree", "milk_mug"]
        .map(load)
        .into_iter()
        .collect::<Result<Vec<_>, _>>()?;
    for hierarchy in Hierarchy::ALL {
        for scn in &paper {
            push(measure(scn, samples, false, hierarchy)?);
        }
    }
    let linear = load("linear_pour")?;
    push(measure(&linear, samples, true, Hierarchy::Projected)?);
    let chains = [5, 20, 50, 100]
        .iter()
        .map(|&k| {
            Scenario::from_spec(
                synthetic::chain(&linear.spec, k),
                &format!("chain of {k}"),
                calibration,
            )
        })
        .collect::<Result<Vec<_>, _>>()?;
    measure_interleaved(&chains, synthetic_samples)?
        .into_iter()
        .for_each(&mut push);
    let part_rows = parts::breakdown(&chains)?;
    for b in [2, 4, 8] {
        let spec = synthetic::tree(&linear.spec, b);
        let scn = Scenario::from_spec(spec, &format!("tree of {b}"), calibration)?;
        push(measure(&scn, synthetic_samples, false, Hierarchy::Projected)?);
    }
    // 100 keyframes × 8 branches: eight copies of the 100-keyframe chain's 99 predicted keyframes.
    let long_tree = synthetic::tree(&chains[3].spec, 8);
    let scn = Scenario::from_spec(long_tree, "tree of 8 chains of 100", calibration)?;
    push(measure(&scn, synthetic_samples, false, Hierarchy::Projected)?);
    let policies = variants::compare(&paper, samples, &variants::policies())?;
    let hierarchies = variants::compare(&paper, samples, &variants::hierarchies())?;
    std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
    std::fs::write(
        out.join("solver_release.json"),
        serde_json::to_string_pretty(&policies)? + "\n",
    )?;
    std::fs::write(
        out.join("solver_hierarchy.json"),
        serde_json::to_string_pretty(&hierarchies)? + "\n",
    )?;
    std::fs::write(
        out.join("solver.json"),
        serde_json::to_string_pretty(&cases)? + "\n",
    )?;
    std::fs::write(
        out.join("solver_parts.json"),
        serde_json::to_string_pretty(&part_rows)? + "\n",
    )?;
    let md = markdown(&cases)
        + &parts::markdown(&part_rows)
        + &variants::policies_markdown(&policies)
        + &variants::hierarchies_markdown(&hierarchies);
    std::fs::write(out.join("solver.md"), &md)?;
    println!("{md}");
    Ok(())
}

fn markdown(cases: &[Case]) -> String {
    let mut s = String::from(
        "# Solver benchmark\n\nWritten by `tcc-solver bench` (`scripts/bench.sh`). Per case: every iteration of every \
         sample timed (median, p90), time to converge (median and range over the converged samples), iterations \
         to converge (median), the problem size and the rows active at the solution. Base poses of the person sampled with seed 7. One \
         thread, this 2-core machine; the paper reports 50–70 ms per iteration and 1–2 s to converge on a \
         3.8 GHz i5.\n\n| scenario | backend | hierarchy | keyframes | branches | variables | rows | active | iteration ms (p10 / median / p90) | converge ms (median, min–max) | iterations | converged | trials / it. | evaluations / it. | factorisations / it. |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n",
    );
    for c in cases {
        s += &format!(
            "| {} | {} | {} | {} | {} | {} | {} | {} | {:.3} / {:.3} / {:.3} | {:.1} ({:.1}–{:.1}) | {} | {}/{} | {:.2} | {:.2} | {:.2} |\n",
            c.scenario,
            c.backend,
            c.hierarchy,
            c.keyframes,
            c.branches,
            c.variables,
            c.rows,
            c.active_rows,
            c.iteration_ms_p10,
            c.iteration_ms_median,
            c.iteration_ms_p90,
            c.convergence_ms_median,
            c.convergence_ms_min,
            c.convergence_ms_max,
            c.iterations_to_converge,
            c.converged,
            c.samples,
            c.trials_per_iteration,
            c.evaluations_per_iteration,
            c.factorizations_per_iteration
        );
    }
    let find = |name: &str, backend: &str| {
        cases.iter().find(|c| {
            c.scenario == name && c.backend == backend && c.hierarchy == Hierarchy::Projected.name()
        })
    };
    if let (Some(sp), Some(de)) = (find("linear_pour", "sparse"), find("linear_pour", "dense")) {
        s += &format!(
            "\nDense against sparse on linear_pour (same math, same run): {:.1}× the iteration time.\n",
            de.iteration_ms_median / sp.iteration_ms_median
        );
    }
    let chains: Vec<&Case> = cases
        .iter()
        .filter(|c| c.scenario.contains("_chain") && !c.scenario.contains("_tree"))
        .collect();
    s + &scaling_markdown(&chains)
}

/// How the chains' iteration time grows with their length (`chains` shortest first).
fn scaling_markdown(chains: &[&Case]) -> String {
    let (Some(first), Some(last)) = (chains.first(), chains.last()) else {
        return String::new();
    };
    // Keyframe 0 is the measurement: per unknown keyframe.
    let unknown = |c: &Case| (c.keyframes - 1) as f64;
    let per_kf = |c: &Case| c.iteration_ms_median / unknown(c);
    let range = |v: Vec<f64>| {
        let s = Spread::of(&v);
        format!("{:.2}–{:.2}", s.min, s.max)
    };
    // Sample s of every chain ran in the same pass, under the same load.
    let per_sample = |a: &Case, b: &Case, f: &dyn Fn(f64, f64) -> f64| {
        range(
            a.iteration_ms_median_per_sample
                .iter()
                .zip(&b.iteration_ms_median_per_sample)
                .map(|(&ta, &tb)| f(ta, tb))
                .collect(),
        )
    };
    let mut s = format!(
        "\n## Scaling in keyframes\n\nThe chains' convergence runs above, their samples interleaved (sample s of \
         every length in one pass, under the same load). Times per unknown keyframe (keyframe 0 is the measurement); \
         per sample means that sample's median iteration. The growth exponent from the next shorter chain is \
         ln(T₂/T₁) / ln(u₂/u₁) for iteration times T and unknown keyframes u: 1 is linear growth, and a \
         shorter chain's smaller ratio to {} keyframes can come from its ends (the first and last keyframe lack a \
         coupling block) and from fitting in the core's L2.\n\n| keyframes | iteration ms per unknown keyframe \
         (median) | vs {} keyframes (per sample) | growth exponent from the shorter chain (median; per sample) | \
         added ms per added keyframe (medians) | trials / it. | factorisations / it. |\n|---|---|---|---|---|---|---|\n",
        first.keyframes, first.keyframes
    );
    for (i, c) in chains.iter().enumerate() {
        let ratio = per_sample(first, c, &|ta, tb| (tb / unknown(c)) / (ta / unknown(first)));
        let (exponent, added) = match i.checked_sub(1).map(|j| chains[j]) {
            None => ("–".to_string(), "–".to_string()),
            Some(p) => {
                let lu = (unknown(c) / unknown(p)).ln();
                (
                    format!(
                        "{:.2}; {}",
                        (c.iteration_ms_median / p.iteration_ms_median).ln() / lu,
                        per_sample(p, c, &|ta, tb| (tb / ta).ln() / lu)
                    ),
                    format!(
                        "{:.3}",
                        (c.iteration_ms_median - p.iteration_ms_median) / (c.keyframes - p.keyframes) as f64
                    ),
                )
            }
        };
        s += &format!(
            "| {} | {:.3} | {:.2} ({}) | {} | {} | {:.2} | {:.2} |\n",
            c.keyframes,
            per_kf(c),
            per_kf(c) / per_kf(first),
            ratio,
            exponent,
            added,
            c.trials_per_iteration,
            c.factorizations_per_iteration
        );
    }
    s + &format!(
        "\nPer unknown keyframe from {} to {} keyframes: {:.2}× (medians), {:.2}× (means). The fixed work of one trial, \
         part by part, is below; `solver_work.md` counts its instructions.\n",
        first.keyframes,
        last.keyframes,
        per_kf(last) / per_kf(first),
        (last.iteration_ms_mean / unknown(last)) / (first.iteration_ms_mean / unknown(first))
    )
}
