//! What a frame source gives when asked for a frame.

use assist_perception::camera::GrayImage;

/// What a frame source (`crate::source::Source::next_frame`) gave.
pub enum Next {
    /// A frame and when it was acquired (ns since the Unix epoch: a replayed sequence's timestamp
    /// from the replay's start, else the time it was read or rendered out).
    Frame(GrayImage, u64),
    /// Nothing due yet (wait and ask again).
    NotYet,
    /// The source is over (end of a file without repeat).
    End,
    /// A frame could not be read; the source stays (a device may come back).
    Failed(String),
}
