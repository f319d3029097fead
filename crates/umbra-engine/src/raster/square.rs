//! Squares: a cluster or a mid-range disk of solid angle `Ω` in the unit direction `d` as an
//! axis-aligned square on the face of `d`'s largest component, filtered by the tent (see the
//! module docs of [`crate::raster`], **Squares**).

use glam::Vec3;

use super::block::{fast_block, reaches_over, span_block, square_pos, Block, Pos};
use super::buffer::Raster;
use super::pixel::{Coverage, NoSpill, PixelOp, Quad, Row};
use super::tables::BORDER;
use super::tent::tent_cdf;
use crate::lanes::{floor_small, largest_face, side_faces};

impl Raster {
    /// Adds an occluder of solid angle `omega` in the unit direction `d` (receiver frame) as a
    /// square of equal solid angle, with coverage scaled by `weight` (the falloff).
    #[inline]
    pub fn splat(&mut self, d: Vec3, omega: f32, weight: f32) {
        self.splat_op(Coverage, d, omega, weight);
    }

    /// [`Raster::splat`] writing through `op`.
    #[inline]
    pub(crate) fn splat_op<P: PixelOp>(&mut self, op: P, d: Vec3, omega: f32, weight: f32) {
        let mx = d.x.abs().max(d.y.abs());
        // Components along each face's axis: top, ±x, ±y (the bottom face does not exist).
        let f = largest_face(d.x, d.y, d.z);
        let (primary, m) = (f.face as usize, f.m);
        if m <= 0.0 || d.z < -mx {
            return;
        }
        if P::FOLD {
            self.spill = true;
        }
        if self.face(op, primary, d, m, omega, weight) {
            self.splat_others(op, d, primary, m, omega, weight);
        }
    }

    /// The square on `face` only (`m`: `d`'s component along the face axis), clipped to it.
    pub(crate) fn splat_face(&mut self, d: Vec3, face: usize, m: f32, omega: f32, weight: f32) {
        self.face(NoSpill, face, d, m, omega, weight);
    }

    /// The parts of a square that crosses an edge of its `primary` face (`m`: `d`'s component
    /// along that face's axis) on the other faces it reaches ([`reaches_over`]).
    #[inline]
    pub(crate) fn splat_others<P: PixelOp>(
        &mut self,
        op: P,
        d: Vec3,
        primary: usize,
        m: f32,
        omega: f32,
        weight: f32,
    ) {
        let (ax, ay) = (d.x.abs(), d.y.abs());
        let (fx, fy) = side_faces(d.x, d.y);
        let (fx, fy) = (fx as usize, fy as usize);
        let t = &*self.tables;
        let reach = [d.z, ax, ay].map(|c| reaches_over(t, m, c, omega));
        if primary != 0 && reach[0] {
            self.face(op, 0, d, d.z, omega, weight);
        }
        if primary != fx && reach[1] {
            self.face(op, fx, d, ax, omega, weight);
        }
        if primary != fy && reach[2] {
            self.face(op, fy, d, ay, omega, weight);
        }
    }

    /// Rasterises the square on `face` (`m`: `d`'s component along the face axis), filtered by
    /// a tent of one pixel's half-width; returns whether its parts on the other faces are to be
    /// rasterised too (it reaches, with the filter, beyond the face, and is not left to the fold).
    /// Squares under two pixels wide are a 4×4 block (`block`), wider ones a span of columns
    /// a row.
    #[inline(always)]
    fn face<P: PixelOp>(&mut self, op: P, face: usize, d: Vec3, m: f32, omega: f32, weight: f32) -> bool {
        let t = &*self.tables;
        let p = square_pos::<f32>(t, face as f32, m, d.to_array(), omega, P::FOLD);
        let b = if p.fast {
            fast_block(t, &p, weight)
        } else if p.h < 1.0 {
            span_block(t, &p, weight)
        } else {
            self.span(op, face, &p, weight);
            return p.others;
        };
        self.write_block(op, &b, p.k);
        p.others
    }

    /// Writes `b` (unless empty) through `op`, mass `k` a unit of coverage.
    #[inline(always)]
    pub(super) fn write_block<P: PixelOp>(&mut self, op: P, b: &Block<f32>, k: f32) {
        if !b.empty {
            self.write_quad(op, b.base as usize, b.wx, b.wy, k);
        }
    }

    /// Writes the 4×4 pixels from `base`, pixel `(c, r)` coverage `wy[r]·wx[c]`, through `op`,
    /// mass `k` a unit of coverage.
    #[inline(always)]
    pub(super) fn write_quad<P: PixelOp>(&mut self, op: P, base: usize, wx: [f32; 4], wy: [f32; 4], k: f32) {
        let q = Quad {
            base,
            stride: self.tables.stride(),
            wx,
            wy,
            k,
        };
        op.add_quad(&mut self.cov, &mut self.mass, &mut self.col, &q);
    }

    /// The part of a wide square (at `p`) on `face`: the span of columns it covers on each row
    /// it covers, clipped to the face.
    pub(super) fn span<P: PixelOp>(&mut self, op: P, face: usize, p: &Pos<f32>, weight: f32) {
        let Raster {
            tables,
            cov,
            mass,
            col,
            span,
            ..
        } = self;
        let t = &**tables;
        let (x, y, h, k) = (p.x, p.y, p.h, p.k);
        let row0 = p.row0 as usize;
        let r = h + 1.0;
        let n = t.res as i32;
        let off = t.face_offset(face);
        let stride = t.stride();
        let ix0 = (floor_small(x - r - 0.5) as i32 + 1).max(0);
        let ix1 = (floor_small(x + r - 0.5) as i32 + 1).min(n);
        let iy0 = (floor_small(y - r - 0.5) as i32 + 1).max(row0 as i32);
        let iy1 = (floor_small(y + r - 0.5) as i32 + 1).min(n);
        if ix0 >= ix1 || iy0 >= iy1 {
            return;
        }
        let w = (ix1 - ix0) as usize;
        for (j, ix) in (ix0..ix1).enumerate() {
            let c = ix as f32 + 0.5;
            span[j] = weight * (tent_cdf(x + h - c) - tent_cdf(x - h - c));
        }
        for iy in iy0..iy1 {
            let c = iy as f32 + 0.5;
            let oy = tent_cdf(y + h - c) - tent_cdf(y - h - c);
            let base = off + (iy as usize + BORDER - row0) * stride + ix0 as usize + BORDER;
            let row = Row {
                base,
                w: &span[..w],
                scale: oy,
                k,
            };
            op.add_row(cov, mass, col, &row);
        }
    }
}
