//! The branch belief's evaluation written out (`tcc-solver belief`): `belief.md` (tables and
//! the targets of issue 26), `belief_traces.csv` (belief per frame), `belief_prior.csv` (the
//! repetitions), `belief.png`/`.svg` (belief in the true branch over time).

use std::fmt::Write as _;
use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::belief::{
    baselines, prior_sweep, run_prior, run_within, Baselines, BeliefEvalConfig, BranchCost, PriorSummary,
    Repetition, Trace,
};
use crate::plot::{draw_legend, legend_line, write_figure, Figure};
use crate::StudyError;
use assist_scenario::Scenario;

/// Runs the evaluation: within a run on `within` (a tree whose intervention follows the
/// branching), across runs on `prior` (one whose intervention precedes it); writes into `out`.
pub fn run_belief_eval(
    calibration: &Path,
    within: &str,
    prior: &str,
    out: &Path,
    config: &BeliefEvalConfig,
    command: &str,
) -> Result<(), StudyError> {
    std::fs::create_dir_all(out).map_err(io(out))?;
    let w = Scenario::load_named(calibration, within)?;
    let wb = baselines(&w, config)?;
    let traces = run_within(&w, &wb, config, calibration)?;
    let p = Scenario::load_named(calibration, prior)?;
    let pb = baselines(&p, config)?;
    let reps = run_prior(&p, &pb, config)?;
    let sweep = prior_sweep(&p, &pb, config, &PERSON_SHARES)?;
    let mut md = format!("# The branch belief (issue 26)\n\nWritten by `{command}`. The model is in `shared/belief/src/lib.rs`; the evaluation in `shared/study/src/belief/`.\n\n");
    within_section(&mut md, &w, &wb, &traces, config);
    prior_section(&mut md, &p, &pb, &reps, config);
    sweep_section(&mut md, &p, &pb, &sweep, config);
    write(out, "belief.md", &md)?;
    write(out, "belief_traces.csv", &traces_csv(&traces))?;
    write(out, "belief_prior.csv", &prior_csv(&pb, &reps))?;
    write(out, "belief_prior_shares.csv", &sweep_csv(&sweep))?;
    crate::plot::register_font()?;
    write_figure(out, "belief", (900, 420), &Traces(&traces))
}

fn io(path: &Path) -> impl Fn(std::io::Error) -> StudyError + '_ {
    move |source| StudyError::Io {
        path: path.display().to_string(),
        source,
    }
}

fn write(out: &Path, name: &str, text: &str) -> Result<(), StudyError> {
    let path = out.join(name);
    std::fs::write(&path, text).map_err(io(&path))
}

/// Share of the hedge's gap to the divergent optimum that `with` closes (1: all of it), as
/// text; "no gap" where the hedge is the divergent optimum.
pub fn gap_closed(hedged: f64, with: f64, divergent: f64) -> String {
    let gap = hedged - divergent;
    if gap.abs() < 1e-12 {
        "no gap".into()
    } else {
        format!("{:.2}", (hedged - with) / gap)
    }
}

fn opt(v: Option<f64>) -> String {
    v.map_or("never".into(), |x| format!("{x:.2}"))
}

fn within_section(
    md: &mut String,
    scn: &Scenario,
    base: &Baselines,
    traces: &[Trace],
    config: &BeliefEvalConfig,
) {
    let _ = writeln!(
        md,
        "## Within a run: `{}`\n\nSynthetic Kinect recordings ({} Hz, {} mm joint noise, {} s rest, {} s per keyframe transition) of the hedged prediction along each branch, and one that starts {:.0} % of the way towards `{}` and returns first; each frame retargeted onto the subject's model (positions) and fed to the belief (uniform prior). Times are seconds since the recording's start; the motion starts at {:.2} s. *Decided*: every other branch below `prune_below` = {}. *Deadline*: the person reaches the keyframe the intervention must precede; the robot starts {} s before it (an assumed motion time, not a measured one) and executes the decision of that moment.\n",
        scn.spec.name, config.rate_hz, config.noise_mm, config.hold_s, config.seconds, config.hesitation * 100.0, base.names[1], config.hold_s, scn.spec.belief.prune_below, config.robot_lead_s
    );
    md.push_str("| run | onset s | true branch > 0.9 s | after onset s | first decision s (branch) | decision changes | robot starts s | decision then | deadline s |\n|---|---|---|---|---|---|---|---|---|\n");
    let name = |d: Option<usize>| d.map_or("undecided".to_string(), |b| base.names[b].clone());
    for t in traces {
        let after = t.true_above_09_s.zip(t.onset_s).map(|(a, o)| a - o);
        let decided = t
            .decided
            .map_or("never".into(), |(s, b)| format!("{s:.2} ({})", base.names[b]));
        let _ = writeln!(
            md,
            "| {} | {} | {} | {} | {decided} | {} | {:.2} | {} | {:.2} |",
            t.label,
            opt(t.onset_s),
            opt(t.true_above_09_s),
            opt(after),
            t.changes.len(),
            t.commit_s,
            name(t.committed),
            t.deadline_s
        );
    }
    md.push_str("\nThe goal switch at the first decision: the pruned problem built and solved once, warm-started from the hedged solution (what the anytime solver has ready first; the divergent optimum below adds the multistart):\n\n| run | build ms | solve ms | iterations | converged | true branch's c₂ after it | multistart ms |\n|---|---|---|---|---|---|---|\n");
    for t in traces {
        let c2 = t
            .switch_cost
            .map_or("(wrong branch)".into(), |c| format!("{:.3}", c.c2));
        let (sw, ms) = t.switch.map_or(("– | – | – | –".into(), "–".into()), |s| {
            (
                format!(
                    "{:.1} | {:.1} | {} | {}",
                    s.build_ms, s.solve_ms, s.iterations, s.converged
                ),
                format!("{:.1}", s.multistart_ms),
            )
        });
        let _ = writeln!(md, "| {} | {sw} | {c2} | {ms} |", t.label);
    }
    md.push_str("\nThe re-weighting before it, as the daemon makes it when the belief first moves by 0.05 from the hedge's weights (both branches kept): a solve from the hedged solution takes the weighted keyframe weights (`set_keyframe_weights`, as the daemon does; here with a fresh damping, the daemon keeps its own) and iterates until it converges:\n\n| run | at s | true branch's belief | weights set and converged ms | iterations | converged |\n|---|---|---|---|---|---|\n");
    for t in traces {
        let row = t.reweight.map_or("– | – | – | – | –".into(), |r| {
            format!(
                "{:.2} | {:.3} | {:.1} | {} | {}",
                r.at_s, r.belief, r.solve_ms, r.iterations, r.converged
            )
        });
        let _ = writeln!(md, "| {} | {row} |", t.label);
    }
    md.push_str("\nThe executed branch (the one the person takes) with the belief, against the hedged coupled solution (fixed probabilities) and the branch's divergent optimum (the tree pruned to it, solved from the multistart and the extra starts); gap closed = (hedged − belief) / (hedged − divergent) in c₂. A right decision by the time the robot starts executes the divergent optimum, by construction (the pruned problem is the divergent one); what the belief decides is whether, and in time:\n\n| run | c₂ hedged | c₂ with the belief | c₂ divergent | gap closed | REBA−1 hedged | with the belief | divergent |\n|---|---|---|---|---|---|---|---|\n");
    for t in traces {
        let (h, d) = (base.hedged_cost[t.truth], base.divergent_cost[t.truth]);
        md.push_str(&cost_row(&t.label, h, t.executed, d));
    }
    md.push('\n');
}

fn cost_row(label: &str, h: BranchCost, w: BranchCost, d: BranchCost) -> String {
    format!(
        "| {label} | {:.3} | {:.3} | {:.3} | {} | {:.2} | {:.2} | {:.2} |\n",
        h.c2,
        w.c2,
        d.c2,
        gap_closed(h.c2, w.c2, d.c2),
        h.reba_minus_1,
        w.reba_minus_1,
        d.reba_minus_1
    )
}

fn prior_section(
    md: &mut String,
    scn: &Scenario,
    base: &Baselines,
    reps: &[Repetition],
    config: &BeliefEvalConfig,
) {
    let _ = writeln!(
        md,
        "## Across runs: `{}`\n\nThe robot acts before the branching here, so the belief within a run comes too late; only the prior across runs can help. {} repetitions of a person who takes `{}` with probability {} (seed {}); before each, the Dirichlet mean ({} pseudo-count per branch) weights the branches in c₂ (a branch below {} would be pruned); then the branch taken is counted.\n",
        scn.spec.name, config.repetitions, base.names[0], config.branch0_share, config.seed, scn.spec.belief.prior_count, scn.spec.belief.prune_below
    );
    md.push_str("| repetition | prior | taken | pruned | c₂ hedged | c₂ with prior | c₂ divergent | gap closed | c₂ had the likeliest alone been kept | its gap closed | c₂ as the daemon takes it | its gap closed from the daemon's own hedge |\n|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    let mut sums = [0.0; 6];
    for (i, r) in reps.iter().enumerate() {
        let (h, d) = (base.hedged_cost[r.truth], base.divergent_cost[r.truth]);
        for (s, v) in sums.iter_mut().zip([
            h.c2,
            r.taken_with_prior().c2,
            d.c2,
            r.if_pruned.c2,
            r.in_place.c2,
            r.daemon_hedged.c2,
        ]) {
            *s += v;
        }
        let _ = writeln!(
            md,
            "| {} | {:.3?} | {} | {:?} | {:.3} | {:.3} | {:.3} | {} | {:.3} | {} | {:.3} | {} |",
            i + 1,
            r.prior,
            base.names[r.truth],
            r.pruned,
            h.c2,
            r.taken_with_prior().c2,
            d.c2,
            gap_closed(h.c2, r.taken_with_prior().c2, d.c2),
            r.if_pruned.c2,
            gap_closed(h.c2, r.if_pruned.c2, d.c2),
            r.in_place.c2,
            if r.in_place_converged {
                gap_closed(r.daemon_hedged.c2, r.in_place.c2, d.c2)
            } else {
                "not converged".into()
            }
        );
    }
    let _ = writeln!(
        md,
        "\nOver the repetitions: Σ c₂ hedged {:.3}, with the prior {:.3}, divergent {:.3}: the prior closes {} of the summed gap; had the likeliest branch alone been kept every time, {:.3} ({} of the gap); as the solver daemon takes the prior at load (its own hedge, the multistart it solves at load, settled, Σ {:.3}; then started from the best of that hedge and the branches' own optima for the prior's weights, `Scenario::weighted_start`, and re-weighted in place; no pruning), {:.3}: {} of the gap between its own hedge and the divergent optima.\n",
        sums[0],
        sums[1],
        sums[2],
        gap_closed(sums[0], sums[1], sums[2]),
        sums[3],
        gap_closed(sums[0], sums[3], sums[2]),
        sums[5],
        sums[4],
        gap_closed(sums[5], sums[4], sums[2])
    );
}

/// The simulated persons of the sweep: the share of their runs on the first branch.
const PERSON_SHARES: [f64; 6] = [0.5, 0.6, 0.7, 0.8, 0.9, 1.0];

fn sweep_section(
    md: &mut String,
    scn: &Scenario,
    base: &Baselines,
    sweep: &[PriorSummary],
    config: &BeliefEvalConfig,
) {
    let _ = writeln!(
        md,
        "### How consistent the person must be\n\nThe same {} repetitions (seed {}) for persons who take `{}` in the given share of their runs (the other branch in the rest). *Realised*: Σ over the repetitions of the taken branch's closed gap over Σ of its gap (as above; which branch the seed draws when decides much of it). *Expected*: each repetition's solution (the priors as realised) with the branch taken averaged over the person's shares. *Weighted by the true shares*: in expectation, the solution weighted by the person's shares (every branch kept and feasible, no pruning; a share of 1 as 0.999): what weighting alone gives once the prior has learnt the shares; a reference, not a bound (pruning does better for a person who keeps to the branch; the solver minimises w₁c₁ + w₂c₂ from its starts, not c₂ alone). *Pruned*: realised, had every branch but the prior's likeliest been pruned (more where the person keeps to it, less where they do not). The prior itself prunes a branch whose mean falls below {}, so for consistent persons the last repetitions are pruned ones.\n\n| share of `{}` | realised | expected | weighted by the true shares | pruned |\n|---|---|---|---|---|",
        config.repetitions, config.seed, base.names[0], scn.spec.belief.prune_below, base.names[0]
    );
    for s in sweep {
        let _ = writeln!(
            md,
            "| {:.1} | {:.2} | {:.2} | {:.2} | {:.2} |",
            s.branch0_share, s.realised, s.expected, s.true_shares, s.if_pruned
        );
    }
    md.push('\n');
}

fn sweep_csv(sweep: &[PriorSummary]) -> String {
    let mut s = String::from("branch0_share,realised,expected,true_shares,if_pruned\n");
    for r in sweep {
        let _ = writeln!(
            s,
            "{:.2},{:.6},{:.6},{:.6},{:.6}",
            r.branch0_share, r.realised, r.expected, r.true_shares, r.if_pruned
        );
    }
    s
}

fn traces_csv(traces: &[Trace]) -> String {
    let n = traces
        .iter()
        .flat_map(|t| t.samples.first())
        .map(|s| s.1.len())
        .max()
        .unwrap_or(0);
    let mut s = String::from("run,truth,t_s");
    (0..n).for_each(|b| s.push_str(&format!(",belief_{b}")));
    s.push('\n');
    for t in traces {
        for (time, b) in &t.samples {
            let _ = write!(s, "\"{}\",{},{time:.4}", t.label, t.truth);
            b.iter().for_each(|v| s.push_str(&format!(",{v:.6}")));
            s.push('\n');
        }
    }
    s
}

fn prior_csv(base: &Baselines, reps: &[Repetition]) -> String {
    let mut s = String::from("repetition");
    (0..base.names.len()).for_each(|b| s.push_str(&format!(",prior_{b}")));
    s.push_str(",taken,c2_hedged,c2_with_prior,c2_divergent,c2_if_pruned,c2_in_place,c2_daemon_hedged\n");
    for (i, r) in reps.iter().enumerate() {
        let _ = write!(s, "{}", i + 1);
        r.prior.iter().for_each(|p| s.push_str(&format!(",{p:.6}")));
        let _ = writeln!(
            s,
            ",{},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6}",
            base.names[r.truth],
            base.hedged_cost[r.truth].c2,
            r.taken_with_prior().c2,
            base.divergent_cost[r.truth].c2,
            r.if_pruned.c2,
            r.in_place.c2,
            r.daemon_hedged.c2
        );
    }
    s
}

const COLOURS: [RGBColor; 3] = [RGBColor(0, 114, 178), RGBColor(213, 94, 0), RGBColor(0, 158, 115)];

/// Belief in the true branch over time, one line per run.
struct Traces<'a>(&'a [Trace]);

impl Figure for Traces<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        draw_traces(root, self.0)
    }
}

fn draw_traces<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, traces: &[Trace]) -> Result<(), String> {
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let t_max = traces
        .iter()
        .filter_map(|t| t.samples.last().map(|s| s.0))
        .fold(1.0, f64::max);
    let mut chart = ChartBuilder::on(root)
        .caption("belief in the branch the person takes", ("sans-serif", 20))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(50)
        .build_cartesian_2d(0.0..t_max, 0.0..1.0)
        .map_err(|e| e.to_string())?;
    chart
        .configure_mesh()
        .x_desc("time since the recording's start, s")
        .y_desc("belief")
        .label_style(("sans-serif", 13))
        .draw()
        .map_err(|e| e.to_string())?;
    for (i, t) in traces.iter().enumerate() {
        let c = COLOURS[i % COLOURS.len()];
        chart
            .draw_series(LineSeries::new(
                t.samples.iter().map(|(x, b)| (*x, b[t.truth])),
                c.stroke_width(2),
            ))
            .map_err(|e| e.to_string())?
            .label(t.label.clone())
            .legend(legend_line(c));
    }
    chart
        .draw_series(DashedLineSeries::new(
            [(0.0, 0.9), (t_max, 0.9)],
            6,
            4,
            BLACK.stroke_width(1),
        ))
        .map_err(|e| e.to_string())?;
    draw_legend(&mut chart, SeriesLabelPosition::LowerRight)?;
    root.present().map_err(|e| e.to_string())
}
