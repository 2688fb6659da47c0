//! Camera intrinsics (pinhole + Brown–Conrady distortion k1 k2 p1 p2 k3) in OpenCV FileStorage YAML,
//! as `calibrate` writes them (`camera_matrix`, `distortion_coefficients`, `image_width`,
//! `image_height`), and 8-bit gray images.

use std::path::Path;

use opencv::core::{
    FileNodeTraitConst, FileStorage, FileStorageTrait, FileStorageTraitConst, Mat, MatTraitConst,
};
use opencv::prelude::*;

use crate::error::{CvContext, PerceptionError, Result};

/// Intrinsics of one camera: pixels x right, y down.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Intrinsics {
    /// Focal length x, px.
    pub fx: f64,
    /// Focal length y, px.
    pub fy: f64,
    /// Principal point x, px.
    pub cx: f64,
    /// Principal point y, px.
    pub cy: f64,
    /// Distortion k1, k2, p1, p2, k3 (OpenCV order).
    pub distortion: [f64; 5],
    /// Image width, px.
    pub width: u32,
    /// Image height, px.
    pub height: u32,
}

impl Intrinsics {
    /// The 3×3 camera matrix as an OpenCV Mat.
    pub fn camera_matrix(&self) -> Result<Mat> {
        Mat::from_slice_2d(&[[self.fx, 0.0, self.cx], [0.0, self.fy, self.cy], [0.0, 0.0, 1.0]])
            .cv("camera matrix")
    }

    /// The distortion coefficients as a 5×1 OpenCV Mat.
    pub fn distortion_mat(&self) -> Result<Mat> {
        Mat::from_slice_2d(&self.distortion.map(|d| [d])).cv("distortion coefficients")
    }

    /// Reads a FileStorage YAML (or XML) file; a missing file, a missing key or a malformed matrix
    /// is an error naming the file and the key.
    pub fn load(path: impl AsRef<Path>) -> Result<Self> {
        let path = path.as_ref();
        let file = path.display().to_string();
        let bad = |message: String| PerceptionError::File {
            file: file.clone(),
            message,
        };
        if !path.is_file() {
            return Err(bad("no such file".into()));
        }
        let fs = FileStorage::new(&file, opencv::core::FileStorage_READ, "")
            .map_err(|e| bad(format!("not an OpenCV FileStorage file ({e})")))?;
        if !fs.is_opened().cv("FileStorage")? {
            return Err(bad("not an OpenCV FileStorage file".into()));
        }
        let mat = |key: &str, rows: i32, cols: i32| -> Result<Vec<f64>> {
            let node = fs.get(key).cv(key)?;
            if node.is_none().cv(key)? {
                return Err(bad(format!("no `{key}`")));
            }
            let m = node
                .mat()
                .map_err(|e| bad(format!("`{key}` is not a matrix ({e})")))?;
            if m.rows() * m.cols() != rows * cols {
                return Err(bad(format!(
                    "`{key}` is {}×{}, expected {rows}×{cols}",
                    m.rows(),
                    m.cols()
                )));
            }
            let mut out = Vec::with_capacity((rows * cols) as usize);
            for r in 0..m.rows() {
                for c in 0..m.cols() {
                    out.push(*m.at_2d::<f64>(r, c).map_err(|e| bad(format!("`{key}`: {e}")))?);
                }
            }
            if out.iter().any(|v| !v.is_finite()) {
                return Err(bad(format!("`{key}` holds a non-finite value")));
            }
            Ok(out)
        };
        let k = mat("camera_matrix", 3, 3)?;
        let d = mat("distortion_coefficients", 5, 1)?;
        let size = |key: &str| -> Result<u32> {
            let node = fs.get(key).cv(key)?;
            if node.is_none().cv(key)? {
                return Err(bad(format!("no `{key}`")));
            }
            let v = node.to_i32().map_err(|e| bad(format!("`{key}`: {e}")))?;
            u32::try_from(v).map_err(|_| bad(format!("`{key}` = {v}")))
        };
        let out = Self {
            fx: k[0],
            fy: k[4],
            cx: k[2],
            cy: k[5],
            distortion: [d[0], d[1], d[2], d[3], d[4]],
            width: size("image_width")?,
            height: size("image_height")?,
        };
        if !(out.fx > 0.0 && out.fy > 0.0) {
            return Err(bad(format!(
                "focal lengths {} {} must be positive",
                out.fx, out.fy
            )));
        }
        Ok(out)
    }

    /// Writes the FileStorage YAML file (with `extra` key–value numbers, e.g. the RMS error).
    pub fn save(&self, path: impl AsRef<Path>, extra: &[(&str, f64)]) -> Result<()> {
        let file = path.as_ref().display().to_string();
        let mut fs = FileStorage::new(&file, opencv::core::FileStorage_WRITE, "").cv(&file)?;
        fs.write_i32("image_width", self.width as i32).cv(&file)?;
        fs.write_i32("image_height", self.height as i32).cv(&file)?;
        fs.write_mat("camera_matrix", &self.camera_matrix()?).cv(&file)?;
        fs.write_mat("distortion_coefficients", &self.distortion_mat()?)
            .cv(&file)?;
        for (k, v) in extra {
            fs.write_f64(k, *v).cv(&file)?;
        }
        fs.release().cv(&file)
    }
}

/// An 8-bit gray image, row-major, `stride` bytes per row.
#[derive(Debug, Clone, PartialEq)]
pub struct GrayImage {
    /// Width, px.
    pub width: usize,
    /// Height, px.
    pub height: usize,
    /// Pixels.
    pub data: Vec<u8>,
}

impl GrayImage {
    /// Reads an image file as gray (OpenCV `IMREAD_GRAYSCALE`); an unreadable file is an error.
    pub fn load(path: impl AsRef<Path>) -> Result<Self> {
        let file = path.as_ref().display().to_string();
        let m = opencv::imgcodecs::imread(&file, opencv::imgcodecs::IMREAD_GRAYSCALE).cv(&file)?;
        if m.empty() {
            return Err(PerceptionError::File {
                file,
                message: "not a readable image".into(),
            });
        }
        Self::from_mat(&m)
    }

    /// Decodes an encoded image (JPEG, PNG: OpenCV `imdecode`) as gray; bytes that do not decode
    /// are an error naming `what`.
    pub fn decode(bytes: &[u8], what: &str) -> Result<Self> {
        let buf = opencv::core::Vector::<u8>::from_slice(bytes);
        let m = opencv::imgcodecs::imdecode(&buf, opencv::imgcodecs::IMREAD_GRAYSCALE).cv(what)?;
        if m.empty() {
            return Err(PerceptionError::Insufficient(format!(
                "{what}: {} bytes that do not decode as an image",
                bytes.len()
            )));
        }
        Self::from_mat(&m)
    }

    /// Copies a single-channel 8-bit Mat.
    pub fn from_mat(m: &Mat) -> Result<Self> {
        if m.typ() != opencv::core::CV_8UC1 {
            return Err(PerceptionError::Insufficient(format!(
                "expected an 8-bit gray image, got type {}",
                m.typ()
            )));
        }
        let m = if m.is_continuous() {
            m.clone()
        } else {
            m.try_clone().cv("copy")?
        };
        Ok(Self {
            width: m.cols() as usize,
            height: m.rows() as usize,
            data: m.data_bytes().cv("pixels")?.to_vec(),
        })
    }

    /// As an OpenCV Mat (a copy).
    pub fn to_mat(&self) -> Result<Mat> {
        let m =
            Mat::new_rows_cols_with_data(self.height as i32, self.width as i32, &self.data).cv("image")?;
        m.try_clone().cv("image")
    }

    /// The image as JPEG of `quality` (0–100) into `out` (replacing what it held).
    pub fn encode_jpeg(&self, quality: i32, out: &mut Vec<u8>) -> Result<()> {
        let params =
            opencv::core::Vector::<i32>::from_slice(&[opencv::imgcodecs::IMWRITE_JPEG_QUALITY, quality]);
        let mut buf = opencv::core::Vector::<u8>::new();
        let mat =
            Mat::new_rows_cols_with_data(self.height as i32, self.width as i32, &self.data).cv("image")?;
        let ok = opencv::imgcodecs::imencode(".jpg", &mat, &mut buf, &params).cv("JPEG")?;
        if !ok {
            return Err(PerceptionError::Insufficient(
                "the image did not encode as JPEG".into(),
            ));
        }
        out.clear();
        out.extend_from_slice(buf.as_slice());
        Ok(())
    }

    /// Writes the image (format from the extension; PNG is lossless).
    pub fn save(&self, path: impl AsRef<Path>) -> Result<()> {
        let file = path.as_ref().display().to_string();
        let ok =
            opencv::imgcodecs::imwrite(&file, &self.to_mat()?, &opencv::core::Vector::new()).cv(&file)?;
        if ok {
            Ok(())
        } else {
            Err(PerceptionError::File {
                file,
                message: "could not write the image".into(),
            })
        }
    }
}
