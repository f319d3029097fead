//! The composited samples kept between hiding and filtering: a window of whole rows of
//! sampled pixels, from the first row a pixel still to be filtered needs to the last row
//! hidden. A pixel's filter footprint reaches `⌈width/2⌉` pixels into the neighbouring buckets
//! (those beside it in the same batch, those above in the batch before and those below in the
//! next), so the rows stay until the pixels that need them are filtered, then are dropped:
//! memory is a batch of bucket rows and the filter's reach, whatever the image's height.
//!
//! Each row keeps its samples' values (`nch` floats: colour, alpha, AOVs), their raster
//! positions (computed once, for the filter), whether each bucket's part of the row has any
//! non-zero value (so the filter can skip empty stretches), and, for rows of the image, the
//! nearest depth of each pixel's own samples.

use std::collections::VecDeque;

use rayon::prelude::*;

use crate::hider::SampleLayout;

/// One row of sampled pixels.
#[derive(Clone, Debug, Default)]
pub struct WindowRow {
    /// `width·spp·nch` floats: per sampled pixel, per sample, the composited channels.
    pub values: Vec<f32>,
    /// Raster position of each sample ([`SampleLayout::position`]).
    pub pos: Vec<(f32, f32)>,
    /// Per bucket column: whether some value in its part of the row is not zero.
    pub filled: Vec<bool>,
    /// For a row of the image (sampled row `y + margin`), the nearest depth of each of its
    /// pixels' own samples (0 where none hit); empty for the margin's rows.
    pub depth: Vec<f32>,
}

/// Consecutive rows of sampled pixels, from `first`.
#[derive(Debug)]
pub struct SampleWindow {
    layout: SampleLayout,
    nch: usize,
    columns: usize,
    first: usize,
    rows: VecDeque<WindowRow>,
}

impl SampleWindow {
    /// An empty window for `layout`'s samples of `nch` floats, `columns` bucket columns.
    pub fn new(layout: &SampleLayout, nch: usize, columns: usize) -> SampleWindow {
        SampleWindow {
            layout: *layout,
            nch,
            columns,
            first: 0,
            rows: VecDeque::new(),
        }
    }

    /// One past the last row held.
    pub fn end(&self) -> usize {
        self.first + self.rows.len()
    }

    /// Sampled row `sy`, when held.
    pub fn row(&self, sy: usize) -> Option<&WindowRow> {
        sy.checked_sub(self.first).and_then(|k| self.rows.get(k))
    }

    /// Appends rows `end()..end() + n`, zero, with their sample positions, and returns them to
    /// be filled.
    pub fn push(&mut self, n: usize) -> &mut [WindowRow] {
        let (l, nch, cols) = (self.layout, self.nch, self.columns);
        let (w, spp, m) = (l.width(), l.spp(), l.margin);
        let start = self.end();
        let fresh: Vec<WindowRow> = (start..start + n)
            .into_par_iter()
            .map(|sy| WindowRow {
                values: vec![0.0; w * spp * nch],
                pos: (0..w * spp).map(|k| l.position(k / spp, sy, k % spp)).collect(),
                filled: vec![false; cols],
                depth: if sy >= m && sy - m < l.yres {
                    vec![0.0; l.xres]
                } else {
                    Vec::new()
                },
            })
            .collect();
        self.rows.extend(fresh);
        let len = self.rows.len();
        &mut self.rows.make_contiguous()[len - n..]
    }

    /// Drops the rows before `sy`.
    pub fn drop_before(&mut self, sy: usize) {
        while self.first < sy && !self.rows.is_empty() {
            self.rows.pop_front();
            self.first += 1;
        }
    }

    /// Samples held.
    pub fn samples(&self) -> usize {
        self.rows.len() * self.layout.width() * self.layout.spp()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_come_and_go_in_order() {
        let l = SampleLayout {
            xres: 5,
            yres: 4,
            margin: 1,
            nx: 2,
            ny: 1,
        };
        let mut w = SampleWindow::new(&l, 3, 2);
        let rows = w.push(2);
        assert_eq!(rows.len(), 2);
        assert_eq!(rows[0].values.len(), 7 * 2 * 3);
        assert!(rows[0].depth.is_empty(), "row 0 is the margin");
        assert_eq!(rows[1].depth.len(), 5);
        assert_eq!(rows[1].pos[3], l.position(1, 1, 1));
        w.push(3);
        assert_eq!((w.end(), w.samples()), (5, 5 * 7 * 2));
        w.drop_before(3);
        assert!(w.row(2).is_none() && w.row(3).is_some() && w.row(5).is_none());
        assert_eq!(w.samples(), 2 * 7 * 2);
    }
}
