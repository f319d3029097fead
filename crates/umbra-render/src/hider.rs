//! The hider (RI spec 3.2 §4.1.2 `PixelSamples`; Cook, Carpenter and Catmull 1987):
//! stratified jittered samples and micropolygons rasterised into them with a z-buffer, region
//! by region (a bucket and the grids that overlap it, [`crate::buckets`]); the samples are
//! filtered into pixels by [`crate::pixel_filter`].
//!
//! - **Samples.** `nx × ny` strata per pixel (`PixelSamples`, rounded, at least 1), one sample
//!   jittered in each by a hash of the pixel and stratum (no global random state, so the image
//!   does not depend on the thread count). Samples are also taken in a margin of pixels around
//!   the image as wide as the filter's radius, so the edge pixels are filtered like the others.
//! - **Visibility.** Each micropolygon (a quad of four projected grid vertices) is split into
//!   two triangles; every sample inside one (edge functions, bounding box in raster space) gets
//!   the depth interpolated linearly in raster space (exact enough for micropolygons of about a
//!   pixel); the nearest opaque hit within `Clipping` near/far wins, ties going to the first in
//!   primitive order. A sample records the grid, the triangle and its barycentric weights, so
//!   shading happens after visibility and only for the grids some sample sees.
//! - **Translucency** (RI spec 3.2 §4.1.2 and the compositing of Porter and Duff 1984, "over").
//!   Grids whose opacity may be below 1 (`Opacity` or an `Os` variable below 1) do not hide
//!   what is behind them: every hit of such a grid in front of the sample's nearest opaque hit
//!   is kept as a layer, the layers of a sample sorted front to back (ties in primitive order),
//!   for [`crate::beauty`] to composite after shading.

use std::ops::Range;

use glam::Vec3;

use crate::hash::hash_unit;
use crate::scene::Clipping;

/// What the nearest surface at a sample is.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hit {
    /// Camera-space depth (`f32::INFINITY` for none).
    pub z: f32,
    /// Index of the grid.
    pub grid: u32,
    /// Micropolygon index `j·nu + i` times 2, plus 1 for the second triangle.
    pub tri: u32,
    /// Barycentric weights of the triangle's second and third vertices.
    pub b: [f32; 2],
}

impl Hit {
    /// No surface.
    pub const NONE: Hit = Hit {
        z: f32::INFINITY,
        grid: u32::MAX,
        tri: 0,
        b: [0.0; 2],
    };

    /// Whether a surface was hit.
    pub fn is_hit(&self) -> bool {
        self.grid != u32::MAX
    }
}

/// A grid projected to raster space: vertices `(x, y, camera z)`, NaN when in front of the
/// near plane; micropolygons that are back-facing (with `Sides 1`) are marked culled.
#[derive(Clone, Debug, Default)]
pub struct RasterGrid {
    /// Micropolygons along u.
    pub nu: usize,
    /// Micropolygons along v.
    pub nv: usize,
    /// Projected vertices.
    pub verts: Vec<Vec3>,
    /// Culled micropolygons (empty: none).
    pub culled: Vec<bool>,
    /// Raster bound (xmin, ymin, xmax, ymax).
    pub bound: [f32; 4],
    /// Raster bound of each block of [`BLOCK`] micropolygons (in index order, the last one
    /// shorter): of the valid vertices of its micropolygons that are not culled.
    pub blocks: Vec<[f32; 4]>,
    /// Whether the grid may be less than opaque somewhere (its hits do not hide others).
    pub translucent: bool,
}

/// Micropolygons (consecutive in index order) per block that buckets are binned by: a bucket
/// rasterises only the blocks whose bound meets it, in index order, so that its samples see the
/// triangles in the order the whole grid would give them.
pub const BLOCK: usize = 16;

/// An empty raster bound.
const EMPTY: [f32; 4] = [f32::INFINITY, f32::INFINITY, f32::NEG_INFINITY, f32::NEG_INFINITY];

impl RasterGrid {
    /// Computes the bound and the blocks' bounds from the vertices (empty when none is valid).
    pub fn compute_bound(&mut self) {
        let grow = |b: [f32; 4], v: &Vec3| [b[0].min(v.x), b[1].min(v.y), b[2].max(v.x), b[3].max(v.y)];
        self.bound = self.verts.iter().filter(|v| v.z.is_finite()).fold(EMPTY, grow);
        let n = self.nu * self.nv;
        let w = self.nu + 1;
        self.blocks = (0..n.div_ceil(BLOCK))
            .map(|k| {
                let mut b = EMPTY;
                for mp in k * BLOCK..((k + 1) * BLOCK).min(n) {
                    if self.culled.get(mp).copied().unwrap_or(false) {
                        continue;
                    }
                    let (i, j) = (mp % self.nu, mp / self.nu);
                    for v in [j * w + i, j * w + i + 1, (j + 1) * w + i, (j + 1) * w + i + 1] {
                        if let Some(v) = self.verts.get(v).filter(|v| v.z.is_finite()) {
                            b = grow(b, v);
                        }
                    }
                }
                b
            })
            .collect();
    }

    /// The three vertex indices of triangle `tri` (see [`Hit::tri`]).
    pub fn tri_vertices(&self, tri: u32) -> [usize; 3] {
        tri_vertices(self.nu, tri)
    }
}

/// The three vertex indices of triangle `tri` of a grid `nu` wide.
pub fn tri_vertices(nu: usize, tri: u32) -> [usize; 3] {
    let mp = (tri / 2) as usize;
    let (i, j) = (mp % nu.max(1), mp / nu.max(1));
    let w = nu + 1;
    let c = |a: usize, b: usize| (j + b) * w + i + a;
    if tri.is_multiple_of(2) {
        [c(0, 0), c(1, 0), c(1, 1)]
    } else {
        [c(0, 0), c(1, 1), c(0, 1)]
    }
}

/// The sampling layout of a frame.
#[derive(Clone, Copy, Debug)]
pub struct SampleLayout {
    /// Image size.
    pub xres: usize,
    /// Image size.
    pub yres: usize,
    /// Margin in pixels.
    pub margin: usize,
    /// Strata along x.
    pub nx: usize,
    /// Strata along y.
    pub ny: usize,
}

impl SampleLayout {
    /// Samples per pixel.
    pub fn spp(&self) -> usize {
        self.nx * self.ny
    }

    /// Width of the sampled area in pixels.
    pub fn width(&self) -> usize {
        self.xres + 2 * self.margin
    }

    /// Height of the sampled area in pixels.
    pub fn height(&self) -> usize {
        self.yres + 2 * self.margin
    }

    /// Raster position of sample `s` of sampled pixel (px, py) (margin-relative indices).
    pub fn position(&self, px: usize, py: usize, s: usize) -> (f32, f32) {
        let (si, sj) = (s % self.nx, s / self.nx);
        let seed = (py as u32).wrapping_mul(0x0001_0001) ^ px as u32;
        let jx = hash_unit(seed, s as u32, 1);
        let jy = hash_unit(seed, s as u32, 2);
        let x = px as f32 - self.margin as f32 + (si as f32 + jx) / self.nx as f32;
        let y = py as f32 - self.margin as f32 + (sj as f32 + jy) / self.ny as f32;
        (x, y)
    }
}

/// What the samples see: the nearest opaque hit of each sample and the translucent hits in
/// front of it.
#[derive(Clone, Debug, Default)]
pub struct Hits {
    /// The nearest opaque hit per sample ([`Hit::NONE`] for none), `width·height·spp` of them,
    /// row after row of sampled pixels, samples of a pixel together.
    pub opaque: Vec<Hit>,
    /// Translucent hits in front of their sample's opaque one: `(sample, hit)`, sorted by
    /// sample, then front to back.
    pub layers: Vec<(usize, Hit)>,
}

impl Hits {
    /// The layers of samples `range` (a slice of [`Hits::layers`]).
    pub fn layers_of(&self, range: std::ops::Range<usize>) -> &[(usize, Hit)] {
        let a = self.layers.partition_point(|(s, _)| *s < range.start);
        let b = self.layers.partition_point(|(s, _)| *s < range.end);
        &self.layers[a..b]
    }

    /// Every hit, opaque and translucent.
    pub fn all(&self) -> impl Iterator<Item = &Hit> {
        self.opaque
            .iter()
            .chain(self.layers.iter().map(|(_, h)| h))
            .filter(|h| h.is_hit())
    }
}

/// A rectangle of sampled pixels (margin-relative indices, see [`SampleLayout::position`]):
/// columns `x`, rows `y`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Region {
    /// Columns.
    pub x: Range<usize>,
    /// Rows.
    pub y: Range<usize>,
}

impl Region {
    /// Sampled pixels in the region.
    pub fn pixels(&self) -> usize {
        self.x.len() * self.y.len()
    }
}

/// A block of a grid's micropolygons: grid index, block index ([`BLOCK`]).
pub type BlockRef = (u32, u32);

/// Finds what the samples of `region` see ([`Hits`], in the region's row order, sample indices
/// counted from its first) among the blocks of micropolygons `list` names (in increasing order
/// of grid, then block, so that ties go to the first in primitive order). `clip` is the
/// camera-z range seen. A sample's hits depend only on the sample and the triangles that can
/// reach it, taken in the same order, so hiding a frame region by region, with the blocks that
/// meet each region, gives the same hits as hiding it at once.
pub fn hide_region(
    layout: &SampleLayout,
    grids: &[RasterGrid],
    list: &[BlockRef],
    region: &Region,
    clip: Clipping,
) -> Hits {
    let spp = layout.spp();
    let w = region.x.len();
    let mut out = vec![Hit::NONE; region.pixels() * spp];
    let pos: Vec<(f32, f32)> = (0..region.pixels() * spp)
        .map(|k| {
            let (pix, s) = (k / spp, k % spp);
            layout.position(region.x.start + pix % w, region.y.start + pix / w, s)
        })
        .collect();
    let mut layers = Vec::new();
    let mut hider = RegionHider {
        region,
        pos: &pos,
        out: &mut out,
        layers: &mut layers,
    };
    for &(gi, block) in list {
        if let Some(g) = grids.get(gi as usize) {
            let first = block as usize * BLOCK;
            let mps = first..(first + BLOCK).min(g.nu * g.nv);
            hider.raster_block(gi, g, mps, layout, &clip);
        }
    }
    layers.retain(|(s, h)| h.z < out[*s].z);
    layers.sort_by(|(s, a), (t, b)| s.cmp(t).then(a.z.total_cmp(&b.z)).then(a.grid.cmp(&b.grid)));
    Hits { opaque: out, layers }
}

/// A region of sampled pixels being hidden: the raster position of each of its samples, the
/// opaque hits found so far and the translucent ones (region-relative sample index, hit).
struct RegionHider<'a> {
    region: &'a Region,
    pos: &'a [(f32, f32)],
    out: &'a mut [Hit],
    layers: &'a mut Vec<(usize, Hit)>,
}

impl RegionHider<'_> {
    /// Rasterises the triangles of micropolygons `mps` of grid `gi` into the region.
    fn raster_block(
        &mut self,
        gi: u32,
        g: &RasterGrid,
        mps: Range<usize>,
        layout: &SampleLayout,
        clip: &Clipping,
    ) {
        let (x0, y0, pos) = (self.region.x.start, self.region.y.start, self.pos);
        let (x1, y1) = (self.region.x.end, self.region.y.end);
        let (w, spp) = (x1 - x0, layout.spp());
        let m = layout.margin as f32;
        for mp in mps {
            if g.culled.get(mp).copied().unwrap_or(false) {
                continue;
            }
            for half in 0..2u32 {
                let tri = mp as u32 * 2 + half;
                let [a, b, c] = g
                    .tri_vertices(tri)
                    .map(|i| g.verts.get(i).copied().unwrap_or(Vec3::NAN));
                if !(a.z.is_finite() && b.z.is_finite() && c.z.is_finite()) {
                    continue;
                }
                let area = (b.x - a.x) * (c.y - a.y) - (c.x - a.x) * (b.y - a.y);
                if area.is_nan() || area.abs() <= 1e-12 {
                    continue;
                }
                let inv = 1.0 / area;
                let xmin = a.x.min(b.x).min(c.x);
                let xmax = a.x.max(b.x).max(c.x);
                let ymin = a.y.min(b.y).min(c.y);
                let ymax = a.y.max(b.y).max(c.y);
                // Sampled pixel ranges (margin-relative) overlapping the bound.
                let px0 = ((xmin + m).floor().max(x0 as f32)) as usize;
                let px1 = ((xmax + m).floor().min(x1 as f32 - 1.0)) as i64;
                let py0 = ((ymin + m).floor().max(y0 as f32)) as usize;
                let py1 = ((ymax + m).floor().min(y1 as f32 - 1.0)) as i64;
                if px1 < px0 as i64 || py1 < py0 as i64 {
                    continue;
                }
                for py in py0..=py1 as usize {
                    let row = (py - y0) * w;
                    for px in px0..=px1 as usize {
                        let base = (row + px - x0) * spp;
                        for s in 0..spp {
                            let (x, y) = pos[base + s];
                            // Barycentric weights of b and c.
                            let wb = ((x - a.x) * (c.y - a.y) - (c.x - a.x) * (y - a.y)) * inv;
                            let wc = ((b.x - a.x) * (y - a.y) - (x - a.x) * (b.y - a.y)) * inv;
                            let wa = 1.0 - wb - wc;
                            if wa < 0.0 || wb < 0.0 || wc < 0.0 {
                                continue;
                            }
                            let z = wa * a.z + wb * b.z + wc * c.z;
                            if z < clip.near || z > clip.far {
                                continue;
                            }
                            let found = Hit {
                                z,
                                grid: gi,
                                tri,
                                b: [wb, wc],
                            };
                            let hit = &mut self.out[base + s];
                            if z < hit.z {
                                if g.translucent {
                                    self.layers.push((base + s, found));
                                } else {
                                    *hit = found;
                                }
                            }
                        }
                    }
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn samples_are_stratified_and_deterministic() {
        let l = SampleLayout {
            xres: 4,
            yres: 4,
            margin: 1,
            nx: 4,
            ny: 4,
        };
        for s in 0..16 {
            let (x, y) = l.position(2, 3, s);
            assert_eq!((x, y), l.position(2, 3, s));
            let (si, sj) = (s % 4, s / 4);
            assert!(x >= 1.0 + si as f32 / 4.0 && x < 1.0 + (si + 1) as f32 / 4.0);
            assert!(y >= 2.0 + sj as f32 / 4.0 && y < 2.0 + (sj + 1) as f32 / 4.0);
        }
    }

    fn quad(x0: f32, y0: f32, x1: f32, y1: f32, z: f32, translucent: bool) -> RasterGrid {
        let mut g = RasterGrid {
            nu: 1,
            nv: 1,
            verts: vec![
                Vec3::new(x0, y0, z),
                Vec3::new(x1, y0, z + 0.5),
                Vec3::new(x0, y1, z + 0.25),
                Vec3::new(x1, y1, z),
            ],
            culled: vec![],
            bound: [0.0; 4],
            blocks: Vec::new(),
            translucent,
        };
        g.compute_bound();
        g
    }

    #[test]
    fn a_covering_quad_hits_every_sample() {
        let l = SampleLayout {
            xres: 6,
            yres: 5,
            margin: 1,
            nx: 2,
            ny: 2,
        };
        let g = quad(-2.0, -2.0, 9.0, 8.0, 1.0, false);
        let all = Region { x: 0..8, y: 0..7 };
        let hits = hide_region(&l, &[g], &[(0, 0)], &all, Clipping { near: 0.1, far: 10.0 }).opaque;
        assert_eq!(hits.len(), 8 * 7 * 4);
        assert!(hits.iter().all(|h| h.is_hit() && h.z >= 1.0 && h.z <= 1.5));
    }

    #[test]
    fn hiding_by_regions_gives_the_hits_of_hiding_at_once() {
        let l = SampleLayout {
            xres: 13,
            yres: 11,
            margin: 2,
            nx: 3,
            ny: 2,
        };
        let grids = [
            quad(1.3, 0.7, 9.6, 7.2, 2.0, false),
            quad(-1.5, 3.1, 5.2, 12.0, 1.5, true),
            quad(4.4, -3.0, 14.9, 6.6, 1.0, true),
            quad(6.1, 5.5, 16.0, 14.0, 3.0, false),
        ];
        let clip = Clipping { near: 0.1, far: 10.0 };
        let list = [(0, 0), (1, 0), (2, 0), (3, 0)];
        let (w, h, spp) = (l.width(), l.height(), l.spp());
        let whole = hide_region(&l, &grids, &list, &Region { x: 0..w, y: 0..h }, clip);
        assert!(!whole.layers.is_empty());
        for (cw, ch) in [(1, 1), (4, 3), (5, 17), (17, 2)] {
            for y0 in (0..h).step_by(ch) {
                for x0 in (0..w).step_by(cw) {
                    let r = Region {
                        x: x0..(x0 + cw).min(w),
                        y: y0..(y0 + ch).min(h),
                    };
                    let part = hide_region(&l, &grids, &list, &r, clip);
                    for (k, hit) in part.opaque.iter().enumerate() {
                        let (px, py) = (
                            r.x.start + (k / spp) % r.x.len(),
                            r.y.start + (k / spp) / r.x.len(),
                        );
                        let at = (py * w + px) * spp + k % spp;
                        assert_eq!(*hit, whole.opaque[at]);
                        let mine: Vec<Hit> = part.layers_of(k..k + 1).iter().map(|(_, h)| *h).collect();
                        let theirs: Vec<Hit> = whole.layers_of(at..at + 1).iter().map(|(_, h)| *h).collect();
                        assert_eq!(mine, theirs);
                    }
                }
            }
        }
    }
}
