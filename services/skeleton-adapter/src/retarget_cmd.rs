//! `skeleton-adapter retarget`: a whole recording fitted offline.

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Context, Result};
use assist_model::human::profile::SubjectProfile;
use assist_skeleton::camera::KinectCalibration;
use assist_skeleton::joints::JOINT_NAMES;
use assist_skeleton::recording::Recording;
use assist_skeleton::retarget::{fitted_subject_model, Retargeter};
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
    ms_per_frame: f64,
    ms_per_frame_p95: f64,
}

pub fn quantile(v: &mut [f64], q: f64) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(f64::total_cmp);
    v[((v.len() - 1) as f64 * q).round() as usize]
}

/// Fits a whole recording and prints per-frame residuals and the summary.
pub fn run(
    calibration: &Path,
    input: &Path,
    subject: &Path,
    json: bool,
    bench_out: Option<PathBuf>,
) -> Result<()> {
    let rec = Recording::load(input)?;
    let profile = SubjectProfile::from_file(calibration.join(subject))?;
    let cam = KinectCalibration::load(calibration.join("kinect.toml"))?;
    let first = rec
        .frames
        .iter()
        .find_map(|f| f.bodies.first())
        .context("the recording has no body")?;
    let track_id = first.id;
    let bodies: Vec<_> = rec
        .frames
        .iter()
        .filter_map(|f| Recording::select(f, Some(track_id), None))
        .collect();
    let fitted = fitted_subject_model(&profile, &bodies, &subject.display().to_string())?;
    let (subject_model, fitted_stature_m, segment_scale) =
        (fitted.model, fitted.stature_m, fitted.segment_scale);
    let retargeter = Retargeter::new(subject_model, cam.t_table_camera())?;
    let mut data = assist_model::Data::new(retargeter.model());
    let mut q = retargeter.initial_guess(first);
    let t0 = rec.frames.first().map_or(0, |f| f.timestamp_us);
    let mut all = Vec::new();
    let mut fitted = 0;
    let mut last_pelvis = None;
    let mut frame_ms = Vec::new();
    for f in &rec.frames {
        let Some(body) = Recording::select(f, Some(track_id), last_pelvis.as_ref()) else {
            continue;
        };
        let t = Instant::now();
        let fit = retargeter.fit(body, &mut q, &mut data)?;
        frame_ms.push(t.elapsed().as_secs_f64() * 1e3);
        last_pelvis = Some(body.positions_m[0]);
        fitted += 1;
        let used: Vec<(String, f64)> = fit
            .residual_m
            .iter()
            .enumerate()
            .filter(|(_, r)| r.is_finite())
            .map(|(j, r)| (JOINT_NAMES[j].to_owned(), r * 1e3))
            .collect();
        let mut mm: Vec<f64> = used.iter().map(|u| u.1).collect();
        all.extend(&mm);
        let report = FrameReport {
            frame: f.index,
            time_s: (f.timestamp_us.saturating_sub(t0)) as f64 * 1e-6,
            body_id: body.id,
            iterations: fit.iterations,
            median_mm: quantile(&mut mm, 0.5),
            max_mm: quantile(&mut mm, 1.0),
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
    for (i, why) in &rec.skipped {
        eprintln!("skeleton-adapter: skipped frame {i}: {why}");
    }
    let summary = Summary {
        frames_read: rec.frames_read,
        frames_fitted: fitted,
        frames_skipped: rec.skipped.len(),
        gaps: rec.gaps.clone(),
        fitted_stature_m,
        segment_scale: [
            segment_scale.upper_arm,
            segment_scale.forearm,
            segment_scale.thigh,
            segment_scale.shank,
            segment_scale.trunk,
        ],
        median_residual_mm: quantile(&mut all.clone(), 0.5),
        p95_residual_mm: quantile(&mut all, 0.95),
        ms_per_frame: quantile(&mut frame_ms.clone(), 0.5),
        ms_per_frame_p95: quantile(&mut frame_ms, 0.95),
    };
    if let Some(dir) = bench_out {
        std::fs::create_dir_all(&dir)?;
        std::fs::write(
            dir.join("skeleton.json"),
            serde_json::to_string_pretty(&summary)? + "\n",
        )?;
        let md = format!(
            "# Retargeting\n\nWritten by `skeleton-adapter retarget --input {} --bench-out ...` (`scripts/bench.sh`): every \
             frame of the recording fitted onto the human model (stature rescaled to the measured segments, then upper arm, \
             forearm, thigh, shank and trunk each to its own), warm-started \
             from the previous frame, one thread, this 2-core VM. Target ≤ 5 ms per frame (5 Hz leaves 200 ms).\n\n\
             | frames read | fitted | skipped | ms per frame (median / p95) | joint residual median mm | p95 mm | fitted stature m | segment scales (upper arm, forearm, thigh, shank, trunk) |\n\
             |---|---|---|---|---|---|---|---|\n| {} | {} | {} | {:.2} / {:.2} | {:.1} | {:.1} | {:.3} | {:.2?} |\n",
            input.file_name().map(|f| f.to_string_lossy().into_owned()).unwrap_or_default(),
            summary.frames_read,
            summary.frames_fitted,
            summary.frames_skipped,
            summary.ms_per_frame,
            summary.ms_per_frame_p95,
            summary.median_residual_mm,
            summary.p95_residual_mm,
            summary.fitted_stature_m,
            summary.segment_scale
        );
        std::fs::write(dir.join("skeleton.md"), md)?;
    }
    if json {
        println!("{}", serde_json::to_string(&summary)?);
    } else {
        println!(
            "summary: frames read {}, fitted {}, skipped {}; joint residual median {:.1} mm, p95 {:.1} mm; stature fitted {:.3} m, segment scales {:.2?}; {:.2} ms per frame",
            summary.frames_read,
            summary.frames_fitted,
            summary.frames_skipped,
            summary.median_residual_mm,
            summary.p95_residual_mm,
            summary.fitted_stature_m,
            summary.segment_scale,
            summary.ms_per_frame
        );
    }
    Ok(())
}
