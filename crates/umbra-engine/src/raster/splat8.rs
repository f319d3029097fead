//! Eight squares at once: the common case of the cube raster's squares ([`crate::raster`],
//! Christensen, Pixar Technical Memo #08-01, 2008, §4.2) in SIMD lanes.
//!
//! A square of solid angle `Ω` in the unit direction `d` (receiver frame) lies on the face of
//! `d`'s largest component `m`, at face coordinates `(a/m, b/m)`, with side `s = √(Ω/m³)`. Its
//! coverage is filtered by a tent of one pixel's half-width: pixel `k` (centre `k + ½` in pixel
//! units) of an axis gets `T(x + h − k − ½) − T(x − h − k − ½)`, `x` the square's centre and
//! `h` its half side in pixels, `T` the tent's integral
//! `T(u) = ½(1 + v)²` for `v = clamp(u, −1, 1) < 0` and `1 − ½(1 − v)²` else. A square with
//! `h ≤ 1` touches at most four pixels an axis, from `k₀ = ⌊x − h − ½⌋`, and is written as a
//! 4×4 block. A square inside its face writes the block whole: the filter's spill lands in the
//! face's one-pixel border and is folded onto the neighbouring face at resolve
//! (`Raster::fold_borders`). A square crossing an edge is clipped to each face it reaches, as
//! the scalar [`Raster::splat`] does: its block (moved to lie within the face and its border)
//! gets no weight outside the face, and its parts on the other faces it reaches
//! ([`super::block::reaches_over`]) wait in a second queue, rasterised eight at a time in the
//! same way. Squares
//! wider than two pixels go to the scalar path.
//!
//! The faces, positions, clipping, block origins and the 2×4 tent weights of eight squares are
//! computed in the lanes of `f32x8` without branches; only the writes are per square.

use glam::Vec3;
use wide::f32x8;

use super::block::reaches_over;
use super::buffer::Raster;
#[cfg(test)]
use super::pixel::NoSpill;
use super::tables::{RasterTables, BORDER};
use super::tent::tent_cdf8;
use crate::lanes::{floor_small, largest_face, side_faces};

/// Squares waiting to be rasterised, eight at a time: new squares on their own faces, and
/// the parts of squares crossing an edge on the other faces.
#[derive(Default)]
pub(crate) struct SplatQueue {
    primary: Lanes,
    /// Up to [`CROSSING`] parts on given faces (each primary batch adds at most 16).
    crossing: Lanes<CROSSING>,
}

/// Room for the parts on other faces: eight pending and sixteen from a batch.
const CROSSING: usize = 24;

impl SplatQueue {
    /// Queues a square of solid angle `omega` in the unit direction `d` (receiver frame), its
    /// coverage scaled by `weight`; rasterises eight when there are eight.
    #[inline(always)]
    pub fn push(&mut self, raster: &mut Raster, d: Vec3, omega: f32, weight: f32) {
        self.primary.push(d, omega, weight, PRIMARY);
        if self.primary.len == 8 {
            self.write_primary(raster);
        }
    }

    fn write_primary(&mut self, raster: &mut Raster) {
        raster.write_lanes(&self.primary, Some(&mut self.crossing));
        self.primary.len = 0;
        while self.crossing.len >= 8 {
            self.write_crossing(raster);
        }
    }

    /// Writes the first eight (or fewer) parts on other faces.
    fn write_crossing(&mut self, raster: &mut Raster) {
        let c = &mut self.crossing;
        let n = c.len.min(8);
        let mut l = Lanes::<8> {
            len: n,
            ..Default::default()
        };
        for a in 0..3 {
            l.d[a].copy_from_slice(&c.d[a][..8]);
        }
        l.omega.copy_from_slice(&c.omega[..8]);
        l.weight.copy_from_slice(&c.weight[..8]);
        l.face.copy_from_slice(&c.face[..8]);
        // These are on given faces: nothing crosses on from them.
        raster.write_lanes::<0>(&l, None);
        // Move the rest to the front.
        for a in 0..3 {
            c.d[a].copy_within(n..c.len, 0);
        }
        c.omega.copy_within(n..c.len, 0);
        c.weight.copy_within(n..c.len, 0);
        c.face.copy_within(n..c.len, 0);
        c.len -= n;
    }

    /// Rasterises the queued squares into `raster`.
    pub fn flush(&mut self, raster: &mut Raster) {
        if self.primary.len > 0 {
            self.write_primary(raster);
        }
        while self.crossing.len > 0 {
            self.write_crossing(raster);
        }
    }
}

/// Up to `N` squares (eight for the SIMD lanes), each on a given face or [`PRIMARY`].
pub(super) struct Lanes<const N: usize = 8> {
    pub d: [[f32; N]; 3],
    pub omega: [f32; N],
    pub weight: [f32; N],
    /// The face of each lane (0 top, 1..=4 sides), or [`PRIMARY`].
    pub face: [f32; N],
    pub len: usize,
}

impl<const N: usize> Default for Lanes<N> {
    fn default() -> Self {
        Lanes {
            d: [[0.0; N]; 3],
            omega: [0.0; N],
            weight: [0.0; N],
            face: [0.0; N],
            len: 0,
        }
    }
}

impl<const N: usize> Lanes<N> {
    #[inline(always)]
    pub(super) fn push(&mut self, d: Vec3, omega: f32, weight: f32, face: f32) {
        let i = self.len;
        self.d[0][i] = d.x;
        self.d[1][i] = d.y;
        self.d[2][i] = d.z;
        self.omega[i] = omega;
        self.weight[i] = weight;
        self.face[i] = face;
        self.len = i + 1;
    }
}

/// The face of a lane is that of its direction's largest component.
pub(super) const PRIMARY: f32 = -1.0;

/// Per lane: the face, its axis component `m`, the 4×4 block's first pixel `(kx, ky)` (face
/// pixel coordinates) and its tent weights by column (scaled by the weight) and by row.
struct Blocks {
    face: [f32; 8],
    m: [f32; 8],
    /// Lanes written as a block (valid, at most two pixels wide).
    block: u32,
    /// Lanes valid but wider (the scalar path).
    wide: u32,
    /// The lanes that reach the top face, the side face of the x axis and that of the y axis
    /// from their own ([`reaches_over`]).
    reach: [u32; 3],
    inside: u32,
    /// Index of each block's first pixel.
    base: [f32; 8],
    /// The mass of a unit of coverage (`max(0, d_z)·m³·ps²/π`).
    mass: [f32; 8],
    /// Tent weights of each block's columns (weighted; 0 outside the face for a clipped
    /// square) and rows.
    wx: [[f32; 8]; 4],
    wy: [[f32; 8]; 4],
}

impl Raster {
    /// Writes the squares of `lanes`, as [`Raster::splat`] would one after the other; those
    /// on [`PRIMARY`] faces that cross an edge go to `next` on the faces they cross (`None`
    /// for lanes on given faces).
    fn write_lanes<const M: usize>(&mut self, lanes: &Lanes, mut next: Option<&mut Lanes<M>>) {
        if self.tables().res < 4 {
            // No room for 4×4 blocks: the scalar path.
            for i in 0..lanes.len {
                let d = Vec3::new(lanes.d[0][i], lanes.d[1][i], lanes.d[2][i]);
                self.splat(d, lanes.omega[i], lanes.weight[i]);
            }
            return;
        }
        let b = blocks(self.tables(), lanes);
        let stride = self.tables().stride();
        let (cov, mass, spill) = self.coverage_mut();
        if b.block & b.inside != 0 {
            // The filter's spill into the border is folded at resolve.
            *spill = true;
        }
        let mut todo = b.block;
        while todo != 0 {
            let i = todo.trailing_zeros() as usize;
            todo &= todo - 1;
            let base = b.base[i] as usize;
            let row = [b.wx[0][i], b.wx[1][i], b.wx[2][i], b.wx[3][i]];
            let col = [b.wy[0][i], b.wy[1][i], b.wy[2][i], b.wy[3][i]];
            add_block4(
                &mut cov[base..base + 3 * stride + 4],
                &mut mass[base..base + 3 * stride + 4],
                stride,
                row,
                col,
                b.mass[i],
            );
            if b.inside & (1 << i) == 0 && lanes.face[i] == PRIMARY {
                // Clipped to the face; the other faces get their part.
                if let Some(next) = next.as_deref_mut() {
                    push_others(lanes, i, b.face[i] as usize, b.reach, next);
                }
            }
        }
        let mut scalar = b.wide;
        // Squares larger than two pixels.
        while scalar != 0 {
            let i = scalar.trailing_zeros() as usize;
            scalar &= scalar - 1;
            let dir = Vec3::new(lanes.d[0][i], lanes.d[1][i], lanes.d[2][i]);
            if lanes.face[i] == PRIMARY {
                self.splat(dir, lanes.omega[i], lanes.weight[i]);
            } else {
                self.splat_face(dir, b.face[i] as usize, b.m[i], lanes.omega[i], lanes.weight[i]);
            }
        }
    }
}

/// Queues square `i` of `lanes` (on `primary`) on the other faces it reaches, as
/// [`Raster::splat`] does: `reach` holds the lanes that reach the top face, the side face of
/// the x axis and that of the y axis ([`reaches_over`]).
fn push_others<const M: usize>(
    lanes: &Lanes,
    i: usize,
    primary: usize,
    reach: [u32; 3],
    next: &mut Lanes<M>,
) {
    let d = Vec3::new(lanes.d[0][i], lanes.d[1][i], lanes.d[2][i]);
    let (fx, fy) = side_faces(d.x, d.y);
    for (f, r) in [0.0, fx, fy].into_iter().zip(reach) {
        if f != primary as f32 && r & (1 << i) != 0 {
            next.push(d, lanes.omega[i], lanes.weight[i], f);
        }
    }
}

/// The faces, positions and tent weights of the squares of `lanes`, in SIMD lanes.
#[inline(always)]
fn blocks(t: &RasterTables, lanes: &Lanes) -> Blocks {
    let res = t.res as f32;
    let half_res = f32x8::splat(0.5 * res);
    let (x, y, z) = (
        f32x8::from(lanes.d[0]),
        f32x8::from(lanes.d[1]),
        f32x8::from(lanes.d[2]),
    );
    let mx = x.abs().max(y.abs());
    // The primary face: the largest component (0 top, 1/2 ±x, 3/4 ±y).
    let primary = largest_face(x, y, z).face;
    let given = f32x8::from(lanes.face);
    let face = given.simd_lt(f32x8::ZERO).select(primary, given);
    let on = |f: f32| face.simd_eq(f32x8::splat(f));
    let on_top = on(0.0);
    let on_x = on(1.0) | on(2.0);
    let m = on_top.select(z, on(1.0).select(x, on(2.0).select(-x, on(3.0).select(y, -y))));
    let a = on_x.select(y, x);
    let b = on_top.select(y, z);
    // Lanes with m ≤ 0 or below the horizon (the bottom face) are invalid.
    let valid = m.simd_gt(f32x8::ZERO) & z.simd_ge(-mx);
    let m_safe = m.max(f32x8::splat(1e-20));
    let inv = f32x8::ONE / m_safe;
    let root = (f32x8::from(lanes.omega) * m_safe).sqrt();
    let cx = (a * inv + f32x8::ONE) * half_res;
    let cy = (b * inv + f32x8::ONE) * half_res;
    let h = f32x8::splat(0.5) * root * (inv * inv) * half_res;
    let half = f32x8::splat(0.5);
    let row0 = on_top.select(f32x8::ZERO, f32x8::splat(t.side_row0 as f32));
    // Inside the face (the bottom of a side face is the horizon: what lies below is dropped).
    let resv = f32x8::splat(res);
    let inside = (cx - h).simd_ge(f32x8::ZERO)
        & (cx + h).simd_le(resv)
        & (cy + h).simd_le(resv)
        & ((cy - h).simd_ge(f32x8::ZERO) | !on_top);
    // The first of the four pixels an axis the square (with the filter) touches, moved into
    // the face and its border: a clipped square's pixels outside the face get no weight.
    let border = f32x8::splat(BORDER as f32);
    let last = resv + border - f32x8::splat(4.0);
    let kx = floor_small(cx - h - half).max(-border).min(last);
    let ky = floor_small(cy - h - half).max(row0 - border).min(last);
    let mut wx = [[0.0f32; 8]; 4];
    let mut wy = [[0.0f32; 8]; 4];
    let wgt = f32x8::from(lanes.weight);
    for k in 0..4 {
        let c = f32x8::splat(k as f32 + 0.5);
        let px = cx - kx - c;
        let py = cy - ky - c;
        let wxk = wgt * (tent_cdf8(px + h) - tent_cdf8(px - h));
        let wyk = tent_cdf8(py + h) - tent_cdf8(py - h);
        // A clipped square writes nothing outside its face.
        let kk = f32x8::splat(k as f32);
        let (col, row) = (kx + kk, ky + kk);
        let out_x = (col.simd_lt(f32x8::ZERO) | col.simd_ge(resv)) & !inside;
        let out_y = (row.simd_lt(row0) | row.simd_ge(resv)) & !inside;
        wx[k] = out_x.select(f32x8::ZERO, wxk).to_array();
        wy[k] = out_y.select(f32x8::ZERO, wyk).to_array();
    }
    // Face offsets and the block's first pixel, exact in f32 (well below 2^24).
    let off = |f: usize| f32x8::splat(t.face_offset(f) as f32);
    let offs = on_top.select(
        off(0),
        on(1.0).select(off(1), on(2.0).select(off(2), on(3.0).select(off(3), off(4)))),
    );
    let stride = f32x8::splat(t.stride() as f32);
    let base = offs + (ky - row0 + border) * stride + (kx + border);
    let small = h.simd_le(f32x8::ONE);
    // Only the queued lanes (the others hold stale squares).
    let valid = valid.to_bitmask() & ((1u32 << lanes.len) - 1);
    let mass = z.max(f32x8::ZERO) * m * m * m * f32x8::splat(t.mass_unit);
    let omega = f32x8::from(lanes.omega);
    // Only squares on their primary face have parts elsewhere (the crossing queue's are parts).
    let reach = if given.simd_lt(f32x8::ZERO).any() {
        [z, x.abs(), y.abs()].map(|c| reaches_over(t, m, c, omega).to_bitmask())
    } else {
        [0; 3]
    };
    Blocks {
        reach,
        face: face.to_array(),
        m: m.to_array(),
        mass: mass.to_array(),
        block: valid & small.to_bitmask(),
        wide: valid & !small.to_bitmask(),
        inside: inside.to_bitmask(),
        base: base.to_array(),
        wx,
        wy,
    }
}

/// Adds coverage `row[c]·col[r]` to the 4×4 pixels at the start of `cov` (rows `stride` apart),
/// and `k` times as much to `mass`.
#[inline(always)]
fn add_block4(cov: &mut [f32], mass: &mut [f32], stride: usize, row: [f32; 4], col: [f32; 4], k: f32) {
    let krow = row.map(|r| r * k);
    for (r, w) in col.iter().enumerate() {
        let px = &mut cov[r * stride..r * stride + 4];
        let pm = &mut mass[r * stride..r * stride + 4];
        for c in 0..4 {
            px[c] += w * row[c];
            pm[c] += w * krow[c];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Directions on a Fibonacci sphere.
    fn fibonacci(n: usize) -> impl Iterator<Item = Vec3> {
        (0..n).map(move |k| {
            let z = 1.0 - 2.0 * (k as f32 + 0.5) / n as f32;
            let r = (1.0 - z * z).max(0.0).sqrt();
            let a = k as f32 * 2.399_963;
            Vec3::new(r * a.cos(), r * a.sin(), z)
        })
    }

    fn queued(r: &mut Raster, squares: impl Iterator<Item = (Vec3, f32)>) {
        let mut q = SplatQueue::default();
        for (d, omega) in squares {
            q.push(r, d, omega, 1.0);
        }
        q.flush(r);
        r.fold_borders();
    }

    #[test]
    fn folding_keeps_full_cover() {
        // The sphere tiled with 400,000 tiny squares of equal solid angle (4π/N each): every
        // pixel of the hemicube is covered once, edges and corners included (the filter's
        // spill into the borders folded onto the neighbouring faces), and occ = 1.
        for res in [8, 12, 13] {
            let n = 400_000;
            let omega = 4.0 * std::f32::consts::PI / n as f32;
            let mut r = Raster::new(res);
            queued(&mut r, fibonacci(n).map(|d| (d, omega)));
            let t = r.tables();
            for (c, w) in r.coverage().iter().zip(&t.weight) {
                if *w > 0.0 {
                    assert!((c - 1.0).abs() < 0.02, "res {res}: coverage {c}");
                }
            }
            let (occ, _) = r.resolve(false);
            assert!((occ - 1.0).abs() < 5e-4, "res {res}: {occ}");
        }
    }

    /// Whether the square of solid angle `omega` in the direction `d` lies with its filter (a
    /// pixel) inside its face, above the horizon row, at resolution `res`.
    fn inside(res: usize, d: Vec3, omega: f32) -> bool {
        let f = largest_face(d.x, d.y, d.z);
        let (face, m) = (f.face as usize, f.m);
        let (a, b) = match face {
            0 => (d.x, d.y),
            1 | 2 => (d.y, d.z),
            _ => (d.x, d.z),
        };
        let half = 0.5 * res as f32;
        let (x, y) = ((a / m + 1.0) * half, (b / m + 1.0) * half);
        let r = 0.5 * (omega * m).sqrt() / (m * m) * half + 1.0;
        let low = if face == 0 { 0.0 } else { (res / 2) as f32 };
        m > 0.0 && x - r >= 0.0 && x + r <= res as f32 && y - r >= low && y + r <= res as f32
    }

    #[test]
    fn eight_at_once_as_one_at_a_time() {
        // A square of solid angle Ω in the direction d, well above the horizon, has the
        // cosine-weighted mass Ω·d_z/π (Σ cov·w over the pixels). The queued path (the
        // filter's spill folded onto the neighbouring face) is as close to it as the scalar
        // path, which rasterises a square crossing an edge on each face (both within 8 %: a
        // square of 0.05 sr spans two pixels at resolution 8, where the pixels vary in size).
        for res in [8, 12] {
            for omega in [0.001f32, 0.01, 0.05] {
                let (mut e_queued, mut e_scalar) = (0.0f32, 0.0f32);
                let dirs: Vec<Vec3> = fibonacci(4000).filter(|d| d.z > 0.3).collect();
                for d in &dirs {
                    let exact = omega * d.z / std::f32::consts::PI;
                    let mass = |r: &Raster| -> f32 {
                        r.coverage()
                            .iter()
                            .zip(&r.tables().weight)
                            .map(|(c, w)| c * w)
                            .sum()
                    };
                    let mut a = Raster::new(res);
                    a.splat_op(NoSpill, *d, omega, 1.0);
                    let mut b = Raster::new(res);
                    queued(&mut b, std::iter::once((*d, omega)));
                    e_scalar += (mass(&a) - exact).abs() / exact / dirs.len() as f32;
                    e_queued += (mass(&b) - exact).abs() / exact / dirs.len() as f32;
                }
                assert!(
                    e_queued < 0.08 && e_queued <= e_scalar + 0.002,
                    "res {res} Ω {omega}: mean relative error {e_queued} against {e_scalar}"
                );
            }
        }
    }

    #[test]
    fn squares_inside_a_face_are_the_scalar_squares() {
        // A square that lies with its filter inside its face, queued and rasterised eight at a
        // time, gives the scalar splat's pixels: the same face and the same pixels written, and
        // every pixel's coverage and mass agree to the rounding of the tent weights. (A square
        // reaching over an edge is treated differently on purpose: the scalar splat rasterises
        // its parts on the neighbouring faces with their filters' spill left for the fold, the
        // queue clips each part to its face; `eight_at_once_as_one_at_a_time` bounds both.)
        // They do not agree bit for bit, and cannot without changing one path's results: the
        // scalar path evaluates the tent's integral as `½ + (½ − ½a²)·sign(v)` (and for squares
        // under a pixel wide at the offsets from the centre pixel, `tent_cdf3`), the eight-wide
        // path as `1 − ½a²` or `½a²` at the offsets from the block's first pixel; the two
        // round differently (by up to an ulp of the pixel coordinate, about 10⁻⁶ at resolution
        // 12), so a pixel's weight differs in its last bits, and a pixel at the filter's edge,
        // where the tent's argument is ±1 up to that rounding, may get 10⁻¹⁰ in one and 0 in the
        // other. Asserted: every real pixel's coverage within 4·10⁻⁶ and mass within 4·10⁻⁶
        // relative, at weight 0.7, for squares from 10⁻⁴ to 0.2 sr at resolutions 4 to 13.
        let mut worst = 0.0f32;
        for res in [4, 8, 12, 13] {
            for omega in [1e-4f32, 0.001, 0.01, 0.05, 0.2] {
                for d in fibonacci(3000).filter(|&d| inside(res, d, omega)) {
                    let mut a = Raster::new(res);
                    a.splat(d, omega, 0.7);
                    a.fold_borders();
                    let mut b = Raster::new(res);
                    let mut q = SplatQueue::default();
                    q.push(&mut b, d, omega, 0.7);
                    q.flush(&mut b);
                    b.fold_borders();
                    let tol = 4e-6;
                    let w = &a.tables().weight;
                    // The real pixels (the borders hold no occlusion once folded).
                    for i in (0..w.len()).filter(|&i| w[i] > 0.0) {
                        let (x, y) = (a.cov[i], b.cov[i]);
                        worst = worst.max((x - y).abs());
                        assert!(
                            (x - y).abs() <= tol,
                            "res {res} Ω {omega} {d}: pixel {i} {x} against {y}"
                        );
                        let (m, n) = (a.mass[i], b.mass[i]);
                        assert!(
                            (m - n).abs() <= tol * m.abs().max(n.abs()).max(1e-3),
                            "res {res} Ω {omega} {d}: mass {m} against {n}"
                        );
                    }
                }
            }
        }
        assert!(worst > 0.0);
    }
}
