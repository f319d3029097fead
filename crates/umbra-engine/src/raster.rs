//! The cube raster of `clamp 1` in Christensen's point-based occlusion (Pixar Technical Memo
//! #08-01, 2008, §4.2): occluders are rasterised into a small cube around the receiver, and
//! each pixel's occlusion is clamped to the pixel: in the memo,
//! `occ = Σ_pixels min(1, cov)·w`, `w = ∫_pixel max(0, cos θ) dω / π`. Here (see **Resolve**)
//! a pixel counts whole where it is covered, and with the exact cosine weights of its
//! contributions elsewhere.
//!
//! **Orientation.** The cube is aligned with the receiver's frame `(t, b, n)`, so only the
//! hemicube above the tangent plane exists: the top face (`res²` pixels) and the upper halves of
//! the four side faces (`⌈res/2⌉` rows each), 432 pixels at `res = 12` against 864 for a world
//! cube. The horizon runs along pixel rows (for even `res`), so no pixel straddles it, and the
//! cosine weight of every pixel is a constant of the table; the price is three dot products a
//! contribution to move its direction into the frame.
//!
//! **Tables** ([`RasterTables`], built once per resolution and shared through an `Arc`): per
//! pixel the cosine-weighted solid angle `w = ∫ max(0, cos θ) dω / π` (integrated on 16×16
//! sub-samples with `dω = du dv / (1 + u² + v²)^{3/2}`, normalised so that `Σ w = 1` exactly),
//! the cosine-weighted direction `∫ max(0, cos θ) ω dω / π` (for the environment direction), the
//! centre direction and the angular size `√dω`.
//!
//! **Squares.** A cluster or mid-range disk of solid angle `Ω` in the unit direction `d` becomes
//! an axis-aligned square on the face of `d`'s largest component `m`: a face area `s²` at face
//! coordinates `(u, v)` subtends `s²·m³`, so the side is `s = √(Ω/m³)`. Pixels get the square's
//! fractional coverage filtered by a tent of one pixel's half-width (separable, integer pixel
//! ranges; the tent's integral is closed-form): the mass `Ω` is kept, and a finely tiled surface
//! (squares smaller than pixels, on a lattice that beats against the pixel grid) covers its
//! pixels evenly (a box filter leaves ±7 % ripples there, which the clamp turns into losses). A
//! square crossing a face edge is also rasterised on the neighbouring face(s) from the same
//! direction and solid angle, each part clipped to its face. A square inside a face writes its
//! filter's spill beyond the edge into the face's one-pixel border, which is folded onto the
//! neighbouring face's pixel of the same direction at resolve (`Raster::fold_borders`): by
//! the tent's symmetry across the edge that is what the neighbour's edge pixel would have
//! received, and most squares near an edge are rasterised once. Occlusion queues its squares
//! and rasterises them eight at a time in SIMD lanes (`splat8`). **Near disks** are rasterised
//! exactly: every pixel inside the disk's bounding cone intersects its ray with the disk's
//! plane and gets the coverage `clamp(½ + (r − dist)/f, 0, 1)` with `f` the pixel's footprint
//! on the plane (an anti-aliased ray/disk test).
//!
//! **Resolve.** Each pixel also accumulates the *mass* of its contributions: a square's share
//! of coverage times `Ω·max(0, cos θ)/π` at the square's own direction (a unit of coverage on a
//! face with axis component `m` subtends `ps²·m³` sr); an exact disk's or a contact's coverage
//! times the pixel's weight `w`. Then
//! `occ = Σ_full pixels w + Σ_other pixels mass`,
//! a pixel being *full* when its coverage is at least 1, or when it and its four neighbours on
//! its face are all at least [`FULL_COVERAGE`]. Two errors of `Σ min(1, cov)·w` go:
//! - The filter moves coverage between pixels whose weights differ. Near the horizon the
//!   weight of the bottom row is its mean cosine, so an occluder seen at 1° counted 7 times
//!   its cosine-weighted solid angle at resolution 8, and at the face centres the pixels
//!   around a square subtend less than its own face area (−4 %). Summed with their own
//!   cosines, unclamped contributions give `Σ Ω·cos θ/π` exactly.
//! - Behind a surface, squares that do not tile (an irregular lattice, clusters of the octree's
//!   cut) sum to `1 ±` a ripple, and the clamp keeps the troughs: in the bundled bunny on its
//!   plane (500k disks, raster 8, maxsolidangle 0.03) 30 % of the pixels that 4096 rays find
//!   fully covered have coverage 0.9–1 and 3 % 0.8–0.9. The neighbours tell a trough behind a
//!   surface from a pixel on a silhouette, which has an emptier neighbour.
//!
//! The filter's spill of mass below the horizon is moved up onto the bottom row.
//!
//! Against 4096 rays (`RES=8 RMSE=4096 cargo run --release -p umbra-engine --example
//! mesh_profile -- MESH 500000 1 0.03 10000`: 500k disks, 10,000 receivers, maxsolidangle
//! 0.03) the bunny's RMSE went from 0.0057 to 0.0034 at raster 8 and from 0.0066 to 0.0030
//! at raster 12, the teapot's from 0.0091 to 0.0081 at raster 8 (its error is mostly at the
//! rim, where the sliver triangles' covering disks were much larger than their areas; since
//! `umbra_pointcloud::mesh_disks` cuts slivers into compact pieces it is 0.0044 at raster
//! 12). With
//! [`FULL_COVERAGE`] 0.7 / 0.8 / 0.9 the bunny gives 0.0034 / 0.0034 / 0.0035 and the teapot
//! 0.0079 / 0.0081 / 0.0083. The environment direction and the environment light count a
//! pixel occluded by `min(1, occluded/w)`.

use std::sync::{Arc, Mutex, OnceLock};

use glam::Vec3;

use crate::envmap::EnvironmentMap;

/// An orthonormal basis `(t, b)` completing the unit `n` (Duff et al., "Building an
/// Orthonormal Basis, Revisited", 2017); `(t, b, n)` is the receiver frame of the raster.
#[inline]
pub fn tangent_frame(n: Vec3) -> (Vec3, Vec3) {
    let s = 1f32.copysign(n.z);
    let a = -1.0 / (s + n.z);
    let b = n.x * n.y * a;
    (
        Vec3::new(1.0 + s * n.x * n.x * a, s * b, -s * n.x),
        Vec3::new(b, s + n.y * n.y * a, -n.y),
    )
}

/// Per-resolution pixel tables, shared by all threads.
#[derive(Debug)]
pub struct RasterTables {
    /// Face resolution.
    pub res: usize,
    /// First row kept on the side faces (`res / 2`).
    pub side_row0: usize,
    /// Rows kept on the side faces.
    pub side_rows: usize,
    /// `∫_pixel max(0, cos θ) dω / π`, summing to 1.
    pub weight: Vec<f32>,
    /// `∫_pixel max(0, cos θ)·ω dω / π` in the receiver frame (x, y, z arrays).
    pub wdir: [Vec<f32>; 3],
    /// Unit centre direction of each pixel in the receiver frame (x, y, z arrays).
    pub dir: [Vec<f32>; 3],
    /// Angular size `√dω` of each pixel.
    pub width: Vec<f32>,
    /// Border pixels whose coverage is moved onto a pixel of a neighbouring face at resolve:
    /// `(border, target)` (see [`fold_table`]).
    fold: Vec<(u32, u32)>,
    /// The border row below the horizon of each side face, with the pixel of the bottom row
    /// above each: the filter's spill of the mass there is moved up at resolve.
    horizon: Vec<(u32, u32)>,
    /// `ps²/π` (`ps` a pixel's side in face units): a unit of coverage of a square in the
    /// direction `d` on a face with axis component `m` has the mass `d_z·m³·ps²/π`.
    pub(crate) mass_unit: f32,
    /// Cosine of the largest angle between a pixel's centre and its corners.
    cos_pixel: f32,
    sin_pixel: f32,
}

/// A pixel whose coverage, and the coverage of each of its four neighbours on its face, is at
/// least this is fully covered (see the module docs, **Resolve**).
pub const FULL_COVERAGE: f32 = 0.8;

/// Face 0 is the top (+n); 1..=4 are the side faces +t, −t, +b, −b.
const SIDE_FACES: usize = 4;

/// Pixels of border around each face: written by squares near an edge, folded onto the
/// neighbouring faces at resolve, weight 0.
pub(crate) const BORDER: usize = 1;
const B: i64 = BORDER as i64;

/// The direction through face coordinates `(u, v)` of `face` (unnormalised).
fn face_dir(face: usize, u: f64, v: f64) -> [f64; 3] {
    match face {
        0 => [u, v, 1.0],
        1 => [1.0, u, v],
        2 => [-1.0, u, v],
        3 => [u, 1.0, v],
        _ => [u, -1.0, v],
    }
}

impl RasterTables {
    /// The shared tables for resolution `res` (built on first use).
    pub fn shared(res: usize) -> Arc<RasterTables> {
        static CACHE: OnceLock<Mutex<Vec<Arc<RasterTables>>>> = OnceLock::new();
        let mut cache = CACHE.get_or_init(|| Mutex::new(Vec::new())).lock().unwrap();
        if let Some(t) = cache.iter().find(|t| t.res == res) {
            return t.clone();
        }
        let t = Arc::new(RasterTables::new(res));
        cache.push(t.clone());
        t
    }

    /// Builds the tables for resolution `res` (at least 2).
    pub fn new(res: usize) -> RasterTables {
        let res = res.max(2);
        let side_row0 = res / 2;
        let side_rows = res - side_row0;
        let stride = res + 2 * BORDER;
        let n = stride * (res + 2 * BORDER) + SIDE_FACES * stride * (side_rows + 2 * BORDER);
        let mut t = RasterTables {
            res,
            side_row0,
            side_rows,
            weight: Vec::with_capacity(n),
            wdir: [
                Vec::with_capacity(n),
                Vec::with_capacity(n),
                Vec::with_capacity(n),
            ],
            dir: [
                Vec::with_capacity(n),
                Vec::with_capacity(n),
                Vec::with_capacity(n),
            ],
            width: Vec::with_capacity(n),
            fold: Vec::new(),
            horizon: Vec::new(),
            mass_unit: (4.0 / (res * res) as f64 / std::f64::consts::PI) as f32,
            cos_pixel: 1.0,
            sin_pixel: 0.0,
        };
        let ps = 2.0 / res as f64;
        let sub = 16;
        let mut min_cos = 1.0f64;
        for face in 0..=SIDE_FACES {
            let row0 = if face == 0 { 0 } else { side_row0 };
            for j in row0 as i64 - B..res as i64 + B {
                for i in -B..res as i64 + B {
                    if j < row0 as i64 || j >= res as i64 || i < 0 || i >= res as i64 {
                        // The border: spill of the squares near the edge, folded at resolve.
                        t.weight.push(0.0);
                        for k in 0..3 {
                            t.wdir[k].push(0.0);
                            t.dir[k].push(0.0);
                        }
                        t.width.push(0.0);
                        continue;
                    }
                    let (u0, v0) = (-1.0 + i as f64 * ps, -1.0 + j as f64 * ps);
                    let (mut w, mut wd, mut sa) = (0.0, [0.0; 3], 0.0);
                    for sj in 0..sub {
                        for si in 0..sub {
                            let u = u0 + (si as f64 + 0.5) * ps / sub as f64;
                            let v = v0 + (sj as f64 + 0.5) * ps / sub as f64;
                            let d = face_dir(face, u, v);
                            let l2 = 1.0 + u * u + v * v;
                            let l = l2.sqrt();
                            let domega = (ps / sub as f64).powi(2) / (l2 * l);
                            let cos = (d[2] / l).max(0.0);
                            sa += domega;
                            w += cos * domega;
                            for k in 0..3 {
                                wd[k] += cos * domega * d[k] / l;
                            }
                        }
                    }
                    let (uc, vc) = (u0 + 0.5 * ps, v0 + 0.5 * ps);
                    let c = face_dir(face, uc, vc);
                    let lc = (c[0] * c[0] + c[1] * c[1] + c[2] * c[2]).sqrt();
                    for (cu, cv) in [(u0, v0), (u0 + ps, v0), (u0, v0 + ps), (u0 + ps, v0 + ps)] {
                        let e = face_dir(face, cu, cv);
                        let le = (e[0] * e[0] + e[1] * e[1] + e[2] * e[2]).sqrt();
                        min_cos = min_cos.min((c[0] * e[0] + c[1] * e[1] + c[2] * e[2]) / (lc * le));
                    }
                    t.weight.push((w / std::f64::consts::PI) as f32);
                    for k in 0..3 {
                        t.wdir[k].push((wd[k] / std::f64::consts::PI) as f32);
                        t.dir[k].push((c[k] / lc) as f32);
                    }
                    t.width.push(sa.sqrt() as f32);
                }
            }
        }
        let total: f64 = t.weight.iter().map(|&w| w as f64).sum();
        let s = (1.0 / total) as f32;
        t.weight.iter_mut().for_each(|w| *w *= s);
        t.wdir.iter_mut().for_each(|a| a.iter_mut().for_each(|w| *w *= s));
        t.fold = fold_table(&t);
        let (r0, n) = (side_row0 as i64, res as i64);
        for face in 1..=SIDE_FACES {
            for i in -B..n + B {
                let below = t.index(face, i, r0 - 1) as u32;
                let above = t.index(face, i.clamp(0, n - 1), r0) as u32;
                t.horizon.push((below, above));
            }
        }
        t.cos_pixel = min_cos as f32;
        t.sin_pixel = (1.0 - min_cos * min_cos).max(0.0).sqrt() as f32;
        t
    }

    /// Index of pixel `(i, j)` of `face` (`j` from the face's first row; −1 and `res` are the
    /// border).
    fn index(&self, face: usize, i: i64, j: i64) -> usize {
        let row0 = if face == 0 { 0 } else { self.side_row0 } as i64;
        (self.face_offset(face) as i64 + (j - row0 + B) * self.stride() as i64 + i + B) as usize
    }

    /// Distance between rows of a face (borders included).
    #[inline(always)]
    pub(crate) fn stride(&self) -> usize {
        self.res + 2 * BORDER
    }

    /// Number of pixels, borders included.
    pub fn pixels(&self) -> usize {
        self.weight.len()
    }

    /// Offset of `face`'s pixel `(-1, row0 − 1)` (faces are stored with a one-pixel border,
    /// rows of `res + 2`).
    #[inline(always)]
    pub(crate) fn face_offset(&self, face: usize) -> usize {
        let stride = self.stride();
        if face == 0 {
            0
        } else {
            stride * (self.res + 2 * BORDER) + (face - 1) * stride * (self.side_rows + 2 * BORDER)
        }
    }
}

/// How the borders fold onto the neighbouring faces: each border pixel of each face whose
/// centre direction lies on another face above the horizon, with the pixel of that face
/// holding the direction. A border pixel holds only the spill of the tent filter of squares
/// that lie inside the face (a square crossing an edge is rasterised on both faces instead):
/// by the tent's symmetry across the edge, that is what the neighbour's edge pixel would
/// have received from those squares in its own plane, so it is added unscaled. A hemisphere
/// tiled with tiny squares then covers every pixel to 1 within 2 % (the `folding_keeps_full_cover`
/// test). Spill below the horizon is dropped, as for the pixels below the horizon.
fn fold_table(t: &RasterTables) -> Vec<(u32, u32)> {
    let res = t.res as i64;
    let ps = 2.0 / res as f64;
    let mut out = Vec::new();
    for face in 0..=SIDE_FACES {
        let row0 = if face == 0 { 0 } else { t.side_row0 as i64 };
        for j in row0 - B..res + B {
            for i in -B..res + B {
                if i >= 0 && i < res && j >= row0 && j < res {
                    continue;
                }
                let u = -1.0 + (i as f64 + 0.5) * ps;
                let v = -1.0 + (j as f64 + 0.5) * ps;
                let [x, y, z] = face_dir(face, u, v);
                // The face of the largest component, and (u', v') on it.
                let (ax, ay) = (x.abs(), y.abs());
                let (f2, m, a, b) = if z >= ax && z >= ay {
                    (0, z, x, y)
                } else if ax >= ay {
                    (if x > 0.0 { 1 } else { 2 }, ax, y, z)
                } else {
                    (if y > 0.0 { 3 } else { 4 }, ay, x, z)
                };
                if f2 == face || z < 0.0 {
                    continue;
                }
                let r0 = if f2 == 0 { 0 } else { t.side_row0 as i64 };
                let i2 = (((a / m + 1.0) / ps).floor() as i64).clamp(0, res - 1);
                let j2 = (((b / m + 1.0) / ps).floor() as i64).clamp(r0, res - 1);
                out.push((t.index(face, i, j) as u32, t.index(f2, i2, j2) as u32));
            }
        }
    }
    out
}

/// `⌊v⌋` for `v > −4096` without a libm call.
#[inline(always)]
fn floor(v: f32) -> i32 {
    (v + 4096.0) as i32 - 4096
}

/// The integral from −∞ to `u` of the unit tent `max(0, 1 − |u|)` (branch-free).
#[inline(always)]
fn tent_cdf(u: f32) -> f32 {
    let v = u.clamp(-1.0, 1.0);
    let a = 1.0 - v.abs();
    0.5 + (0.5 - 0.5 * a * a).copysign(v)
}

/// `[T(p + ½), T(p − ½), T(p − 3⁄2)]` with `T` = [`tent_cdf`], for `p ∈ (−½, 3⁄2)`: the tent's
/// integral up to an endpoint at `p` (relative to a pixel's left edge) for that pixel and its two
/// neighbours. Only two of the three are fractional, both quadratics of `frac(p + ½)`.
#[inline(always)]
fn tent_cdf3(p: f32) -> [f32; 3] {
    let t = p + 0.5;
    let hi = t >= 1.0;
    let f = if hi { t - 1.0 } else { t };
    let g = 1.0 - f;
    let a = 1.0 - 0.5 * g * g;
    let b = 0.5 * f * f;
    if hi {
        [1.0, a, b]
    } else {
        [a, b, 0.0]
    }
}

/// How a contribution's coverage `a` of a pixel is written (monomorphised into the splats).
pub(crate) trait PixelOp: Copy {
    /// Whether a small square at a face edge leaves its spill in the face's border, folded onto
    /// the neighbouring face at resolve, instead of being rasterised again on that face. The
    /// front-to-back compositing of `sortbleeding` needs the contributions in order, so it
    /// rasterises again.
    const FOLD: bool = true;
    /// Pixel `i` gets coverage `a`; returns the coverage added.
    fn add(self, cov: &mut [f32], col: &mut [Vec3], i: usize, a: f32) -> f32;
    /// Pixels `base..base + w.len()` get coverage `scale·w[k]`, and mass `k` a unit of
    /// coverage added.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn add_row(
        self,
        cov: &mut [f32],
        mass: &mut [f32],
        col: &mut [Vec3],
        base: usize,
        w: &[f32],
        scale: f32,
        k: f32,
    ) {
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
    #[inline(always)]
    fn add(self, cov: &mut [f32], _col: &mut [Vec3], i: usize, a: f32) -> f32 {
        cov[i] += a;
        a
    }

    #[inline(always)]
    fn add_row(
        self,
        cov: &mut [f32],
        mass: &mut [f32],
        _col: &mut [Vec3],
        base: usize,
        w: &[f32],
        scale: f32,
        k: f32,
    ) {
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

/// A per-thread coverage (and colour) buffer over shared [`RasterTables`].
#[derive(Debug, Clone)]
pub struct Raster {
    tables: Arc<RasterTables>,
    cov: Vec<f32>,
    /// The cosine-weighted solid angle `Σ share·Ω·max(0, cos θ)/π` of the contributions in
    /// each pixel, each at its own direction (see [`Raster::resolve`]).
    mass: Vec<f32>,
    /// Colour of each pixel (colour bleeding; cleared by [`Raster::clear_color`]).
    col: Vec<Vec3>,
    span: Vec<f32>,
    /// Whether the borders may hold spill to fold ([`PixelOp::FOLD`] splats since the clear).
    spill: bool,
    env: EnvCache,
}

impl Raster {
    /// A cleared raster of resolution `res`.
    pub fn new(res: usize) -> Raster {
        let tables = RasterTables::shared(res);
        let n = tables.pixels();
        let span = vec![0.0; tables.res + 2];
        Raster {
            tables,
            cov: vec![0.0; n],
            mass: vec![0.0; n],
            col: vec![Vec3::ZERO; n],
            span,
            spill: false,
            env: EnvCache::default(),
        }
    }

    /// The tables.
    pub fn tables(&self) -> &RasterTables {
        &self.tables
    }

    /// The coverage and mass buffers and the flag saying the borders may hold spill to fold (for
    /// writers that compute their pixels first).
    #[inline(always)]
    pub(crate) fn coverage_mut(&mut self) -> (&mut [f32], &mut [f32], &mut bool) {
        (&mut self.cov, &mut self.mass, &mut self.spill)
    }

    /// The coverage of each pixel (unclamped), in the layout of the tables (faces with a
    /// one-pixel border of weight 0).
    pub fn coverage(&self) -> &[f32] {
        &self.cov
    }

    /// Clears the coverage.
    #[inline]
    pub fn clear(&mut self) {
        self.cov.fill(0.0);
        self.mass.fill(0.0);
        self.spill = false;
    }

    /// Clears the colours (the coverage is cleared by [`Raster::clear`]).
    #[inline]
    pub fn clear_color(&mut self) {
        self.col.fill(Vec3::ZERO);
    }

    /// The colour of each pixel, in the layout of [`Raster::coverage`].
    pub fn colors(&self) -> &[Vec3] {
        &self.col
    }

    /// Adds `weight` to every pixel's coverage (an occluder over the whole hemisphere).
    #[inline]
    pub fn fill(&mut self, weight: f32) {
        self.fill_op(Coverage, weight);
    }

    #[inline]
    pub(crate) fn fill_op<P: PixelOp>(&mut self, op: P, weight: f32) {
        // The real pixels only: the borders hold spill to fold.
        for (i, w) in self.tables.weight.iter().enumerate() {
            if *w > 0.0 {
                let a = op.add(&mut self.cov, &mut self.col, i, weight);
                self.mass[i] += a * w;
            }
        }
    }

    /// Moves the coverage (and mass and colour) that the tent filter of squares inside a face spilled
    /// into its border onto the neighbouring faces' pixels holding the same directions
    /// ([`fold_table`]), and clears the borders (so a second call does nothing).
    pub(crate) fn fold_borders(&mut self) {
        if !self.spill {
            return;
        }
        self.spill = false;
        let fold = &self.tables.fold;
        for &(b, t) in fold {
            let (b, t) = (b as usize, t as usize);
            let c = self.cov[b];
            if c != 0.0 {
                self.cov[t] += c;
                let m = self.mass[b];
                self.mass[t] += m;
                let k = self.col[b];
                self.col[t] += k;
            }
        }
        for &(b, _) in fold {
            self.cov[b as usize] = 0.0;
            self.mass[b as usize] = 0.0;
            self.col[b as usize] = Vec3::ZERO;
        }
        // The mass the filter spilled below the horizon belongs to the bottom row (the
        // coverage there is dropped: what lies below the horizon does not occlude).
        for &(b, t) in &self.tables.horizon {
            let (b, t) = (b as usize, t as usize);
            self.mass[t] += self.mass[b];
            self.mass[b] = 0.0;
        }
    }

    /// Adds an occluder of solid angle `omega` in the unit direction `d` (receiver frame) as a
    /// square of equal solid angle, with coverage scaled by `weight` (the falloff).
    #[inline]
    pub fn splat(&mut self, d: Vec3, omega: f32, weight: f32) {
        self.splat_op(Coverage, d, omega, weight);
    }

    /// [`Raster::splat`] writing through `op`.
    #[inline]
    pub(crate) fn splat_op<P: PixelOp>(&mut self, op: P, d: Vec3, omega: f32, weight: f32) {
        let (ax, ay) = (d.x.abs(), d.y.abs());
        let mx = ax.max(ay);
        // Components along each face's axis: top, ±x, ±y (the bottom face does not exist).
        let fx = if d.x >= 0.0 { 1 } else { 2 };
        let fy = if d.y >= 0.0 { 3 } else { 4 };
        let (primary, m) = if d.z >= mx {
            (0, d.z)
        } else if ax >= ay {
            (fx, ax)
        } else {
            (fy, ay)
        };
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
    /// along that face's axis) on the other faces with a positive component.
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
        let fx = if d.x >= 0.0 { 1 } else { 2 };
        let fy = if d.y >= 0.0 { 3 } else { 4 };
        let lim = 0.2 * m;
        if primary != 0 && d.z > lim {
            self.face(op, 0, d, d.z, omega, weight);
        }
        if primary != fx && ax > lim {
            self.face(op, fx, d, ax, omega, weight);
        }
        if primary != fy && ay > lim {
            self.face(op, fy, d, ay, omega, weight);
        }
    }

    /// Rasterises the square on `face` (`m`: `d`'s component along the face axis), filtered by
    /// a tent of one pixel's half-width; returns whether it (with the filter) reaches beyond the
    /// face.
    #[inline(always)]
    fn face<P: PixelOp>(&mut self, op: P, face: usize, d: Vec3, m: f32, omega: f32, weight: f32) -> bool {
        let Raster {
            tables,
            cov,
            mass,
            col,
            span,
            ..
        } = self;
        let t = &**tables;
        // The mass of a unit of coverage: a pixel's face area ps² subtends ps²·m³ sr.
        let k = d.z.max(0.0) * m * m * m * t.mass_unit;
        // 1/m and √(Ω·m) are independent (√(Ω/m³) = √(Ω·m)/m²), so they overlap.
        let inv = 1.0 / m;
        let root = (omega * m).sqrt();
        let (a, b) = match face {
            0 => (d.x, d.y),
            1 | 2 => (d.y, d.z),
            _ => (d.x, d.z),
        };
        let half_res = 0.5 * t.res as f32;
        let x = (a * inv + 1.0) * half_res;
        let y = (b * inv + 1.0) * half_res;
        // Side s = √(Ω/m³) in face units; half of it in pixels.
        let h = 0.5 * root * (inv * inv) * half_res;
        let res = t.res as f32;
        let row0 = if face == 0 { 0 } else { t.side_row0 };
        let r = h + 1.0;
        let crossed = x - r < 0.0 || x + r > res || y + r > res || (face == 0 && y - r < 0.0);
        let n = t.res as i32;
        let off = t.face_offset(face);
        let stride = t.stride();
        let (ic, jc) = (floor(x), floor(y));
        // With folding, only a square inside the face may leave its filter's spill in the border.
        let inside = !P::FOLD || x - h >= 0.0 && x + h <= res && y + h <= res && (face != 0 || y - h >= 0.0);
        if h < 0.5 && inside && ic >= 0 && ic < n && jc >= row0 as i32 && jc < n {
            // The common case: a 3×3 block around the centre pixel, borders absorbing overflow.
            // Separable weights from the closed-form tent integral at the two ends of each axis.
            let (fx, fy) = (x - ic as f32, y - jc as f32);
            let (xh, xl) = (tent_cdf3(fx + h), tent_cdf3(fx - h));
            let (yh, yl) = (tent_cdf3(fy + h), tent_cdf3(fy - h));
            let mut wx = [0.0f32; 3];
            let mut wy = [0.0f32; 3];
            for k in 0..3 {
                wx[k] = weight * (xh[k] - xl[k]);
                wy[k] = yh[k] - yl[k];
            }
            let base = off + (jc as usize + BORDER - 1 - row0) * stride + ic as usize + BORDER - 1;
            for (ky, wy) in wy.iter().enumerate() {
                op.add_row(cov, mass, col, base + ky * stride, &wx, *wy, k);
            }
            return crossed && !P::FOLD;
        }
        let ix0 = (floor(x - r - 0.5) + 1).max(0);
        let ix1 = (floor(x + r - 0.5) + 1).min(n);
        let iy0 = (floor(y - r - 0.5) + 1).max(row0 as i32);
        let iy1 = (floor(y + r - 0.5) + 1).min(n);
        if ix0 >= ix1 || iy0 >= iy1 {
            return crossed;
        }
        let w = (ix1 - ix0) as usize;
        for (k, ix) in (ix0..ix1).enumerate() {
            let c = ix as f32 + 0.5;
            span[k] = weight * (tent_cdf(x + h - c) - tent_cdf(x - h - c));
        }
        for iy in iy0..iy1 {
            let c = iy as f32 + 0.5;
            let oy = tent_cdf(y + h - c) - tent_cdf(y - h - c);
            let base = off + (iy as usize + BORDER - row0) * stride + ix0 as usize + BORDER;
            op.add_row(cov, mass, col, base, &span[..w], oy, k);
        }
        crossed
    }

    /// Rasterises a near disk exactly: centre `c` relative to the receiver and unit normal `m`,
    /// both in the receiver frame, radius `r`, coverage scaled by `weight`.
    pub fn disk_exact(&mut self, c: Vec3, m: Vec3, r: f32, weight: f32) {
        self.disk_exact_op(Coverage, c, m, r, weight);
    }

    /// [`Raster::disk_exact`] writing through `op`.
    pub(crate) fn disk_exact_op<P: PixelOp>(&mut self, op: P, c: Vec3, m: Vec3, r: f32, weight: f32) {
        let Raster {
            tables,
            cov: covb,
            mass,
            col,
            ..
        } = self;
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
        let mut pixel = |i: usize| {
            let u = Vec3::new(dx[i], dy[i], dz[i]);
            if t.weight[i] == 0.0 || u.dot(dir) < cos_lim {
                return;
            }
            let den = m.dot(u);
            let th = num / den;
            if th.is_nan() || th <= min_t {
                return;
            }
            let dist = (u * th - c).length();
            let foot = (th * t.width[i] / den.abs()).min(r);
            let cov = (0.5 + (r - dist) / foot).clamp(0.0, 1.0);
            let a = op.add(covb, col, i, weight * cov);
            mass[i] += a * t.weight[i];
        };
        if cos_lim <= 0.0 {
            // A cone as wide as the hemisphere: every pixel.
            (0..t.pixels()).for_each(pixel);
            return;
        }
        // The pixels whose centres can lie in the cone of half-angle θ (cos θ = cos_lim) around
        // `dir`: each component w_k of a unit direction in the cone lies in
        // [cos(φ_k + θ), cos(max(0, φ_k − θ))] with cos φ_k = dir_k; a face's (u, v) are ratios of
        // components, bounded by interval arithmetic (the face axis component is at least
        // 1/√3 on its face), widened by a pixel against rounding.
        let sin_lim = (1.0 - cos_lim * cos_lim).max(0.0).sqrt();
        let range = |a: f32| -> (f32, f32) {
            let s = (1.0 - a * a).max(0.0).sqrt() * sin_lim;
            let hi = if a >= cos_lim { 1.0 } else { a * cos_lim + s };
            let lo = if a <= -cos_lim { -1.0 } else { a * cos_lim - s };
            (lo, hi)
        };
        let (rx, ry, rz) = (range(dir.x), range(dir.y), range(dir.z));
        let neg = |(lo, hi): (f32, f32)| (-hi, -lo);
        let res = t.res as i32;
        let ps = 2.0 / t.res as f32;
        let stride = t.stride();
        // Pixel index range [i0, i1) of centres −1 + (i + ½)·ps within [lo, hi], widened by one.
        let span = |(lo, hi): (f32, f32), first: i32| -> (i32, i32) {
            let i0 = floor((lo.max(-1.5) + 1.0) / ps - 0.5);
            let i1 = floor((hi.min(1.5) + 1.0) / ps - 0.5) + 2;
            (i0.max(first), i1.min(res))
        };
        let ratio = |(alo, ahi): (f32, f32), (flo, fhi): (f32, f32)| -> (f32, f32) {
            let flo = flo.max(0.57);
            let lo = alo / if alo < 0.0 { flo } else { fhi };
            let hi = ahi / if ahi > 0.0 { flo } else { fhi };
            (lo, hi)
        };
        for face in 0..=SIDE_FACES {
            let (f, a, b) = match face {
                0 => (rz, rx, ry),
                1 => (rx, ry, rz),
                2 => (neg(rx), ry, rz),
                3 => (ry, rx, rz),
                _ => (neg(ry), rx, rz),
            };
            if f.1 <= 0.0 {
                continue;
            }
            let row0 = if face == 0 { 0 } else { t.side_row0 };
            let (i0, i1) = span(ratio(a, f), 0);
            let (j0, j1) = span(ratio(b, f), row0 as i32);
            let off = t.face_offset(face);
            for j in j0..j1 {
                let base = off + (j as usize + BORDER - row0) * stride + BORDER;
                for i in i0..i1 {
                    pixel(base + i as usize);
                }
            }
        }
    }

    /// Whether real pixel `i` counts as fully covered: its coverage is at least 1, or it and
    /// its four neighbours on its face are at least [`FULL_COVERAGE`] (border pixels do not
    /// count against it).
    #[inline(always)]
    fn full(&self, i: usize) -> bool {
        let c = self.cov[i];
        if c >= 1.0 {
            return true;
        }
        if c < FULL_COVERAGE {
            return false;
        }
        let st = self.tables.stride();
        let w = &self.tables.weight;
        [i - 1, i + 1, i - st, i + st]
            .into_iter()
            .all(|j| w[j] <= 0.0 || self.cov[j] >= FULL_COVERAGE)
    }

    /// The occluded cosine-weighted solid angle of real pixel `i` (weight `w`): `w` when
    /// [full](Raster::full), else the mass of its contributions.
    #[inline(always)]
    fn occluded(&self, i: usize, w: f32) -> f32 {
        if self.full(i) {
            w
        } else {
            self.mass[i]
        }
    }

    /// `(occlusion, Σ (1 − o)·∫ cos ω dω / π)`: the occlusion `Σ_pixels` of the full pixels'
    /// weights and the other pixels' masses, and the unnormalised mean unoccluded direction
    /// (receiver frame), each pixel occluded by the share `o = min(1, occluded/weight)`.
    #[inline]
    pub fn resolve(&mut self, envdir: bool) -> (f32, Vec3) {
        self.fold_borders();
        let t = &*self.tables;
        let mut occ = 0.0f32;
        let mut e = Vec3::ZERO;
        let [wx, wy, wz] = &t.wdir;
        for (i, &w) in t.weight.iter().enumerate() {
            if w <= 0.0 {
                continue;
            }
            let o = self.occluded(i, w);
            occ += o;
            if envdir {
                let f = 1.0 - (o / w).min(1.0);
                e += f * Vec3::new(wx[i], wy[i], wz[i]);
            }
        }
        (occ.min(1.0), e)
    }

    /// The irradiance of the colour buffer, `Σ_pixels colour·∫ cos dω/π`, each pixel's colour
    /// divided by its coverage where that exceeds 1 (`sortbleeding 0`; with front-to-back
    /// compositing the coverage never does).
    #[inline]
    pub fn resolve_color(&mut self) -> Vec3 {
        self.fold_borders();
        let t = &*self.tables;
        let mut irr = Vec3::ZERO;
        for ((c, cov), w) in self.col.iter().zip(&self.cov).zip(&t.weight) {
            irr += *c * (w / cov.max(1.0));
        }
        irr
    }

    /// The environment illumination through the uncovered part of each pixel:
    /// `E_cos(n)·Σ_i (1 − min(1, cov_i))·E_i·w_i / Σ_i E_i·w_i` per channel, with `E_i` the map
    /// looked up in pixel `i`'s world-space centre direction pre-filtered to its solid angle,
    /// `w_i = ∫_pixel cos dω/π`, and `E_cos(n)` the map's exact cosine convolution
    /// ([`EnvironmentMap::irradiance`]); `(t, b, n)` is the receiver frame. The pixel lookups
    /// give the share of the light that is not occluded, the convolution the total: this is
    /// `Σ (1 − min(1, cov))·E·w` but exact with nothing occluded (432 point lookups of a map of
    /// small bright lights err by ±5 %) and 0 with everything occluded.
    pub fn resolve_env(&mut self, t_axis: Vec3, b_axis: Vec3, n: Vec3, env: &EnvironmentMap) -> Vec3 {
        self.fold_borders();
        let t = &*self.tables;
        let cache = &mut self.env;
        if cache.map != env.id() {
            // The pyramid level of each pixel depends on its solid angle only.
            cache.map = env.id();
            cache.frame = None;
            cache.level.clear();
            cache.level.extend(t.width.iter().map(|w| env.level(w * w)));
            cache.e.resize(t.pixels(), Vec3::ZERO);
        }
        // Receivers of a flat surface share their frame, hence every pixel's lookup.
        if cache.frame != Some([t_axis, b_axis, n]) {
            let [dx, dy, dz] = &t.dir;
            let mut total = Vec3::ZERO;
            for i in 0..t.pixels() {
                let w = t.weight[i];
                if w <= 0.0 {
                    continue;
                }
                let d = dx[i] * t_axis + dy[i] * b_axis + dz[i] * n;
                let uv = EnvironmentMap::direction_to_uv_fast(d);
                let e = w * env.lookup_level(uv, cache.level[i]);
                cache.e[i] = e;
                total += e;
            }
            cache.total = total;
            cache.frame = Some([t_axis, b_axis, n]);
        }
        let total = cache.total;
        let mut free = Vec3::ZERO;
        for (i, &w) in t.weight.iter().enumerate() {
            if w > 0.0 {
                let o = (self.occluded(i, w) / w).min(1.0);
                free += (1.0 - o) * self.env.e[i];
            }
        }
        let share = Vec3::select(total.cmpgt(Vec3::ZERO), free / total, Vec3::ZERO);
        env.irradiance(n) * share
    }
}

/// Per-raster cache of the environment lookups of [`Raster::resolve_env`].
#[derive(Debug, Clone, Default)]
struct EnvCache {
    /// [`EnvironmentMap::id`] of the map of `level` (0: none).
    map: u64,
    /// The pyramid level of each pixel.
    level: Vec<(u32, f32)>,
    /// The receiver frame of `e` and `total`.
    frame: Option<[Vec3; 3]>,
    /// `w_i·E_i` per pixel (0 on the borders).
    e: Vec<Vec3>,
    total: Vec3,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tables_integrate_the_hemisphere() {
        // Σ w = 1 by normalisation; the raw integrals must be close: Σ dω over the hemicube is
        // 2π and Σ w·ω = (2/3)·n (the cosine-weighted mean direction of the hemisphere).
        for res in [4, 12, 13] {
            let t = RasterTables::new(res);
            let s: f32 = t.weight.iter().sum();
            assert!((s - 1.0).abs() < 1e-5);
            let wz: f32 = t.wdir[2].iter().sum();
            assert!((wz - 2.0 / 3.0).abs() < 2e-3, "{wz}");
            let wx: f32 = t.wdir[0].iter().sum();
            assert!(wx.abs() < 1e-5);
            let sa: f32 = t.width.iter().map(|w| w * w).sum();
            let full = if res % 2 == 0 {
                2.0 * std::f32::consts::PI
            } else {
                sa
            };
            assert!((sa - full).abs() < 1e-3, "{sa}");
        }
    }

    #[test]
    fn a_square_keeps_its_mass() {
        // A small occluder anywhere above the horizon adds coverage Ω/dω_pixel in total
        // (approximately: Σ cov·dω ≈ Ω).
        let mut r = Raster::new(12);
        for d in [
            Vec3::Z,
            Vec3::new(0.3, 0.2, 0.9),
            Vec3::new(0.7, 0.69, 0.3),
            Vec3::new(0.98, 0.0, 0.2),
        ] {
            r.clear();
            let d = d.normalize();
            r.splat(d, 0.01, 1.0);
            let t = r.tables();
            let m: f32 = r.coverage().iter().zip(&t.width).map(|(c, w)| c * w * w).sum();
            assert!((m - 0.01).abs() < 0.0015, "{d}: {m}");
        }
    }

    #[test]
    fn squares_count_their_own_cosine() {
        // An occluder of small solid angle Ω at elevation α adds Ω·sin α/π, near the horizon
        // too (the bottom row's weight is its mean cosine: at resolution 8 one at 1° used to
        // count 7 times too much), and at the face centres.
        for res in [8, 12] {
            let mut r = Raster::new(res);
            for deg in [1.0f32, 3.0, 10.0, 30.0, 44.0, 60.0, 89.0] {
                for az in [0.1f32, 0.7, 2.0] {
                    let a = deg.to_radians();
                    let d = Vec3::new(a.cos() * az.cos(), a.cos() * az.sin(), a.sin());
                    r.clear();
                    r.splat(d, 1e-3, 1.0);
                    let (o, _) = r.resolve(false);
                    let exact = 1e-3 * a.sin() / std::f32::consts::PI;
                    assert!(
                        (o / exact - 1.0).abs() < 0.03,
                        "res {res}, {deg}°: {o} against {exact}"
                    );
                }
            }
        }
    }

    #[test]
    fn covered_troughs_count_whole() {
        // Coverage 0.85 everywhere (a surface whose squares leave troughs): every pixel and its
        // neighbours are at least FULL_COVERAGE, so occ = Σ w = 1.
        let mut r = Raster::new(8);
        r.fill(0.85);
        assert!((r.resolve(false).0 - 1.0).abs() < 1e-5);
        // A pixel at 0.85 beside an empty one is on a silhouette: it counts its mass.
        r.clear();
        let t = r.tables.clone();
        let i = t.index(0, 3, 3);
        for j in [i, i - 1, i - t.stride(), i + t.stride()] {
            r.cov[j] = 0.85;
            r.mass[j] = 0.85 * t.weight[j];
        }
        let (o, _) = r.resolve(false);
        let w: f32 = [i, i - 1, i - t.stride(), i + t.stride()]
            .iter()
            .map(|&j| t.weight[j])
            .sum();
        assert!((o - 0.85 * w).abs() < 1e-6, "{o} against {}", 0.85 * w);
        // With its fourth neighbour covered too, the pixel is full.
        r.cov[i + 1] = 0.9;
        r.mass[i + 1] = 0.9 * t.weight[i + 1];
        let (o, _) = r.resolve(false);
        let expect = 0.85 * (w - t.weight[i]) + t.weight[i] + 0.9 * t.weight[i + 1];
        assert!((o - expect).abs() < 1e-6, "{o} against {expect}");
    }

    #[test]
    fn full_cover_gives_one() {
        // A disk of radius 100 at height 1 covers the whole raster but the horizon band:
        // occ = r²/(r² + h²) = 1 − 1e-4.
        let mut r = Raster::new(12);
        r.disk_exact(Vec3::Z, -Vec3::Z, 100.0, 1.0);
        let (o, _) = r.resolve(false);
        assert!((o - 1.0).abs() < 0.01, "{o}");
        // An on-axis disk of radius 1 at height 1: occ = 1/2.
        r.clear();
        r.disk_exact(Vec3::Z, -Vec3::Z, 1.0, 1.0);
        let (o, e) = r.resolve(true);
        assert!((o - 0.5).abs() < 0.01, "{o}");
        assert!(e.x.abs() < 1e-4 && e.y.abs() < 1e-4);
    }
}
