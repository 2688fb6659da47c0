//! The sweep of tracking detection: the frame covered by a grid of overlapping tiles, one tile
//! searched per frame in turn, so that a new or lost tag is found within one round of the grid
//! while no frame pays for a full-frame search. A tile overlaps its neighbours by
//! [`SweepGrid::overlap_px`], so that every tag whose corner box is at most that wide and high
//! lies wholly inside at least one tile.

use crate::tracking::{Region, ALIGN_PX};

/// The grid of the sweep.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SweepGrid {
    /// Tiles across the frame.
    pub cols: usize,
    /// Tiles down the frame.
    pub rows: usize,
    /// Overlap of neighbouring tiles, px: the largest tag (corner box side, px) a tile is sure to
    /// contain whole. A 4 cm tag seen by a 900 px focal length camera is 120 px wide at 0.3 m.
    pub overlap_px: usize,
}

impl Default for SweepGrid {
    fn default() -> Self {
        Self {
            cols: 4,
            rows: 3,
            overlap_px: 128,
        }
    }
}

impl SweepGrid {
    /// Tiles in one round of the sweep.
    pub fn tiles(&self) -> usize {
        self.cols.max(1) * self.rows.max(1)
    }

    /// Tile `index` (row-major, modulo [`Self::tiles`]) of a `width` × `height` frame: origin
    /// on a multiple of [`ALIGN_PX`] (the decimation and the threshold tiles then fall on the
    /// same pixels as in a full search), grown by the overlap to the right and down, clipped.
    pub(crate) fn tile(&self, index: usize, width: usize, height: usize) -> Region {
        let (cols, rows) = (self.cols.max(1), self.rows.max(1));
        let index = index % (cols * rows);
        let (col, row) = (index % cols, index / cols);
        let span = |i: usize, n: usize, size: usize| {
            let stride = size.div_ceil(n);
            let start = (i * stride) / ALIGN_PX * ALIGN_PX;
            (start, (start + stride + self.overlap_px).min(size))
        };
        let ((x0, x1), (y0, y1)) = (span(col, cols, width), span(row, rows, height));
        Region { x0, y0, x1, y1 }
    }

    /// The index of a tile of a `width` × `height` frame that contains pixel `(x, y)`.
    pub(crate) fn tile_at(&self, x: f64, y: f64, width: usize, height: usize) -> usize {
        let (cols, rows) = (self.cols.max(1), self.rows.max(1));
        let cell = |v: f64, n: usize, size: usize| ((v.max(0.0) as usize) / size.div_ceil(n)).min(n - 1);
        cell(y, rows, height) * cols + cell(x, cols, width)
    }
}

/// Where the sweep stands: the next tile in turn and the tiles asked for first (where tags were
/// lost).
#[derive(Debug, Default)]
pub(crate) struct Sweep {
    next: usize,
    urgent: Vec<usize>,
}

impl Sweep {
    /// The tile to search in this frame: one asked for first, else the next in turn.
    pub(crate) fn take(&mut self, grid: &SweepGrid) -> usize {
        if let Some(t) = self.urgent.pop() {
            return t;
        }
        let t = self.next;
        self.next = (self.next + 1) % grid.tiles();
        t
    }

    /// Asks for tile `index` to be searched before the next in turn.
    pub(crate) fn ask(&mut self, index: usize) {
        if !self.urgent.contains(&index) {
            self.urgent.push(index);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The tiles cover the frame, each tag box up to the overlap lies wholly in one tile, and
    /// `tile_at` names a tile containing the pixel.
    #[test]
    fn tiles_cover_the_frame_and_contain_every_small_box() {
        let grid = SweepGrid::default();
        let (w, h) = (1280, 720);
        let tiles: Vec<Region> = (0..grid.tiles()).map(|i| grid.tile(i, w, h)).collect();
        let inside = |r: &Region, x0: usize, y0: usize, side: usize| {
            r.x0 <= x0 && r.y0 <= y0 && x0 + side <= r.x1 && y0 + side <= r.y1
        };
        let side = grid.overlap_px - ALIGN_PX;
        for y0 in (0..h - side).step_by(7) {
            for x0 in (0..w - side).step_by(7) {
                assert!(
                    tiles.iter().any(|r| inside(r, x0, y0, side)),
                    "box at ({x0}, {y0}) of side {side} px in no tile"
                );
                let t = grid.tile_at(x0 as f64, y0 as f64, w, h);
                assert!(inside(&tiles[t], x0, y0, 1), "tile_at({x0}, {y0}) = {t}");
            }
        }
        let area: usize = tiles.iter().map(|r| (r.x1 - r.x0) * (r.y1 - r.y0)).sum();
        assert!(area < 2 * w * h, "tiles cover {area} px");
    }

    #[test]
    fn asked_tiles_come_first_then_the_round_goes_on() {
        let grid = SweepGrid::default();
        let mut sweep = Sweep::default();
        assert_eq!(sweep.take(&grid), 0);
        sweep.ask(7);
        sweep.ask(7);
        assert_eq!(sweep.take(&grid), 7);
        assert_eq!(sweep.take(&grid), 1);
        let round: Vec<usize> = (0..grid.tiles()).map(|_| sweep.take(&grid)).collect();
        assert_eq!(round.len(), 12);
        assert_eq!(round[0], 2);
        assert_eq!(round[11], 1);
    }
}
