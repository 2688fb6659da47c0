//! `tcc-solver synthesize` (also reached as `skeleton-adapter synthesize`): the coupled prediction
//! of a scenario played as a motion, through the Kinect's eyes (`assist_skeleton::synthetic`). It
//! needs the solver, so it lives with it.

use std::path::Path;

use anyhow::{Context, Result};
use assist_scenario::{Method, MethodConfig, Scenario};
use assist_skeleton::camera::KinectCalibration;
use assist_skeleton::synthetic::synthesize;

/// What the recording plays.
#[derive(Debug, Clone, Copy)]
pub struct Options {
    /// Seconds per keyframe transition.
    pub seconds: f64,
    /// Seconds the person first stands still in the sensed keyframe.
    pub hold_s: f64,
    /// Frame rate, Hz.
    pub rate_hz: f64,
    /// Joint noise per coordinate, mm.
    pub noise_mm: f64,
    /// On a tree, the branch taken: its index among the first branching's branches, in the
    /// file's order (as the branch belief and `assistctl status` list them).
    pub branch: u32,
}

/// Writes the recording to `out`: the person stands still in the sensed keyframe for `hold_s`,
/// then moves through the keyframes of the chosen branch, `seconds` per transition.
pub fn run(calibration: &Path, scenario: &str, out: &Path, opts: &Options) -> Result<()> {
    let Options {
        seconds,
        hold_s,
        rate_hz,
        noise_mm,
        branch,
    } = *opts;
    let scn = Scenario::load_named(calibration, scenario)?;
    let sensed = scn.sensed_state(&scn.world.t_table_pelvis)?;
    let outcome = scn.solve_method(&sensed, Method::Coupled, &MethodConfig::default())?;
    // The script follows the chosen branch.
    let chain = scn.branch_path(scn.branching().as_ref(), branch as usize)?;
    let q_of = |k: usize| outcome.solver.states()[k].human_q.clone();
    let script: Vec<(f64, Vec<f64>)> = std::iter::once((0.0, q_of(chain[0])))
        .chain(
            chain
                .iter()
                .enumerate()
                .map(|(i, &k)| (hold_s + i as f64 * seconds, q_of(k))),
        )
        .collect();
    let cam = KinectCalibration::load(calibration.join("kinect.toml"))?;
    let text = synthesize(
        &scn.world.subject.model,
        &cam.t_table_camera(),
        &script,
        rate_hz,
        noise_mm,
        7,
    )?;
    std::fs::write(out, text).with_context(|| format!("writing {}", out.display()))?;
    eprintln!(
        "tcc-solver: wrote {} ({} keyframes, {:.1} s at {rate_hz} Hz, noise {noise_mm} mm)",
        out.display(),
        chain.len(),
        script.last().map_or(0.0, |s| s.0)
    );
    Ok(())
}
