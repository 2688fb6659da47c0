//! Tracking detection: between full-frame searches, libapriltag runs only on regions around the
//! tags found last (each tag's corner box grown by a margin, overlapping boxes merged), which is a
//! fraction of a 1280×720 frame. A full-frame search runs every `full_frame_every` frames, on the
//! first frame, and whenever a tracked tag is not found again in its region (it moved further than
//! the margin, or left the view).
//!
//! - In the frame (`background: false`, the default): the full search runs at once, so every frame reports the
//!   tags a full-frame search would find, except a tag that newly enters the view, which waits for
//!   the next full search; a frame with a full search takes its time.
//! - In the background (`background: true`): the full search runs on its own
//!   thread on a copy of the frame ([`crate::full_search`]); the tags it finds that are not tracked
//!   join the regions of the next frame. No frame waits for a full search; a lost tag (or a new one)
//!   is missing for the frames the search takes. On a 2-core machine the search thread competes
//!   with the other daemons and made the live loop slower (docs/bench/live/background/), so it is
//!   not the default.

use crate::apriltag::{Detection, Detector, DetectorOptions};
use crate::camera::GrayImage;
use crate::full_search::BackgroundSearch;

/// Region origins are multiples of this, px: libapriltag's threshold tiles are 4 px of the
/// decimated image, 8 px of the frame at decimate 2, so 16 covers decimations up to 4.
const ALIGN_PX: usize = 16;

/// When and where tracking searches.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackingOptions {
    /// A full-frame search at least every this many frames (1: every frame, no tracking).
    pub full_frame_every: u32,
    /// Margin around a tag's corner box, as a fraction of the box's larger side.
    pub margin_rel: f64,
    /// Margin at least this, px.
    pub margin_min_px: f64,
    /// Full searches on their own thread instead of in the frame.
    pub background: bool,
}

impl Default for TrackingOptions {
    fn default() -> Self {
        Self {
            full_frame_every: 15,
            margin_rel: 1.0,
            margin_min_px: 24.0,
            background: false,
        }
    }
}

/// An axis-aligned pixel box `[x0, x1) × [y0, y1)`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct Region {
    x0: usize,
    y0: usize,
    x1: usize,
    y1: usize,
}

impl Region {
    fn overlaps(&self, o: &Region) -> bool {
        self.x0 < o.x1 && o.x0 < self.x1 && self.y0 < o.y1 && o.y0 < self.y1
    }

    fn union(&self, o: &Region) -> Region {
        Region {
            x0: self.x0.min(o.x0),
            y0: self.y0.min(o.y0),
            x1: self.x1.max(o.x1),
            y1: self.y1.max(o.y1),
        }
    }
}

/// What one tracked detection did.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Tracked {
    /// The tags found (image coordinates of the whole frame, px).
    pub detections: Vec<Detection>,
    /// Whether a full-frame search ran in this frame (in the background: finished with it).
    pub full_frame: bool,
    /// Pixels searched in regions (0 when only the full frame was searched).
    pub region_px: usize,
}

/// The tracker's state: the tags found last, the frames since the last full-frame search, and the
/// background search, if any.
pub struct Tracker {
    options: TrackingOptions,
    last: Vec<Detection>,
    since_full: u32,
    background: Option<BackgroundSearch>,
}

impl Tracker {
    /// A tracker that has seen nothing yet (its first frame is searched whole); with
    /// `options.background`, its full searches run on a thread with a detector of `detector`.
    pub fn new(options: TrackingOptions, detector: &DetectorOptions) -> Self {
        Self {
            options,
            last: Vec::new(),
            since_full: 0,
            background: options.background.then(|| BackgroundSearch::spawn(detector)),
        }
    }

    /// Whether a background search is under way.
    pub fn searching(&self) -> bool {
        self.background.as_ref().is_some_and(BackgroundSearch::in_flight)
    }

    /// The tags of `image`, by regions around the last ones or by a full-frame search.
    pub fn detect(&mut self, detector: &mut Detector, image: &GrayImage) -> Tracked {
        if self.background.is_some() {
            return self.detect_with_background(detector, image);
        }
        let due = self.last.is_empty() || self.since_full + 1 >= self.options.full_frame_every;
        let mut out = Tracked::default();
        if !due {
            let lost = self.search_regions(detector, image, &mut out);
            if !lost {
                self.since_full += 1;
                self.last.clone_from(&out.detections);
                return out;
            }
        }
        out.detections = detector.detect_image(image);
        out.full_frame = true;
        self.since_full = 0;
        self.last.clone_from(&out.detections);
        out
    }

    /// [`Self::detect`] with the full searches on their own thread: the regions of the last tags
    /// and of those the finished search found; a new search when one is due or a tag was lost.
    fn detect_with_background(&mut self, detector: &mut Detector, image: &GrayImage) -> Tracked {
        let mut out = Tracked::default();
        let search = self.background.as_mut().expect("a background search");
        if let Some(found) = search.poll() {
            out.full_frame = true;
            for d in found {
                if !self.last.iter().any(|t| t.id == d.id) {
                    self.last.push(d);
                }
            }
        }
        let lost = self.search_regions(detector, image, &mut out);
        self.since_full += 1;
        self.last.clone_from(&out.detections);
        let due = lost || self.last.is_empty() || self.since_full >= self.options.full_frame_every;
        let search = self.background.as_mut().expect("a background search");
        if due && search.submit(image) {
            self.since_full = 0;
        }
        out
    }

    /// Searches the regions of the last tags of `image` into `out`; whether a last tag was not
    /// found again (lost).
    fn search_regions(&self, detector: &mut Detector, image: &GrayImage, out: &mut Tracked) -> bool {
        for r in &self.regions(image.width, image.height) {
            out.region_px += (r.x1 - r.x0) * (r.y1 - r.y0);
            detect_in(detector, image, r, &mut out.detections);
        }
        self.last
            .iter()
            .any(|t| !out.detections.iter().any(|d| d.id == t.id))
    }

    /// The search regions of the last tags in a `width` × `height` frame: corner boxes grown by
    /// the margin, clipped, origins on multiples of [`ALIGN_PX`] (so that the decimation and the
    /// threshold tiles fall on the same pixels as in a full search), merged until none overlap.
    fn regions(&self, width: usize, height: usize) -> Vec<Region> {
        let mut regions: Vec<Region> = self
            .last
            .iter()
            .map(|d| {
                let xs = d.corners.map(|c| c[0]);
                let ys = d.corners.map(|c| c[1]);
                let (x0, x1) = (
                    xs.iter().copied().fold(f64::MAX, f64::min),
                    xs.iter().copied().fold(f64::MIN, f64::max),
                );
                let (y0, y1) = (
                    ys.iter().copied().fold(f64::MAX, f64::min),
                    ys.iter().copied().fold(f64::MIN, f64::max),
                );
                let m = (self.options.margin_rel * (x1 - x0).max(y1 - y0)).max(self.options.margin_min_px);
                let clip = |v: f64, max: usize| v.clamp(0.0, max as f64) as usize;
                Region {
                    x0: clip(x0 - m, width) / ALIGN_PX * ALIGN_PX,
                    y0: clip(y0 - m, height) / ALIGN_PX * ALIGN_PX,
                    x1: clip(x1 + m, width),
                    y1: clip(y1 + m, height),
                }
            })
            .filter(|r| r.x1 > r.x0 + 8 && r.y1 > r.y0 + 8)
            .collect();
        let mut merged = true;
        while merged {
            merged = false;
            'outer: for i in 0..regions.len() {
                for j in i + 1..regions.len() {
                    if regions[i].overlaps(&regions[j]) {
                        regions[i] = regions[i].union(&regions[j]);
                        regions.swap_remove(j);
                        merged = true;
                        break 'outer;
                    }
                }
            }
        }
        regions
    }
}

/// Detects in region `r` of `image` (a view into its rows, no copy) and appends the tags found,
/// moved into the frame's coordinates.
fn detect_in(detector: &mut Detector, image: &GrayImage, r: &Region, out: &mut Vec<Detection>) {
    let start = r.y0 * image.width + r.x0;
    let view = &image.data[start..];
    let found = detector.detect(view, r.x1 - r.x0, r.y1 - r.y0, image.width, None);
    let (dx, dy) = (r.x0 as f64, r.y0 as f64);
    for (mut d, _) in found {
        d.center = [d.center[0] + dx, d.center[1] + dy];
        for c in &mut d.corners {
            *c = [c[0] + dx, c[1] + dy];
        }
        out.push(d);
    }
}
