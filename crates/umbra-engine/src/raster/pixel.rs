//! How a contribution's coverage is written into a pixel: occlusion's coverage, the colour of
//! colour bleeding mixed by coverage (`sortbleeding 0`) or composited front to back
//! (`sortbleeding 1`).

use glam::Vec3;

/// A row of pixels a square writes: pixels `base..base + w.len()` get coverage `scale·w[j]`,
/// and mass `k` a unit of coverage.
#[derive(Clone, Copy)]
pub(crate) struct Row<'a> {
    pub base: usize,
    pub w: &'a [f32],
    pub scale: f32,
    pub k: f32,
}

/// How a contribution's coverage `a` of a pixel is written (monomorphised into the splats).
pub(crate) trait PixelOp: Copy {
    /// Whether a small square at a face edge leaves its spill in the face's border, folded onto
    /// the neighbouring face at resolve, instead of being rasterised again on that face. The
    /// front-to-back compositing of `sortbleeding` needs the contributions in order, so it
    /// rasterises again.
    const FOLD: bool = true;
    /// Whether near disks combine by union (occlusion's coverage: the disks of one surface
    /// overlap, and a pixel is covered once however many cover it) rather than through
    /// [`PixelOp::add`].
    const UNION_NEAR: bool = false;
    /// Pixel `i` gets coverage `a`; returns the coverage added.
    fn add(self, cov: &mut [f32], col: &mut [Vec3], i: usize, a: f32) -> f32;
    /// Writes `row`: its pixels get coverage `scale·w[j]`, and mass `k` a unit of coverage
    /// added.
    #[inline(always)]
    fn add_row(self, cov: &mut [f32], mass: &mut [f32], col: &mut [Vec3], row: &Row) {
        let Row { base, w, scale, k } = *row;
        for (j, w) in w.iter().enumerate() {
            let a = self.add(cov, col, base + j, scale * w);
            mass[base + j] += a * k;
        }
    }
}

/// Occlusion: coverage only.
#[derive(Clone, Copy)]
pub(crate) struct Coverage;

impl PixelOp for Coverage {
    const UNION_NEAR: bool = true;

    #[inline(always)]
    fn add(self, cov: &mut [f32], _col: &mut [Vec3], i: usize, a: f32) -> f32 {
        cov[i] += a;
        a
    }

    #[inline(always)]
    fn add_row(self, cov: &mut [f32], mass: &mut [f32], _col: &mut [Vec3], row: &Row) {
        let Row { base, w, scale, k } = *row;
        let n = w.len();
        for ((c, m), w) in cov[base..base + n]
            .iter_mut()
            .zip(&mut mass[base..base + n])
            .zip(w)
        {
            *c += scale * w;
            *m += scale * k * w;
        }
    }
}

/// Coverage, for a square clipped to a face (its filter leaves no spill in the border).
#[derive(Clone, Copy)]
pub(crate) struct NoSpill;

impl PixelOp for NoSpill {
    const FOLD: bool = false;

    #[inline(always)]
    fn add(self, cov: &mut [f32], _col: &mut [Vec3], i: usize, a: f32) -> f32 {
        cov[i] += a;
        a
    }
}

/// `sortbleeding 0`: the colour is accumulated in proportion to the coverage (mixed regardless
/// of distance; [`Raster::resolve_color`] divides by the coverage where it exceeds 1).
#[derive(Clone, Copy)]
pub(crate) struct Mix(pub Vec3);

impl PixelOp for Mix {
    #[inline(always)]
    fn add(self, cov: &mut [f32], col: &mut [Vec3], i: usize, a: f32) -> f32 {
        cov[i] += a;
        col[i] += a * self.0;
        a
    }
}

/// `sortbleeding 1` (contributions arrive front to back): a contribution takes what is left of
/// the pixel, `take = min(a, 1 − cov)`; `cov += take`, `colour += c·take`. A nearer source that
/// covers a pixel hides everything behind it, and the pixel's coverage is `min(1, Σ a)` as in
/// occlusion. (The multiplicative "over" operator `α += a(1 − α)` would leave a finely tiled
/// surface, whose squares each cover a small part of a pixel, at `1 − e^{−1}` coverage.)
#[derive(Clone, Copy)]
pub(crate) struct Front(pub Vec3);

impl PixelOp for Front {
    const FOLD: bool = false;

    #[inline(always)]
    fn add(self, cov: &mut [f32], col: &mut [Vec3], i: usize, a: f32) -> f32 {
        let take = a.min(1.0 - cov[i]).max(0.0);
        cov[i] += take;
        col[i] += take * self.0;
        take
    }
}
