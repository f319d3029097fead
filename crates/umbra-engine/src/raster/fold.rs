//! The fold: the spill of the tent filter of squares inside a face, written into the face's
//! border, moved onto the neighbouring faces' pixels of the same directions at resolve.

use super::buffer::Raster;

impl Raster {
    /// Moves the coverage (and mass and colour) that the tent filter of squares inside a face
    /// spilled into its border onto the neighbouring faces' pixels holding the same directions
    /// ([`RasterTables`](super::RasterTables)'s fold table), and clears the borders (so a
    /// second call does nothing). Colours move only where the colour buffer is in use.
    pub(crate) fn fold_borders(&mut self) {
        if !self.spill {
            return;
        }
        self.spill = false;
        let fold = &self.tables.fold;
        let col = if self.color { &mut self.col[..] } else { &mut [] };
        // A border pixel appears once in the table and a target is a real pixel, so each
        // border is cleared as it is moved (one that holds no coverage holds no mass or colour).
        for &(b, t) in fold {
            let (b, t) = (b as usize, t as usize);
            let c = self.cov[b];
            if c != 0.0 {
                self.cov[t] += c;
                self.cov[b] = 0.0;
                let m = self.mass[b];
                self.mass[t] += m;
                self.mass[b] = 0.0;
                for ch in col.iter_mut() {
                    let k = ch[b];
                    ch[t] += k;
                    ch[b] = 0.0;
                }
            }
        }
        // The mass the filter spilled below the horizon belongs to the bottom row (the
        // coverage there is dropped: what lies below the horizon does not occlude).
        for &(b, t) in &self.tables.horizon {
            let (b, t) = (b as usize, t as usize);
            self.mass[t] += self.mass[b];
            self.mass[b] = 0.0;
        }
    }
}
