//! The scene camera's view for observers (the Foxglove view, recorders): a JPEG of the frame the
//! detector processed and the tags it found in it, at a limited rate. Not an input of any daemon.

use iceoryx2::prelude::ZeroCopySend;

use crate::Header;

/// Bytes of the JPEG of one [`CameraImage`] (a rendered 1280×720 gray frame at quality 80 is ~45 kB,
/// `docs/foxglove/check_output.txt`; a real camera's noisier frames are larger).
pub const MAX_JPEG_BYTES: usize = 512 * 1024;
/// Tags of one [`CameraImage`].
pub const MAX_IMAGE_TAGS: usize = 32;

/// One detected AprilTag in the image.
#[derive(Debug, Clone, Copy, Default, PartialEq, ZeroCopySend)]
#[repr(C)]
pub struct ImageTag {
    /// Tag id (tag36h11).
    pub id: i32,
    /// Reserved, 0.
    pub reserved: u32,
    /// Corners in libapriltag's order (counter-clockwise as seen in the image), pixels from the
    /// top-left corner of the image, x right, y down.
    pub corners_px: [[f32; 2]; 4],
}

/// Marker detector → observers: a processed camera frame as JPEG and its tags.
#[derive(Debug, Clone, Copy, ZeroCopySend)]
#[repr(C)]
pub struct CameraImage {
    /// Header (stamp: the frame's acquisition; source_seq: its frame number).
    pub header: Header,
    /// Image width, px.
    pub width: u32,
    /// Image height, px.
    pub height: u32,
    /// Used bytes of `jpeg`.
    pub jpeg_len: u32,
    /// Valid entries of `tags`.
    pub n_tags: u32,
    /// The frame as JPEG (gray).
    pub jpeg: [u8; MAX_JPEG_BYTES],
    /// The tags detected in the frame.
    pub tags: [ImageTag; MAX_IMAGE_TAGS],
}
