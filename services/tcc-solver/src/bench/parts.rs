//! Where a chain's iteration time goes (the solver benchmark's breakdown): each part of an
//! iteration timed apart at the initial guess, µs per unknown keyframe, and the unit iteration (one
//! of each part) timed as one sequence, warm and with the core's L2 evicted before each repetition.

use std::time::Instant;

use anyhow::Result;
use assist_scenario::{BuildOptions, Scenario};
use assist_tcc::linalg::NormalEquations;
use serde::Serialize;

use assist_stats::Spread;

/// Where a chain's iteration time goes, per unknown keyframe (keyframe 0 is the measurement and
/// has none), at the initial guess of one sample; each part timed in [`PART_ROUNDS`] rounds that
/// interleave the chain lengths, so that load on the machine hits every length alike.
#[derive(Debug, Serialize)]
pub(super) struct Parts {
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
    /// The unit iteration timed as one sequence (its parts one after the other, as in a solve),
    /// repetitions alternating with the evicted ones below (µs per unknown keyframe).
    unit_sequence_us: Spread,
    /// `unit_sequence_us` over the shortest chain's, per round.
    unit_sequence_vs_shortest: Spread,
    /// The same sequence after [`EVICT_BYTES`] were swept (untimed) before each repetition, so that
    /// none of the problem's data is left in the core's L2 (2 MiB; the L3 still holds it), as for
    /// a long chain's parts (µs per unknown keyframe).
    unit_sequence_evicted_us: Spread,
    /// `unit_sequence_evicted_us` over the shortest chain's, per round.
    unit_sequence_evicted_vs_shortest: Spread,
    /// Bytes swept before each evicted repetition.
    evict_bytes: usize,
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
    /// Per round: the unit iteration as one sequence, µs per unknown keyframe, without and with
    /// the L2 evicted before each repetition.
    sequence: Vec<[f64; 2]>,
}

/// Bytes written between repetitions of the evicted unit iteration: 4× this machine's per-core L2
/// (2 MiB), so that none of the problem's data is left in it.
const EVICT_BYTES: usize = 8 << 20;

/// Parts of an iteration timed and counted apart (see [`PartCase::part`]).
const PARTS: usize = 6;

impl PartCase {
    /// The problem of `scn` at its first sampled base pose (seed 7), with its workspaces.
    pub(crate) fn new(scn: &Scenario) -> Result<Self> {
        let sensed = scn.sensed_state(&scn.sampled_bases(1, 7)[0])?;
        let built = scn.build(&sensed, BuildOptions::default())?;
        let p = &built.problem;
        let kin = assist_tcc::kinematics::KinematicsCache::new(&p.world, built.states.len());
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
            sequence: Vec::new(),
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
            0 => self.kin.update(&p.world, &b.states)?,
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

    /// Times each part once (repeated to ~20 ms of work per part), then the unit iteration as one
    /// sequence, its repetitions alternating between a warm start and one after `sweep`
    /// ([`EVICT_BYTES`] of scratch) was written.
    fn round(&mut self, sweep: &mut [u8]) -> Result<()> {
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
        let mut total = [0.0; 2];
        for rep in 0..2 * reps {
            let evict = rep % 2 == 1;
            if evict {
                // A read-modify-write of every cache line brings each into the cache (a plain
                // fill could use non-temporal stores); `black_box` keeps the writes.
                for line in sweep.iter_mut().step_by(64) {
                    *line = line.wrapping_add(1);
                }
                std::hint::black_box(&mut *sweep);
            }
            let t = Instant::now();
            self.unit()?;
            total[usize::from(evict)] += t.elapsed().as_secs_f64();
        }
        self.sequence
            .push(total.map(|s| s * 1e6 / (reps as f64 * unknown)));
        Ok(())
    }

    fn parts(&self, shortest: &PartCase) -> Parts {
        let p = &self.built.problem;
        let column = |i: usize| Spread::of(&self.times.iter().map(|t| t[i]).collect::<Vec<_>>());
        let unit = |c: &PartCase| c.times.iter().map(|t| t.iter().sum::<f64>()).collect::<Vec<_>>();
        let per_round =
            |a: &[f64], b: &[f64]| Spread::of(&a.iter().zip(b).map(|(a, b)| a / b).collect::<Vec<_>>());
        let sequence = |c: &PartCase, k: usize| c.sequence.iter().map(|t| t[k]).collect::<Vec<_>>();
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
            unit_iteration_us: Spread::of(&unit(self)),
            unit_iteration_vs_shortest: per_round(&unit(self), &unit(shortest)),
            unit_sequence_us: Spread::of(&sequence(self, 0)),
            unit_sequence_vs_shortest: per_round(&sequence(self, 0), &sequence(shortest, 0)),
            unit_sequence_evicted_us: Spread::of(&sequence(self, 1)),
            unit_sequence_evicted_vs_shortest: per_round(&sequence(self, 1), &sequence(shortest, 1)),
            evict_bytes: EVICT_BYTES,
        }
    }
}

/// The breakdown of `chains` (shortest first): [`PART_ROUNDS`] rounds, each timing every chain.
pub(super) fn breakdown(chains: &[Scenario]) -> Result<Vec<Parts>> {
    let mut cases = chains.iter().map(PartCase::new).collect::<Result<Vec<_>>>()?;
    let mut sweep = vec![0u8; EVICT_BYTES];
    for _ in 0..PART_ROUNDS {
        for c in &mut cases {
            c.round(&mut sweep)?;
        }
    }
    Ok(cases.iter().map(|c| c.parts(&cases[0])).collect())
}

/// The breakdown's Markdown section.
pub(super) fn markdown(rows: &[Parts]) -> String {
    let cell = |x: &Spread| format!("{:.1} ({:.1}–{:.1})", x.median, x.min, x.max);
    let ratio = |x: &Spread| format!("{:.2} ({:.2}–{:.2})", x.median, x.min, x.max);
    let shortest = rows.first().map_or(0, |r| r.keyframes);
    let mut s = format!(
        "\n## Where an iteration's time goes, per unknown keyframe (chains, µs)\n\nEach part timed at the initial \
         guess of one sample, repeated to ~20 ms per part, in {} rounds that interleave the chain lengths; median \
         (min–max) over the rounds. Keyframe 0 is the measurement and has no unknowns, so times are per unknown \
         keyframe. A unit iteration is one of each part (one trial, one factorisation, one solve); its ratio \
         to the shortest chain is taken per round. \"Sequence\": the unit iteration timed as one run of its parts, \
         repetitions alternating between a warm start and one after {} MiB were written (\"evicted\"), so that it \
         starts with nothing of the problem in the core's L2 (2 MiB; the L3 still holds it), as a long chain's parts \
         do.\n\n| keyframes | kinematics | rows + Jacobian | cost + gradient | H assembly | numeric factorisation | \
         solve | unit iteration | unit iteration vs {} keyframes | sequence | sequence vs {} keyframes | sequence, \
         evicted | evicted vs {} keyframes | factor entries per unknown keyframe |\n\
         |---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n",
        rows.first().map_or(0, |r| r.rounds),
        EVICT_BYTES >> 20,
        shortest,
        shortest,
        shortest,
    );
    for r in rows {
        s += &format!(
            "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {:.0} |\n",
            r.keyframes,
            cell(&r.kinematics_us),
            cell(&r.rows_and_jacobian_us),
            cell(&r.cost_and_gradient_us),
            cell(&r.normal_assembly_us),
            cell(&r.numeric_factorisation_us),
            cell(&r.solve_us),
            cell(&r.unit_iteration_us),
            ratio(&r.unit_iteration_vs_shortest),
            cell(&r.unit_sequence_us),
            ratio(&r.unit_sequence_vs_shortest),
            cell(&r.unit_sequence_evicted_us),
            ratio(&r.unit_sequence_evicted_vs_shortest),
            r.factor_entries_per_unknown_keyframe
        );
    }
    s
}
