//! `skeleton-adapter retarget`: a whole recording fitted offline.

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Context, Result};
use assist_model::human::profile::SubjectProfile;
use assist_skeleton::calibration::{calibrate, LiveCalibration, CALIBRATION_BODIES};
use assist_skeleton::camera::KinectCalibration;
use assist_skeleton::joints::JOINT_NAMES;
use assist_skeleton::recording::Recording;
use assist_skeleton::retarget::{fitted_subject_model, Fit, Retargeter};
use assist_stats::quantile_of;
use serde::Serialize;

#[derive(Serialize)]
struct FrameReport {
    frame: usize,
    time_s: f64,
    body_id: u32,
    iterations: usize,
    residual_mm: Vec<(String, f64)>,
    median_mm: f64,
    max_mm: f64,
}

#[derive(Serialize)]
struct Summary {
    frames_read: usize,
    frames_fitted: usize,
    frames_skipped: usize,
    gaps: Vec<(f64, f64)>,
    fitted_stature_m: f64,
    /// Upper arm, forearm, thigh, shank, trunk lengths relative to the stature-scaled table.
    segment_scale: [f64; 5],
    median_residual_mm: f64,
    p95_residual_mm: f64,
    /// Kinect joint orientations fitted (0: positions only).
    orientation_terms: usize,
    /// Median angle between the fitted model frames and the measured orientations, deg (NaN
    /// without orientation terms).
    orientation_residual_deg_median: f64,
    ms_per_frame: f64,
    ms_per_frame_p95: f64,
    /// Median ms per frame of each repeated pass over the recording (the first pass is the one reported).
    ms_per_frame_median_per_repeat: Vec<f64>,
    /// With `--bench-out`: the live calibration window against one call ([`CalibrationBench`]).
    #[serde(flatten, skip_serializing_if = "Option::is_none")]
    live_calibration: Option<CalibrationBench>,
}

/// The live calibration window ([`LiveCalibration`]) fed the recording's tracked bodies (repeated
/// up to its 150) against one batch call on the same bodies.
#[derive(Serialize)]
struct CalibrationBench {
    /// The longest single push, ms: what one frame of a live stream waits for at most.
    live_calibration_push_ms_max: f64,
    /// Its median push, ms.
    live_calibration_push_ms_p50: f64,
    /// The same 150 bodies calibrated in one call ([`calibrate`], as the live window did in its
    /// last push until 2026-12-24), ms.
    calibration_batch_ms: f64,
    /// The window calibrated (the bodies are plausible for the fitted subject).
    live_calibration_done: bool,
}

/// The live calibration window against one batch call on the same bodies.
fn live_calibration_bench(
    retargeter: &Retargeter,
    rec: &Recording,
    track_id: u32,
) -> Result<CalibrationBench> {
    let bodies: Vec<_> = rec
        .frames
        .iter()
        .filter_map(|f| Recording::select(f, Some(track_id), None))
        .collect();
    let window: Vec<_> = bodies.iter().copied().cycle().take(CALIBRATION_BODIES).collect();
    let mut live = Retargeter::new(retargeter.model().clone(), retargeter.t_table_camera)?;
    let weight = retargeter.orientations().map_or(0.0, |t| t.weight_m_per_rad);
    let t = Instant::now();
    calibrate(&live, &window, weight)?;
    let batch_ms = t.elapsed().as_secs_f64() * 1e3;
    let mut calibration = LiveCalibration::new(weight);
    let (mut push_ms, mut done) = (Vec::new(), false);
    for body in &window {
        let t = Instant::now();
        done |= calibration.push(&mut live, body)?;
        push_ms.push(t.elapsed().as_secs_f64() * 1e3);
    }
    Ok(CalibrationBench {
        live_calibration_push_ms_max: quantile_of(&push_ms, 1.0),
        live_calibration_push_ms_p50: quantile_of(&push_ms, 0.5),
        calibration_batch_ms: batch_ms,
        live_calibration_done: done,
    })
}

/// The retargeter for a recording, with the subject fitted to its tracked body.
struct Fitted {
    /// The retargeter: the fitted subject model, the camera's placement, the calibrated
    /// orientation terms.
    retargeter: Retargeter,
    /// The tracked body: the first body of the recording.
    track_id: u32,
    /// The fitted stature, m.
    stature_m: f64,
    /// Upper arm, forearm, thigh, shank, trunk lengths relative to the stature-scaled table.
    segment_scale: [f64; 5],
}

/// Fits the subject `subject` (a profile under `calibration`) to the first tracked body of `rec`
/// and builds its retargeter (the calibration's Kinect placement), with the orientation offsets
/// calibrated on the recording at `orientation_weight`.
fn fitted_retargeter(
    calibration: &Path,
    rec: &Recording,
    subject: &Path,
    orientation_weight: f64,
) -> Result<Fitted> {
    let profile = SubjectProfile::from_file(calibration.join(subject))?;
    let cam = KinectCalibration::load(calibration.join("kinect.toml"))?;
    let track_id = rec
        .frames
        .iter()
        .find_map(|f| f.bodies.first())
        .context("the recording has no body")?
        .id;
    let bodies: Vec<_> = rec
        .frames
        .iter()
        .filter_map(|f| Recording::select(f, Some(track_id), None))
        .collect();
    let fitted = fitted_subject_model(&profile, &bodies, &subject.display().to_string())?;
    let s = fitted.segment_scale;
    let mut retargeter = Retargeter::new(fitted.model, cam.t_table_camera())?;
    retargeter.set_orientations(calibrate(&retargeter, &bodies, orientation_weight)?);
    Ok(Fitted {
        retargeter,
        track_id,
        stature_m: fitted.stature_m,
        segment_scale: [s.upper_arm, s.forearm, s.thigh, s.shank, s.trunk],
    })
}

/// Fits a whole recording and prints per-frame residuals and the summary.
pub fn run(
    calibration: &Path,
    input: &Path,
    subject: &Path,
    json: bool,
    bench_out: Option<PathBuf>,
    repeats: usize,
    orientation_weight: f64,
) -> Result<()> {
    let rec = Recording::load(input)?;
    let Fitted {
        retargeter,
        track_id,
        stature_m,
        segment_scale,
    } = fitted_retargeter(calibration, &rec, subject, orientation_weight)?;
    let pass = fit_pass(&rec, &retargeter, track_id)?;
    let mut per_repeat = vec![quantile_of(&pass.frame_ms, 0.5)];
    for _ in 1..repeats {
        per_repeat.push(quantile_of(&fit_pass(&rec, &retargeter, track_id)?.frame_ms, 0.5));
    }
    let live_calibration = match bench_out {
        Some(_) => Some(live_calibration_bench(&retargeter, &rec, track_id)?),
        None => None,
    };
    print_frames(&rec, &pass.reports, json)?;
    for (i, why) in &rec.skipped {
        eprintln!("skeleton-adapter: skipped frame {i}: {why}");
    }
    let summary = Summary {
        frames_read: rec.frames_read,
        frames_fitted: pass.fitted,
        frames_skipped: rec.skipped.len(),
        gaps: rec.gaps.clone(),
        fitted_stature_m: stature_m,
        segment_scale,
        median_residual_mm: quantile_of(&pass.all, 0.5),
        p95_residual_mm: quantile_of(&pass.all, 0.95),
        orientation_terms: retargeter.orientations().map_or(0, |t| t.len()),
        orientation_residual_deg_median: quantile_of(&pass.orientation_rad, 0.5).to_degrees(),
        ms_per_frame: quantile_of(&pass.frame_ms, 0.5),
        ms_per_frame_p95: quantile_of(&pass.frame_ms, 0.95),
        ms_per_frame_median_per_repeat: per_repeat,
        live_calibration,
    };
    if let Some(dir) = bench_out {
        write_bench(&dir, input, &summary)?;
    }
    if json {
        println!("{}", serde_json::to_string(&summary)?);
    } else {
        println!(
            "summary: frames read {}, fitted {}, skipped {}; joint residual median {:.1} mm, p95 {:.1} mm; {} orientation terms, residual median {:.1}°; stature fitted {:.3} m, segment scales {:.2?}; {:.2} ms per frame",
            summary.frames_read,
            summary.frames_fitted,
            summary.frames_skipped,
            summary.median_residual_mm,
            summary.p95_residual_mm,
            summary.orientation_terms,
            summary.orientation_residual_deg_median,
            summary.fitted_stature_m,
            summary.segment_scale,
            summary.ms_per_frame
        );
    }
    Ok(())
}

/// Prints one line per fitted frame (`reports` of a pass over `rec`): its time (s from the first
/// frame), iterations and joint residuals (mm); a JSON object per line when `json`.
fn print_frames(rec: &Recording, reports: &[(usize, u32, Fit)], json: bool) -> Result<()> {
    let t0 = rec.frames.first().map_or(0, |f| f.timestamp_us);
    for (frame, body_id, fit) in reports {
        let used: Vec<(String, f64)> = fit
            .residual_m
            .iter()
            .enumerate()
            .filter(|(_, r)| r.is_finite())
            .map(|(j, r)| (JOINT_NAMES[j].to_owned(), r * 1e3))
            .collect();
        let mm: Vec<f64> = used.iter().map(|u| u.1).collect();
        let f = &rec.frames[*frame];
        let report = FrameReport {
            frame: f.index,
            time_s: (f.timestamp_us.saturating_sub(t0)) as f64 * 1e-6,
            body_id: *body_id,
            iterations: fit.iterations,
            median_mm: quantile_of(&mm, 0.5),
            max_mm: quantile_of(&mm, 1.0),
            residual_mm: used,
        };
        if json {
            println!("{}", serde_json::to_string(&report)?);
        } else {
            println!(
                "frame {:4} t {:6.3} s: {:2} iterations, residual median {:5.1} mm, max {:5.1} mm",
                report.frame, report.time_s, report.iterations, report.median_mm, report.max_mm
            );
        }
    }
    Ok(())
}

/// Writes `skeleton.json` (the summary) and `skeleton.md` (its table, ms per frame over the
/// passes) into `dir`; `input` is the recording's path.
fn write_bench(dir: &Path, input: &Path, summary: &Summary) -> Result<()> {
    std::fs::create_dir_all(dir)?;
    std::fs::write(
        dir.join("skeleton.json"),
        serde_json::to_string_pretty(summary)? + "\n",
    )?;
    let passes = &summary.ms_per_frame_median_per_repeat;
    let spread = (
        quantile_of(passes, 0.5),
        quantile_of(passes, 0.0),
        quantile_of(passes, 1.0),
    );
    let mut md = format!(
        "# Retargeting\n\nWritten by `skeleton-adapter retarget --input {} --bench-out ...` (`scripts/bench.sh`): every \
         frame of the recording fitted onto the human model (stature rescaled to the measured segments, then upper arm, \
         forearm, thigh, shank and trunk each to its own) by its joint positions and, unless `--orientation-weight 0`, \
         the Kinect joint orientations (offsets calibrated on the recording: `assist_skeleton::orientation`), warm-started \
         from the previous frame, one thread, this 2-core VM. Target ≤ 5 ms per frame (5 Hz leaves 200 ms). \
         The whole pass repeated {} times: the median ms per frame of each pass gives the range.\n\n\
         | frames read | fitted | skipped | ms per frame (median / p95, first pass) | median ms per frame over the passes (min–max) | joint residual median mm | p95 mm | orientation terms | orientation residual median ° | fitted stature m | segment scales (upper arm, forearm, thigh, shank, trunk) |\n\
         |---|---|---|---|---|---|---|---|---|---|---|\n| {} | {} | {} | {:.2} / {:.2} | {:.2} ({:.2}–{:.2}) | {:.1} | {:.1} | {} | {:.1} | {:.3} | {:.2?} |\n",
        input.file_name().map(|f| f.to_string_lossy().into_owned()).unwrap_or_default(),
        summary.ms_per_frame_median_per_repeat.len(),
        summary.frames_read,
        summary.frames_fitted,
        summary.frames_skipped,
        summary.ms_per_frame,
        summary.ms_per_frame_p95,
        spread.0,
        spread.1,
        spread.2,
        summary.median_residual_mm,
        summary.p95_residual_mm,
        summary.orientation_terms,
        summary.orientation_residual_deg_median,
        summary.fitted_stature_m,
        summary.segment_scale
    );
    if let Some(c) = &summary.live_calibration {
        md += &format!(
        "\nThe live calibration window (`LiveCalibration`, a live stream's first {CALIBRATION_BODIES} plausible bodies; here \
         the recording's, repeated): one position-only fit and sum per frame, against the same bodies calibrated in one \
         call (what its last push did until 2026-12-24, a stall of the skeleton adapter's loop that once let a posture \
         age past the robot's 300 ms watchdog in `scripts/ros2/two_hosts.sh`).\n\n\
         | pushes | calibrated | push ms median | push ms max | one call ms | max push / one call |\n\
         |---|---|---|---|---|---|\n| {CALIBRATION_BODIES} | {} | {:.2} | {:.2} | {:.1} | {:.3} |\n",
        c.live_calibration_done,
        c.live_calibration_push_ms_p50,
        c.live_calibration_push_ms_max,
        c.calibration_batch_ms,
        c.live_calibration_push_ms_max / c.calibration_batch_ms
        );
    }
    std::fs::write(dir.join("skeleton.md"), md)?;
    Ok(())
}

/// One pass of the fit over the recording.
struct Pass {
    /// (index into the recording's frames, body id, fit) per fitted frame.
    reports: Vec<(usize, u32, Fit)>,
    /// Every used joint's residual of every frame, mm.
    all: Vec<f64>,
    /// Every orientation term's residual of every frame, rad.
    orientation_rad: Vec<f64>,
    fitted: usize,
    /// Fit time per frame, ms.
    frame_ms: Vec<f64>,
}

fn fit_pass(rec: &Recording, retargeter: &Retargeter, track_id: u32) -> Result<Pass> {
    let first = rec
        .frames
        .iter()
        .find_map(|f| f.bodies.first())
        .context("the recording has no body")?;
    let mut data = assist_model::Data::new(retargeter.model());
    let mut q = retargeter.initial_guess(first);
    let mut pass = Pass {
        reports: Vec::new(),
        all: Vec::new(),
        orientation_rad: Vec::new(),
        fitted: 0,
        frame_ms: Vec::new(),
    };
    let mut last_pelvis = None;
    for (i, f) in rec.frames.iter().enumerate() {
        let Some(body) = Recording::select(f, Some(track_id), last_pelvis.as_ref()) else {
            continue;
        };
        let t = Instant::now();
        let fit = retargeter.fit(body, &mut q, &mut data)?;
        pass.frame_ms.push(t.elapsed().as_secs_f64() * 1e3);
        last_pelvis = Some(body.positions_m[0]);
        pass.fitted += 1;
        pass.all
            .extend(fit.residual_m.iter().filter(|r| r.is_finite()).map(|r| r * 1e3));
        pass.orientation_rad.extend(&fit.orientation_residual_rad);
        pass.reports.push((i, body.id, fit));
    }
    Ok(pass)
}
