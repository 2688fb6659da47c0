//! `marker-detector run`: the daemon. Reads frames from its source, runs the perception pipeline
//! and publishes ObjectPoses (table frame; stamp = when the frame was acquired) for every frame
//! that shows an object. A missing or corrupt calibration file (intrinsics, tag map, extrinsics) is
//! logged and reported in the status, and loading is retried every 2 s while the daemon keeps
//! serving; unreadable frames, a camera that disappears and unknown tag ids are counted. With the
//! simulated camera it also subscribes ObjectPoses and moves what other processes (the simulated
//! robot) report in its rendered world.
//! SIGINT/SIGTERM stop it.

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use anyhow::Result;
use assist_ipc::{
    now_ns, status_reply, Domain, InputMeter, StatusServer, TopicPublisher, TopicSubscriber, Window,
};
use assist_msgs::services::{self, daemons};
use assist_msgs::{fixed_text, Header, Name, ObjectPoses, Payload, MAX_OBJECTS};
use assist_perception::apriltag::DetectorOptions;
use assist_perception::camera::Intrinsics;
use assist_perception::pipeline::Pipeline;
use assist_perception::recording::read_pose_toml;
use assist_perception::tags::TagMap;
use assist_scenario::inputs::{check_object_poses, pose_msg};

use crate::source::{Next, Source};

/// Calibration files of the daemon, relative to the calibration folder.
#[derive(Debug, Clone)]
pub struct CalibrationFiles {
    /// Intrinsics (OpenCV FileStorage YAML).
    pub intrinsics: PathBuf,
    /// Tag map.
    pub tags: PathBuf,
    /// Extrinsics (`t_table_camera` TOML); optional: without it the table's tags must be in view.
    pub extrinsics: Option<PathBuf>,
}

/// Loads the pipeline, or says which file is wrong.
pub fn load_pipeline(
    calibration: &Path,
    files: &CalibrationFiles,
    options: &DetectorOptions,
) -> anyhow::Result<Pipeline> {
    let camera = Intrinsics::load(calibration.join(&files.intrinsics))?;
    let map = TagMap::load(calibration.join(&files.tags), calibration)?;
    let extrinsics = match &files.extrinsics {
        Some(e) => Some(read_pose_toml(&calibration.join(e))?),
        None => None,
    };
    Ok(Pipeline::new(options, map, camera, extrinsics, 0.5))
}

/// Runs the daemon until SIGINT/SIGTERM or the end of a non-repeating source.
pub fn run(
    calibration: &Path,
    files: &CalibrationFiles,
    mut source: Source,
    options: DetectorOptions,
) -> Result<()> {
    let domain = Domain::from_env()?;
    let node = domain.node(daemons::MARKER_DETECTOR)?;
    let mut out = TopicPublisher::<ObjectPoses>::new(&node, services::OBJECT_POSES)?;
    // The simulated camera follows the objects the simulated robot moves.
    let world_in = match &source {
        Source::Simulated(_) => Some(TopicSubscriber::<ObjectPoses>::new(
            &node,
            services::OBJECT_POSES,
        )?),
        _ => None,
    };
    let status = StatusServer::new(&node, daemons::MARKER_DETECTOR)?;
    eprintln!(
        "marker-detector: domain prefix {}, pid {}",
        domain.prefix,
        std::process::id()
    );
    let started = Instant::now();
    let mut pipeline: Option<Pipeline> = None;
    let mut last_load: Option<Instant> = None;
    let mut st = assist_msgs::MarkerDetectorStatus::default();
    let (mut latency, mut detect) = (Window::new(500), Window::new(500));
    let mut frames_in = InputMeter::new("camera frames");
    let (mut errors, mut last_error) = (0u64, String::new());
    let mut logged = std::collections::HashSet::new();
    let mut note = |kind: &str, msg: String, last_error: &mut String| {
        if logged.insert(kind.to_owned()) {
            eprintln!("marker-detector: {msg} (further ones of this kind only counted)");
        }
        *last_error = msg;
    };
    loop {
        if node.wait(Duration::from_millis(2)).is_err() {
            eprintln!("marker-detector: stopping after {} frames", frames_in.received);
            break;
        }
        if pipeline.is_none() && last_load.is_none_or(|t| t.elapsed() > Duration::from_secs(2)) {
            last_load = Some(Instant::now());
            match load_pipeline(calibration, files, &options) {
                Ok(p) => {
                    eprintln!(
                        "marker-detector: camera {}×{}, calibration loaded",
                        p.camera().width,
                        p.camera().height
                    );
                    pipeline = Some(p);
                }
                Err(e) => {
                    errors += 1;
                    note("calibration", format!("calibration: {e}"), &mut last_error);
                }
            }
        }
        if let (Some(sub), Source::Simulated(camera)) = (&world_in, &mut source) {
            let names = camera.names();
            let own_pid = std::process::id();
            let drained = sub.drain(|m| {
                if m.source_pid == own_pid {
                    return;
                }
                match check_object_poses(m, &names) {
                    Ok(poses) => poses.iter().for_each(|(o, p)| camera.observe(*o, p)),
                    Err(e) => {
                        errors += 1;
                        note(
                            "world",
                            format!("simulated world: {}", e.message),
                            &mut last_error,
                        );
                    }
                }
            });
            if let Err(e) = drained {
                errors += 1;
                last_error = e.to_string();
            }
        }
        let frame = if pipeline.is_some() {
            source.next_frame()
        } else {
            Next::NotYet
        };
        match frame {
            Next::End => {
                eprintln!(
                    "marker-detector: end of the source after {} frames",
                    frames_in.received
                );
                break;
            }
            Next::NotYet => {}
            Next::Failed(e) => {
                frames_in.reject();
                note("frame", e, &mut last_error);
            }
            Next::Frame(img) => {
                let acquired_ns = now_ns();
                let p = pipeline.as_mut().expect("loaded");
                match p.process(&img) {
                    Ok(r) => {
                        frames_in.accept();
                        st.unknown_tags += r.unknown_ids.len() as u64;
                        if let Some(id) = r.unknown_ids.first() {
                            note(
                                "unknown tag",
                                format!("tag id {id} is not in the tag map"),
                                &mut last_error,
                            );
                        }
                        st.camera_from_table_tags = u32::from(r.camera_from_table_tags);
                        st.objects_seen = r.objects.len() as u32;
                        detect.push(r.detect_ms);
                        if !r.objects.is_empty() {
                            let mut m = ObjectPoses::zeroed();
                            m.header = Header::new(out.next_seq(), acquired_ns);
                            m.source_pid = std::process::id();
                            for (slot, o) in m.objects.iter_mut().zip(r.objects.iter().take(MAX_OBJECTS)) {
                                slot.name = Name::new(&o.object);
                                slot.pose = pose_msg(&o.t_table_object);
                                slot.tags_seen = o.tags as u32;
                                slot.reprojection_px = o.reprojection_px as f32;
                                m.count += 1;
                            }
                            match out.send(&m) {
                                Ok(_) => latency.push((now_ns().saturating_sub(acquired_ns)) as f64 / 1e6),
                                Err(e) => {
                                    errors += 1;
                                    last_error = e.to_string();
                                }
                            }
                        }
                    }
                    Err(e) => {
                        frames_in.reject();
                        note("process", e.to_string(), &mut last_error);
                    }
                }
            }
        }
        let answered = status.serve(|rid| {
            let mut s = status_reply(daemons::MARKER_DETECTOR, rid, started);
            s.n_inputs = 1;
            s.inputs[0] = frames_in.status();
            s.degraded =
                u32::from(pipeline.is_none() || frames_in.age().is_none_or(|a| a > Duration::from_secs(1)));
            s.errors = errors;
            s.last_error = fixed_text(&last_error);
            let mut m = st;
            m.frames = frames_in.received;
            m.frames_failed = frames_in.rejected;
            [m.latency_ms_p50, m.latency_ms_p99] = latency.percentiles([0.5, 0.99]);
            [m.detect_ms_p50] = detect.percentiles([0.5]);
            s.marker = m;
            s
        });
        if let Err(e) = answered {
            errors += 1;
            last_error = e.to_string();
        }
    }
    Ok(())
}
