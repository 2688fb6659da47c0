//! `tcc-solver`: the solver daemon (`run`), one solve, the paper's evaluation study, the benchmark,
//! the export of a compiled scenario for a general NLP solver (`export`), and the report of a
//! recorded live run (`live-report`).

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use assist_scenario::{BuildOptions, MethodConfig, Scenario};
use assist_tcc::solver::{Hierarchy, SolverConfig, TccSolver};
use clap::{Parser, Subcommand};
use tcc_solver::{bench, export, live_report, synthesize, work};

#[derive(Parser)]
#[command(version, about = "The Tree-Consistent-Constraint solver")]
struct Cli {
    /// The calibration folder (models, subjects, scenarios).
    #[arg(long, default_value = "calibration")]
    calibration: PathBuf,
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Solve one scenario for one sampled base pose and print the per-iteration progress.
    Solve {
        /// Scenario name (file in calibration/scenarios without .toml) or a path.
        #[arg(long)]
        scenario: String,
        /// Base-pose sample index (seed 7).
        #[arg(long, default_value_t = 0)]
        sample: usize,
        /// Solve without the robot's interventions.
        #[arg(long)]
        no_intervention: bool,
        /// Iteration limit.
        #[arg(long, default_value_t = 600)]
        max_iterations: usize,
        /// How c₁ and c₂ enter the step: "projected" (default) or "paper" (eq. 8).
        #[arg(long, default_value = "projected", value_parser = Hierarchy::parse)]
        hierarchy: Hierarchy,
    },
    /// The solver daemon: subscribes ObjectPoses and HumanPosture, publishes Prediction and
    /// InterventionGoals, answers status queries; until SIGINT/SIGTERM. The iceoryx2 domain comes
    /// from ASSIST_IOX2_PREFIX / ASSIST_IOX2_ROOT.
    Run {
        /// Scenario name or path.
        #[arg(long, default_value = "linear_pour")]
        scenario: String,
        /// Share of a core the iterations may take while a solve needs them (0.05–1).
        #[arg(long, default_value_t = 0.8)]
        cpu_share: f64,
        /// Prediction and goals are published on a new measurement or a change, together at most
        /// this often (a token bucket of this rate holding two), Hz.
        #[arg(long, default_value_t = 100.0)]
        max_rate_hz: f64,
        /// Inputs acquired longer ago than this (by their stamps) are refused, mark the status
        /// degraded and the goals not valid, s.
        #[arg(long, default_value_t = 1.0)]
        max_input_age_s: f64,
        /// Accepted for older command lines and ignored: the solver no longer runs in ticks (it
        /// iterates as measurements arrive, see --cpu-share and --max-rate-hz).
        #[arg(long, hide = true)]
        budget_ms: Option<u64>,
    },
    /// The branch belief evaluated (issue 26): synthetic runs along each branch of `--within` (and
    /// one hesitating), repetitions with the prior across runs on `--prior`; belief.md, CSVs and
    /// a plot into `--out`.
    Belief(BeliefArgs),
    /// The paper's evaluation: the four-method study on the linear and the tree scenario, the
    /// personalised predictions and the divergent tree; tables, plots and pictures into `--out`.
    Study {
        /// Sampled base poses per scenario.
        #[arg(long, default_value_t = 10)]
        samples: usize,
        /// Seed of the base-pose sampling.
        #[arg(long, default_value_t = 7)]
        seed: u64,
        /// Output folder.
        #[arg(long, default_value = "out/results")]
        out: PathBuf,
        /// How c₁ and c₂ enter the step: "projected" (default) or "paper" (eq. 8).
        #[arg(long, default_value = "projected", value_parser = Hierarchy::parse)]
        hierarchy: Hierarchy,
    },
    /// Benchmark the paper's scenarios, scaling in keyframes and branches, sparse against dense;
    /// writes solver.json and solver.md into `--out`.
    Bench {
        /// Output folder.
        #[arg(long, default_value = "out/bench")]
        out: PathBuf,
        /// Base-pose samples per paper scenario.
        #[arg(long, default_value_t = 10)]
        samples: usize,
        /// Base-pose samples per synthetic case.
        #[arg(long, default_value_t = 3)]
        synthetic_samples: usize,
    },
    /// A fixed amount of solver work on the linear pour repeated as a chain, for counting its
    /// instructions from outside (`scripts/solver_work.py` runs it under cachegrind): `--units N`
    /// unit iterations at the initial guess, or `--solve N` one solve of at most N iterations; 0
    /// builds the problem only (the baseline).
    Work {
        /// Keyframes of the chain (≥ 2).
        #[arg(long)]
        keyframes: usize,
        /// Unit iterations (one of each part) at the initial guess.
        #[arg(long, conflicts_with = "solve")]
        units: Option<usize>,
        /// Iteration limit of one solve.
        #[arg(long)]
        solve: Option<usize>,
    },
    /// Write one scenario's compiled problem (models, initial states, unknowns, rows, cost) and our
    /// solve of it (median time over repeated solves, iterations, c1, c2, error ratio) as JSON, for
    /// the CasADi/IPOPT comparison (`scripts/casadi.sh`).
    Export {
        /// Scenario name or path.
        #[arg(long, default_value = "linear_pour")]
        scenario: String,
        /// Base-pose sample index (seed 7, as `solve`).
        #[arg(long, default_value_t = 0)]
        sample: usize,
        /// Repeated solves of ours (the median time is reported).
        #[arg(long, default_value_t = 5)]
        repeats: usize,
        /// Output JSON file.
        #[arg(long)]
        out: PathBuf,
    },
    /// Writes a synthetic Kinect recording (offline_processor JSON) of a scenario's coupled
    /// prediction played as a motion (also reached as `skeleton-adapter synthesize`).
    Synthesize(SynthesizeArgs),
    /// The report of a live run from its MCAP recording (`assistctl record`): timeline, rates,
    /// frame-to-goal latency, predicted ergonomics with and without the intervention, pictures;
    /// `report.md`, `report.json` and PNG/SVG pictures into `--out`.
    LiveReport {
        /// The recording.
        #[arg(long)]
        mcap: PathBuf,
        /// The scenario the solver ran.
        #[arg(long, default_value = "linear_pour_live")]
        scenario: String,
        /// Output folder.
        #[arg(long)]
        out: PathBuf,
    },
}

/// `tcc-solver synthesize`'s arguments.
#[derive(clap::Args)]
struct SynthesizeArgs {
    /// Scenario whose coupled prediction is the script.
    #[arg(long, default_value = "linear_pour")]
    scenario: String,
    /// Output file.
    #[arg(long)]
    out: PathBuf,
    /// Seconds per keyframe transition.
    #[arg(long, default_value_t = 2.0)]
    seconds_per_keyframe: f64,
    /// Seconds the person first stands still in the sensed keyframe (the robot's time to act).
    #[arg(long, default_value_t = 10.0)]
    hold_s: f64,
    /// Frame rate, Hz.
    #[arg(long, default_value_t = 30.0)]
    rate_hz: f64,
    /// Noise per coordinate, mm.
    #[arg(long, default_value_t = 8.0)]
    noise_mm: f64,
    /// On a tree, the branch the person takes (the keyframes' `branch` label).
    #[arg(long, default_value_t = 0)]
    branch: u32,
}

/// `tcc-solver belief`'s arguments.
#[derive(clap::Args)]
struct BeliefArgs {
    /// A tree whose intervention follows the branching.
    #[arg(long, default_value = "tree_pour")]
    within: String,
    /// A tree whose intervention precedes the branching.
    #[arg(long, default_value = "tree_mug")]
    prior: String,
    /// Repetitions of the prior's evaluation.
    #[arg(long, default_value_t = 10)]
    repetitions: usize,
    /// Share of the repetitions in which the person takes the first branch.
    #[arg(long, default_value_t = 0.8)]
    share: f64,
    /// Seed of the repetitions and of the recordings' noise.
    #[arg(long, default_value_t = 7)]
    seed: u64,
    /// Rate of the synthetic postures, Hz (the Kinect's 30; the skeleton adapter publishes 5 by
    /// default).
    #[arg(long, default_value_t = 30.0)]
    rate_hz: f64,
    /// Output folder.
    #[arg(long, default_value = "out/results/belief")]
    out: PathBuf,
}

fn main() -> Result<()> {
    assist_ipc::logging::init();
    dispatch(Cli::parse())
}

/// Runs the subcommand.
fn dispatch(cli: Cli) -> Result<()> {
    match cli.command {
        Command::Solve {
            scenario,
            sample,
            no_intervention,
            max_iterations,
            hierarchy,
        } => solve(
            &cli.calibration,
            &scenario,
            sample,
            no_intervention,
            hierarchy,
            max_iterations,
        )?,
        Command::Run {
            scenario,
            cpu_share,
            max_rate_hz,
            max_input_age_s,
            budget_ms,
        } => {
            let opts = tcc_solver::DaemonOptions {
                max_input_age: std::time::Duration::from_secs_f64(max_input_age_s.max(0.0)),
                cpu_share,
                max_rate_hz,
            };
            run_daemon(&cli.calibration, &scenario, opts, budget_ms.is_some())?
        }
        Command::Study {
            samples,
            seed,
            out,
            hierarchy,
        } => study(&cli.calibration, samples, seed, hierarchy, &out)?,
        Command::Belief(args) => belief(&cli.calibration, &args)?,
        Command::Bench {
            out,
            samples,
            synthetic_samples,
        } => bench::run(&cli.calibration, &out, samples, synthetic_samples)?,
        Command::Work {
            keyframes,
            units,
            solve,
        } => run_work(&cli.calibration, keyframes, units, solve)?,
        Command::Export {
            scenario,
            sample,
            repeats,
            out,
        } => {
            let opts = export::ExportOptions {
                scenario,
                sample,
                repeats,
            };
            export::run(&cli.calibration, &opts, &out)?
        }
        Command::Synthesize(a) => synthesize::run(
            &cli.calibration,
            &a.scenario,
            &a.out,
            &synthesize::Options {
                seconds: a.seconds_per_keyframe,
                hold_s: a.hold_s,
                rate_hz: a.rate_hz,
                noise_mm: a.noise_mm,
                branch: a.branch,
            },
        )?,
        Command::LiveReport { mcap, scenario, out } => live(&cli.calibration, &mcap, &scenario, &out)?,
    }
    Ok(())
}

/// `live-report`: the report of a recorded live run of `scenario` into `out`, printed.
fn live(calibration: &Path, mcap: &Path, scenario: &str, out: &Path) -> Result<()> {
    let scn = Scenario::load_named(calibration, scenario)?;
    print!("{}", live_report::write_report(mcap, &scn, out)?);
    Ok(())
}

/// `run`: the daemon on scenario `scenario`; `budget_ms_given` warns that the old batch budget is
/// no longer used.
fn run_daemon(
    calibration: &Path,
    scenario: &str,
    opts: tcc_solver::DaemonOptions,
    budget_ms_given: bool,
) -> Result<()> {
    if budget_ms_given {
        tracing::warn!("--budget-ms is ignored: the solver iterates as measurements arrive");
    }
    tcc_solver::run(
        calibration,
        &assist_world::scenario_file(calibration, scenario),
        opts,
    )
}

/// `solve`: solves `scenario` for base-pose sample `sample` (seed 7), with or without the robot's
/// interventions, for at most `max_iterations`; prints the problem's size, each iteration's
/// progress, and every keyframe's object positions (table frame, m).
fn solve(
    calibration: &Path,
    scenario: &str,
    sample: usize,
    no_intervention: bool,
    hierarchy: Hierarchy,
    max_iterations: usize,
) -> Result<()> {
    let config = SolverConfig {
        hierarchy,
        ..SolverConfig::default()
    };
    let scn = Scenario::load_named(calibration, scenario)?;
    let base = scn.sampled_bases(sample + 1, 7)[sample];
    let sensed = scn.sensed_state(&base)?;
    let opts = BuildOptions {
        interventions: !no_intervention,
        ..BuildOptions::default()
    };
    let built = scn.build(&sensed, opts)?;
    println!(
        "{}: {} keyframes, {} unknowns, {} rows",
        scn.spec.name,
        built.problem.graph.len(),
        built.problem.layout.n(),
        built.problem.n_rows()
    );
    let mut solver =
        TccSolver::new(built.problem, built.cost, built.states, config).context("building the solver")?;
    for _ in 0..max_iterations {
        let r = solver.iterate()?;
        println!(
            "{:4}  merit {:.3e}  error/tol {:7.2}  c {:.4}  c1 {:.4}  c2 {:.4}  λ {:.1e}  α {:.2e}",
            r.iteration,
            r.merit,
            r.max_error_ratio,
            r.cost.total,
            r.cost.motion,
            r.cost.ergonomic,
            r.lambda,
            r.alpha
        );
        if r.converged || r.stalled {
            println!("{}", if r.converged { "converged" } else { "stalled" });
            break;
        }
    }
    print_object_positions(&solver);
    Ok(())
}

/// Prints one line per keyframe of `solver`: every object's position (table frame, m).
fn print_object_positions(solver: &TccSolver) {
    for (k, kf) in solver.problem().graph.keyframes().iter().enumerate() {
        let names: Vec<String> = solver
            .problem()
            .world
            .objects
            .iter()
            .zip(&solver.states()[k].objects)
            .map(|(o, p)| {
                format!(
                    "{} ({:.3}, {:.3}, {:.3})",
                    o.name, p.translation.x, p.translation.y, p.translation.z
                )
            })
            .collect();
        println!("keyframe {k} {}: {}", kf.name, names.join(", "));
    }
}

/// `work`: the solver work on a chain of `keyframes` keyframes, either `units` unit iterations
/// or one solve of at most `solve` iterations (exactly one of them given).
fn run_work(calibration: &Path, keyframes: usize, units: Option<usize>, solve: Option<usize>) -> Result<()> {
    let work = match (units, solve) {
        (Some(n), None) => work::Work::Units(n),
        (None, Some(n)) => work::Work::Solve(n),
        _ => anyhow::bail!("work: give one of --units N or --solve N"),
    };
    work::run(calibration, keyframes, work)
}

/// `belief`: the branch belief's evaluation into `a.out`.
fn belief(calibration: &Path, a: &BeliefArgs) -> Result<()> {
    let command = format!(
        "tcc-solver --calibration {} belief --within {} --prior {} --repetitions {} --share {} --seed {} --rate-hz {} --out {}",
        calibration.display(),
        a.within,
        a.prior,
        a.repetitions,
        a.share,
        a.seed,
        a.rate_hz,
        a.out.display()
    );
    let config = assist_study::belief::BeliefEvalConfig {
        repetitions: a.repetitions,
        branch0_share: a.share,
        seed: a.seed,
        rate_hz: a.rate_hz,
        ..Default::default()
    };
    assist_study::belief_report::run_belief_eval(
        calibration,
        &a.within,
        &a.prior,
        &a.out,
        &config,
        &command,
    )?;
    println!("wrote {}", a.out.join("belief.md").display());
    Ok(())
}

/// `study`: runs the paper's evaluation with `samples` base poses per scenario from `seed` into
/// `out`, then prints whether Coupled is best per scenario and metric, and what it wrote.
fn study(calibration: &Path, samples: usize, seed: u64, hierarchy: Hierarchy, out: &Path) -> Result<()> {
    let command = format!(
        "tcc-solver --calibration {} study --samples {samples} --seed {seed} --out {}{}",
        calibration.display(),
        out.display(),
        match hierarchy {
            Hierarchy::Projected => String::new(),
            h => format!(" --hierarchy {}", h.name()),
        }
    );
    let config = MethodConfig {
        solver: SolverConfig {
            hierarchy,
            ..SolverConfig::default()
        },
        ..MethodConfig::default()
    };
    let mut progress = |line: &str| eprintln!("study: {line}");
    let run =
        assist_study::report::run_study(calibration, out, samples, seed, &config, &command, &mut progress)?;
    for (sc, metric, c, other, v, ok) in &run.coupled_best {
        println!(
            "{sc} {metric}: coupled {c:.3}, best other {other} {v:.3}: {}",
            if c == v {
                "tied with it"
            } else if *ok {
                "coupled best"
            } else {
                "COUPLED NOT BEST"
            }
        );
    }
    println!(
        "wrote {} files to {} in {:.1} s",
        run.files.len(),
        out.display(),
        run.wall_s
    );
    Ok(())
}
