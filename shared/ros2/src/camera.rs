//! Camera images from ROS 2 as the marker detector's frames: `sensor_msgs/Image` (converted to 8-bit
//! gray here) or `sensor_msgs/CompressedImage` (JPEG or PNG, passed on for the detector to decode),
//! with `sensor_msgs/CameraInfo` compared with our calibration ([`check_camera_info`]). Image topics are read
//! best-effort (it matches reliable and best-effort camera drivers alike), newest frame first: the
//! older ones waiting are dropped and counted, as a camera device's are.

use std::os::fd::{AsFd, AsRawFd, BorrowedFd};
use std::path::Path;

use anyhow::{Context as _, Result};
use ros2_client::dds::rustdds::mio1;
use ros2_client::qos::History;
use ros2_client::{QosProfile, Subscription};
use serde::Deserialize;

use crate::config::DdsConfig;
use crate::messages::{type_names, CameraInfo, CompressedImage, Image};
use crate::node::Ros2Node;

/// The camera source's configuration (`calibration/camera_ros2.toml`).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CameraConfig {
    /// The DDS participant.
    pub dds: DdsConfig,
    /// The image topic (full name): `…/image_raw` (Image) or `…/image_raw/compressed`.
    pub image_topic: String,
    /// Whether `image_topic` carries CompressedImage.
    pub compressed: bool,
    /// The CameraInfo topic, if any.
    #[serde(default)]
    pub camera_info_topic: Option<String>,
    /// How far the driver's CameraInfo may be from our calibration.
    #[serde(default)]
    pub camera_info: InfoTolerance,
}

/// How far the driver's CameraInfo may differ from our calibration before its images are refused
/// (`[camera_info]` of `camera_ros2.toml`): the two must describe the same camera, or our poses
/// from its images would be wrong.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct InfoTolerance {
    /// fx and fy, relative to ours (0.02: 2 %).
    pub focal: f64,
    /// cx and cy, px.
    pub principal_point_px: f64,
}

impl Default for InfoTolerance {
    fn default() -> Self {
        Self {
            focal: 0.02,
            principal_point_px: 10.0,
        }
    }
}

/// Our calibration's pinhole, to compare a CameraInfo with (px).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pinhole {
    /// Focal lengths and principal point, px.
    pub fx: f64,
    /// See `fx`.
    pub fy: f64,
    /// See `fx`.
    pub cx: f64,
    /// See `fx`.
    pub cy: f64,
    /// Image size, px.
    pub width: u32,
    /// See `width`.
    pub height: u32,
}

/// What a CameraInfo says of our calibration.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum InfoCheck {
    /// The same camera, within the tolerances.
    Agrees,
    /// The driver has no calibration (K all zero, as uncalibrated drivers send): nothing to
    /// compare; ours is the one used anyway.
    Uncalibrated,
}

/// Compares the driver's CameraInfo with our calibration: the same image size, no binning or
/// region of interest (our calibration is of full frames), fx, fy, cx, cy within `tolerance`. An
/// error names the first field that differs and both values. Distortion is not compared (two
/// calibrations of one lens spread their coefficients differently).
pub fn check_camera_info(
    info: &CameraInfo,
    ours: &Pinhole,
    tolerance: &InfoTolerance,
) -> std::result::Result<InfoCheck, String> {
    if (info.width, info.height) != (ours.width, ours.height) {
        return Err(format!(
            "CameraInfo is of {}×{} images, our calibration of {}×{}",
            info.width, info.height, ours.width, ours.height
        ));
    }
    if info.binning_x > 1 || info.binning_y > 1 || info.roi.width > 0 || info.roi.height > 0 {
        return Err(format!(
            "CameraInfo has binning {}×{} or a region of interest {}×{}: our calibration is of full frames",
            info.binning_x, info.binning_y, info.roi.width, info.roi.height
        ));
    }
    if info.k.iter().all(|v| *v == 0.0) {
        return Ok(InfoCheck::Uncalibrated);
    }
    let [fx, _, cx, _, fy, cy, ..] = info.k;
    let focal = [("fx", fx, ours.fx), ("fy", fy, ours.fy)];
    for (name, theirs, mine) in focal {
        if !within(theirs, mine, tolerance.focal * mine) {
            return Err(format!(
                "CameraInfo {name} = {theirs} px, ours {mine} px (more than {} % apart)",
                tolerance.focal * 100.0
            ));
        }
    }
    for (name, theirs, mine) in [("cx", cx, ours.cx), ("cy", cy, ours.cy)] {
        if !within(theirs, mine, tolerance.principal_point_px) {
            return Err(format!(
                "CameraInfo {name} = {theirs} px, ours {mine} px (more than {} px apart)",
                tolerance.principal_point_px
            ));
        }
    }
    Ok(InfoCheck::Agrees)
}

/// `a` within `tolerance` of `b` (false for NaN).
fn within(a: f64, b: f64, tolerance: f64) -> bool {
    (a - b).abs() <= tolerance
}

impl CameraConfig {
    /// Reads `path`; an error names the file and the problem.
    pub fn from_file(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path)
            .with_context(|| format!("camera configuration {}", path.display()))?;
        let c: Self =
            toml::from_str(&text).with_context(|| format!("camera configuration {}", path.display()))?;
        crate::node::split_topic(&c.image_topic)?;
        if let Some(t) = &c.camera_info_topic {
            crate::node::split_topic(t)?;
        }
        Ok(c)
    }
}

/// A camera image as it came: 8-bit gray pixels, or encoded bytes for the detector to decode.
#[derive(Debug, Clone, PartialEq)]
pub enum CameraImage {
    /// Row-major gray pixels.
    Gray {
        /// Columns, px.
        width: usize,
        /// Rows, px.
        height: usize,
        /// `width × height` bytes.
        data: Vec<u8>,
    },
    /// A CompressedImage's bytes and its `format` string.
    Encoded {
        /// As sent, e.g. `jpeg`, `png`, `bgra8; jpeg compressed bgr8`.
        format: String,
        /// The encoded image.
        data: Vec<u8>,
    },
}

/// One frame: the image and its acquisition time (the header's stamp, ns since the Unix epoch on
/// the sender's clock).
#[derive(Debug, Clone, PartialEq)]
pub struct CameraFrame {
    /// The image.
    pub image: CameraImage,
    /// The header's stamp, ns.
    pub stamp_ns: u64,
}

/// Raw Image `m` as 8-bit gray (mono8 as is; rgb8, bgr8, rgba8, bgra8 by the BT.601 luma weights
/// 0.299 R + 0.587 G + 0.114 B); an error names what is wrong (encoding, sizes).
pub fn gray_from_image(m: &Image) -> Result<CameraImage> {
    let (w, h) = (m.width as usize, m.height as usize);
    let (bytes, order): (usize, Option<[usize; 3]>) = match m.encoding.as_str() {
        "mono8" | "8UC1" => (1, None),
        "rgb8" => (3, Some([0, 1, 2])),
        "bgr8" => (3, Some([2, 1, 0])),
        "rgba8" => (4, Some([0, 1, 2])),
        "bgra8" => (4, Some([2, 1, 0])),
        e => anyhow::bail!("image encoding {e:?} is not supported (mono8, rgb8, bgr8, rgba8, bgra8)"),
    };
    anyhow::ensure!(w > 0 && h > 0, "an empty image ({w} × {h})");
    let step = m.step as usize;
    anyhow::ensure!(
        step >= w * bytes,
        "step {step} is shorter than a row of {w} px × {bytes} bytes"
    );
    anyhow::ensure!(
        m.data.len() >= step * h,
        "{} bytes for {h} rows of {step} bytes",
        m.data.len()
    );
    let mut data = Vec::with_capacity(w * h);
    for row in m.data.chunks_exact(step).take(h) {
        let px = &row[..w * bytes];
        match order {
            None => data.extend_from_slice(px),
            Some([r, g, b]) => data.extend(px.chunks_exact(bytes).map(|p| {
                let y = 0.299 * f64::from(p[r]) + 0.587 * f64::from(p[g]) + 0.114 * f64::from(p[b]);
                y.round().min(255.0) as u8
            })),
        }
    }
    Ok(CameraImage::Gray {
        width: w,
        height: h,
        data,
    })
}

enum ImageSubscription {
    Raw(Subscription<Image>),
    Compressed(Subscription<CompressedImage>),
}

/// The subscriptions, with a descriptor that is readable while images wait (for a WaitSet).
pub struct CameraInput {
    poll: mio1::Poll,
    events: mio1::Events,
    image: ImageSubscription,
    info: Option<Subscription<CameraInfo>>,
    camera_info: Option<CameraInfo>,
    dropped: u64,
    config: CameraConfig,
    // Dropped last.
    _node: Ros2Node,
}

impl CameraInput {
    /// Joins the configured domain and subscribes (best effort, keep last 2).
    pub fn open(config: &CameraConfig) -> Result<Self> {
        let mut node = Ros2Node::new(&config.dds)?;
        let qos = QosProfile::subscription_default().history(History::KeepLast { depth: 2 });
        let poll = mio1::Poll::new()?;
        let token = mio1::Token(0);
        let image = if config.compressed {
            let mut s = node.subscription(&config.image_topic, type_names::COMPRESSED_IMAGE, &qos)?;
            poll.registry()
                .register(&mut s, token, mio1::Interest::READABLE)?;
            ImageSubscription::Compressed(s)
        } else {
            let mut s = node.subscription(&config.image_topic, type_names::IMAGE, &qos)?;
            poll.registry()
                .register(&mut s, token, mio1::Interest::READABLE)?;
            ImageSubscription::Raw(s)
        };
        let info = config
            .camera_info_topic
            .as_deref()
            .map(|t| node.subscription(t, type_names::CAMERA_INFO, &qos))
            .transpose()?;
        Ok(Self {
            poll,
            events: mio1::Events::with_capacity(4),
            image,
            info,
            camera_info: None,
            dropped: 0,
            config: config.clone(),
            _node: node,
        })
    }

    /// The image topic.
    pub fn topic(&self) -> &str {
        &self.config.image_topic
    }

    /// Images replaced by a newer one before they were taken.
    pub fn dropped(&self) -> u64 {
        self.dropped
    }

    /// The configuration it was opened with.
    pub fn config(&self) -> &CameraConfig {
        &self.config
    }

    /// The newest CameraInfo, if one came.
    pub fn camera_info(&self) -> Option<&CameraInfo> {
        self.camera_info.as_ref()
    }

    /// The newest image that arrived (the older ones dropped), or why it is refused; `None` if
    /// none came.
    pub fn take_newest(&mut self) -> Option<Result<CameraFrame>> {
        let _ = self.poll.poll(&mut self.events, Some(std::time::Duration::ZERO));
        if let Some(info) = &self.info {
            while let Ok(Some((m, _))) = info.take() {
                self.camera_info = Some(m);
            }
        }
        let mut newest = None;
        let mut taken = 0u64;
        loop {
            let next = match &self.image {
                ImageSubscription::Raw(s) => s.take().map(|o| {
                    o.map(|(m, _)| {
                        gray_from_image(&m).map(|image| CameraFrame {
                            image,
                            stamp_ns: m.header.stamp.unix_ns(),
                        })
                    })
                }),
                ImageSubscription::Compressed(s) => s.take().map(|o| {
                    o.map(|(m, _)| {
                        Ok(CameraFrame {
                            stamp_ns: m.header.stamp.unix_ns(),
                            image: CameraImage::Encoded {
                                format: m.format,
                                data: m.data,
                            },
                        })
                    })
                }),
            };
            match next {
                Ok(Some(frame)) => {
                    taken += 1;
                    newest = Some(frame);
                }
                Ok(None) => break,
                Err(e) => {
                    newest = Some(Err(anyhow::anyhow!("reading {}: {e:?}", self.config.image_topic)));
                    break;
                }
            }
        }
        self.dropped += taken.saturating_sub(1);
        newest
    }
}

impl AsFd for CameraInput {
    fn as_fd(&self) -> BorrowedFd<'_> {
        // SAFETY: the poll's descriptor is open for as long as `self.poll` lives, which the
        // borrow of `self` outlives.
        unsafe { BorrowedFd::borrow_raw(self.poll.as_raw_fd()) }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn image(encoding: &str, w: u32, h: u32, step: u32, data: Vec<u8>) -> Image {
        Image {
            width: w,
            height: h,
            encoding: encoding.into(),
            step,
            data,
            ..Default::default()
        }
    }

    #[test]
    fn raw_images_become_gray_rows_without_padding() {
        // 2 × 2 bgr8 with 2 bytes of row padding: blue, green / red, white.
        let bgr = vec![255, 0, 0, 0, 255, 0, 9, 9, 0, 0, 255, 255, 255, 255, 9, 9];
        let CameraImage::Gray { width, height, data } =
            gray_from_image(&image("bgr8", 2, 2, 8, bgr)).unwrap()
        else {
            panic!()
        };
        assert_eq!((width, height), (2, 2));
        assert_eq!(data, vec![29, 150, 76, 255]);
        let mono = gray_from_image(&image("mono8", 3, 1, 4, vec![1, 2, 3, 0])).unwrap();
        assert_eq!(
            mono,
            CameraImage::Gray {
                width: 3,
                height: 1,
                data: vec![1, 2, 3]
            }
        );
    }

    #[test]
    fn camera_info_is_compared_with_our_calibration() {
        let ours = Pinhole {
            fx: 900.0,
            fy: 900.0,
            cx: 640.0,
            cy: 360.0,
            width: 1280,
            height: 720,
        };
        let info = |k: [f64; 4], w: u32| CameraInfo {
            width: w,
            height: 720,
            k: [k[0], 0.0, k[2], 0.0, k[1], k[3], 0.0, 0.0, 1.0],
            ..Default::default()
        };
        let tol = InfoTolerance::default();
        let check = |i: CameraInfo| check_camera_info(&i, &ours, &tol);
        assert_eq!(
            check(info([910.0, 890.0, 645.0, 352.0], 1280)),
            Ok(InfoCheck::Agrees)
        );
        assert!(check(info([950.0, 900.0, 640.0, 360.0], 1280))
            .unwrap_err()
            .contains("fx = 950"));
        assert!(check(info([900.0, 870.0, 640.0, 360.0], 1280))
            .unwrap_err()
            .contains("fy = 870"));
        assert!(check(info([900.0, 900.0, 640.0, 371.0], 1280))
            .unwrap_err()
            .contains("cy = 371"));
        assert!(check(info([f64::NAN, 900.0, 640.0, 360.0], 1280))
            .unwrap_err()
            .contains("fx = NaN"));
        assert!(check(info([900.0, 900.0, 640.0, 360.0], 640))
            .unwrap_err()
            .contains("640×720"));
        let mut zero = info([0.0; 4], 1280);
        zero.k = [0.0; 9];
        assert_eq!(check(zero.clone()), Ok(InfoCheck::Uncalibrated));
        zero.binning_x = 2;
        assert!(check(zero).unwrap_err().contains("binning 2×0"));
    }

    #[test]
    fn bad_images_say_what_is_wrong() {
        let e = |m: Image| gray_from_image(&m).unwrap_err().to_string();
        assert!(e(image("16UC1", 2, 2, 4, vec![0; 8])).contains("not supported"));
        assert!(e(image("rgb8", 2, 2, 5, vec![0; 10])).contains("shorter than a row"));
        assert!(e(image("mono8", 4, 4, 4, vec![0; 12])).contains("12 bytes for 4 rows"));
        assert!(e(image("mono8", 0, 4, 4, vec![])).contains("empty"));
    }
}
