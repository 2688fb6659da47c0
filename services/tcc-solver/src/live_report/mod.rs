//! The report of a live run (`tcc-solver live-report`), from the MCAP file `assistctl record`
//! wrote: [`timeline`] reads the recording (events, rates, frame-to-goal latency), [`write_report`]
//! adds the predicted REBA and the pictures and writes `report.md`, `report.json` and the PNG/SVG
//! pictures into a folder.

pub mod timeline;

use std::path::Path;

use anyhow::{Context, Result};
use assist_scenario::{BuildOptions, Method, MethodConfig, Scenario};
use assist_study::metrics::solution_metrics;
use assist_study::picture::keyframes_picture;
use assist_study::plot::{scatter_chart, Scatter};
use assist_tcc::solver::{SolverConfig, TccSolver};
use assist_tcc::state::KeyframeState;
use serde_json::json;

pub use timeline::{Timeline, TimelineEvent};

/// A TccSolver holding `states` (a recorded prediction) for the scenario's problem, built with
/// or without its interventions: for its metrics and pictures.
fn holding(scn: &Scenario, states: Vec<KeyframeState>, interventions: bool) -> Result<TccSolver> {
    let built = scn.build(
        &states[0],
        BuildOptions {
            interventions,
            ..BuildOptions::default()
        },
    )?;
    anyhow::ensure!(
        built.states.len() == states.len(),
        "the recording's prediction has {} keyframes, scenario {} {}",
        states.len(),
        scn.spec.name,
        built.states.len()
    );
    Ok(TccSolver::new(
        built.problem,
        built.cost,
        states,
        SolverConfig::default(),
    )?)
}

/// One predicted solution to report: its label, a solver holding it, and its pictures' stem.
type Row = (&'static str, TccSolver, &'static str);

/// Reads `mcap`, writes the report of scenario `scn`'s live run into `out`; returns the
/// Markdown.
pub fn write_report(mcap: &Path, scn: &Scenario, out: &Path) -> Result<String> {
    std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
    assist_study::plot::register_font()?;
    let t = Timeline::read(mcap, scn)?;
    let mut md = timeline_markdown(mcap, scn, &t);
    latency_chart(out, &t)?;
    let mut summary = summary_json(scn, &t);
    md += "\n## Predicted ergonomics (mean over the evaluated keyframes)\n\n| prediction | REBA − 1 | static effort (N·m)² | spine loading (N·m)² |\n|---|---|---|---|\n";
    let rows = predictions(scn, &t)?;
    let mut metrics = Vec::new();
    for (label, solver, stem) in &rows {
        let m = solution_metrics(scn, solver).map_err(anyhow::Error::msg)?;
        md += &format!(
            "| {label} | {:.2} | {:.1} | {:.1} |\n",
            m.reba_minus_1, m.static_effort_nm2, m.spine_loading_nm2
        );
        keyframes_picture(out, stem, label, scn, solver)?;
        metrics.push(
            json!({"prediction": label, "picture": format!("{stem}.png"), "reba_minus_1": m.reba_minus_1,
            "static_effort_nm2": m.static_effort_nm2, "spine_loading_nm2": m.spine_loading_nm2}),
        );
    }
    if rows.is_empty() {
        md += "| (no feasible prediction was recorded) | | | |\n";
    }
    md += "\nPictures: ";
    md += &rows
        .iter()
        .map(|(label, _, stem)| format!("[{label}]({stem}.png)"))
        .collect::<Vec<_>>()
        .join(", ");
    md += "\n";
    summary["predictions"] = json!(metrics);
    std::fs::write(out.join("report.md"), &md).with_context(|| format!("writing {}", out.display()))?;
    std::fs::write(out.join("report.json"), serde_json::to_string_pretty(&summary)?)
        .with_context(|| format!("writing {}", out.display()))?;
    Ok(md)
}

/// The report's first sections: the run's events (s from the first message) and its input rates
/// (Hz) and camera frame → goal latency (ms).
fn timeline_markdown(mcap: &Path, scn: &Scenario, t: &Timeline) -> String {
    let mut md = format!(
        "# Live run: {} ({})\n\nFrom `{}` ({} messages over {:.1} s).\n\n## Timeline (s from the first message)\n\n| event | t (s) | details |\n|---|---|---|\n",
        scn.spec.name,
        scn.spec.description,
        mcap.display(),
        t.messages,
        t.duration_s
    );
    for e in &t.events {
        md += &format!("| {} | {:.2} | {} |\n", e.what, e.t_s, e.details);
    }
    md += &format!(
        "\n## Rates and latency\n\n| | |\n|---|---|\n| ObjectPoses from the camera | {:.1} Hz |\n| ObjectPoses from the simulated robot | {:.1} Hz |\n| HumanPosture | {:.2} Hz |\n| InterventionGoals | {:.1} Hz |\n| camera frame → first goal using it, p50 / p99 | {:.1} / {:.1} ms ({} frames) |\n| of which camera frame → its ObjectPoses logged (detection), p50 / p99 | {:.1} / {:.1} ms |\n| first valid goal → first robot command | {} |\n\n![camera frame → goal latency per frame](latency.png)\n",
        t.camera_hz, t.robot_objects_hz, t.posture_hz, t.goals_hz, t.latency_ms[0], t.latency_ms[1], t.latency_frames,
        assist_stats::quantile_of(&t.frame_to_objects_ms, 0.5), assist_stats::quantile_of(&t.frame_to_objects_ms, 0.99),
        t.first_goal_to_command_s.map_or("(no command)".into(), |s| format!("{s:.3} s"))
    );
    md
}

/// `latency.png` / `.svg`: each camera frame's latency to the first goal that used it over the
/// run, with the targets of issue 20 (p50 ≤ 20 ms, p99 ≤ 40 ms); the points in `latency.csv`,
/// with the part of each until the frame's ObjectPoses were logged (`frame_to_objects_ms`).
fn latency_chart(out: &Path, t: &Timeline) -> Result<()> {
    let csv: String = std::iter::once("frame_acquired_s,frame_to_goal_ms,frame_to_objects_ms\n".to_owned())
        .chain(
            t.latency_series
                .iter()
                .zip(&t.frame_to_objects_ms)
                .map(|((s, ms), objects_ms)| format!("{s:.6},{ms:.3},{objects_ms:.3}\n")),
        )
        .collect();
    std::fs::write(out.join("latency.csv"), csv)?;
    let title = format!(
        "camera frame → first goal using it (p50 {:.1} ms, p99 {:.1} ms, {} frames)",
        t.latency_ms[0], t.latency_ms[1], t.latency_frames
    );
    let chart = Scatter {
        title: &title,
        x_label: "frame acquired, s after the first recorded message",
        y_label: "latency, ms",
        points: &t.latency_series,
        targets: &[(20.0, "p50 target 20 ms"), (40.0, "p99 target 40 ms")],
    };
    Ok(scatter_chart(out, "latency", &chart)?)
}

/// `report.json` without its predictions: the events (s), rates (Hz) and latency (ms; of it, the
/// detection part: frame → its ObjectPoses logged).
fn summary_json(scn: &Scenario, t: &Timeline) -> serde_json::Value {
    json!({
        "scenario": scn.spec.name,
        "messages": t.messages,
        "duration_s": t.duration_s,
        "events": t.events.iter().map(|e| json!({"event": e.what, "t_s": e.t_s, "details": e.details})).collect::<Vec<_>>(),
        "camera_hz": t.camera_hz,
        "robot_objects_hz": t.robot_objects_hz,
        "posture_hz": t.posture_hz,
        "goals_hz": t.goals_hz,
        "frame_to_goal_ms_p50": t.latency_ms[0],
        "frame_to_goal_ms_p99": t.latency_ms[1],
        "frame_to_goal_frames": t.latency_frames,
        "frame_to_objects_ms_p50": assist_stats::quantile_of(&t.frame_to_objects_ms, 0.5),
        "frame_to_objects_ms_p99": assist_stats::quantile_of(&t.frame_to_objects_ms, 0.99),
        "first_goal_to_command_s": t.first_goal_to_command_s,
        "latency_plot": "latency.png",
    })
}

/// The predictions to report: without the intervention (solved here from the first measurement)
/// and with it (the first valid prediction), if the run had a valid goal; the last prediction, if
/// any was within tolerance.
fn predictions(scn: &Scenario, t: &Timeline) -> Result<Vec<Row>> {
    let mut rows = Vec::new();
    if let Some(first) = t.first_valid_prediction.clone() {
        let mut before = first[0].clone();
        // Without the robot: the same measurement, every object where the camera first saw it.
        before.objects.clone_from(&t.first_objects);
        let none = scn.solve_method(&before, Method::NoIntervention, &MethodConfig::default())?;
        rows.push((
            "without the intervention (solved here from the first measurement)",
            none.solver,
            "prediction_without",
        ));
        rows.push((
            "with the planned intervention (the first valid prediction)",
            holding(scn, first, true)?,
            "prediction_planned",
        ));
    }
    if let Some(last) = t.last_prediction.clone() {
        rows.push((
            "after the run (the last prediction)",
            holding(scn, last, !t.done)?,
            "prediction_last",
        ));
    }
    Ok(rows)
}
