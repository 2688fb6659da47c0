//! The comparative study (the paper's Figs. 5–6), the personalised predictions (Fig. 7) and the
//! divergent tree (Fig. 8): running them, and their tables.

use std::fmt::Write as _;
use std::path::Path;

use assist_model::Pose;
use assist_scenario::{BuildOptions, Method, MethodConfig, MethodOutcome, Scenario};
use assist_tcc::solver::{SolverConfig, TccSolver};
use assist_tcc::state::KeyframeState;

use crate::metrics::{solution_metrics, Metrics, METRICS};
use crate::StudyError;

/// Iteration limit of every solve in the study.
pub const MAX_ITERATIONS: usize = 800;

/// One method on one sampled base pose.
#[derive(Debug, Clone)]
pub struct SampleResult {
    /// Scenario name.
    pub scenario: String,
    /// Method.
    pub method: Method,
    /// Sample index.
    pub sample: usize,
    /// Mean metrics over the evaluated keyframes.
    pub metrics: Metrics,
    /// c₂ of the final solve.
    pub c2: f64,
    /// Its whole cost w₁c₁ + w₂c₂ (what every method's solve minimises).
    pub cost: f64,
    /// Every row within tolerance.
    pub feasible: bool,
    /// Iterations over all phases.
    pub iterations: usize,
    /// Where Coupled's kept solution started (`heading k`, the heuristic whose solution it
    /// started from, or `<heuristic> as is` where that solution itself was kept); empty for the
    /// other methods.
    pub start: String,
}

/// One row of `study.csv`.
#[derive(Debug, Clone, PartialEq)]
pub struct SummaryRow {
    /// Scenario name.
    pub scenario: String,
    /// Method name.
    pub method: String,
    /// Metric name (see [`METRICS`]).
    pub metric: String,
    /// Mean over every sample, within tolerance or not (`study.md` counts the solves that are not),
    /// so that each method is averaged over the same base poses.
    pub mean: f64,
    /// Sample standard deviation.
    pub std: f64,
    /// Number of samples.
    pub n: usize,
}

/// Per-sample results and the outcomes of sample 0 (for the pictures).
pub type Comparison = (Vec<SampleResult>, Vec<MethodOutcome>);

/// Runs every method on `samples` base poses (seeded) of `scn`: None, First and Average, then
/// Coupled from its headings and from the heuristics' feasible solutions (points of its problem),
/// so that its local search is not left behind a heuristic's basin.
/// `on_sample(i)` is called after sample i (from 0) is done.
pub fn compare_methods(
    scn: &Scenario,
    samples: usize,
    seed: u64,
    config: &MethodConfig,
    on_sample: &mut dyn FnMut(usize),
) -> Result<Comparison, StudyError> {
    let mut results = Vec::new();
    let mut first = Vec::new();
    for (i, base) in scn.sampled_bases(samples, seed).iter().enumerate() {
        let sensed = scn.sensed_state(base)?;
        let mut outcomes: Vec<MethodOutcome> = Vec::new();
        for method in Method::ALL {
            let heuristics: Vec<&MethodOutcome> = outcomes
                .iter()
                .filter(|o| matches!(o.method, Method::First | Method::Average) && o.feasible)
                .collect();
            let extra: Vec<&[KeyframeState]> = heuristics.iter().map(|o| o.solver.states()).collect();
            let out = scn.solve_method_from(&sensed, method, config, &extra)?;
            let start = match out.start.checked_sub(out.headings) {
                None if method == Method::Coupled => format!("heading {}", out.start),
                None => String::new(),
                Some(j) if out.as_is => format!("{} as is", heuristics[j].method.name()),
                Some(j) => heuristics[j].method.name().to_owned(),
            };
            results.push(SampleResult {
                scenario: scn.spec.name.clone(),
                method,
                sample: i,
                metrics: solution_metrics(scn, &out.solver).map_err(StudyError::Metric)?,
                c2: out.solver.report().cost.ergonomic,
                cost: out.solver.report().cost.total,
                feasible: out.feasible,
                iterations: out.iterations,
                start,
            });
            outcomes.push(out);
        }
        if i == 0 {
            first = outcomes;
        }
        on_sample(i);
    }
    Ok((results, first))
}

/// Mean and sample standard deviation per (scenario, method, metric).
pub fn summarise(results: &[SampleResult]) -> Vec<SummaryRow> {
    let mut rows = Vec::new();
    let mut scenarios: Vec<&str> = results.iter().map(|r| r.scenario.as_str()).collect();
    scenarios.dedup();
    for scenario in scenarios {
        for method in Method::ALL {
            let of: Vec<&SampleResult> = results
                .iter()
                .filter(|r| r.scenario == scenario && r.method == method)
                .collect();
            for (m, name) in METRICS.iter().enumerate() {
                let v: Vec<f64> = of.iter().map(|r| r.metrics.values()[m]).collect();
                let n = v.len();
                let mean = v.iter().sum::<f64>() / n as f64;
                let var = v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n.max(2) - 1) as f64;
                rows.push(SummaryRow {
                    scenario: scenario.to_owned(),
                    method: method.name().to_owned(),
                    metric: (*name).to_owned(),
                    mean,
                    std: var.sqrt(),
                    n,
                });
            }
        }
    }
    rows
}

/// `study.csv`: `scenario,method,metric,mean,std,n`.
pub fn csv(rows: &[SummaryRow]) -> String {
    let mut s = String::from("scenario,method,metric,mean,std,n\n");
    for r in rows {
        let _ = writeln!(
            s,
            "{},{},{},{:.6},{:.6},{}",
            r.scenario, r.method, r.metric, r.mean, r.std, r.n
        );
    }
    s
}

/// Markdown table, one line per (scenario, method), mean ± std per metric.
pub fn markdown_table(rows: &[SummaryRow]) -> String {
    let mut s = String::from("| scenario | method | ");
    s += &METRICS.join(" | ");
    s += " |\n|---|---|---|---|---|---|\n";
    let mut keys: Vec<(String, String)> = rows
        .iter()
        .map(|r| (r.scenario.clone(), r.method.clone()))
        .collect();
    keys.dedup();
    for (sc, me) in keys {
        let _ = write!(s, "| {sc} | {me} |");
        for metric in METRICS {
            if let Some(r) = rows
                .iter()
                .find(|r| r.scenario == sc && r.method == me && r.metric == metric)
            {
                let _ = write!(s, " {:.3} ± {:.3} |", r.mean, r.std);
            }
        }
        s += "\n";
    }
    s
}

/// The metrics of the paper's panels: Fig. 5 (a linear sequence) REBA − 1, static effort and spine
/// loading; Fig. 6 (a tree) REBA − 1, spine loading and joint-limit violation. (Every metric is in
/// `study.csv`; these are the ones the scoreboard compares.)
pub fn paper_panels(tree: bool) -> [&'static str; 3] {
    if tree {
        ["reba_minus_1", "spine_loading_nm2", "joint_limit_violation_rad"]
    } else {
        ["reba_minus_1", "static_effort_nm2", "spine_loading_nm2"]
    }
}

/// Whether Coupled's mean is ≤ every other method's on the paper's panels ([`paper_panels`]; a
/// scenario is a tree where `is_tree` says so), per scenario: `(scenario, metric, coupled mean,
/// best other (method, mean), holds)`.
pub fn coupled_is_best(
    rows: &[SummaryRow],
    is_tree: impl Fn(&str) -> bool,
) -> Vec<(String, String, f64, String, f64, bool)> {
    let mut out = Vec::new();
    let mut scenarios: Vec<&str> = rows.iter().map(|r| r.scenario.as_str()).collect();
    scenarios.dedup();
    for sc in scenarios {
        for metric in &paper_panels(is_tree(sc)) {
            let of = |m: &str| {
                rows.iter()
                    .find(|r| r.scenario == sc && r.method == m && r.metric == *metric)
            };
            let Some(coupled) = of("coupled") else { continue };
            let best = Method::ALL
                .iter()
                .filter(|m| **m != Method::Coupled)
                .filter_map(|m| of(m.name()))
                .min_by(|a, b| a.mean.total_cmp(&b.mean));
            if let Some(b) = best {
                out.push((
                    sc.to_owned(),
                    (*metric).to_owned(),
                    coupled.mean,
                    b.method.clone(),
                    b.mean,
                    coupled.mean <= b.mean,
                ));
            }
        }
    }
    out
}

/// One personalised prediction (the coupled solve for a subject on the linear pour).
pub struct Personalised {
    /// Subject profile name.
    pub subject: String,
    /// Its scenario (the linear pour with that subject).
    pub scenario: Scenario,
    /// The coupled outcome.
    pub outcome: MethodOutcome,
    /// Mean metrics over the evaluated keyframes.
    pub metrics: Metrics,
}

/// The linear pour solved (coupled) for each subject profile, the person at the nominal base pose
/// moved `toward_table_m` along the table frame's +x (towards the table; 0: the nominal pose).
pub fn personalised(
    base: &Scenario,
    subjects: &[&str],
    calibration: &Path,
    config: &MethodConfig,
    toward_table_m: f64,
) -> Result<Vec<Personalised>, StudyError> {
    let mut out = Vec::new();
    for subject in subjects {
        let mut spec = base.spec.clone();
        spec.world.subject = format!("subjects/{subject}.toml");
        spec.name = format!("{}_{subject}", base.spec.name);
        let scn = Scenario::from_spec(spec, &format!("{} with {subject}", base.source_name), calibration)?;
        let mut pose = scn.world.t_table_pelvis;
        pose.append_translation_mut(&nalgebra::Translation3::new(toward_table_m, 0.0, 0.0));
        let sensed = scn.sensed_state(&pose)?;
        let outcome = scn.solve_method(&sensed, Method::Coupled, config)?;
        let metrics = solution_metrics(&scn, &outcome.solver).map_err(StudyError::Metric)?;
        out.push(Personalised {
            subject: (*subject).to_owned(),
            scenario: scn,
            outcome,
            metrics,
        });
    }
    Ok(out)
}

/// Divergent against coupled tree: the mug pose(s) each chooses, and each branch's c₂ when the mug
/// stands at a given pose (re-solved with the mug fixed there).
pub struct DivergentReport {
    /// (label, mug pose, c₂ of the right-hand branch, c₂ of the left-hand branch, feasible).
    pub rows: Vec<(String, Pose, f64, f64, bool)>,
    /// The coupled and divergent solvers (for pictures).
    pub coupled: TccSolver,
    /// The divergent solver.
    pub divergent: TccSolver,
}

/// Sum of the weighted ergonomic terms over the keyframes of `branch`.
fn branch_c2(solver: &TccSolver, branch: u32) -> f64 {
    let weights = &solver.cost().ergonomic.weights;
    solver
        .problem()
        .graph
        .keyframes()
        .iter()
        .enumerate()
        .skip(1)
        .filter(|(_, kf)| kf.branch == branch)
        .map(|(k, _)| solver.ergonomic_terms()[k].weighted(weights))
        .sum()
}

/// Runs the coupled tree and the divergent tree at the nominal base pose, then evaluates both
/// branches with the mug at each candidate pose.
pub fn divergent_vs_coupled(
    tree: &Scenario,
    divergent: &Scenario,
    config: &MethodConfig,
) -> Result<DivergentReport, StudyError> {
    let pose = tree.world.t_table_pelvis;
    let sensed = tree.sensed_state(&pose)?;
    let coupled = tree.solve_method(&sensed, Method::Coupled, config)?;
    let div = divergent.solve_method(&sensed, Method::Coupled, config)?;
    let mug = tree.intervened_objects()[0];
    let at = |s: &TccSolver, k: usize| s.states()[k].objects[mug];
    let ivs: Vec<usize> = divergent.interventions.iter().map(|i| i.1).collect();
    let candidates = [
        ("coupled (common pose)".to_owned(), at(&coupled.solver, ivs[0])),
        (
            format!(
                "divergent, {} branch's pose",
                divergent.graph.keyframes()[ivs[0]].name
            ),
            at(&div.solver, ivs[0]),
        ),
        (
            format!(
                "divergent, {} branch's pose",
                divergent.graph.keyframes()[ivs[1]].name
            ),
            at(&div.solver, ivs[1]),
        ),
    ];
    let mut rows = Vec::new();
    for (label, p) in candidates {
        let built = tree.build_with_poses(&sensed, BuildOptions::default(), &[(mug, p)])?;
        let mut s = TccSolver::new(built.problem, built.cost, built.states, SolverConfig::default())
            .map_err(|e| StudyError::Solve(e.to_string()))?;
        let r = s
            .solve(MAX_ITERATIONS)
            .map_err(|e| StudyError::Solve(e.to_string()))?;
        rows.push((
            label,
            p,
            branch_c2(&s, 0),
            branch_c2(&s, 1),
            r.max_error_ratio <= 1.0,
        ));
    }
    Ok(DivergentReport {
        rows,
        coupled: coupled.solver,
        divergent: div.solver,
    })
}
