//! Tracking detection: libapriltag runs on regions around the tags found last (each tag's corner
//! box grown by a margin, overlapping boxes merged), which is a fraction of a 1280×720 frame; the
//! first frame is searched whole. New tags, and tags lost from their regions (moved further than
//! the margin, hidden, out of view), are found by one of three [`FullSearch`] modes:
//!
//! - [`FullSearch::InFrame`]: a full-frame search every `full_frame_every` frames and whenever a
//!   tracked tag is lost, at once, so every frame reports the tags a full-frame search would find,
//!   except a tag that newly enters the view, which waits for the next full search; a frame with a
//!   full search takes its time (~50 ms on this VM: the live loop's p99).
//! - [`FullSearch::Background`]: the full search runs on its own thread on a copy of the frame
//!   ([`crate::full_search`]); the tags it finds that are not tracked join the regions of the next
//!   frame. No frame waits for a full search; a lost tag (or a new one) is missing for the frames
//!   the search takes. On a 2-core machine the search thread competes with the other daemons and
//!   made the live loop slower (docs/bench/live/background/).
//! - [`FullSearch::Sweep`] (the default): besides the regions, every frame searches one tile of a
//!   [`SweepGrid`] in turn ([`crate::sweep`]), the tile of a lost tag's last place first; the tags
//!   a tile finds that are not tracked join. No frame after the first searches more than its
//!   regions and one tile; a new or lost tag is found again within one round of the grid (12
//!   frames by default, 0.4 s at 30 Hz).

use crate::apriltag::{Detection, Detector, DetectorOptions};
use crate::camera::GrayImage;
use crate::full_search::BackgroundSearch;
use crate::sweep::Sweep;
pub use crate::sweep::SweepGrid;

/// Region origins are multiples of this, px: libapriltag's threshold tiles are 4 px of the
/// decimated image, 8 px of the frame at decimate 2, so 16 covers decimations up to 4.
pub(crate) const ALIGN_PX: usize = 16;

/// How tracking finds tags outside the regions of the tracked ones (see the module's doc).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FullSearch {
    /// A full-frame search in the frame, periodically and when a tag is lost.
    InFrame,
    /// A full-frame search on its own thread, periodically and when a tag is lost.
    Background,
    /// One tile of the grid per frame.
    Sweep(SweepGrid),
}

/// When and where tracking searches.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackingOptions {
    /// A full-frame search at least every this many frames, in the modes that make them (1: every
    /// frame, no tracking, in every mode).
    pub full_frame_every: u32,
    /// Margin around a tag's corner box, as a fraction of the box's larger side.
    pub margin_rel: f64,
    /// Margin at least this, px.
    pub margin_min_px: f64,
    /// How tags outside the tracked regions are found.
    pub search: FullSearch,
}

impl Default for TrackingOptions {
    fn default() -> Self {
        Self {
            full_frame_every: 15,
            margin_rel: 1.0,
            margin_min_px: 24.0,
            search: FullSearch::Sweep(SweepGrid::default()),
        }
    }
}

/// An axis-aligned pixel box `[x0, x1) × [y0, y1)`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Region {
    pub(crate) x0: usize,
    pub(crate) y0: usize,
    pub(crate) x1: usize,
    pub(crate) y1: usize,
}

impl Region {
    fn overlaps(&self, o: &Region) -> bool {
        self.x0 < o.x1 && o.x0 < self.x1 && self.y0 < o.y1 && o.y0 < self.y1
    }

    fn area(&self) -> usize {
        (self.x1 - self.x0) * (self.y1 - self.y0)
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
    /// Pixels searched in regions and the sweep's tile (0 when only the full frame was searched).
    pub region_px: usize,
    /// The sweep's tile searched in this frame.
    pub sweep_tile: Option<usize>,
}

/// The tracker's state: the tags found last, the frames since the last full-frame search, and the
/// background search or the sweep, if any.
pub struct Tracker {
    options: TrackingOptions,
    last: Vec<Detection>,
    since_full: u32,
    /// Whether any frame has been searched (the first is searched whole).
    started: bool,
    background: Option<BackgroundSearch>,
    sweep: Sweep,
}

impl Tracker {
    /// A tracker that has seen nothing yet (its first frame is searched whole); with
    /// [`FullSearch::Background`], its full searches run on a thread with a detector of `detector`.
    pub fn new(options: TrackingOptions, detector: &DetectorOptions) -> Self {
        Self {
            options,
            last: Vec::new(),
            since_full: 0,
            started: false,
            background: (options.search == FullSearch::Background).then(|| BackgroundSearch::spawn(detector)),
            sweep: Sweep::default(),
        }
    }

    /// Whether a background search is under way.
    pub fn searching(&self) -> bool {
        self.background.as_ref().is_some_and(BackgroundSearch::in_flight)
    }

    /// The tags of `image`, by regions around the last ones or by a full-frame search.
    pub fn detect(&mut self, detector: &mut Detector, image: &GrayImage) -> Tracked {
        let first = !self.started;
        self.started = true;
        match self.options.search {
            FullSearch::Background => return self.detect_with_background(detector, image),
            FullSearch::Sweep(grid) if !first => return self.detect_with_sweep(detector, image, &grid),
            _ => {}
        }
        let due = self.last.is_empty() || self.since_full + 1 >= self.options.full_frame_every;
        let mut out = Tracked::default();
        if !due {
            let lost = self.search_regions(detector, image, &mut out);
            if lost.is_empty() {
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
        let due =
            !lost.is_empty() || self.last.is_empty() || self.since_full >= self.options.full_frame_every;
        let search = self.background.as_mut().expect("a background search");
        if due && search.submit(image) {
            self.since_full = 0;
        }
        out
    }

    /// [`Self::detect`] with the sweep: the regions of the last tags and one tile of `grid` (the
    /// tile of a tag lost in the last frame first); tags the tile finds that are not tracked join.
    fn detect_with_sweep(&mut self, detector: &mut Detector, image: &GrayImage, grid: &SweepGrid) -> Tracked {
        let mut out = Tracked::default();
        for [x, y] in self.search_regions(detector, image, &mut out) {
            self.sweep.ask(grid.tile_at(x, y, image.width, image.height));
        }
        let index = self.sweep.take(grid);
        let tile = grid.tile(index, image.width, image.height);
        out.region_px += tile.area();
        out.sweep_tile = Some(index);
        let tracked = out.detections.len();
        detect_in(detector, image, &tile, &mut out.detections);
        // A tag found by both its region and the tile keeps the region's detection.
        let mut k = tracked;
        while k < out.detections.len() {
            if out.detections[..tracked]
                .iter()
                .any(|d| d.id == out.detections[k].id)
            {
                out.detections.swap_remove(k);
            } else {
                k += 1;
            }
        }
        self.since_full += 1;
        self.last.clone_from(&out.detections);
        out
    }

    /// Searches the regions of the last tags of `image` into `out`; the last centres (px) of the
    /// tags not found again (lost).
    fn search_regions(&self, detector: &mut Detector, image: &GrayImage, out: &mut Tracked) -> Vec<[f64; 2]> {
        for r in &self.regions(image.width, image.height) {
            out.region_px += r.area();
            detect_in(detector, image, r, &mut out.detections);
        }
        self.last
            .iter()
            .filter(|t| !out.detections.iter().any(|d| d.id == t.id))
            .map(|t| t.center)
            .collect()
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
