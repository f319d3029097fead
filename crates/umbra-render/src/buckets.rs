//! Buckets (PRMan's `Option "limits" "bucketsize" [16 16]`; Cook, Carpenter and Catmull 1987,
//! "The Reyes image rendering architecture", §4): the image is cut into rectangles of
//! `bucketsize` pixels, and a bucket is hidden with only the grids whose raster bound meets
//! its samples, so that the samples held at once are those of the buckets in flight, not the
//! whole frame's.
//!
//! - **Ownership.** Bucket `(i, j)` covers pixels `[i·bw, (i+1)·bw) × [j·bh, (j+1)·bh)` and
//!   owns their samples; the first and last columns and rows of buckets own the samples of the
//!   filter's margin beyond the image too ([`crate::hider::SampleLayout`]), so every sample is
//!   owned by exactly one bucket.
//! - **Binning.** Grids are binned by blocks of [`crate::hider::BLOCK`] micropolygons (a grid
//!   can cover the whole image). A block's raster bound `[xmin, xmax] × [ymin, ymax]` can only
//!   hit samples of sampled pixels `⌊xmin + m⌋ ..= ⌊xmax + m⌋` (the same for y; `m` the
//!   margin), so it is listed, in grid then block order, in each bucket row and then each
//!   bucket those pixels meet.
//! - **Batches.** Buckets are hidden a batch of bucket rows at a time, at least sixteen
//!   buckets per thread in a batch (so that the threads stay busy to the end of a batch); the filter's footprint crosses bucket borders, so the samples of a
//!   batch are kept ([`crate::sample_window`]) until the pixels that need them are filtered.

use std::ops::Range;

use crate::hider::{BlockRef, RasterGrid, Region, SampleLayout};

/// Buckets per thread that a batch of bucket rows holds at least.
const BUCKETS_PER_THREAD: usize = 16;

/// The buckets of a frame.
#[derive(Clone, Copy, Debug)]
pub struct Buckets {
    layout: SampleLayout,
    /// Bucket width and height in pixels.
    pub size: [usize; 2],
    /// Buckets across.
    pub nx: usize,
    /// Buckets down.
    pub ny: usize,
}

impl Buckets {
    /// The buckets of `layout` of `size` pixels (each at least 1).
    pub fn new(layout: &SampleLayout, size: [usize; 2]) -> Buckets {
        let size = [size[0].max(1), size[1].max(1)];
        Buckets {
            layout: *layout,
            size,
            nx: layout.xres.div_ceil(size[0]).max(1),
            ny: layout.yres.div_ceil(size[1]).max(1),
        }
    }

    /// How many buckets.
    pub fn count(&self) -> usize {
        self.nx * self.ny
    }

    /// The sampled columns that bucket column `i` owns.
    pub fn cols(&self, i: usize) -> Range<usize> {
        owned(i, self.nx, self.size[0], self.layout.margin, self.layout.width())
    }

    /// The sampled rows that bucket row `j` owns.
    pub fn rows(&self, j: usize) -> Range<usize> {
        owned(j, self.ny, self.size[1], self.layout.margin, self.layout.height())
    }

    /// The sampled pixels bucket `(i, j)` owns.
    pub fn region(&self, i: usize, j: usize) -> Region {
        Region {
            x: self.cols(i),
            y: self.rows(j),
        }
    }

    /// The bucket column that owns sampled column `sx`.
    pub fn col_of(&self, sx: usize) -> usize {
        (sx.saturating_sub(self.layout.margin) / self.size[0]).min(self.nx - 1)
    }

    /// The bucket row that owns sampled row `sy`.
    pub fn row_of(&self, sy: usize) -> usize {
        (sy.saturating_sub(self.layout.margin) / self.size[1]).min(self.ny - 1)
    }

    /// Bucket rows per batch: enough that a batch has sixteen buckets for each
    /// of `threads`.
    pub fn rows_per_batch(&self, threads: usize) -> usize {
        (BUCKETS_PER_THREAD * threads.max(1))
            .div_ceil(self.nx)
            .clamp(1, self.ny)
    }

    /// The sampled columns and rows a raster bound can hit (`None` for an empty bound or one
    /// outside the sampled area).
    fn span(&self, bound: &[f32; 4]) -> Option<(Range<usize>, Range<usize>)> {
        let m = self.layout.margin as f32;
        let [x0, y0, x1, y1] = *bound;
        if !(x0 <= x1 && y0 <= y1) {
            return None;
        }
        let (w, h) = (self.layout.width() as f32, self.layout.height() as f32);
        let lo = |v: f32| (v + m).floor().max(0.0);
        let (cx0, cy0) = (lo(x0), lo(y0));
        let (cx1, cy1) = ((x1 + m).floor().min(w - 1.0), (y1 + m).floor().min(h - 1.0));
        if cx1 < cx0 || cy1 < cy0 {
            return None;
        }
        Some((cx0 as usize..cx1 as usize + 1, cy0 as usize..cy1 as usize + 1))
    }

    /// For each bucket row, the blocks of micropolygons (increasing) whose bound meets its
    /// samples.
    pub fn bin_rows(&self, grids: &[RasterGrid]) -> Vec<Vec<BlockRef>> {
        let mut rows = vec![Vec::new(); self.ny];
        for (gi, g) in grids.iter().enumerate() {
            for (k, b) in g.blocks.iter().enumerate() {
                if let Some((_, ys)) = self.span(b) {
                    for r in &mut rows[self.row_of(ys.start)..=self.row_of(ys.end - 1)] {
                        r.push((gi as u32, k as u32));
                    }
                }
            }
        }
        rows
    }

    /// For each bucket of a row whose blocks are `row` (from [`Buckets::bin_rows`]), the blocks
    /// whose bound meets its samples, in the same order.
    pub fn bin_columns(&self, grids: &[RasterGrid], row: &[BlockRef]) -> Vec<Vec<BlockRef>> {
        let mut cols = vec![Vec::new(); self.nx];
        for &(gi, k) in row {
            let bound = grids.get(gi as usize).and_then(|g| g.blocks.get(k as usize));
            if let Some((xs, _)) = bound.and_then(|b| self.span(b)) {
                for c in &mut cols[self.col_of(xs.start)..=self.col_of(xs.end - 1)] {
                    c.push((gi, k));
                }
            }
        }
        cols
    }

    /// The last sampled row grid `g` can hit (`None` when it hits none).
    pub fn last_row(&self, g: &RasterGrid) -> Option<usize> {
        self.span(&g.bound).map(|(_, ys)| ys.end - 1)
    }
}

/// The sampled range bucket `k` of `n` (of `size` pixels, margin `m`, `total` sampled) owns.
fn owned(k: usize, n: usize, size: usize, m: usize, total: usize) -> Range<usize> {
    let start = if k == 0 { 0 } else { k * size + m };
    let end = if k + 1 >= n { total } else { (k + 1) * size + m };
    start..end.max(start)
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3;

    fn layout() -> SampleLayout {
        SampleLayout {
            xres: 37,
            yres: 20,
            margin: 2,
            nx: 2,
            ny: 2,
        }
    }

    #[test]
    fn every_sampled_pixel_has_one_owner() {
        let l = layout();
        for size in [[16, 16], [5, 3], [1, 1], [64, 64]] {
            let b = Buckets::new(&l, size);
            let mut owners = vec![0u8; l.width() * l.height()];
            for j in 0..b.ny {
                for i in 0..b.nx {
                    let r = b.region(i, j);
                    for y in r.y.clone() {
                        assert_eq!(b.row_of(y), j);
                        for x in r.x.clone() {
                            assert_eq!(b.col_of(x), i);
                            owners[y * l.width() + x] += 1;
                        }
                    }
                }
            }
            assert!(owners.iter().all(|&n| n == 1), "{size:?}");
        }
    }

    #[test]
    fn grids_are_binned_where_their_bound_can_hit() {
        let l = layout();
        let b = Buckets::new(&l, [5, 3]);
        let p = |x: f32, y: f32| Vec3::new(x, y, 1.0);
        let mut g = RasterGrid {
            nu: 1,
            nv: 1,
            verts: vec![p(6.2, 2.5), p(9.9, 2.5), p(6.2, 8.0), p(9.9, 8.0)],
            ..Default::default()
        };
        g.compute_bound();
        assert_eq!(g.blocks, [[6.2, 2.5, 9.9, 8.0]]);
        let empty = RasterGrid {
            bound: [f32::INFINITY, f32::INFINITY, f32::NEG_INFINITY, f32::NEG_INFINITY],
            ..Default::default()
        };
        let grids = [empty, g];
        let rows = b.bin_rows(&grids);
        // Sampled rows 4..=10 (y + 2): bucket rows 0 (rows 0..5), 1 (5..8), 2 (8..11).
        let with: Vec<usize> = (0..b.ny).filter(|&j| rows[j] == [(1, 0)]).collect();
        assert_eq!(with, [0, 1, 2]);
        assert!(rows
            .iter()
            .enumerate()
            .all(|(j, r)| with.contains(&j) || r.is_empty()));
        // Sampled columns 8..=11: bucket columns 1 (7..12).
        let cols = b.bin_columns(&grids, &rows[1]);
        let with: Vec<usize> = (0..b.nx).filter(|&i| !cols[i].is_empty()).collect();
        assert_eq!(with, [1]);
        assert_eq!(b.last_row(&grids[1]), Some(10));
        assert_eq!(b.last_row(&grids[0]), None);
    }

    #[test]
    fn batches_hold_sixteen_buckets_per_thread() {
        let b = Buckets::new(&layout(), [5, 3]);
        assert_eq!(b.nx, 8);
        assert_eq!(b.rows_per_batch(1), 2);
        assert_eq!(b.rows_per_batch(2), 4);
        assert_eq!(b.rows_per_batch(1000), b.ny);
    }
}
