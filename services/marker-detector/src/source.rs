//! Where frames come from: a PNG sequence (replayed at its timestamps, or as fast as possible), a
//! video file, a V4L2 camera device (read on its own thread, [`crate::capture_thread`]; reopened
//! every second while it is gone), a ROS 2 image topic ([`assist_ros2::camera`]), or the simulated
//! camera of runs with the simulated robot.

use std::path::PathBuf;
use std::time::{Duration, Instant};

use std::os::fd::{AsFd, BorrowedFd};

use assist_perception::camera::{GrayImage, Intrinsics};
use assist_perception::recording::ImageSequence;
use assist_ros2::camera::{check_camera_info, CameraConfig, CameraImage, CameraInput, Pinhole};
use opencv::prelude::*;
use opencv::videoio::{VideoCapture, CAP_ANY};

use crate::capture_thread::CaptureThread;
use crate::frame::Next;
use crate::sim_camera::SimCamera;

/// A frame source.
pub enum Source {
    /// A PNG sequence.
    Images(Box<Replay>),
    /// A video file, read when a frame is due.
    Capture(Capture),
    /// A camera device, read on its own thread; its frames wake the daemon through
    /// [`Source::wake_fd`].
    Device(Box<CaptureThread>),
    /// The simulated camera ([`SimCamera`]).
    Simulated(Box<SimCamera>),
    /// A ROS 2 image topic; its images wake the daemon through [`Source::wake_fd`].
    Ros2(Box<CameraInput>),
}

/// A PNG sequence replayed at its timestamps (or as fast as it is processed).
pub struct Replay {
    sequence: ImageSequence,
    /// Next frame.
    cursor: usize,
    /// Do not wait for the timestamps.
    fast: bool,
    /// Start again at the end.
    repeat: bool,
    /// When the replay (re)started.
    started: Instant,
    /// The same instant on the realtime clock, ns since the Unix epoch (the frames' stamps count
    /// from it).
    started_ns: u64,
}

/// A video file.
pub struct Capture {
    /// File path.
    path: PathBuf,
    /// The open capture, if any.
    capture: Option<VideoCapture>,
    /// Last open attempt.
    last_open: Option<Instant>,
}

impl Source {
    /// A PNG sequence source.
    pub fn images(dir: PathBuf, fast: bool, repeat: bool) -> anyhow::Result<Self> {
        Ok(Source::Images(Box::new(Replay {
            sequence: ImageSequence::open(&dir)?,
            cursor: 0,
            fast,
            repeat,
            started: Instant::now(),
            started_ns: assist_ipc::now_ns(),
        })))
    }

    /// A video file.
    pub fn video(path: PathBuf) -> Self {
        Source::Capture(Capture {
            path,
            capture: None,
            last_open: None,
        })
    }

    /// A ROS 2 image topic, as configured in `config`.
    pub fn ros2(config: &std::path::Path) -> anyhow::Result<Self> {
        Ok(Source::Ros2(Box::new(CameraInput::open(
            &CameraConfig::from_file(config)?,
        )?)))
    }

    /// A V4L2 camera device, read on its own thread.
    pub fn device(path: PathBuf) -> std::io::Result<Self> {
        Ok(Source::Device(Box::new(CaptureThread::spawn(path, true)?)))
    }

    /// Frames a camera device gave that a newer one replaced before they were taken (0 for the
    /// sources read when a frame is due).
    pub fn dropped(&self) -> u64 {
        match self {
            Source::Device(thread) => thread.dropped(),
            Source::Ros2(input) => input.dropped(),
            _ => 0,
        }
    }

    /// The descriptor that wakes the daemon when the source has a frame, for sources that are
    /// not read when a frame is due (a camera device, a ROS 2 topic).
    pub fn wake_fd(&self) -> Option<BorrowedFd<'_>> {
        match self {
            Source::Device(thread) => Some(thread.wake_fd().as_fd()),
            Source::Ros2(input) => Some(input.as_fd()),
            _ => None,
        }
    }

    /// When the next frame is due: a PNG sequence's next timestamp (now when replaying fast or at
    /// its end), now for an open video file (read as fast as it is processed), a second after
    /// its failed open, the simulated camera's next frame or render; a device's frames are not
    /// due by time (its [`Self::wake_fd`] says when): in an hour.
    pub fn next_due(&self) -> Instant {
        match self {
            Source::Simulated(camera) => camera.next_due(),
            Source::Images(replay) => replay.next_due(),
            Source::Capture(capture) => capture.next_due(),
            Source::Device(_) | Source::Ros2(_) => Instant::now() + Duration::from_secs(3600),
        }
    }

    /// Whether the source's own description of its camera (a ROS 2 driver's newest CameraInfo)
    /// agrees with our calibration `camera`; sources without one agree; one whose CameraInfo
    /// topic is configured and has sent nothing yet does not. An error says which value differs.
    pub fn check_camera(&self, camera: &Intrinsics) -> Result<(), String> {
        let Source::Ros2(input) = self else {
            return Ok(());
        };
        let info = match (input.camera_info(), &input.config().camera_info_topic) {
            (Some(info), _) => info,
            (None, None) => return Ok(()),
            (None, Some(topic)) => return Err(format!("{topic}: no CameraInfo yet to compare")),
        };
        let ours = Pinhole {
            fx: camera.fx,
            fy: camera.fy,
            cx: camera.cx,
            cy: camera.cy,
            width: camera.width,
            height: camera.height,
        };
        check_camera_info(info, &ours, &input.config().camera_info)
            .map(|_| ())
            .map_err(|e| format!("{}: {e}", input.topic()))
    }

    /// The next frame if one is due.
    pub fn next_frame(&mut self) -> Next {
        match self {
            Source::Simulated(camera) => camera.next_frame(),
            Source::Images(replay) => replay.next_frame(),
            Source::Capture(capture) => capture.next_frame(),
            Source::Device(thread) => thread.take(),
            Source::Ros2(input) => ros2_frame(input),
        }
    }
}

impl Replay {
    fn next_due(&self) -> Instant {
        match self.sequence.frames.get(self.cursor) {
            Some(f) if !self.fast => self.started + Duration::from_nanos(f.1),
            _ => Instant::now(),
        }
    }

    /// The next frame, stamped with the replay's start on the realtime clock plus the frame's
    /// timestamp (now when replaying fast).
    fn next_frame(&mut self) -> Next {
        if self.cursor >= self.sequence.frames.len() {
            if !self.repeat {
                return Next::End;
            }
            self.cursor = 0;
            self.started = Instant::now();
            self.started_ns = assist_ipc::now_ns();
        }
        let offset_ns = self.sequence.frames[self.cursor].1;
        if !self.fast && self.started.elapsed() < Duration::from_nanos(offset_ns) {
            return Next::NotYet;
        }
        let stamp_ns = if self.fast {
            assist_ipc::now_ns()
        } else {
            self.started_ns + offset_ns
        };
        let k = self.cursor;
        self.cursor += 1;
        match self.sequence.frame(k) {
            Ok(f) => Next::Frame(f, stamp_ns),
            Err(e) => Next::Failed(e.to_string()),
        }
    }
}

impl Capture {
    fn next_due(&self) -> Instant {
        match (&self.capture, self.last_open) {
            (None, Some(t)) => t + Duration::from_secs(1),
            _ => Instant::now(),
        }
    }

    /// Opens the file if it is closed (at most once a second); false while it is not open.
    fn ensure_open(&mut self) -> Result<bool, String> {
        if self.capture.is_some() {
            return Ok(true);
        }
        if self
            .last_open
            .is_some_and(|t| t.elapsed() < Duration::from_secs(1))
        {
            return Ok(false);
        }
        self.last_open = Some(Instant::now());
        match VideoCapture::from_file(self.path.as_path(), CAP_ANY) {
            Ok(c) if c.is_opened().unwrap_or(false) => {
                self.capture = Some(c);
                Ok(true)
            }
            _ => Err(format!("{}: cannot open", self.path.display())),
        }
    }

    /// The next frame read, in gray, stamped when it was read.
    fn next_frame(&mut self) -> Next {
        match self.ensure_open() {
            Ok(true) => {}
            Ok(false) => return Next::NotYet,
            Err(e) => return Next::Failed(e),
        }
        let Some(c) = self.capture.as_mut() else {
            return Next::NotYet;
        };
        let mut bgr = opencv::core::Mat::default();
        match c.read(&mut bgr) {
            Ok(true) if !bgr.empty() => match to_gray(bgr) {
                Ok(f) => Next::Frame(f, assist_ipc::now_ns()),
                Err(e) => Next::Failed(e),
            },
            _ => Next::End,
        }
    }
}

/// The newest image of a ROS 2 topic as a gray frame stamped with its header (decoded here if it
/// came compressed); one that does not convert or decode fails with the reason.
fn ros2_frame(input: &mut CameraInput) -> Next {
    let topic = input.topic().to_owned();
    match input.take_newest() {
        None => Next::NotYet,
        Some(Err(e)) => Next::Failed(format!("{topic}: {e:#}")),
        Some(Ok(frame)) => {
            let image = match frame.image {
                CameraImage::Gray { width, height, data } => Ok(GrayImage { width, height, data }),
                CameraImage::Encoded { format, data } => {
                    GrayImage::decode(&data, &format!("{topic} ({format})")).map_err(|e| e.to_string())
                }
            };
            // The driver's CameraInfo must describe the images it sends (our calibration is the
            // one used; the pipeline checks the size against it).
            let info = input.camera_info().map(|i| (i.width as usize, i.height as usize));
            match image {
                Ok(img) if info.is_some_and(|wh| wh != (img.width, img.height)) => Next::Failed(format!(
                    "{topic}: a {}×{} image, its CameraInfo says {}×{} (size)",
                    img.width,
                    img.height,
                    info.map_or(0, |i| i.0),
                    info.map_or(0, |i| i.1)
                )),
                Ok(img) => Next::Frame(img, frame.stamp_ns),
                Err(e) => Next::Failed(e),
            }
        }
    }
}

/// A captured frame (BGR or gray) as a gray image.
pub(crate) fn to_gray(frame: opencv::core::Mat) -> Result<GrayImage, String> {
    let gray = if frame.channels() == 1 {
        frame
    } else {
        let mut gray = opencv::core::Mat::default();
        opencv::imgproc::cvt_color_def(&frame, &mut gray, opencv::imgproc::COLOR_BGR2GRAY)
            .map_err(|e| e.to_string())?;
        gray
    };
    GrayImage::from_mat(&gray).map_err(|e| e.to_string())
}
