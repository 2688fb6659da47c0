//! The processed frames for observers (`assist/camera_image`): every frame due by the configured
//! rate goes out as JPEG with the tags found in it. Encoded into a reused buffer, then written once
//! into the loaned sample. A frame whose JPEG exceeds the sample's capacity is skipped and counted.

use std::time::{Duration, Instant};

use anyhow::Result;
use assist_ipc::{DaemonCore, Problems, TopicPublisher};
use assist_msgs::services;
use assist_msgs::{CameraImage, Header, ImageTag, MAX_IMAGE_TAGS, MAX_JPEG_BYTES};
use assist_perception::camera::GrayImage;
use assist_perception::pipeline::FrameResult;

/// How the detector shares its frames.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ImageOptions {
    /// Frames per second at most (0: none).
    pub rate_hz: f64,
    /// JPEG quality, 0–100.
    pub jpeg_quality: i32,
}

/// The image publisher and its pacing.
pub struct ImageOut {
    publisher: TopicPublisher<CameraImage>,
    period: Duration,
    next: Instant,
    quality: i32,
    jpeg: Vec<u8>,
}

impl ImageOut {
    /// The publisher on `assist/camera_image` of `core`'s node, `None` when `options.rate_hz` is 0.
    pub fn new(core: &DaemonCore, options: ImageOptions) -> Result<Option<Self>> {
        if options.rate_hz.is_nan() || options.rate_hz <= 0.0 {
            return Ok(None);
        }
        Ok(Some(Self {
            publisher: TopicPublisher::new(&core.node, services::CAMERA_IMAGE)?,
            period: Duration::from_secs_f64(1.0 / options.rate_hz),
            next: Instant::now(),
            quality: options.jpeg_quality.clamp(0, 100),
            jpeg: Vec::with_capacity(MAX_JPEG_BYTES),
        }))
    }

    /// Publishes `img` with the tags of `r` if it is due; `header`: the frame's stamp and number
    /// (the sequence number is this topic's).
    pub fn offer(&mut self, img: &GrayImage, r: &FrameResult, header: Header, problems: &mut Problems) {
        let now = Instant::now();
        if now < self.next {
            return;
        }
        // On the rate's grid (frames come every ~33 ms; from `now` it would be 4.3 Hz at 5 Hz).
        self.next = (self.next + self.period).max(now);
        if let Err(e) = img.encode_jpeg(self.quality, &mut self.jpeg) {
            return problems.note("jpeg", e.to_string());
        }
        if self.jpeg.len() > MAX_JPEG_BYTES {
            return problems.note(
                "jpeg",
                format!(
                    "a frame's JPEG has {} bytes, more than {MAX_JPEG_BYTES}: not sent (lower --jpeg-quality)",
                    self.jpeg.len()
                ),
            );
        }
        let jpeg = &self.jpeg;
        let seq = self.publisher.next_seq();
        let sent = self.publisher.publish(|m| {
            m.header = Header { seq, ..header };
            (m.width, m.height) = (img.width as u32, img.height as u32);
            m.jpeg_len = jpeg.len() as u32;
            m.jpeg[..jpeg.len()].copy_from_slice(jpeg);
            for (slot, (id, corners)) in m.tags.iter_mut().zip(r.tags.iter().take(MAX_IMAGE_TAGS)) {
                *slot = ImageTag {
                    id: *id,
                    reserved: 0,
                    corners_px: corners.map(|[x, y]| [x as f32, y as f32]),
                };
                m.n_tags += 1;
            }
        });
        if let Err(e) = sent {
            problems.error("publish", e.to_string());
        }
    }
}
