//! Intrinsics from chessboard images: inner corners found, refined to sub-pixel, then
//! `calibrateCamera` (aspect ratio fixed to 1, as OpenCV's sample does).

use opencv::core::{Point2f, Point3f, Size, TermCriteria, TermCriteria_Type, Vector};
use opencv::prelude::*;

use crate::camera::{GrayImage, Intrinsics};
use crate::error::{CvContext, PerceptionError, Result};

/// The board: inner corners per row and column, square edge.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Board {
    /// Inner corners along a row.
    pub columns: u32,
    /// Inner corners along a column.
    pub rows: u32,
    /// Square edge, m.
    pub square_m: f64,
}

/// The result of a calibration.
#[derive(Debug, Clone, PartialEq)]
pub struct Calibration {
    /// The intrinsics.
    pub intrinsics: Intrinsics,
    /// RMS reprojection error, px.
    pub rms_px: f64,
    /// Views used (the board was found), of those given.
    pub views_used: usize,
    /// Views given.
    pub views_given: usize,
}

/// Calibrates from `images` of `board` (all of the same size).
pub fn calibrate(images: &[GrayImage], board: &Board) -> Result<Calibration> {
    let pattern = Size::new(board.columns as i32, board.rows as i32);
    let object = board_points(board);
    let mut object_points = Vector::<Vector<Point3f>>::new();
    let mut image_points = Vector::<Vector<Point2f>>::new();
    let mut size = None;
    for img in images {
        let Some(corners) = find_corners(img, pattern)? else {
            continue;
        };
        size = Some(Size::new(img.width as i32, img.height as i32));
        object_points.push(object.clone());
        image_points.push(corners);
    }
    let Some(size) = size.filter(|_| image_points.len() >= 3) else {
        return Err(PerceptionError::Insufficient(format!(
            "the board was found in {} of {} images, at least 3 are needed",
            image_points.len(),
            images.len()
        )));
    };
    let (intrinsics, rms) = solve_intrinsics(&object_points, &image_points, size)?;
    Ok(Calibration {
        intrinsics,
        rms_px: rms,
        views_used: image_points.len(),
        views_given: images.len(),
    })
}

/// The board's inner corners in the board frame, m (row by row, z = 0).
fn board_points(board: &Board) -> Vector<Point3f> {
    let mut object = Vector::<Point3f>::new();
    for r in 0..board.rows {
        for c in 0..board.columns {
            object.push(Point3f::new(
                (c as f64 * board.square_m) as f32,
                (r as f64 * board.square_m) as f32,
                0.0,
            ));
        }
    }
    object
}

/// The inner corners of a board of `pattern` (corners per row, per column) in `img`, px,
/// refined to sub-pixel; `None` when the board is not found.
fn find_corners(img: &GrayImage, pattern: Size) -> Result<Option<Vector<Point2f>>> {
    let m = img.to_mat()?;
    let mut corners = Vector::<Point2f>::new();
    let flags = opencv::calib3d::CALIB_CB_ADAPTIVE_THRESH | opencv::calib3d::CALIB_CB_NORMALIZE_IMAGE;
    if !opencv::calib3d::find_chessboard_corners(&m, pattern, &mut corners, flags)
        .cv("findChessboardCorners")?
    {
        return Ok(None);
    }
    let criteria = TermCriteria::new(
        TermCriteria_Type::EPS as i32 + TermCriteria_Type::COUNT as i32,
        30,
        1e-3,
    )
    .cv("criteria")?;
    opencv::imgproc::corner_sub_pix(&m, &mut corners, Size::new(11, 11), Size::new(-1, -1), criteria)
        .cv("cornerSubPix")?;
    Ok(Some(corners))
}

/// `calibrateCamera` (aspect ratio fixed) on the board's corners per view, board frame (m), and
/// their images (px) in images of `size`: the intrinsics and the RMS reprojection error, px.
fn solve_intrinsics(
    object_points: &Vector<Vector<Point3f>>,
    image_points: &Vector<Vector<Point2f>>,
    size: Size,
) -> Result<(Intrinsics, f64)> {
    let mut k = Mat::eye(3, 3, opencv::core::CV_64F).cv("K")?.to_mat().cv("K")?;
    let mut dist = Mat::zeros(5, 1, opencv::core::CV_64F)
        .cv("dist")?
        .to_mat()
        .cv("dist")?;
    let mut rvecs = Vector::<Mat>::new();
    let mut tvecs = Vector::<Mat>::new();
    let criteria = TermCriteria::new(
        TermCriteria_Type::EPS as i32 + TermCriteria_Type::COUNT as i32,
        30,
        f64::EPSILON,
    )
    .cv("criteria")?;
    let rms = opencv::calib3d::calibrate_camera(
        object_points,
        image_points,
        size,
        &mut k,
        &mut dist,
        &mut rvecs,
        &mut tvecs,
        opencv::calib3d::CALIB_FIX_ASPECT_RATIO,
        criteria,
    )
    .cv("calibrateCamera")?;
    let at = |m: &Mat, r: i32, c: i32| m.at_2d::<f64>(r, c).copied().cv("result");
    let intrinsics = Intrinsics {
        fx: at(&k, 0, 0)?,
        fy: at(&k, 1, 1)?,
        cx: at(&k, 0, 2)?,
        cy: at(&k, 1, 2)?,
        distortion: [
            at(&dist, 0, 0)?,
            at(&dist, 1, 0)?,
            at(&dist, 2, 0)?,
            at(&dist, 3, 0)?,
            at(&dist, 4, 0)?,
        ],
        width: size.width as u32,
        height: size.height as u32,
    };
    Ok((intrinsics, rms))
}
