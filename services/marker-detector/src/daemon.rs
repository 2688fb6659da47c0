//! `marker-detector run`: the daemon. Reads frames from its source, runs the perception pipeline
//! and publishes ObjectPoses (table frame; stamp = when the frame was acquired) for every frame
//! that shows an object. A missing or corrupt calibration file (intrinsics, tag map, extrinsics) is
//! logged and reported in the status, and loading is retried every 2 s while the daemon keeps
//! serving; unreadable frames, a camera that disappears and unknown tag ids are counted. With the
//! simulated camera it also subscribes ObjectPoses and moves what other processes (the simulated
//! robot) report in its rendered world. SIGINT/SIGTERM stop it.
//!
//! One WaitSet: the status service, (simulated camera) the ObjectPoses of the simulated robot, (a
//! camera device) its capture thread's wake-up descriptor, and the source's next frame as the
//! wake-up deadline (replays, video files, the simulated camera).

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use anyhow::Result;
use assist_ipc::{
    fired_from, now_ns, receive_checked, DaemonCore, ExternalFd, InputMeter, Problems, TopicPublisher,
    TopicSubscriber,
};
use assist_msgs::services::{self, daemons};
use assist_msgs::{DaemonStatus, Header, MarkerDetectorStatus, Name, ObjectPoses, MAX_OBJECTS};
use assist_perception::apriltag::DetectorOptions;
use assist_perception::camera::{GrayImage, Intrinsics};
use assist_perception::pipeline::{FrameResult, Pipeline};
use assist_perception::recording::read_pose_toml;
use assist_perception::tags::TagMap;
use assist_perception::tracking::TrackingOptions;
use assist_stats::Window;
use assist_wire::{check_object_poses, pose_msg};

use crate::frame::Next;
use crate::image_out::{ImageOptions, ImageOut};
use crate::source::Source;

/// How often a calibration that fails to load is tried again.
const RELOAD_PERIOD: Duration = Duration::from_secs(2);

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

/// The daemon's state between wake-ups.
struct State {
    calibration: PathBuf,
    files: CalibrationFiles,
    options: DetectorOptions,
    tracking: Option<TrackingOptions>,
    pipeline: Option<Pipeline>,
    last_load: Option<Instant>,
    source: Source,
    counts: MarkerDetectorStatus,
    latency_ms: Window,
    detect_ms: Window,
    frames_in: InputMeter,
    /// Frames taken from the source so far (the source sequence number of the newest).
    frames_taken: u64,
    /// The simulated robot's ObjectPoses (simulated camera only).
    world_in: InputMeter,
    /// The processed frames for observers (none at rate 0).
    images: Option<ImageOut>,
    problems: Problems,
}

/// Runs the daemon until SIGINT/SIGTERM or the end of a non-repeating source; with `tracking`,
/// frames between full-frame searches are searched around the last tags.
pub fn run(
    calibration: &Path,
    files: &CalibrationFiles,
    source: Source,
    options: DetectorOptions,
    tracking: Option<TrackingOptions>,
    image_options: ImageOptions,
) -> Result<()> {
    let core = DaemonCore::new(daemons::MARKER_DETECTOR)?;
    let out = TopicPublisher::<ObjectPoses>::new(&core.node, services::OBJECT_POSES)?;
    // The simulated camera follows the objects the simulated robot moves.
    let world = match &source {
        Source::Simulated(_) => Some(TopicSubscriber::<ObjectPoses>::new(
            &core.node,
            services::OBJECT_POSES,
        )?),
        _ => None,
    };
    let mut d = State {
        calibration: calibration.to_owned(),
        files: files.clone(),
        options,
        tracking,
        pipeline: None,
        last_load: None,
        source,
        counts: MarkerDetectorStatus::default(),
        latency_ms: Window::new(500),
        detect_ms: Window::new(500),
        frames_in: InputMeter::new("camera frames"),
        frames_taken: 0,
        world_in: InputMeter::new(services::OBJECT_POSES),
        images: ImageOut::new(&core, image_options)?,
        problems: Problems::new(daemons::MARKER_DETECTOR),
    };
    let waitset = core.waitset()?;
    let _status = waitset.attach_notification(&core.status.listener)?;
    let g_world = world
        .as_ref()
        .map(|w| waitset.attach_notification(&w.listener))
        .transpose()?;
    // A camera device's frames arrive on their thread's descriptor, a ROS 2 topic's on its
    // subscription's.
    let camera_fd = d.source.wake_fd().map(|fd| ExternalFd::of(&fd)).transpose()?;
    let g_camera = camera_fd
        .as_ref()
        .map(|fd| waitset.attach_notification(fd))
        .transpose()?;
    let mut fired = Vec::new();
    if let Some(sub) = &world {
        // What the topic's history holds arrives without a notification: read it once.
        d.on_world(sub);
    }
    while core.wait(&waitset, Some(d.next_due()), &mut fired)? {
        if let (Some(g), Some(sub)) = (&g_world, &world) {
            if fired_from(&fired, g) {
                d.on_world(sub);
            }
        }
        d.load_if_due();
        let camera_woke = g_camera.as_ref().is_some_and(|g| fired_from(&fired, g));
        let due = camera_woke || d.source.next_due() <= Instant::now();
        if d.pipeline.is_some() && due && !d.on_frame(&out) {
            break;
        }
        let served = core.answer_status(&d, |d| &d.problems, State::status);
        d.problems.count("status", served);
    }
    d.problems
        .log(format_args!("stopping after {} frames", d.frames_in.received));
    Ok(())
}

impl State {
    /// The next frame, or the next try of a calibration that failed to load.
    fn next_due(&self) -> Instant {
        match (&self.pipeline, self.last_load) {
            (None, Some(t)) => t + RELOAD_PERIOD,
            (None, None) => Instant::now(),
            (Some(_), _) => self.source.next_due(),
        }
    }

    fn load_if_due(&mut self) {
        if self.pipeline.is_some() || self.last_load.is_some_and(|t| t.elapsed() < RELOAD_PERIOD) {
            return;
        }
        self.last_load = Some(Instant::now());
        match load_pipeline(&self.calibration, &self.files, &self.options) {
            Ok(mut p) => {
                p.set_tracking(self.tracking);
                self.problems.log(format_args!(
                    "camera {}×{}, calibration loaded",
                    p.camera().width,
                    p.camera().height
                ));
                self.pipeline = Some(p);
            }
            Err(e) => self.problems.error("calibration", format!("calibration: {e}")),
        }
    }

    /// The simulated robot's object poses, moved in the simulated camera's world.
    fn on_world(&mut self, sub: &TopicSubscriber<ObjectPoses>) {
        let Source::Simulated(camera) = &mut self.source else {
            return;
        };
        let names = camera.names();
        let own_pid = std::process::id();
        receive_checked(
            sub,
            services::OBJECT_POSES,
            &mut self.world_in,
            &mut self.problems,
            // Our own detections come back on the same topic: skipped.
            |m| {
                if m.source_pid == own_pid {
                    return Ok(None);
                }
                check_object_poses(m, &names).map(Some)
            },
            |_, poses| poses.iter().for_each(|(o, p)| camera.observe(*o, p)),
        );
    }

    /// Takes the source's frame if one is due and processes it; false at the end of the source.
    fn on_frame(&mut self, out: &TopicPublisher<ObjectPoses>) -> bool {
        match self.source.next_frame() {
            Next::End => {
                self.problems.log(format_args!(
                    "end of the source after {} frames",
                    self.frames_in.received
                ));
                return false;
            }
            Next::NotYet => {}
            Next::Failed(e) => {
                self.frames_in.reject();
                self.problems.note("frame", e);
            }
            Next::Frame(img, stamp_ns) => {
                self.frames_taken += 1;
                // A camera that describes itself otherwise than our calibration gives wrong poses.
                let camera = self
                    .pipeline
                    .as_ref()
                    .map(|p| self.source.check_camera(p.camera()));
                match camera {
                    Some(Err(e)) => {
                        self.frames_in.reject();
                        self.problems.note("camera info", e);
                    }
                    _ => self.process(&img, stamp_ns, out),
                }
            }
        }
        true
    }

    /// Processes frame number `frames_taken` of the source, acquired at `acquired_ns`.
    fn process(&mut self, img: &GrayImage, acquired_ns: u64, out: &TopicPublisher<ObjectPoses>) {
        let Some(p) = self.pipeline.as_mut() else {
            return;
        };
        let r = match p.process(img) {
            Ok(r) => r,
            Err(e) => {
                self.frames_in.reject();
                return self.problems.note("process", e.to_string());
            }
        };
        self.frames_in.accept_stamped(acquired_ns);
        self.counts.unknown_tags += r.unknown_ids.len() as u64;
        if let Some(id) = r.unknown_ids.first() {
            self.problems
                .note("unknown tag", format!("tag id {id} is not in the tag map"));
        }
        self.counts.camera_from_table_tags = u32::from(r.camera_from_table_tags);
        self.counts.objects_seen = r.objects.len() as u32;
        self.detect_ms.push(r.detect_ms);
        self.counts.full_frames += u64::from(r.full_frame);
        if let Some(images) = self.images.as_mut() {
            let header = Header::from_source(0, acquired_ns, self.frames_taken);
            images.offer(img, &r, header, &mut self.problems);
        }
        if r.objects.is_empty() {
            return;
        }
        let header = Header::from_source(out.next_seq(), acquired_ns, self.frames_taken);
        match out.publish(|m| poses_msg(m, &r, header)) {
            Ok(_) => self
                .latency_ms
                .push((now_ns().saturating_sub(acquired_ns)) as f64 / 1e6),
            Err(e) => self.problems.error("publish", e.to_string()),
        }
    }
}

/// The ObjectPoses of one processed frame (`header`: its acquisition stamp and frame number),
/// written into `m` (zeroed: a loaned sample).
fn poses_msg(m: &mut ObjectPoses, r: &FrameResult, header: Header) {
    m.header = header;
    m.source_pid = std::process::id();
    for (slot, o) in m.objects.iter_mut().zip(r.objects.iter().take(MAX_OBJECTS)) {
        slot.name = Name::new(&o.object);
        slot.pose = pose_msg(&o.t_table_object);
        slot.tags_seen = o.tags as u32;
        slot.reprojection_px = o.reprojection_px as f32;
        m.count += 1;
    }
}

impl State {
    /// The daemon's part of its status (the skeleton fills pid, uptime, errors and the last
    /// error).
    fn status(&self, s: &mut DaemonStatus) {
        s.n_inputs = 1;
        s.inputs[0] = self.frames_in.status();
        if let Source::Simulated(_) = self.source {
            // The simulated robot's object poses the simulated camera follows.
            s.n_inputs = 2;
            s.inputs[1] = self.world_in.status();
        }
        s.degraded = u32::from(
            self.pipeline.is_none() || self.frames_in.age().is_none_or(|a| a > Duration::from_secs(1)),
        );
        let mut m = self.counts;
        m.frames = self.frames_in.received;
        m.frames_failed = self.frames_in.rejected;
        m.frames_dropped = self.source.dropped();
        [m.latency_ms_p50, m.latency_ms_p99] = self.latency_ms.percentiles([0.5, 0.99]);
        [m.detect_ms_p50] = self.detect_ms.percentiles([0.5]);
        s.marker = m;
    }
}
