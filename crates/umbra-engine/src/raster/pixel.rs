//! How a contribution's coverage is written into a pixel: occlusion's coverage, the colour of
//! colour bleeding mixed by coverage (`sortbleeding 0`) or composited front to back
//! (`sortbleeding 1`).

use glam::Vec3;
use wide::f32x4;

use crate::lanes::Lane;

/// The colour of each pixel, one array a channel (so that a row of pixels is a SIMD lane load).
pub(crate) type Colors = [Vec<f32>; 3];

/// A row of pixels a square writes: pixels `base..base + w.len()` get coverage `scale·w[j]`,
/// and mass `k` a unit of coverage.
#[derive(Clone, Copy)]
pub(crate) struct Row<'a> {
    pub base: usize,
    pub w: &'a [f32],
    pub scale: f32,
    pub k: f32,
}

/// A 4×4 block of pixels from `base` (rows `stride` apart): pixel `(c, r)` gets coverage
/// `wy[r]·wx[c]`, and mass `k` a unit of coverage added (a zero weight leaves a pixel as it
/// was, for every operation).
pub(crate) struct Quad {
    pub base: usize,
    pub stride: usize,
    pub wx: [f32; 4],
    pub wy: [f32; 4],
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
    fn add(self, cov: &mut [f32], col: &mut Colors, i: usize, a: f32) -> f32;
    /// Writes `row`: its pixels get coverage `scale·w[j]`, and mass `k` a unit of coverage
    /// added.
    #[inline(always)]
    fn add_row(self, cov: &mut [f32], mass: &mut [f32], col: &mut Colors, row: &Row) {
        let Row { base, w, scale, k } = *row;
        for (j, w) in w.iter().enumerate() {
            let a = self.add(cov, col, base + j, scale * w);
            mass[base + j] += a * k;
        }
    }
    /// Writes `q` (as four rows).
    #[inline(always)]
    fn add_quad(self, cov: &mut [f32], mass: &mut [f32], col: &mut Colors, q: &Quad) {
        for (r, &scale) in q.wy.iter().enumerate() {
            let row = Row {
                base: q.base + r * q.stride,
                w: &q.wx,
                scale,
                k: q.k,
            };
            self.add_row(cov, mass, col, &row);
        }
    }
}

/// A colour operation's pixel, written once over a [`Lane`]: coverage `a` into a pixel of
/// coverage `cov` and colour `col` (the contribution's colour `c`); returns the coverage added.
trait ColorPixel {
    fn pixel<L: Lane>(c: [L; 3], a: L, cov: &mut L, col: &mut [L; 3]) -> L;
}

/// [`PixelOp::add`] of a colour operation through its pixel.
#[inline(always)]
fn add_color<P: ColorPixel>(c: Vec3, cov: &mut [f32], col: &mut Colors, i: usize, a: f32) -> f32 {
    let mut cv = cov[i];
    let mut cl = [col[0][i], col[1][i], col[2][i]];
    let added = P::pixel(c.to_array(), a, &mut cv, &mut cl);
    cov[i] = cv;
    for (ch, v) in col.iter_mut().zip(cl) {
        ch[i] = v;
    }
    added
}

/// The four pixels from `i` (one bounds check for the load and the store).
#[inline(always)]
fn four(v: &mut [f32], i: usize) -> &mut [f32; 4] {
    (&mut v[i..i + 4]).try_into().expect("four pixels")
}

/// [`PixelOp::add_quad`] of a colour operation through its pixel, a row of four pixels at a
/// time in SIMD lanes (the same pixels as the scalar rows, bit for bit). A row of weight 0 is
/// skipped, as it would leave its pixels as they were: the 3×3 form's fourth row, and rows
/// clipped off the face.
#[inline(always)]
fn add_color_quad<P: ColorPixel>(c: Vec3, cov: &mut [f32], mass: &mut [f32], col: &mut Colors, q: &Quad) {
    let c = [f32x4::splat(c.x), f32x4::splat(c.y), f32x4::splat(c.z)];
    let wx = f32x4::from(q.wx);
    let k = f32x4::splat(q.k);
    let [c0, c1, c2] = col;
    for (r, &s) in q.wy.iter().enumerate() {
        if s == 0.0 {
            continue;
        }
        let i = q.base + r * q.stride;
        // The row's scale times the column weight, as the scalar rows compute it.
        let a = f32x4::splat(s) * wx;
        let (pc, p0, p1, p2, pm) = (four(cov, i), four(c0, i), four(c1, i), four(c2, i), four(mass, i));
        let mut cv = f32x4::from(*pc);
        let mut cl = [f32x4::from(*p0), f32x4::from(*p1), f32x4::from(*p2)];
        let added = P::pixel(c, a, &mut cv, &mut cl);
        *pc = cv.to_array();
        *p0 = cl[0].to_array();
        *p1 = cl[1].to_array();
        *p2 = cl[2].to_array();
        *pm = (f32x4::from(*pm) + added * k).to_array();
    }
}

/// Implements [`PixelOp::add`] and [`PixelOp::add_quad`] of a colour operation through its
/// [`ColorPixel`].
macro_rules! color_op {
    () => {
        #[inline(always)]
        fn add(self, cov: &mut [f32], col: &mut Colors, i: usize, a: f32) -> f32 {
            add_color::<Self>(self.0, cov, col, i, a)
        }

        #[inline(always)]
        fn add_quad(self, cov: &mut [f32], mass: &mut [f32], col: &mut Colors, q: &Quad) {
            add_color_quad::<Self>(self.0, cov, mass, col, q);
        }
    };
}

/// Occlusion: coverage only.
#[derive(Clone, Copy)]
pub(crate) struct Coverage;

impl PixelOp for Coverage {
    const UNION_NEAR: bool = true;

    #[inline(always)]
    fn add(self, cov: &mut [f32], _col: &mut Colors, i: usize, a: f32) -> f32 {
        cov[i] += a;
        a
    }

    #[inline(always)]
    fn add_row(self, cov: &mut [f32], mass: &mut [f32], _col: &mut Colors, row: &Row) {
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
    fn add(self, cov: &mut [f32], _col: &mut Colors, i: usize, a: f32) -> f32 {
        cov[i] += a;
        a
    }
}

/// `sortbleeding 0`: the colour is accumulated in proportion to the coverage (mixed regardless
/// of distance; [`Raster::resolve_color`] divides by the coverage where it exceeds 1).
#[derive(Clone, Copy)]
pub(crate) struct Mix(pub Vec3);

impl ColorPixel for Mix {
    #[inline(always)]
    fn pixel<L: Lane>(c: [L; 3], a: L, cov: &mut L, col: &mut [L; 3]) -> L {
        *cov = *cov + a;
        for (ch, c) in col.iter_mut().zip(c) {
            *ch = *ch + a * c;
        }
        a
    }
}

impl PixelOp for Mix {
    color_op!();
}

/// `sortbleeding 1` (contributions arrive front to back): a contribution takes what is left of
/// the pixel, `take = min(a, 1 − cov)`; `cov += take`, `colour += c·take`. A nearer source that
/// covers a pixel hides everything behind it, and the pixel's coverage is `min(1, Σ a)` as in
/// occlusion. (The multiplicative "over" operator `α += a(1 − α)` would leave a finely tiled
/// surface, whose squares each cover a small part of a pixel, at `1 − e^{−1}` coverage.)
#[derive(Clone, Copy)]
pub(crate) struct Front(pub Vec3);

impl ColorPixel for Front {
    #[inline(always)]
    fn pixel<L: Lane>(c: [L; 3], a: L, cov: &mut L, col: &mut [L; 3]) -> L {
        let take = a.min(L::splat(1.0) - *cov).max(L::splat(0.0));
        *cov = *cov + take;
        for (ch, c) in col.iter_mut().zip(c) {
            *ch = *ch + take * c;
        }
        take
    }
}

impl PixelOp for Front {
    const FOLD: bool = false;
    color_op!();
}
