//! A safe wrapper of libapriltag's tag36h11 detector: options, detection on an 8-bit gray image
//! (no copy), per-tag pose, and RAII freeing of every C allocation.

use std::os::raw::c_int;

use nalgebra::{Matrix3, Vector3};

use crate::camera::GrayImage;
use crate::ffi;

/// Detector options (libapriltag's `apriltag_detector_t` fields).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DetectorOptions {
    /// Decimation of the image for quad detection (1 = full resolution).
    pub decimate: f32,
    /// Gaussian blur sigma before quad detection, px (0 = none).
    pub sigma: f32,
    /// Worker threads.
    pub threads: i32,
    /// Snap edges to strong gradients after decimation.
    pub refine_edges: bool,
    /// Sharpening of the decoded image (libapriltag default 0.25).
    pub decode_sharpening: f64,
    /// Largest number of corrected bits accepted (tag36h11 allows up to 3; 2 is libapriltag's default).
    pub max_hamming: i32,
}

impl Default for DetectorOptions {
    fn default() -> Self {
        Self {
            decimate: 2.0,
            sigma: 0.0,
            threads: 1,
            refine_edges: true,
            decode_sharpening: 0.25,
            max_hamming: 2,
        }
    }
}

/// One detected tag, image coordinates (px; x right, y down).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Detection {
    /// Tag id.
    pub id: i32,
    /// Corrected bits.
    pub hamming: i32,
    /// Decoding margin (higher is more certain).
    pub decision_margin: f32,
    /// Centre, px.
    pub center: [f64; 2],
    /// Corners in libapriltag's order (counter-clockwise around the tag as seen in the image,
    /// starting bottom-left of the tag's own frame), px.
    pub corners: [[f64; 2]; 4],
}

/// A tag's pose in the camera frame (x right, y down, z forward), from libapriltag's
/// `estimate_tag_pose` (homography, then orthogonal iteration with ambiguity resolution).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TagPose {
    /// Rotation `R_camera_tag` (tag frame: x right, y down, z into the tag).
    pub r_camera_tag: Matrix3<f64>,
    /// Position of the tag centre, m.
    pub t_camera_tag_m: Vector3<f64>,
    /// Object-space error of the estimate.
    pub error: f64,
}

/// Pinhole parameters for the per-tag pose (undistorted pixels).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PoseParams {
    /// Focal length x, px.
    pub fx: f64,
    /// Focal length y, px.
    pub fy: f64,
    /// Principal point x, px.
    pub cx: f64,
    /// Principal point y, px.
    pub cy: f64,
    /// Tag edge (black border, outer), m.
    pub tag_size_m: f64,
}

/// A tag36h11 detector. Not `Sync`: one per thread.
pub struct Detector {
    td: *mut ffi::apriltag_detector_t,
    tf: *mut ffi::apriltag_family_t,
}

// SAFETY: the detector owns its C objects; moving it to another thread is fine (not sharing).
unsafe impl Send for Detector {}

impl Detector {
    /// A detector for tag36h11 with `options`.
    pub fn new(options: &DetectorOptions) -> Self {
        // SAFETY: plain constructors; null results are checked.
        unsafe {
            let td = ffi::apriltag_detector_create();
            let tf = ffi::tag36h11_create();
            assert!(
                !td.is_null() && !tf.is_null(),
                "libapriltag could not allocate a detector"
            );
            ffi::apriltag_detector_add_family_bits(td, tf, options.max_hamming as c_int);
            let mut d = Self { td, tf };
            d.set_options(options);
            d
        }
    }

    /// Changes the options.
    pub fn set_options(&mut self, o: &DetectorOptions) {
        // SAFETY: td is valid for the detector's lifetime.
        unsafe {
            let td = &mut *self.td;
            td.quad_decimate = o.decimate;
            td.quad_sigma = o.sigma;
            td.nthreads = o.threads.max(1);
            td.refine_edges = o.refine_edges;
            td.decode_sharpening = o.decode_sharpening;
        }
    }

    /// The tag family's bit layout, for rendering tags: (codes, bit_x, bit_y, width_at_border,
    /// total_width).
    pub fn family(&self) -> TagFamily {
        // SAFETY: tf is valid; arrays have ncodes / nbits entries.
        unsafe {
            let f = &*self.tf;
            TagFamily {
                codes: std::slice::from_raw_parts(f.codes, f.ncodes as usize).to_vec(),
                bit_x: std::slice::from_raw_parts(f.bit_x, f.nbits as usize).to_vec(),
                bit_y: std::slice::from_raw_parts(f.bit_y, f.nbits as usize).to_vec(),
                width_at_border: f.width_at_border as u32,
                total_width: f.total_width as u32,
                reversed_border: f.reversed_border,
            }
        }
    }

    /// The tags of `image` (no poses).
    pub fn detect_image(&mut self, image: &GrayImage) -> Vec<Detection> {
        self.detect(&image.data, image.width, image.height, image.width, None)
            .into_iter()
            .map(|(d, _)| d)
            .collect()
    }

    /// Detects tags in an 8-bit gray image of `width` × `height` px with `stride` bytes per row;
    /// with `pose`, also each tag's pose.
    pub fn detect(
        &mut self,
        gray: &[u8],
        width: usize,
        height: usize,
        stride: usize,
        pose: Option<&PoseParams>,
    ) -> Vec<(Detection, Option<TagPose>)> {
        let needed = stride
            .checked_mul(height.saturating_sub(1))
            .and_then(|n| n.checked_add(width))
            .filter(|&n| {
                stride >= width
                    && gray.len() >= n
                    && i32::try_from(stride).is_ok()
                    && i32::try_from(height).is_ok()
            });
        let Some(needed) = needed else {
            panic!(
                "image buffer of {} bytes too small for {width}×{height} px at stride {stride}",
                gray.len()
            );
        };
        // libapriltag blurs its quad image in place when it does not decimate (decimate ≤ 1) and
        // sigma ≠ 0: that image is then the input, so the input is a copy of its own.
        // SAFETY: td is valid for the detector's lifetime.
        let (decimate, sigma) = unsafe { ((*self.td).quad_decimate, (*self.td).quad_sigma) };
        let mut owned = (decimate <= 1.0 && sigma != 0.0).then(|| gray[..needed].to_vec());
        let buf = match owned.as_mut() {
            Some(v) => v.as_mut_ptr(),
            // Otherwise libapriltag only reads the input image.
            None => gray.as_ptr() as *mut u8,
        };
        let mut img = ffi::image_u8_t {
            width: width as i32,
            height: height as i32,
            stride: stride as i32,
            buf,
        };
        let mut out = Vec::new();
        // SAFETY: img borrows `gray` (or `owned`) for the call; the detections are destroyed below.
        unsafe {
            let zs = ffi::apriltag_detector_detect(self.td, &mut img);
            if zs.is_null() {
                return out;
            }
            let z = &*zs;
            for i in 0..z.size as usize {
                let det = *(z.data.add(i * z.el_sz) as *const *mut ffi::apriltag_detection_t);
                let d = &*det;
                let detection = Detection {
                    id: d.id,
                    hamming: d.hamming,
                    decision_margin: d.decision_margin,
                    center: d.c,
                    corners: d.p,
                };
                let tag_pose = pose.map(|p| tag_pose(det, p));
                out.push((detection, tag_pose));
            }
            ffi::apriltag_detections_destroy(zs);
        }
        out
    }
}

/// The pose of detection `det` (camera frame) from libapriltag's `estimate_tag_pose`.
///
/// # Safety
/// `det` must be a live detection of `apriltag_detector_detect`.
unsafe fn tag_pose(det: *mut ffi::apriltag_detection_t, p: &PoseParams) -> TagPose {
    let mut info = ffi::apriltag_detection_info_t {
        det,
        tagsize: p.tag_size_m,
        fx: p.fx,
        fy: p.fy,
        cx: p.cx,
        cy: p.cy,
    };
    let mut raw = ffi::apriltag_pose_t {
        R: std::ptr::null_mut(),
        t: std::ptr::null_mut(),
    };
    // SAFETY: `info` points at a live detection; `raw` receives two matrices we free below.
    unsafe {
        let error = ffi::estimate_tag_pose(&mut info, &mut raw);
        let r = (*raw.R).data.as_slice(9);
        let t = (*raw.t).data.as_slice(3);
        let pose = TagPose {
            r_camera_tag: Matrix3::from_row_slice(r),
            t_camera_tag_m: Vector3::new(t[0], t[1], t[2]),
            error,
        };
        // matd_destroy is not exported; in 3.3.0 it is free().
        libc_free(raw.R.cast());
        libc_free(raw.t.cast());
        pose
    }
}

/// A tag family's layout (libapriltag's `apriltag_family_t`).
#[derive(Debug, Clone, PartialEq)]
pub struct TagFamily {
    /// Codes, one per id.
    pub codes: Vec<u64>,
    /// Bit positions (x) in the tag's cell grid, MSB first.
    pub bit_x: Vec<u32>,
    /// Bit positions (y).
    pub bit_y: Vec<u32>,
    /// Width of the black-border square, cells.
    pub width_at_border: u32,
    /// Total width including the white border, cells.
    pub total_width: u32,
    /// Border reversed (white inside).
    pub reversed_border: bool,
}

extern "C" {
    #[link_name = "free"]
    fn c_free(p: *mut std::ffi::c_void);
}

fn libc_free(p: *mut std::ffi::c_void) {
    if !p.is_null() {
        // SAFETY: p was malloc'd by libapriltag (matd_create) and is freed once.
        unsafe { c_free(p) }
    }
}

impl Drop for Detector {
    fn drop(&mut self) {
        // SAFETY: created in `new`, destroyed once.
        unsafe {
            ffi::apriltag_detector_destroy(self.td);
            ffi::tag36h11_destroy(self.tf);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Without decimation and with a blur, libapriltag blurs its quad image in place: the
    /// caller's image stays as it was (the detector works on a copy).
    #[test]
    fn a_blur_without_decimation_leaves_the_input_untouched() {
        let (w, h) = (64usize, 48usize);
        let image: Vec<u8> = (0..w * h).map(|i| ((i * 37) % 251) as u8).collect();
        let before = image.clone();
        let mut d = Detector::new(&DetectorOptions {
            decimate: 1.0,
            sigma: 0.8,
            ..DetectorOptions::default()
        });
        let found = d.detect(&image, w, h, w, None);
        assert!(found.is_empty());
        assert_eq!(image, before, "the detector wrote into its input");
    }

    /// A stride × height that does not fit the buffer (or overflows) is refused.
    #[test]
    #[should_panic(expected = "too small")]
    fn an_impossible_stride_is_refused() {
        let mut d = Detector::new(&DetectorOptions::default());
        d.detect(&[0u8; 16], 4, usize::MAX / 2, 8, None);
    }
}
