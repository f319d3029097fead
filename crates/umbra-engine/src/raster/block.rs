//! A square's part on one face as a 4×4 block of pixels: the geometry of the cube raster's
//! squares ([`crate::raster`], **Squares**; Christensen, Pixar Technical Memo #08-01, 2008,
//! §4.2) under two pixels wide, written once over a [`Lane`], so that the scalar splat and the
//! eight-at-a-time batches of colour bleeding (`batch`) give the same pixels bit for bit.
//!
//! A square of solid angle `Ω` in the unit direction `d` on a face with axis component `m` lies
//! at face coordinates `(a/m, b/m)`, `x = (a/m + 1)·res/2` in pixels, with half side
//! `h = ½·√(Ω·m)/m²·res/2`. Filtered by the tent of one pixel's half-width, pixel `k` of an axis
//! gets `T(x + h − k − ½) − T(x − h − k − ½)` ([`tent_cdf`]). Two forms, as the scalar splat has
//! always computed them:
//! - under a pixel wide (`h < ½`) with its centre pixel `(⌊x⌋, ⌊y⌋)` on the face (and, for a
//!   folding writer, the square inside the face): the 3×3 pixels around the centre pixel, the
//!   weights from [`tent_cdf3`] at the offsets from that pixel (the filter's spill lands in the
//!   face's border);
//! - else the pixels `⌊x − h − 3⁄2⌋ + 1 … ⌊x + h + ½⌋` (at most four for `h < 1`) clipped to the
//!   face, each weighted by [`tent_cdf`].
//!
//! The block starts at the first pixel written; its other pixels get weight 0 (the buffers are
//! padded by [`block_pad`] so that a block at the last rows of the last face stays inside them),
//! and a zero weight leaves a pixel as it was for every pixel operation.

use super::tables::{RasterTables, BORDER};
use super::tent::{tent_cdf, tent_cdf3};
use crate::lanes::{floor_small, Lane};

/// Pixels after the last face that a block may reach with zero weights: three rows and a
/// block's width.
pub(super) fn block_pad(t: &RasterTables) -> usize {
    3 * t.stride() + 4
}

/// Pixels of margin for rounding in [`reaches_over`].
const REACH_MARGIN: f32 = 0.01;

/// Whether the square of solid angle `omega` on a face of axis component `m` has a part to
/// rasterise on another face, of axis component `c`: one that the splats queue (`c > 0.2·m`,
/// as they always have) and that may write a pixel there. On that face the square's centre lies
/// `(m/c − 1)·res/2` pixels beyond the edge it shares with the square's own face, and its half
/// side is `h = ½·√(Ω·c)/c²·res/2`. With the tent filter its pixels reach `h + ½` beyond the
/// pixel edge nearest its centre ([`span_block`], [`fast_block`]), so the part writes nothing
/// when its centre lies farther out. The test is a necessary condition, kept with a margin for
/// rounding: the parts it drops would have written no pixel.
#[inline(always)]
pub(crate) fn reaches_over<L: Lane>(t: &RasterTables, m: L, c: L, omega: L) -> L::Mask {
    let half_res = L::splat(0.5 * t.res as f32);
    let beyond = (m / c - L::splat(1.0)) * half_res;
    let h = L::splat(0.5) * (omega * c).sqrt() / (c * c) * half_res;
    c.gt(L::splat(0.2) * m) & beyond.lt(h + L::splat(0.5 + REACH_MARGIN))
}

/// Where the part of a square on one face lies, one square a lane (see the module docs).
#[derive(Clone, Copy)]
pub(crate) struct Pos<L: Lane> {
    /// Centre `(x, y)` and half side `h` in pixels; the face's first row.
    pub x: L,
    pub y: L,
    pub h: L,
    pub row0: L,
    /// The index of the face's pixel `(−1, row0 − 1)`.
    pub offs: L,
    /// The mass of a unit of coverage (`max(0, d_z)·m³·ps²/π`).
    pub k: L,
    /// The 3×3 form holds the part.
    pub fast: L::Mask,
    /// The square, with its filter, reaches beyond the face and is not left to the fold: its
    /// parts on the other faces are rasterised too.
    pub others: L::Mask,
}

/// A part's pixels as a 4×4 block, one square a lane.
#[derive(Clone, Copy)]
pub(crate) struct Block<L: Lane> {
    /// The index of the block's first pixel (exact: below 2²⁴).
    pub base: L,
    /// Coverage `wy[r]·wx[c]` of pixel `(c, r)` (`wx` scaled by the weight).
    pub wx: [L; 4],
    pub wy: [L; 4],
    /// The part writes nothing (its pixel ranges clipped to the face are empty; `base` is
    /// then meaningless).
    pub empty: L::Mask,
}

/// Whether `a == v` (`a` holds small integers).
#[inline(always)]
fn is<L: Lane>(a: L, v: f32) -> L::Mask {
    a.ge(L::splat(v)) & a.le(L::splat(v))
}

/// Where the square of solid angle `omega` in the unit direction `d` (receiver frame) lies on
/// `face` (0 top, 1..=4 sides), `m` being `d`'s component along the face's axis. `fold`: the
/// writer leaves the spill of squares inside a face in its border
/// ([`super::pixel::PixelOp::FOLD`]).
#[inline(always)]
pub(crate) fn square_pos<L: Lane>(
    t: &RasterTables,
    face: L,
    m: L,
    d: [L; 3],
    omega: L,
    fold: bool,
) -> Pos<L> {
    let c = |v: f32| L::splat(v);
    let (zero, one) = (c(0.0), c(1.0));
    let on_top = is(face, 0.0);
    let on_x = is(face, 1.0) | is(face, 2.0);
    let [dx, dy, dz] = d;
    // The mass of a unit of coverage: a pixel's face area ps² subtends ps²·m³ sr.
    let k = dz.max(zero) * m * m * m * c(t.mass_unit);
    // 1/m and √(Ω·m) are independent (√(Ω/m³) = √(Ω·m)/m²), so they overlap.
    let inv = one / m;
    let root = (omega * m).sqrt();
    let a = L::select(on_x, dy, dx);
    let b = L::select(on_top, dy, dz);
    let half_res = c(0.5 * t.res as f32);
    let x = (a * inv + one) * half_res;
    let y = (b * inv + one) * half_res;
    // Side s = √(Ω/m³) in face units; half of it in pixels.
    let h = c(0.5) * root * (inv * inv) * half_res;
    let res = c(t.res as f32);
    let row0 = L::select(on_top, zero, c(t.side_row0 as f32));
    let r = h + one;
    let crossed = (x - r).lt(zero) | (x + r).gt(res) | (y + r).gt(res) | (on_top & (y - r).lt(zero));
    let (ic, jc) = (floor_small(x), floor_small(y));
    // With folding, only a square inside the face may leave its filter's spill in the border.
    let inside = if fold {
        (x - h).ge(zero) & (x + h).le(res) & (y + h).le(res) & (!on_top | (y - h).ge(zero))
    } else {
        L::all()
    };
    let fast = h.lt(c(0.5)) & inside & ic.ge(zero) & ic.lt(res) & jc.ge(row0) & jc.lt(res);
    let off = |f: usize| c(t.face_offset(f) as f32);
    let offs = L::select(
        on_top,
        off(0),
        L::select(
            is(face, 1.0),
            off(1),
            L::select(is(face, 2.0), off(2), L::select(is(face, 3.0), off(3), off(4))),
        ),
    );
    Pos {
        x,
        y,
        h,
        row0,
        offs,
        k,
        fast,
        others: if fold { crossed & !fast } else { crossed },
    }
}

/// The index of pixel `(kx, ky)` of the face at `p`.
#[inline(always)]
fn index<L: Lane>(t: &RasterTables, p: &Pos<L>, kx: L, ky: L) -> L {
    let border = L::splat(BORDER as f32);
    p.offs + (ky - p.row0 + border) * L::splat(t.stride() as f32) + (kx + border)
}

/// The 3×3 form of a part (where `p.fast`): the pixels around the centre pixel, weights at the
/// offsets from it, coverage scaled by `weight`.
#[inline(always)]
pub(crate) fn fast_block<L: Lane>(t: &RasterTables, p: &Pos<L>, weight: L) -> Block<L> {
    let one = L::splat(1.0);
    let (ic, jc) = (floor_small(p.x), floor_small(p.y));
    let (fx, fy) = (p.x - ic, p.y - jc);
    let (xh, xl) = (tent_cdf3(fx + p.h), tent_cdf3(fx - p.h));
    let (yh, yl) = (tent_cdf3(fy + p.h), tent_cdf3(fy - p.h));
    let zero = L::splat(0.0);
    let mut wx = [zero; 4];
    let mut wy = [zero; 4];
    for j in 0..3 {
        wx[j] = weight * (xh[j] - xl[j]);
        wy[j] = yh[j] - yl[j];
    }
    Block {
        base: index(t, p, ic - one, jc - one),
        wx,
        wy,
        empty: zero.gt(one),
    }
}

/// The block of a part in the form that holds it: the 3×3 form `fb` where `fast`, else the span
/// form `sb`.
#[inline(always)]
pub(crate) fn either_block<L: Lane>(fast: L::Mask, fb: &Block<L>, sb: &Block<L>) -> Block<L> {
    let pick = |a: L, b: L| L::select(fast, a, b);
    Block {
        base: pick(fb.base, sb.base),
        wx: std::array::from_fn(|c| pick(fb.wx[c], sb.wx[c])),
        wy: std::array::from_fn(|c| pick(fb.wy[c], sb.wy[c])),
        empty: sb.empty & !fast,
    }
}

/// The span form of a part under two pixels wide (`h < 1`): the pixels the square and its
/// filter reach, clipped to the face, coverage scaled by `weight`.
#[inline(always)]
pub(crate) fn span_block<L: Lane>(t: &RasterTables, p: &Pos<L>, weight: L) -> Block<L> {
    let c = |v: f32| L::splat(v);
    let (zero, one, half) = (c(0.0), c(1.0), c(0.5));
    let (x, y, h) = (p.x, p.y, p.h);
    let r = h + one;
    let res = c(t.res as f32);
    let ix0 = (floor_small(x - r - half) + one).max(zero);
    let ix1 = (floor_small(x + r - half) + one).min(res);
    let iy0 = (floor_small(y - r - half) + one).max(p.row0);
    let iy1 = (floor_small(y + r - half) + one).min(res);
    let mut wx = [zero; 4];
    let mut wy = [zero; 4];
    for j in 0..4 {
        let (col, row) = (ix0 + c(j as f32), iy0 + c(j as f32));
        let (cx, cy) = (col + half, row + half);
        let sx = weight * (tent_cdf(x + h - cx) - tent_cdf(x - h - cx));
        let sy = tent_cdf(y + h - cy) - tent_cdf(y - h - cy);
        wx[j] = L::select(col.lt(ix1), sx, zero);
        wy[j] = L::select(row.lt(iy1), sy, zero);
    }
    Block {
        base: index(t, p, ix0, iy0),
        wx,
        wy,
        empty: ix0.ge(ix1) | iy0.ge(iy1),
    }
}
