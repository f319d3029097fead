//! Colour bleeding's squares eight at a time: the faces, positions and tent weights of eight
//! squares (and of their parts on the neighbouring faces) computed in SIMD lanes by the
//! geometry the scalar splat uses (`block`), then written one square after the other, each
//! through its colour's pixel operation, 4×4 pixels at a time. The squares are written in the
//! order they were pushed, each with its parts on the other faces before the next, so every
//! pixel sees the same operations in the same order as through [`Raster::splat`] one at a
//! time: the same results bit for bit, which front-to-back compositing (`sortbleeding 1`)
//! needs, its squares arriving sorted by distance.
//!
//! The squares' own parts under two pixels wide (the 3×3 form, or the span form as a 4×4 block)
//! are computed for the eight; the other parts (wider squares' own, and the parts on the other
//! faces they reach, [`super::block::reaches_over`]) are gathered and computed eight at a time
//! in their turn.

use glam::Vec3;
use wide::f32x8;

use super::block::{either_block, fast_block, reaches_over, span_block, square_pos, Pos};
use super::buffer::Raster;
use super::pixel::{Front, Mix, PixelOp};
use super::splat8::{Lanes, PRIMARY};
use crate::lanes::{each_lane, largest_face, side_faces, LANES};

/// A pixel operation carrying a contribution's colour.
pub(crate) trait ColorOp: PixelOp {
    fn with(c: Vec3) -> Self;
}

impl ColorOp for Mix {
    #[inline(always)]
    fn with(c: Vec3) -> Mix {
        Mix(c)
    }
}

impl ColorOp for Front {
    #[inline(always)]
    fn with(c: Vec3) -> Front {
        Front(c)
    }
}

/// Up to eight squares waiting to be written, in the order they came, with their colours
/// (and the room for their parts in the span form, kept to be reused).
pub(crate) struct SquareBatch {
    lanes: Lanes,
    color: [Vec3; LANES],
    spans: Box<Spans>,
}

impl Default for SquareBatch {
    fn default() -> SquareBatch {
        SquareBatch {
            lanes: Lanes::default(),
            color: [Vec3::ZERO; LANES],
            spans: Box::new(Spans::new()),
        }
    }
}

/// Parts in the span form: at most three a square (its own face and two others).
const PARTS: usize = 3 * LANES;

/// The parts of the squares of a batch in the span form, in square order, and their geometry.
struct Spans {
    /// The lane of each part's square (parts of a lane are consecutive, `first[i]..first[i + 1]`).
    owner: [u8; PARTS],
    first: [u8; LANES + 1],
    face: [f32; PARTS],
    m: [f32; PARTS],
    len: usize,
    /// The first pixel of a part's block (exact small integers, converted in lanes).
    base: [i32; PARTS],
    wx: [[f32; PARTS]; 4],
    wy: [[f32; PARTS]; 4],
    empty: u32,
    /// Under two pixels wide (a block; else the scalar span loop).
    small: u32,
    x: [f32; PARTS],
    y: [f32; PARTS],
    h: [f32; PARTS],
    row0: [f32; PARTS],
    k: [f32; PARTS],
}

impl Spans {
    /// Forgets the parts.
    #[inline(always)]
    fn clear(&mut self) {
        self.len = 0;
        self.empty = 0;
        self.small = 0;
    }

    fn new() -> Spans {
        let z = [0.0; PARTS];
        Spans {
            owner: [0; PARTS],
            first: [0; LANES + 1],
            face: z,
            m: z,
            len: 0,
            base: [0; PARTS],
            wx: [z; 4],
            wy: [z; 4],
            empty: 0,
            small: 0,
            x: z,
            y: z,
            h: z,
            row0: z,
            k: z,
        }
    }

    #[inline(always)]
    fn push(&mut self, owner: usize, face: f32, m: f32) {
        let j = self.len;
        self.owner[j] = owner as u8;
        self.face[j] = face;
        self.m[j] = m;
        self.len = j + 1;
    }

    /// The geometry of the parts, eight at a time.
    #[inline(always)]
    fn geometry(&mut self, r: &Raster, l: &Lanes, fold: bool) {
        let t = &*r.tables;
        for g in 0..self.len.div_ceil(LANES) {
            let o = g * LANES;
            let at = |a: &[f32; PARTS]| f32x8::from(std::array::from_fn::<f32, LANES, _>(|j| a[o + j]));
            let by_owner = |a: &[f32; LANES]| {
                f32x8::from(std::array::from_fn::<f32, LANES, _>(|j| {
                    a[usize::from(self.owner[o + j]) % LANES]
                }))
            };
            let d = [by_owner(&l.d[0]), by_owner(&l.d[1]), by_owner(&l.d[2])];
            let p = square_pos::<f32x8>(t, at(&self.face), at(&self.m), d, by_owner(&l.omega), fold);
            let wgt = by_owner(&l.weight);
            // A part on another face may still be in the 3×3 form (its centre exactly on the
            // face's edge), as through the scalar splat.
            let sb = span_block(t, &p, wgt);
            let b = if p.fast.any() {
                either_block(p.fast, &fast_block(t, &p, wgt), &sb)
            } else {
                sb
            };
            let put = |dst: &mut [f32; PARTS], v: f32x8| dst[o..o + LANES].copy_from_slice(&v.to_array());
            self.base[o..o + LANES].copy_from_slice(&b.base.trunc_int().to_array());
            for c in 0..4 {
                put(&mut self.wx[c], b.wx[c]);
                put(&mut self.wy[c], b.wy[c]);
            }
            put(&mut self.x, p.x);
            put(&mut self.y, p.y);
            put(&mut self.h, p.h);
            put(&mut self.row0, p.row0);
            put(&mut self.k, p.k);
            self.empty |= (b.empty.to_bitmask()) << o;
            self.small |= ((p.h.simd_lt(f32x8::ONE) | p.fast).to_bitmask()) << o;
        }
    }

    /// Writes part `j` through `op`.
    #[inline(always)]
    fn write<P: PixelOp>(&self, r: &mut Raster, op: P, j: usize, weight: f32) {
        if self.small & (1 << j) != 0 {
            if self.empty & (1 << j) == 0 {
                let wx = std::array::from_fn(|c| self.wx[c][j]);
                let wy = std::array::from_fn(|c| self.wy[c][j]);
                r.write_quad(op, self.base[j] as usize, wx, wy, self.k[j]);
            }
        } else {
            let p = Pos {
                x: self.x[j],
                y: self.y[j],
                h: self.h[j],
                row0: self.row0[j],
                offs: 0.0,
                k: self.k[j],
                fast: false,
                others: false,
            };
            r.span(op, self.face[j] as usize, &p, weight);
        }
    }
}

impl SquareBatch {
    /// Queues a square of solid angle `omega` in the unit direction `d` (receiver frame),
    /// coverage scaled by `weight`, of colour `color` (written through `P::with(color)`);
    /// writes the batch when it holds eight.
    #[inline(always)]
    pub fn push<P: ColorOp>(&mut self, raster: &mut Raster, d: Vec3, omega: f32, weight: f32, color: Vec3) {
        self.color[self.lanes.len] = color;
        self.lanes.push(d, omega, weight, PRIMARY);
        if self.lanes.len == LANES {
            self.flush::<P>(raster);
        }
    }

    /// Writes the queued squares, in order, as [`Raster::splat`] through `P` would.
    pub fn flush<P: ColorOp>(&mut self, raster: &mut Raster) {
        let l = &self.lanes;
        let n = l.len;
        if n == 0 {
            return;
        }
        self.lanes.len = 0;
        let l = &self.lanes;
        let [x, y, z] = l.d.map(f32x8::from);
        let f = largest_face(x, y, z);
        let mx = x.abs().max(y.abs());
        // As the scalar splat: no square with m ≤ 0 or below the horizon.
        let valid = (f.m.simd_gt(f32x8::ZERO) & z.simd_ge(-mx)).to_bitmask() & ((1u32 << n) - 1);
        if valid == 0 {
            return;
        }
        if P::FOLD {
            raster.spill = true;
        }
        let (omega, weight) = (f32x8::from(l.omega), f32x8::from(l.weight));
        let t = &*raster.tables;
        let p = square_pos::<f32x8>(t, f.face, f.m, [x, y, z], omega, P::FOLD);
        let fast = p.fast.to_bitmask() & valid;
        let others = p.others.to_bitmask() & valid;
        // The squares' own parts as 4×4 blocks: the 3×3 form, or under two pixels wide the span
        // form (the wider ones go through the scalar span loop, with the other faces' parts).
        let small = (p.h.simd_lt(f32x8::ONE) | p.fast).to_bitmask() & valid;
        let fb = fast_block(t, &p, weight);
        let own = if small & !fast != 0 {
            either_block(p.fast, &fb, &span_block(t, &p, weight))
        } else {
            fb
        };
        let (obase, owx, owy, ok) = (
            own.base.trunc_int().to_array(),
            own.wx.map(f32x8::to_array),
            own.wy.map(f32x8::to_array),
            p.k.to_array(),
        );
        let write_own = small & !own.empty.to_bitmask();
        let reach = if others != 0 {
            [z, x.abs(), y.abs()].map(|c| reaches_over(t, f.m, c, omega).to_bitmask())
        } else {
            [0; 3]
        };
        let (pface, pm) = (f.face.to_array(), f.m.to_array());
        // The parts in the span form: the square's own where two pixels wide or more, and
        // those on the other faces it reaches (`reaches_over`, as `splat_others`).
        let spans = &mut *self.spans;
        spans.clear();
        for i in 0..LANES {
            spans.first[i] = spans.len as u8;
            if valid & (1 << i) == 0 {
                continue;
            }
            if small & (1 << i) == 0 {
                spans.push(i, pface[i], pm[i]);
            }
            if others & (1 << i) != 0 {
                let d = [l.d[0][i], l.d[1][i], l.d[2][i]];
                let (fx, fy) = side_faces(d[0], d[1]);
                for ((face, c), r) in [(0.0, d[2]), (fx, d[0].abs()), (fy, d[1].abs())]
                    .into_iter()
                    .zip(reach)
                {
                    if face != pface[i] && r & (1 << i) != 0 {
                        spans.push(i, face, c);
                    }
                }
            }
        }
        spans.first[LANES] = spans.len as u8;
        spans.geometry(raster, l, P::FOLD);
        for i in each_lane(valid) {
            let op = P::with(self.color[i]);
            if write_own & (1 << i) != 0 {
                let wx = std::array::from_fn(|c| owx[c][i]);
                let wy = std::array::from_fn(|c| owy[c][i]);
                raster.write_quad(op, obase[i] as usize, wx, wy, ok[i]);
            }
            for j in usize::from(spans.first[i])..usize::from(spans.first[i + 1]) {
                spans.write(raster, op, j, l.weight[i]);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Directions on a Fibonacci sphere, and some exactly on the cube's edges and corners.
    fn directions(n: usize) -> Vec<Vec3> {
        let mut v: Vec<Vec3> = (0..n)
            .map(|k| {
                let z = 1.0 - 2.0 * (k as f32 + 0.5) / n as f32;
                let r = (1.0 - z * z).max(0.0).sqrt();
                let a = k as f32 * 2.399_963;
                Vec3::new(r * a.cos(), r * a.sin(), z)
            })
            .collect();
        for d in [
            Vec3::new(1.0, 0.0, 1.0),
            Vec3::new(-1.0, 0.0, 1.0),
            Vec3::new(0.0, 1.0, 1.0),
            Vec3::new(1.0, 1.0, 1.0),
            Vec3::new(1.0, -1.0, 0.0),
            Vec3::new(0.3, 1.0, 0.0),
        ] {
            v.push(d.normalize());
        }
        v
    }

    /// The squares of `n` directions through the batch and one at a time through the scalar
    /// splat: every pixel's coverage, mass and colour the same bit for bit (borders and
    /// padding included).
    fn same_as_scalar<P: ColorOp>() {
        for res in [2, 3, 4, 8, 12, 13] {
            let mut a = Raster::new(res);
            let mut b = Raster::new(res);
            let mut batch = SquareBatch::default();
            for (k, d) in directions(3000).into_iter().enumerate() {
                let omega = [1e-4, 0.003, 0.02, 0.2, 0.6][k % 5];
                let weight = 0.3 + 0.1 * (k % 7) as f32;
                let c = Vec3::new((k % 3) as f32, 0.5, 1.0 / (1 + k % 5) as f32);
                a.splat_op(P::with(c), d, omega, weight);
                batch.push::<P>(&mut b, d, omega, weight, c);
                if k % 97 == 0 {
                    batch.flush::<P>(&mut b);
                }
            }
            batch.flush::<P>(&mut b);
            let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&a.cov), bits(&b.cov), "res {res}: coverage");
            assert_eq!(bits(&a.mass), bits(&b.mass), "res {res}: mass");
            for ch in 0..3 {
                assert_eq!(bits(&a.col[ch]), bits(&b.col[ch]), "res {res}: colour");
            }
            assert!(a.cov.iter().any(|&c| c > 0.5));
        }
    }

    #[test]
    fn front_eight_at_a_time_as_one_at_a_time() {
        same_as_scalar::<Front>();
    }

    #[test]
    fn mix_eight_at_a_time_as_one_at_a_time() {
        same_as_scalar::<Mix>();
    }
}
