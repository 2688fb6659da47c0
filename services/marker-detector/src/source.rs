//! Where frames come from: a PNG sequence (replayed at its timestamps, or as fast as possible), a
//! video file, a V4L2 camera device (reopened every second while it is gone), or the simulated
//! camera of runs with the simulated robot.

use std::path::PathBuf;
use std::time::{Duration, Instant};

use assist_perception::camera::GrayImage;
use assist_perception::recording::ImageSequence;
use opencv::prelude::*;
use opencv::videoio::{VideoCapture, CAP_ANY, CAP_V4L2};

use crate::frame::Next;
use crate::sim_camera::SimCamera;

/// A frame source.
pub enum Source {
    /// A PNG sequence.
    Images {
        /// The sequence.
        sequence: ImageSequence,
        /// Next frame.
        cursor: usize,
        /// Do not wait for the timestamps.
        fast: bool,
        /// Start again at the end.
        repeat: bool,
        /// When the replay (re)started.
        started: Instant,
    },
    /// A video file or a camera device.
    Capture {
        /// File or device path.
        path: PathBuf,
        /// A V4L2 device (reopened when it disappears) rather than a file.
        device: bool,
        /// The open capture, if any.
        capture: Option<VideoCapture>,
        /// Last open attempt.
        last_open: Option<Instant>,
    },
    /// The simulated camera ([`SimCamera`]).
    Simulated(Box<SimCamera>),
}

impl Source {
    /// A PNG sequence source.
    pub fn images(dir: PathBuf, fast: bool, repeat: bool) -> anyhow::Result<Self> {
        Ok(Source::Images {
            sequence: ImageSequence::open(&dir)?,
            cursor: 0,
            fast,
            repeat,
            started: Instant::now(),
        })
    }

    /// A video file (`device` false) or a V4L2 device.
    pub fn capture(path: PathBuf, device: bool) -> Self {
        Source::Capture {
            path,
            device,
            capture: None,
            last_open: None,
        }
    }

    /// When the next frame is due: a PNG sequence's next timestamp (now when replaying fast or at
    /// its end), now for an open capture (a device's read blocks until its next frame; a file
    /// reads as fast as it is processed), a second after the last failed open of a device, the
    /// simulated camera's next frame or render.
    pub fn next_due(&self) -> Instant {
        let now = Instant::now();
        match self {
            Source::Simulated(camera) => camera.next_due(),
            Source::Images {
                sequence,
                cursor,
                fast,
                started,
                ..
            } => match sequence.frames.get(*cursor) {
                Some(f) if !*fast => *started + Duration::from_nanos(f.1),
                _ => now,
            },
            Source::Capture {
                capture: None,
                last_open: Some(t),
                ..
            } => *t + Duration::from_secs(1),
            Source::Capture { .. } => now,
        }
    }

    /// The next frame if one is due.
    pub fn next_frame(&mut self) -> Next {
        match self {
            Source::Simulated(camera) => camera.next_frame(),
            Source::Images {
                sequence,
                cursor,
                fast,
                repeat,
                started,
            } => {
                if *cursor >= sequence.frames.len() {
                    if !*repeat {
                        return Next::End;
                    }
                    *cursor = 0;
                    *started = Instant::now();
                }
                let due = Duration::from_nanos(sequence.frames[*cursor].1);
                if !*fast && started.elapsed() < due {
                    return Next::NotYet;
                }
                let k = *cursor;
                *cursor += 1;
                match sequence.frame(k) {
                    Ok(f) => Next::Frame(f),
                    Err(e) => Next::Failed(e.to_string()),
                }
            }
            Source::Capture {
                path,
                device,
                capture,
                last_open,
            } => {
                if capture.is_none() {
                    if last_open.is_some_and(|t| t.elapsed() < Duration::from_secs(1)) {
                        return Next::NotYet;
                    }
                    *last_open = Some(Instant::now());
                    let api = if *device { CAP_V4L2 } else { CAP_ANY };
                    match VideoCapture::from_file(path.as_path(), api) {
                        Ok(c) if c.is_opened().unwrap_or(false) => *capture = Some(c),
                        _ => return Next::Failed(format!("{}: cannot open", path.display())),
                    }
                }
                let Some(c) = capture.as_mut() else {
                    return Next::NotYet;
                };
                let mut bgr = opencv::core::Mat::default();
                match c.read(&mut bgr) {
                    Ok(true) if !bgr.empty() => {
                        let mut gray = opencv::core::Mat::default();
                        let converted = if bgr.channels() == 1 {
                            Ok(bgr)
                        } else {
                            opencv::imgproc::cvt_color_def(&bgr, &mut gray, opencv::imgproc::COLOR_BGR2GRAY)
                                .map(|_| gray)
                        };
                        match converted
                            .map_err(|e| e.to_string())
                            .and_then(|m| GrayImage::from_mat(&m).map_err(|e| e.to_string()))
                        {
                            Ok(f) => Next::Frame(f),
                            Err(e) => Next::Failed(e),
                        }
                    }
                    _ if *device => {
                        // The camera disappeared: drop it and reopen later.
                        *capture = None;
                        Next::Failed(format!("{}: no frame (device gone?)", path.display()))
                    }
                    _ => Next::End,
                }
            }
        }
    }
}
