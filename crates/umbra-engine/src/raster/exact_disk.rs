//! Near disks, rasterised exactly: every pixel inside the disk's bounding cone (and within the
//! projection of its bounding box, which bounds a disk seen obliquely much more tightly)
//! intersects its ray with the disk's plane and gets the anti-aliased coverage
//! `clamp(½ + (r − dist)/f, 0, 1)`, `f` the pixel's footprint on the plane. Occlusion's near
//! disks, which combine by union, write coverage masks instead (an A-buffer, Carpenter 1984):
//! a pixel whose centre lies within `r − f` of the disk's centre on its plane gets all
//! [`SUBSAMPLES`] bits, one beyond `r + f` none (`f` here the whole footprint, however small
//! the disk), and the others the bits of the sub-samples
//! whose rays meet the disk; the masks are OR-ed, so the overlapping disks of one surface cover
//! a sub-sample once and the partial pixels of neighbouring disks add up, where the largest
//! of their coverages (the union of one sample a pixel) would leave the seams between them
//! open. Weighted by a falloff, a near disk keeps the largest weighted coverage instead.

use glam::Vec3;
use wide::f32x8;

use super::buffer::Raster;
use super::pixel::{Coverage, PixelOp};
use super::tables::{BORDER, SIDE_FACES, SUBSAMPLES};
use crate::lanes::{dot, each_lane, floor_small, load8, scale, splat3, sub, Lane, LANES, V3};

/// A lower bound of the axis component of a unit direction on its face: 1/√3 = 0.577…,
/// rounded down to 0.57 (a bound of the interval arithmetic below; the exact value would
/// tighten the pixel ranges and is not used, so that the pixels visited stay the same).
const MIN_FACE_AXIS: f32 = 0.57;

/// The bits of the sub-samples (directions `sd`) whose rays meet the disk of centre `c`,
/// normal `m` and radius `r` beyond `min_t` (`num = m·c`), eight sub-samples at a time in
/// SIMD lanes. A zero direction (below the horizon) gives an infinite or NaN distance: no bit.
#[inline(always)]
fn sub_mask(sd: &[[f32; SUBSAMPLES]; 3], c: Vec3, m: Vec3, num: f32, r: f32, min_t: f32) -> u16 {
    let mut bits = 0u16;
    for half in 0..SUBSAMPLES / 8 {
        let lanes =
            |a: &[f32; SUBSAMPLES]| f32x8::from(std::array::from_fn::<f32, 8, _>(|l| a[half * 8 + l]));
        let (x, y, z) = (lanes(&sd[0]), lanes(&sd[1]), lanes(&sd[2]));
        let th = f32x8::splat(num) / (x * m.x + y * m.y + z * m.z);
        let (px, py, pz) = (x * th - c.x, y * th - c.y, z * th - c.z);
        let d2 = px * px + py * py + pz * pz;
        let hit = th.simd_gt(f32x8::splat(min_t)) & d2.simd_le(f32x8::splat(r * r));
        bits |= (hit.to_bitmask() as u16) << (8 * half);
    }
    bits
}

/// A near disk against pixel directions, in lanes: the centre direction `dir` and the cone
/// `cos_lim` that bounds the disk widened by a pixel, the centre `c`, normal `m`, `num = m·c`,
/// and the least ray distance `min_t`.
struct DiskGeom<L> {
    dir: V3<L>,
    cos_lim: L,
    c: V3<L>,
    m: V3<L>,
    num: L,
    min_t: L,
}

impl<L: Lane> DiskGeom<L> {
    /// For pixels of unit centre direction `u`, cosine weight `w` and angular size `width`:
    /// whether the disk can reach each (a pixel of the hemisphere, inside the cone, whose ray
    /// meets the disk's plane beyond `min_t`), the distance on the plane from the ray's hit to
    /// the disk's centre, and the pixel's footprint on the plane. Infinite or NaN distances
    /// (a ray parallel to the plane) compare false with every radius.
    #[inline(always)]
    fn pixels(&self, u: V3<L>, w: L, width: L) -> (L::Mask, L, L) {
        let zero = L::splat(0.0);
        let inside = w.gt(zero) & !dot(u, self.dir).lt(self.cos_lim);
        let den = dot(self.m, u);
        let th = self.num / den;
        let reach = inside & th.gt(self.min_t);
        let v = sub(scale(u, th), self.c);
        (reach, dot(v, v).sqrt(), th * width / den.abs())
    }
}

impl Raster {
    /// Rasterises a near disk exactly: centre `c` relative to the receiver and unit normal `m`,
    /// both in the receiver frame, radius `r`, coverage scaled by `weight`.
    pub fn disk_exact(&mut self, c: Vec3, m: Vec3, r: f32, weight: f32) {
        self.disk_exact_op(Coverage, c, m, r, weight);
    }

    /// [`Raster::disk_exact`] writing through `op`.
    pub(crate) fn disk_exact_op<P: PixelOp>(&mut self, op: P, c: Vec3, m: Vec3, r: f32, weight: f32) {
        self.disk_exact_in::<P, true>(op, c, m, r, weight);
    }

    /// [`Raster::disk_exact_op`], the pixels visited bounded by the disk's box (`BOX`) as well
    /// as by its cone; without the box (for the tests: the same pixels must come out) by the
    /// cone alone.
    pub(super) fn disk_exact_in<P: PixelOp, const BOX: bool>(
        &mut self,
        op: P,
        c: Vec3,
        m: Vec3,
        r: f32,
        weight: f32,
    ) {
        let Raster {
            tables,
            cov: covb,
            mass,
            col,
            near,
            near_bits,
            has_near,
            ..
        } = self;
        if P::UNION_NEAR {
            *has_near = true;
        }
        let t = &**tables;
        let d = c.length();
        if d <= 0.0 {
            return;
        }
        let dir = c / d;
        // Bounding cone of the disk widened by a pixel: cos(α + δ).
        let cos_lim = if d > r {
            let sa = r / d;
            let ca = (1.0 - sa * sa).sqrt();
            ca * t.cos_pixel - sa * t.sin_pixel
        } else {
            -1.0
        };
        let num = m.dot(c);
        let min_t = 1e-5 * r;
        let [dx, dy, dz] = &t.dir;
        let geom = DiskGeom {
            dir: splat3(dir),
            cos_lim: f32x8::splat(cos_lim),
            c: splat3(c),
            m: splat3(m),
            num: f32x8::splat(num),
            min_t: f32x8::splat(min_t),
        };
        // Pixels `i..i + n` (`n` at most eight, one row of a face or a run of the whole
        // raster): their geometry in SIMD lanes, then each pixel the disk reaches written.
        let mut run = |i: usize, n: usize| {
            let load = |a: &[f32]| load8(a, i as isize);
            let (u, w, width) = ([load(dx), load(dy), load(dz)], load(&t.weight), load(&t.width));
            let (reach, dist, footprint) = geom.pixels(u, w, width);
            let reach = reach.to_bitmask() & ((1u32 << n) - 1);
            if reach == 0 {
                return;
            }
            let (dist, footprint) = (dist.to_array(), footprint.to_array());
            if P::UNION_NEAR && weight >= 1.0 {
                for l in each_lane(reach) {
                    let (d, f) = (dist[l], footprint[l]);
                    if d <= r - f {
                        near_bits[i + l] = u16::MAX;
                    } else if d < r + f {
                        near_bits[i + l] |= sub_mask(&t.sub_dir[i + l], c, m, num, r, min_t);
                    }
                }
                return;
            }
            for l in each_lane(reach) {
                let cov = (0.5 + (r - dist[l]) / footprint[l].min(r)).clamp(0.0, 1.0);
                if P::UNION_NEAR {
                    near[i + l] = near[i + l].max(weight * cov);
                } else {
                    let a = op.add(covb, col, i + l, weight * cov);
                    mass[i + l] += a * t.weight[i + l];
                }
            }
        };
        // The pixels whose centres can lie in the cone of half-angle θ (cos θ = cos_lim) around
        // `dir`: each component w_k of a unit direction in the cone lies in
        // [cos(φ_k + θ), cos(max(0, φ_k − θ))] with cos φ_k = dir_k; a face's (u, v) are ratios of
        // components, bounded by interval arithmetic (the face axis component is at least
        // 1/√3 on its face), widened by a pixel against rounding. A cone as wide as the
        // hemisphere (`cos_lim` ≤ 0) bounds nothing.
        let sin_lim = (1.0 - cos_lim * cos_lim).max(0.0).sqrt();
        let range = |a: f32| -> (f32, f32) {
            if cos_lim <= 0.0 {
                return (-1.0, 1.0);
            }
            let s = (1.0 - a * a).max(0.0).sqrt() * sin_lim;
            let hi = if a >= cos_lim { 1.0 } else { a * cos_lim + s };
            let lo = if a <= -cos_lim { -1.0 } else { a * cos_lim - s };
            (lo, hi)
        };
        let (rx, ry, rz) = (range(dir.x), range(dir.y), range(dir.z));
        // The disk's own bounds, which are much tighter than the cone for a disk seen obliquely
        // (the neighbours of the receiver's surface, the ground seen from near it): the axis-aligned
        // box of the points a pixel can take from it, the disk of radius `bound`. A mask pixel takes bits only from sub-samples whose rays
        // meet the disk, and sub-samples lie inside their pixel; a coverage pixel is non-zero only
        // where its centre's ray meets the plane within r + min(f, r)/2 ≤ 1.5·r. A box point on a
        // face has an axis component of at least |p|/√3 ≥ (d − bound)/√3.
        let bound = if P::UNION_NEAR && weight >= 1.0 {
            r
        } else {
            1.5 * r
        };
        let axis_min = ((d - bound) * MIN_FACE_AXIS).max(f32::MIN_POSITIVE);
        // The extent along axis k is `bound·√(m_j² + m_l²)` from the other two components (in
        // f32, `1 − m_k²` loses them when m_k rounds to 1: a disk seen exactly edge-on, its
        // plane through the receiver, whose rays' hits a few ulps off the plane still count),
        // widened by 10⁻⁵·(d + bound) against the rounding of the hits.
        let slack = 1e-5 * (d + bound);
        let extent = |c: f32, a: f32, b: f32| {
            let e = bound * (a * a + b * b).sqrt() + slack;
            (c - e, c + e)
        };
        let (bx, by, bz) = (
            extent(c.x, m.y, m.z),
            extent(c.y, m.x, m.z),
            extent(c.z, m.x, m.y),
        );
        let neg = |(lo, hi): (f32, f32)| (-hi, -lo);
        let res = t.res as i32;
        let ps = 2.0 / t.res as f32;
        let stride = t.stride();
        // Pixel index range [i0, i1) of centres −1 + (i + ½)·ps within [lo, hi], widened by one.
        let span = |(lo, hi): (f32, f32), first: i32| -> (i32, i32) {
            let i0 = floor_small((lo.max(-1.5) + 1.0) / ps - 0.5) as i32;
            let i1 = floor_small((hi.min(1.5) + 1.0) / ps - 0.5) as i32 + 2;
            (i0.max(first), i1.min(res))
        };
        // Bounds of a/f over the intervals of a and of the face axis f, f at least `floor`.
        let ratio = |(alo, ahi): (f32, f32), (flo, fhi): (f32, f32), floor: f32| -> (f32, f32) {
            let flo = flo.max(floor);
            let lo = alo / if alo < 0.0 { flo } else { fhi };
            let hi = ahi / if ahi > 0.0 { flo } else { fhi };
            (lo, hi)
        };
        // A face's axis and (u, v) components of the intervals of x, y and z.
        let on_face = |face: usize, x, y, z| match face {
            0 => (z, x, y),
            1 => (x, y, z),
            2 => (neg(x), y, z),
            3 => (y, x, z),
            _ => (neg(y), x, z),
        };
        for face in 0..=SIDE_FACES {
            let (f, a, b) = on_face(face, rx, ry, rz);
            let (bf, ba, bb) = on_face(face, bx, by, bz);
            if f.1 <= 0.0 || (BOX && bf.1 <= 0.0) {
                continue;
            }
            let row0 = if face == 0 { 0 } else { t.side_row0 };
            let both = |a, f, ba, bf, first: i32| {
                let (i0, i1) = span(ratio(a, f, MIN_FACE_AXIS), first);
                if !BOX {
                    return (i0, i1);
                }
                let (k0, k1) = span(ratio(ba, bf, axis_min), first);
                (i0.max(k0), i1.min(k1))
            };
            let (i0, i1) = both(a, f, ba, bf, 0);
            let (j0, j1) = both(b, f, bb, bf, row0 as i32);
            let off = t.face_offset(face);
            for j in j0..j1 {
                let base = off + (j as usize + BORDER - row0) * stride + BORDER;
                let (mut i, end) = (base + i0 as usize, base + i1.max(i0) as usize);
                while i < end {
                    run(i, (end - i).min(LANES));
                    i += LANES;
                }
            }
        }
    }
}
