//! The solver benchmark (issue 3): per case, the per-iteration time (median, p90 over every
//! iteration of every sample), the time and iterations to converge (median over samples), the
//! problem size; written as `solver.json` (one object per case) and `solver.md`.

use std::path::Path;
use std::time::Instant;

use anyhow::{Context, Result};
use assist_scenario::{synthetic, BuildOptions, Scenario};
use assist_tcc::linalg::NormalEquations;
use assist_tcc::solver::{SolverConfig, TccSolver};
use serde::Serialize;

/// Iteration limit per solve in the benchmark.
const MAX_ITERATIONS: usize = 800;

#[derive(Debug, Serialize)]
struct Case {
    scenario: String,
    backend: &'static str,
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
}

/// The `q` quantile of `v` (sorted in place), interpolated linearly between the neighbouring
/// values (the median of an even count is the mean of the middle two); NaN when empty.
pub(crate) fn quantile(v: &mut [f64], q: f64) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(f64::total_cmp);
    let at = (v.len() - 1) as f64 * q.clamp(0.0, 1.0);
    let (lo, hi) = (at.floor() as usize, at.ceil() as usize);
    v[lo] + (v[hi] - v[lo]) * (at - lo as f64)
}

/// The timings of one case, sample by sample (so that cases can be measured interleaved).
struct Measurement<'a> {
    scn: &'a Scenario,
    dense: bool,
    bases: Vec<assist_model::Pose>,
    next: usize,
    iteration_ms: Vec<f64>,
    convergence_ms: Vec<f64>,
    iterations: Vec<f64>,
    active: Vec<f64>,
    converged: usize,
    counts: [usize; 4],
    size: (usize, usize, usize, usize),
}

impl<'a> Measurement<'a> {
    fn new(scn: &'a Scenario, samples: usize, dense: bool) -> Self {
        Self {
            scn,
            dense,
            bases: scn.sampled_bases(samples, 7),
            next: 0,
            iteration_ms: Vec::new(),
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
            ..SolverConfig::default()
        };
        let p = &built.problem;
        self.size = (p.graph.len(), p.graph.branch_count(), p.layout.n(), p.n_rows());
        let mut solver = TccSolver::new(built.problem, built.cost, built.states, config)?;
        let mut total = 0.0;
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

    fn case(mut self) -> Case {
        let [trials, evals, facts, iters] = self.counts.map(|c| c as f64);
        let iters = iters.max(1.0);
        Case {
            scenario: self.scn.spec.name.clone(),
            backend: if self.dense { "dense" } else { "sparse" },
            keyframes: self.size.0,
            branches: self.size.1,
            variables: self.size.2,
            rows: self.size.3,
            active_rows: quantile(&mut self.active, 0.5) as usize,
            samples: self.bases.len(),
            converged: self.converged,
            iteration_ms_mean: self.iteration_ms.iter().sum::<f64>() / iters,
            iteration_ms_p10: quantile(&mut self.iteration_ms, 0.1),
            iteration_ms_median: quantile(&mut self.iteration_ms, 0.5),
            iteration_ms_p90: quantile(&mut self.iteration_ms, 0.9),
            convergence_ms_min: quantile(&mut self.convergence_ms, 0.0),
            convergence_ms_median: quantile(&mut self.convergence_ms, 0.5),
            convergence_ms_max: quantile(&mut self.convergence_ms, 1.0),
            iterations_to_converge: quantile(&mut self.iterations, 0.5),
            trials_per_iteration: trials / iters,
            evaluations_per_iteration: evals / iters,
            factorizations_per_iteration: facts / iters,
        }
    }
}

/// Every sample of one case in turn.
fn measure(scn: &Scenario, samples: usize, dense: bool) -> Result<Case> {
    let mut m = Measurement::new(scn, samples, dense);
    while !m.done() {
        m.sample()?;
    }
    Ok(m.case())
}

/// The samples of several cases interleaved (sample 0 of each, then sample 1 of each, …), so that
/// load on the machine hits every case alike.
fn measure_interleaved(scns: &[Scenario], samples: usize) -> Result<Vec<Case>> {
    let mut ms: Vec<Measurement> = scns.iter().map(|s| Measurement::new(s, samples, false)).collect();
    for _ in 0..samples {
        for m in &mut ms {
            m.sample()?;
        }
    }
    Ok(ms.into_iter().map(Measurement::case).collect())
}

/// One part's time, µs per unknown keyframe: median and range over the interleaved rounds.
#[derive(Debug, Serialize)]
struct Spread {
    median: f64,
    min: f64,
    max: f64,
}

impl Spread {
    fn of(mut v: Vec<f64>) -> Self {
        Self {
            median: quantile(&mut v, 0.5),
            min: quantile(&mut v, 0.0),
            max: quantile(&mut v, 1.0),
        }
    }
}

/// Where a chain's iteration time goes, per unknown keyframe (keyframe 0 is the measurement and
/// has none), at the initial guess of one sample; each part timed in [`PART_ROUNDS`] rounds that
/// interleave the chain lengths, so that load on the machine hits every length alike.
#[derive(Debug, Serialize)]
struct Parts {
    keyframes: usize,
    unknown_keyframes: usize,
    rounds: usize,
    factor_entries_per_unknown_keyframe: f64,
    kinematics_us: Spread,
    rows_and_jacobian_us: Spread,
    cost_and_gradient_us: Spread,
    normal_assembly_us: Spread,
    numeric_factorisation_us: Spread,
    solve_us: Spread,
    /// One of each part: the fixed work of an iteration with one trial (µs per unknown keyframe).
    unit_iteration_us: Spread,
    /// `unit_iteration_us` of this chain over the shortest chain's, per round (same round, same load).
    unit_iteration_vs_shortest: Spread,
}

/// Interleaved rounds of the parts breakdown.
const PART_ROUNDS: usize = 7;

/// One chain's problem at a sampled initial guess, with everything a part needs.
pub(crate) struct PartCase {
    built: assist_scenario::Built,
    kin: assist_tcc::kinematics::KinematicsCache,
    values: assist_tcc::problem::RowValues,
    jacobian: assist_tcc::linalg::SparseRows,
    workspace: assist_tcc::problem::EvalWorkspace,
    cost_data: assist_tcc::cost::CostData,
    gradient: Vec<f64>,
    normal: assist_tcc::linalg::NormalSolver,
    /// Row weights of the assembly part (all 1).
    unit_weights: Vec<f64>,
    /// The solve part's right-hand side and solution.
    x: Vec<f64>,
    /// `[round][part]` µs per unknown keyframe.
    times: Vec<[f64; PARTS]>,
}

/// Parts of an iteration timed and counted apart (see [`PartCase::part`]).
const PARTS: usize = 6;

impl PartCase {
    /// The problem of `scn` at its first sampled base pose (seed 7), with its workspaces.
    pub(crate) fn new(scn: &Scenario) -> Result<Self> {
        let sensed = scn.sensed_state(&scn.sampled_bases(1, 7)[0])?;
        let built = scn.build(&sensed, BuildOptions::default())?;
        let p = &built.problem;
        let kin = assist_tcc::kinematics::KinematicsCache::new(&p.scene, built.states.len());
        let jacobian = p.jacobian();
        let normal = assist_tcc::linalg::NormalSolver::new(&jacobian)?;
        Ok(Self {
            kin,
            values: p.row_values(),
            workspace: p.workspace(),
            cost_data: built.cost.data(p),
            gradient: vec![0.0; p.layout.n()],
            normal,
            unit_weights: vec![1.0; p.n_rows()],
            x: vec![0.0; p.layout.n()],
            jacobian,
            built,
            times: Vec::new(),
        })
    }

    /// Unknowns of the problem.
    pub(crate) fn unknowns(&self) -> usize {
        self.built.problem.layout.n()
    }

    /// Part `i` of an iteration once: 0 kinematics, 1 rows + Jacobian, 2 cost + gradient, 3 H
    /// assembly (row weights 1, λ = 1e-3), 4 numeric factorisation, 5 one solve.
    fn part(&mut self, i: usize) -> Result<()> {
        let b = &self.built;
        let p = &b.problem;
        match i {
            0 => self.kin.update(&p.scene, &b.states)?,
            1 => p.evaluate(
                &self.kin,
                &b.states,
                &mut self.values,
                Some(&mut self.jacobian),
                &mut self.workspace,
            ),
            2 => {
                b.cost.evaluate(
                    p,
                    &self.kin,
                    &b.states,
                    &mut self.cost_data,
                    Some(&mut self.gradient),
                );
            }
            3 => self
                .normal
                .assemble(&self.jacobian, &self.unit_weights, 1e-3, &p.layout.metric),
            4 => self.normal.factorize_assembled(1e-3)?,
            _ => {
                self.x.copy_from_slice(&self.gradient);
                self.normal.solve_in_place(&mut self.x);
            }
        }
        Ok(())
    }

    /// One of each part, untimed: the fixed work of an iteration with one trial (for
    /// `tcc-solver work`, whose instructions are counted from outside).
    pub(crate) fn unit(&mut self) -> Result<()> {
        (0..PARTS).try_for_each(|i| self.part(i))
    }

    /// Times each part once (repeated to ~20 ms of work per part).
    fn round(&mut self) -> Result<()> {
        let keyframes = self.built.problem.graph.len();
        let unknown = (keyframes - 1) as f64;
        let reps = (2000 / keyframes).max(5);
        let mut row = [0.0; PARTS];
        for (i, us) in row.iter_mut().enumerate() {
            let t = Instant::now();
            for _ in 0..reps {
                self.part(i)?;
            }
            *us = t.elapsed().as_secs_f64() * 1e6 / (reps as f64 * unknown);
        }
        self.times.push(row);
        Ok(())
    }

    fn parts(&self, shortest: &PartCase) -> Parts {
        let p = &self.built.problem;
        let column = |i: usize| Spread::of(self.times.iter().map(|t| t[i]).collect());
        let unit = |c: &PartCase| c.times.iter().map(|t| t.iter().sum::<f64>()).collect::<Vec<_>>();
        let ratio = unit(self)
            .iter()
            .zip(unit(shortest))
            .map(|(a, b)| a / b)
            .collect();
        Parts {
            keyframes: p.graph.len(),
            unknown_keyframes: p.graph.len() - 1,
            rounds: self.times.len(),
            factor_entries_per_unknown_keyframe: self.normal.factor_len() as f64 / (p.graph.len() - 1) as f64,
            kinematics_us: column(0),
            rows_and_jacobian_us: column(1),
            cost_and_gradient_us: column(2),
            normal_assembly_us: column(3),
            numeric_factorisation_us: column(4),
            solve_us: column(5),
            unit_iteration_us: Spread::of(unit(self)),
            unit_iteration_vs_shortest: Spread::of(ratio),
        }
    }
}

/// Runs every case and writes the reports.
pub fn run(calibration: &Path, out: &Path, samples: usize, synthetic_samples: usize) -> Result<()> {
    let load = |name: &str| Scenario::load_named(calibration, name);
    let mut cases = Vec::new();
    let mut push = |c: Case| {
        eprintln!(
            "{:24} {:6} kf {:3} br {} n {:5}: iteration {:.3} ms (p90 {:.3}), converge {:.1} ms in {} iterations ({}/{}), {:.2} trials/iteration",
            c.scenario, c.backend, c.keyframes, c.branches, c.variables, c.iteration_ms_median, c.iteration_ms_p90,
            c.convergence_ms_median, c.iterations_to_converge, c.converged, c.samples, c.trials_per_iteration
        );
        cases.push(c);
    };
    for name in ["linear_pour", "tree_mug", "divergent_tree", "milk_mug"] {
        push(measure(&load(name)?, samples, false)?);
    }
    let linear = load("linear_pour")?;
    push(measure(&linear, samples, true)?);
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
    let mut part_cases = chains.iter().map(PartCase::new).collect::<Result<Vec<_>>>()?;
    for _ in 0..PART_ROUNDS {
        part_cases.iter_mut().try_for_each(PartCase::round)?;
    }
    let part_rows: Vec<Parts> = part_cases.iter().map(|c| c.parts(&part_cases[0])).collect();
    for b in [2, 4, 8] {
        let spec = synthetic::tree(&linear.spec, b);
        let scn = Scenario::from_spec(spec, &format!("tree of {b}"), calibration)?;
        push(measure(&scn, synthetic_samples, false)?);
    }
    std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
    std::fs::write(
        out.join("solver.json"),
        serde_json::to_string_pretty(&cases)? + "\n",
    )?;
    std::fs::write(
        out.join("solver_parts.json"),
        serde_json::to_string_pretty(&part_rows)? + "\n",
    )?;
    let md = markdown(&cases) + &parts_markdown(&part_rows);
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
         3.8 GHz i5.\n\n| scenario | backend | keyframes | branches | variables | rows | active | iteration ms (p10 / median / p90) | converge ms (median, min–max) | iterations | converged | trials / it. | evaluations / it. | factorisations / it. |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n",
    );
    for c in cases {
        s += &format!(
            "| {} | {} | {} | {} | {} | {} | {} | {:.3} / {:.3} / {:.3} | {:.1} ({:.1}–{:.1}) | {} | {}/{} | {:.2} | {:.2} | {:.2} |\n",
            c.scenario,
            c.backend,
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
    let find = |name: &str, backend: &str| cases.iter().find(|c| c.scenario == name && c.backend == backend);
    if let (Some(sp), Some(de)) = (find("linear_pour", "sparse"), find("linear_pour", "dense")) {
        s += &format!(
            "\nDense against sparse on linear_pour (same math, same run): {:.1}× the iteration time.\n",
            de.iteration_ms_median / sp.iteration_ms_median
        );
    }
    let chains: Vec<&Case> = cases.iter().filter(|c| c.scenario.contains("_chain")).collect();
    if let (Some(first), Some(last)) = (chains.first(), chains.last()) {
        // Keyframe 0 is the measurement: per unknown keyframe.
        let per_kf = |c: &Case| c.iteration_ms_median / (c.keyframes - 1) as f64;
        let mean_per_kf = |c: &Case| c.iteration_ms_mean / (c.keyframes - 1) as f64;
        s += &format!(
            "\nScaling in keyframes (the chains' convergence runs, their samples interleaved): per unknown keyframe an \
             iteration costs {:.3} ms (median; mean {:.3}) at {} keyframes and {:.3} (mean {:.3}) at {}: {:.2}× \
             (mean {:.2}×; ≤ 1 means no worse than linear). Added cost per added keyframe (medians):",
            per_kf(first),
            mean_per_kf(first),
            first.keyframes,
            per_kf(last),
            mean_per_kf(last),
            last.keyframes,
            per_kf(last) / per_kf(first),
            mean_per_kf(last) / mean_per_kf(first)
        );
        for w in chains.windows(2) {
            s += &format!(
                " {:.3} ms from {} to {},",
                (w[1].iteration_ms_median - w[0].iteration_ms_median)
                    / (w[1].keyframes - w[0].keyframes) as f64,
                w[0].keyframes,
                w[1].keyframes
            );
        }
        s.pop();
        let per_trial = |c: &Case| per_kf(c) / c.trials_per_iteration;
        let trials: Vec<String> = chains
            .iter()
            .map(|c| format!("{:.2}", c.trials_per_iteration))
            .collect();
        let sizes: Vec<String> = chains.iter().map(|c| c.keyframes.to_string()).collect();
        s += &format!(
            ". Step trials per iteration (the one secondary step size α of the whole problem, halved until \
             every keyframe accepts it): {} at {} keyframes; per trial an iteration costs {:.3} ms per unknown \
             keyframe at {} keyframes and {:.3} at {} ({:.2}×). The fixed work of one trial, part by part, is \
             below; `solver_work.md` counts its instructions.\n",
            trials.join(", "),
            sizes.join(", "),
            per_trial(first),
            first.keyframes,
            per_trial(last),
            last.keyframes,
            per_trial(last) / per_trial(first)
        );
    }
    s
}

fn parts_markdown(rows: &[Parts]) -> String {
    let cell = |x: &Spread| format!("{:.1} ({:.1}–{:.1})", x.median, x.min, x.max);
    let mut s = format!(
        "\n## Where an iteration's time goes, per unknown keyframe (chains, µs)\n\nEach part timed at the initial \
         guess of one sample, repeated to ~20 ms per part, in {} rounds that interleave the chain lengths; median \
         (min–max) over the rounds. Keyframe 0 is the measurement and has no unknowns, so times are per unknown \
         keyframe. A unit iteration is one of each part (one trial, one factorisation, one solve); its ratio \
         to the shortest chain is taken per round.\n\n| keyframes | kinematics | rows + Jacobian | cost + gradient | \
         H assembly | numeric factorisation | solve | unit iteration | unit iteration vs {} keyframes | factor \
         entries per unknown keyframe |\n|---|---|---|---|---|---|---|---|---|---|\n",
        rows.first().map_or(0, |r| r.rounds),
        rows.first().map_or(0, |r| r.keyframes),
    );
    for r in rows {
        s += &format!(
            "| {} | {} | {} | {} | {} | {} | {} | {} | {:.2} ({:.2}–{:.2}) | {:.0} |\n",
            r.keyframes,
            cell(&r.kinematics_us),
            cell(&r.rows_and_jacobian_us),
            cell(&r.cost_and_gradient_us),
            cell(&r.normal_assembly_us),
            cell(&r.numeric_factorisation_us),
            cell(&r.solve_us),
            cell(&r.unit_iteration_us),
            r.unit_iteration_vs_shortest.median,
            r.unit_iteration_vs_shortest.min,
            r.unit_iteration_vs_shortest.max,
            r.factor_entries_per_unknown_keyframe
        );
    }
    s
}
