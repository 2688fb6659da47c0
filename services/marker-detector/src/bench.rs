//! `marker-detector bench`: detection time per rendered 1280×720 frame of the pour scene with 1 and
//! 2 threads (median over repeated runs, with spread), tracking detection beside it, the pipeline
//! time, and the daemon's
//! frame-to-message latency (the daemon run as a process on a rendered recording).

use std::path::Path;
use std::process::Command;
use std::time::{Duration, Instant};

use anyhow::{Context, Result};
use assist_msgs::DaemonStatus;
use assist_perception::apriltag::{Detection, Detector, DetectorOptions};
use assist_perception::camera::{GrayImage, Intrinsics};
use assist_perception::pipeline::Pipeline;
use assist_perception::recording::{read_pose_toml, ImageSequence};
use assist_perception::tags::TagMap;
use assist_perception::tracking::{FullSearch, SweepGrid, Tracker, TrackingOptions};
use assist_stats::quantile_of;
use serde::Serialize;

#[derive(Serialize)]
struct Report {
    frames: usize,
    width: usize,
    height: usize,
    tags_per_frame: f64,
    detect_ms_1_thread: Stats,
    detect_ms_2_threads: Stats,
    two_thread_speedup: f64,
    pipeline_ms_1_thread: Stats,
    /// Tracking detection (`assist_perception::tracking`, 1 thread) on the same frames, 3 passes
    /// each from a fresh tracker: full searches in the frame, on their own thread with the frames
    /// paced at 30 Hz (its time per frame leaves out the thread's), and the sweep of tiles (the
    /// daemon's default).
    tracking: TrackingReport,
    tracking_background: TrackingReport,
    tracking_sweep: TrackingReport,
    daemon_latency_ms_p50: f64,
    daemon_latency_ms_p99: f64,
    daemon_frames: u64,
    /// pupil-apriltags on the same frames with the same settings (`scripts/pupil/bench_pupil.py`,
    /// run by `scripts/bench.sh` just before), when given.
    pupil: Option<Peer>,
}

/// The peer detector's times on the same frames, and ours over its (median over median).
#[derive(Serialize)]
struct Peer {
    version: String,
    tags_per_frame: f64,
    detect_ms_1_thread: Stats,
    detect_ms_2_threads: Stats,
    ours_over_pupil_1_thread: f64,
    ours_over_pupil_2_threads: f64,
}

/// Tracking against full-frame detection on the same frames.
#[derive(Serialize)]
struct TrackingReport {
    detect_ms: Stats,
    /// The slowest frame after each pass's first (which is searched whole in every mode), ms.
    detect_ms_max_after_first: f64,
    /// Median full-frame detection (1 thread) over median tracking detection.
    speedup_over_full_frame: f64,
    /// Frames searched whole, of all frames of the 3 passes.
    full_frame_searches: usize,
    frames: usize,
    /// Frames where tracking found exactly the tags of the full-frame search.
    same_tags_frames: usize,
}

#[derive(Serialize, serde::Deserialize)]
struct Stats {
    median: f64,
    p10: f64,
    p90: f64,
}

/// A 30 Hz camera's frame period, for pacing the frames of the background tracking bench.
const FRAME_PERIOD: Duration = Duration::from_nanos(33_333_333);

/// The motion of the glass in the rendered bench recording (`record --move`).
pub const BENCH_MOTION: &str = "glass:-0.05,0.05,25@0.5+1";

/// The peer's figures from `scripts/pupil/bench_pupil.py`'s JSON.
fn read_peer(path: &Path, ours_1: f64, ours_2: f64) -> Result<Peer> {
    #[derive(serde::Deserialize)]
    struct File {
        pupil_apriltags: String,
        tags_per_frame_1: f64,
        detect_ms_1_thread: Stats,
        detect_ms_2_threads: Stats,
    }
    let text = std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    let f: File = serde_json::from_str(&text)
        .with_context(|| format!("{}: not a bench_pupil.py result", path.display()))?;
    Ok(Peer {
        version: f.pupil_apriltags,
        tags_per_frame: f.tags_per_frame_1,
        ours_over_pupil_1_thread: ours_1 / f.detect_ms_1_thread.median,
        ours_over_pupil_2_threads: ours_2 / f.detect_ms_2_threads.median,
        detect_ms_1_thread: f.detect_ms_1_thread,
        detect_ms_2_threads: f.detect_ms_2_threads,
    })
}

fn stats(v: Vec<f64>) -> Stats {
    Stats {
        median: quantile_of(&v, 0.5),
        p10: quantile_of(&v, 0.1),
        p90: quantile_of(&v, 0.9),
    }
}

/// Runs the bench on the PNG recording `images` (rendered here when `None`: 60 frames of the pour
/// scene, the glass moving); `pupil_json` is the peer's timing on the same frames.
pub fn run(calibration: &Path, out: &Path, images: Option<&Path>, pupil_json: Option<&Path>) -> Result<()> {
    let exe = std::env::current_exe()?;
    let cal = calibration.display().to_string();
    let rendered = std::env::temp_dir().join(format!("assist-marker-bench-{}", std::process::id()));
    let dir = match images {
        Some(d) => d.to_path_buf(),
        None => {
            render_recording(&exe, &cal, &rendered)?;
            rendered.clone()
        }
    };
    let seq = ImageSequence::open(&dir)?;
    let frames: Vec<_> = (0..seq.frames.len())
        .map(|k| seq.frame(k))
        .collect::<std::result::Result<_, _>>()?;
    let (w, h) = (frames[0].width, frames[0].height);
    let (one, tags) = time_detection(&frames, 1);
    let (two, _) = time_detection(&frames, 2);
    let pipe = time_pipeline(calibration, &frames)?;
    let tracking = time_tracking(&frames, FullSearch::InFrame);
    let background = time_tracking(&frames, FullSearch::Background);
    let sweep = time_tracking(&frames, FullSearch::Sweep(SweepGrid::default()));
    let st = daemon_status(&exe, &cal, &dir)?;
    if images.is_none() {
        let _ = std::fs::remove_dir_all(&rendered);
    }
    let one_median = stats(one.clone()).median;
    let two_median = stats(two.clone()).median;
    let pupil = match pupil_json {
        Some(path) => Some(read_peer(path, one_median, two_median)?),
        None => None,
    };

    let report = Report {
        frames: frames.len(),
        width: w,
        height: h,
        tags_per_frame: tags,
        two_thread_speedup: one_median / two_median,
        detect_ms_1_thread: stats(one),
        detect_ms_2_threads: stats(two),
        pipeline_ms_1_thread: stats(pipe),
        tracking: tracking_report(tracking, one_median, frames.len()),
        tracking_background: tracking_report(background, one_median, frames.len()),
        tracking_sweep: tracking_report(sweep, one_median, frames.len()),
        daemon_latency_ms_p50: st.marker.latency_ms_p50,
        daemon_latency_ms_p99: st.marker.latency_ms_p99,
        daemon_frames: st.marker.frames,
        pupil,
    };
    std::fs::create_dir_all(out)?;
    std::fs::write(
        out.join("perception.json"),
        serde_json::to_string_pretty(&report)? + "\n",
    )?;
    let md = markdown(&report);
    std::fs::write(out.join("perception.md"), &md)?;
    print!("{md}");
    Ok(())
}

/// Renders the bench recording (60 frames, the glass moving by [`BENCH_MOTION`]) into `out` by
/// running this executable's `record`.
fn render_recording(exe: &Path, cal: &str, out: &Path) -> Result<()> {
    let status = Command::new(exe)
        .args([
            "--calibration",
            cal,
            "record",
            "--frames",
            "60",
            "--move",
            BENCH_MOTION,
        ])
        .arg("--out")
        .arg(out)
        .stdout(std::process::Stdio::null())
        .status()?;
    anyhow::ensure!(status.success(), "rendering the bench recording failed");
    Ok(())
}

/// Detection time of each frame over 3 passes with `threads` threads, ms, and the tags found per
/// frame.
fn time_detection(frames: &[GrayImage], threads: i32) -> (Vec<f64>, f64) {
    let mut d = Detector::new(&DetectorOptions {
        threads,
        ..DetectorOptions::default()
    });
    let mut ms = Vec::new();
    let mut tags = 0;
    for _ in 0..3 {
        for f in frames {
            let t0 = Instant::now();
            tags += d.detect(&f.data, f.width, f.height, f.width, None).len();
            ms.push(t0.elapsed().as_secs_f64() * 1e3);
        }
    }
    (ms, tags as f64 / (3 * frames.len()) as f64)
}

/// The report of [`time_tracking`]'s `(ms, full searches, same-tag frames)` over 3 passes of
/// `n` frames; `full_ms` is the full-frame median.
fn tracking_report((ms, full, same): (Vec<f64>, usize, usize), full_ms: f64, n: usize) -> TrackingReport {
    let after_first = ms
        .iter()
        .enumerate()
        .filter(|(k, _)| k % n != 0)
        .map(|(_, &t)| t)
        .fold(0.0, f64::max);
    let detect_ms = stats(ms);
    TrackingReport {
        detect_ms_max_after_first: after_first,
        speedup_over_full_frame: full_ms / detect_ms.median,
        detect_ms,
        full_frame_searches: full,
        frames: 3 * n,
        same_tags_frames: same,
    }
}

/// Tracking detection time of each frame over 3 passes (a fresh tracker each, 1 thread; new and
/// lost tags found by `search`, the frames paced at 30 Hz for the background search), ms; the
/// full-frame searches it made (finished); the frames where it found the ids a full-frame search
/// finds.
fn time_tracking(frames: &[GrayImage], search: FullSearch) -> (Vec<f64>, usize, usize) {
    let options = DetectorOptions::default();
    let background = search == FullSearch::Background;
    let tracking = TrackingOptions {
        search,
        ..TrackingOptions::default()
    };
    let (mut d, mut full) = (Detector::new(&options), Detector::new(&options));
    let truth: Vec<Vec<i32>> = frames.iter().map(|f| sorted_ids(&full.detect_image(f))).collect();
    let (mut ms, mut full_searches, mut same) = (Vec::new(), 0, 0);
    for _ in 0..3 {
        let mut tracker = Tracker::new(tracking, &options);
        for (f, ids) in frames.iter().zip(&truth) {
            let t0 = Instant::now();
            let got = tracker.detect(&mut d, f);
            ms.push(t0.elapsed().as_secs_f64() * 1e3);
            if background {
                // Kept: frames paced as a camera would, so that the search thread runs between them.
                std::thread::sleep(FRAME_PERIOD.saturating_sub(t0.elapsed()));
            }
            full_searches += usize::from(got.full_frame);
            same += usize::from(sorted_ids(&got.detections) == *ids);
        }
    }
    (ms, full_searches, same)
}

fn sorted_ids(d: &[Detection]) -> Vec<i32> {
    let mut ids: Vec<i32> = d.iter().map(|d| d.id).collect();
    ids.sort_unstable();
    ids
}

/// Time of the whole pipeline (detection, PnP, filter; the calibration's camera, tags and
/// extrinsics) per frame, one pass, ms.
fn time_pipeline(calibration: &Path, frames: &[GrayImage]) -> Result<Vec<f64>> {
    let camera = Intrinsics::load(calibration.join("camera.yml"))?;
    let map = TagMap::load(calibration.join("tags.toml"), calibration)?;
    let ext = read_pose_toml(&calibration.join("camera_extrinsics.toml"))?;
    let mut p = Pipeline::new(&DetectorOptions::default(), map, camera, Some(ext), 0.5);
    let mut pipe = Vec::new();
    for f in frames {
        let t0 = Instant::now();
        p.process(f)?;
        pipe.push(t0.elapsed().as_secs_f64() * 1e3);
    }
    Ok(pipe)
}

/// Runs the daemon (this executable's `run`) on the recording `dir` at its own rate, in a private
/// domain, for 5 s; returns its status then, and removes what the domain left in /dev/shm.
fn daemon_status(exe: &Path, cal: &str, dir: &Path) -> Result<DaemonStatus> {
    let prefix = format!("assist_mbench_{}_", std::process::id());
    let mut child = Command::new(exe)
        .args(["--calibration", cal, "run", "--loop"])
        .arg("--images")
        .arg(dir)
        .env(assist_ipc::PREFIX_ENV, &prefix)
        .stderr(std::process::Stdio::null())
        .spawn()?;
    let domain = assist_ipc::Domain::new(&prefix, None)?;
    let node = domain.node("marker-bench")?;
    // Kept: the bench lets the daemon process 5 s of frames before it asks for its figures.
    std::thread::sleep(Duration::from_secs(5));
    let st = assist_ipc::query_status(
        &node,
        assist_msgs::services::daemons::MARKER_DETECTOR,
        Duration::from_millis(500),
    )?
    .context("the daemon did not answer")?;
    let _ = Command::new("kill")
        .args(["-TERM", &child.id().to_string()])
        .status();
    let _ = child.wait();
    drop(node);
    let _ = domain.cleanup_dead_nodes();
    drop(domain);
    // The private domain's persistent node counter is the last file of the bench's prefix.
    for e in std::fs::read_dir("/dev/shm").into_iter().flatten().flatten() {
        if e.file_name().to_string_lossy().starts_with(&prefix) {
            let _ = std::fs::remove_file(e.path());
        }
    }
    Ok(st)
}

/// `perception.md`: the report's table (ms), and the peer's figures when it was run.
fn markdown(report: &Report) -> String {
    let s = |x: &Stats| format!("{:.1} ({:.1}–{:.1})", x.median, x.p10, x.p90);
    let mut md = format!(
        "# Perception\n\nWritten by `marker-detector bench` (`scripts/bench.sh`) on a rendered recording of the pour scene \
         ({} frames, {}×{} px, {:.1} tags per frame, decimate 2, the glass moving), this 2-core VM. Times are medians with the \
         10th–90th percentiles over 3 passes. libapriltag alone was measured at 8–14 ms per 1280×720 frame on this machine \
         (`../shared/reference/perception-opencv-apriltag.md`).\n\n\
         | detection 1 thread ms | detection 2 threads ms | 2-thread speed-up | pipeline (detect + PnP + filter) ms | daemon frame→ObjectPoses latency p50 / p99 ms ({} frames) |\n\
         |---|---|---|---|---|\n| {} | {} | {:.2}× | {} | {:.1} / {:.1} |\n",
        report.frames,
        report.width,
        report.height,
        report.tags_per_frame,
        report.daemon_frames,
        s(&report.detect_ms_1_thread),
        s(&report.detect_ms_2_threads),
        report.two_thread_speedup,
        s(&report.pipeline_ms_1_thread),
        report.daemon_latency_ms_p50,
        report.daemon_latency_ms_p99
    );
    let every = TrackingOptions::default().full_frame_every;
    let grid = SweepGrid::default();
    let periodic = format!("a full-frame search every {every} frames or when a tag is lost");
    for (t, how) in [
        (&report.tracking, format!("{periodic}, in the frame")),
        (
            &report.tracking_background,
            format!("{periodic}, on its own thread, the frames paced at 30 Hz"),
        ),
        (
            &report.tracking_sweep,
            format!(
                "one tile of a {}x{} grid ({} px overlap) per frame, a lost tag's tile first; the daemon's default",
                grid.cols, grid.rows, grid.overlap_px
            ),
        ),
    ] {
        md += &format!(
            "\nTracking (`assist_perception::tracking`: regions around the last tags, the first frame searched whole, \
             {how}; 1 thread): {} ms per frame (slowest after the first frame {:.1} ms), {:.1}× faster than full-frame \
             detection; {} full-frame searches in {} frames; the same tags as the full-frame search in {} of {} frames.\n",
            s(&t.detect_ms),
            t.detect_ms_max_after_first,
            t.speedup_over_full_frame,
            t.full_frame_searches,
            t.frames,
            t.same_tags_frames,
            t.frames
        );
    }
    if let Some(p) = &report.pupil {
        md += &format!(
            "\npupil-apriltags {} on the same frames with the same settings, same run (`scripts/pupil/bench_pupil.py`): \
             {} with 1 thread, {} with 2 ({:.1} tags per frame): ours takes {:.2}× its time with 1 thread, {:.2}× with 2.\n",
            p.version,
            s(&p.detect_ms_1_thread),
            s(&p.detect_ms_2_threads),
            p.tags_per_frame,
            p.ours_over_pupil_1_thread,
            p.ours_over_pupil_2_threads
        );
    }
    md
}
