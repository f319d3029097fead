//! The hider (RI spec 3.2 §4.1.2 `PixelSamples`, `PixelFilter`; Cook, Carpenter and Catmull
//! 1987): stratified jittered samples, micropolygons rasterised into them with a z-buffer, and
//! filter-weighted reconstruction.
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
//! - **Reconstruction.** Each pixel is `Σ w(dx,dy)·v / Σ w(dx,dy)` over the samples within the
//!   filter's extent around its centre (i + ½, j + ½), empty samples counting as 0 (so alpha is
//!   the coverage). Filters: `gaussian` `exp(−2((2x/xw)² + (2y/yw)²))` (RI spec App. E),
//!   `box`, `triangle`, `catmull-rom` and `sinc` (separable, scaled to the width).

use glam::Vec3;
use rayon::prelude::*;

use crate::hash::hash_unit;
use crate::scene::Clipping;

/// A pixel filter of RI spec Appendix E.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum FilterKind {
    /// `"gaussian"`.
    Gaussian,
    /// `"box"`.
    Box,
    /// `"triangle"`.
    Triangle,
    /// `"catmull-rom"`.
    CatmullRom,
    /// `"sinc"`.
    Sinc,
}

/// A filter with its widths.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Filter {
    /// Which.
    pub kind: FilterKind,
    /// Full width in x (pixels).
    pub xwidth: f32,
    /// Full width in y.
    pub ywidth: f32,
}

impl Filter {
    /// The filter named `name` (`None` for an unknown one).
    pub fn new(name: &str, xwidth: f32, ywidth: f32) -> Option<Filter> {
        let kind = match name {
            "gaussian" => FilterKind::Gaussian,
            "box" => FilterKind::Box,
            "triangle" => FilterKind::Triangle,
            "catmull-rom" => FilterKind::CatmullRom,
            "sinc" => FilterKind::Sinc,
            _ => return None,
        };
        let w = |x: f32| {
            if x.is_finite() && x > 0.0 {
                x.min(16.0)
            } else {
                1.0
            }
        };
        Some(Filter {
            kind,
            xwidth: w(xwidth),
            ywidth: w(ywidth),
        })
    }

    /// The weight at offset (x, y) from the pixel centre.
    pub fn weight(&self, x: f32, y: f32) -> f32 {
        let (hx, hy) = (0.5 * self.xwidth, 0.5 * self.ywidth);
        if x.abs() > hx || y.abs() > hy {
            return 0.0;
        }
        match self.kind {
            FilterKind::Gaussian => {
                let (a, b) = (x / hx, y / hy);
                (-2.0 * (a * a + b * b)).exp()
            }
            FilterKind::Box => 1.0,
            FilterKind::Triangle => (1.0 - x.abs() / hx) * (1.0 - y.abs() / hy),
            FilterKind::CatmullRom => catmull_rom(2.0 * x / hx) * catmull_rom(2.0 * y / hy),
            FilterKind::Sinc => sinc(x) * sinc(y),
        }
    }

    /// Margin in pixels that samples are taken beyond the image.
    pub fn margin(&self) -> usize {
        (0.5 * self.xwidth.max(self.ywidth) - 0.5).max(0.0).ceil() as usize
    }
}

fn catmull_rom(x: f32) -> f32 {
    let x = x.abs();
    if x < 1.0 {
        1.5 * x * x * x - 2.5 * x * x + 1.0
    } else if x < 2.0 {
        -0.5 * x * x * x + 2.5 * x * x - 4.0 * x + 2.0
    } else {
        0.0
    }
}

fn sinc(x: f32) -> f32 {
    if x.abs() < 1e-4 {
        1.0
    } else {
        let px = std::f32::consts::PI * x;
        px.sin() / px
    }
}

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
    /// Whether the grid may be less than opaque somewhere (its hits do not hide others).
    pub translucent: bool,
}

impl RasterGrid {
    /// Computes the bound from the vertices (empty when none is valid).
    pub fn compute_bound(&mut self) {
        let mut b = [f32::INFINITY, f32::INFINITY, f32::NEG_INFINITY, f32::NEG_INFINITY];
        for v in self.verts.iter().filter(|v| v.z.is_finite()) {
            b = [b[0].min(v.x), b[1].min(v.y), b[2].max(v.x), b[3].max(v.y)];
        }
        self.bound = b;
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

/// Rows of sampled pixels per parallel band.
const BAND: usize = 8;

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

/// Finds what every sample sees ([`Hits`]). `clip` is the camera-z range seen. `progress` is
/// called with the number of bands done.
pub fn hide(
    layout: &SampleLayout,
    grids: &[RasterGrid],
    clip: Clipping,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Hits {
    let (w, h, spp) = (layout.width(), layout.height(), layout.spp());
    let mut hits = vec![Hit::NONE; w * h * spp];
    let nbands = h.div_ceil(BAND);
    let done = std::sync::atomic::AtomicUsize::new(0);
    let m = layout.margin as f32;
    let layers: Vec<Vec<(usize, Hit)>> = hits
        .par_chunks_mut(BAND * w * spp)
        .enumerate()
        .map(|(band, out)| {
            let y0 = band * BAND;
            let rows = out.len() / (w * spp);
            let (by0, by1) = (y0 as f32 - m, (y0 + rows) as f32 - m);
            let pos: Vec<(f32, f32)> = (0..rows * w * spp)
                .map(|k| {
                    let (pix, s) = (k / spp, k % spp);
                    layout.position(pix % w, y0 + pix / w, s)
                })
                .collect();
            let mut layers = Vec::new();
            for (gi, g) in grids.iter().enumerate() {
                if g.bound[3] < by0 || g.bound[1] > by1 || g.bound[2] < -m || g.bound[0] > w as f32 - m {
                    continue;
                }
                let mut band = Band {
                    y0,
                    rows,
                    pos: &pos,
                    out: &mut *out,
                    layers: &mut layers,
                };
                band.raster_grid(gi as u32, g, layout, &clip);
            }
            layers.retain(|(s, h)| h.z < out[*s].z);
            layers.sort_by(|(s, a), (t, b)| s.cmp(t).then(a.z.total_cmp(&b.z)).then(a.grid.cmp(&b.grid)));
            let first = band * BAND * w * spp;
            layers.iter_mut().for_each(|(s, _)| *s += first);
            let d = done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
            progress(d, nbands);
            layers
        })
        .collect();
    Hits {
        opaque: hits,
        layers: layers.concat(),
    }
}

/// A band of sampled rows that one job hides: rows `y0..y0 + rows` (margin-relative), the
/// raster position of each of their samples, the opaque hits found so far and the
/// translucent ones (band-relative sample index, hit).
struct Band<'a> {
    y0: usize,
    rows: usize,
    pos: &'a [(f32, f32)],
    out: &'a mut [Hit],
    layers: &'a mut Vec<(usize, Hit)>,
}

impl Band<'_> {
    /// Rasterises the triangles of grid `gi` into the band.
    fn raster_grid(&mut self, gi: u32, g: &RasterGrid, layout: &SampleLayout, clip: &Clipping) {
        let (y0, rows, pos) = (self.y0, self.rows, self.pos);
        let (w, spp) = (layout.width(), layout.spp());
        let m = layout.margin as f32;
        for mp in 0..g.nu * g.nv {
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
                let px0 = ((xmin + m).floor().max(0.0)) as usize;
                let px1 = ((xmax + m).floor().min(w as f32 - 1.0)) as i64;
                let py0 = ((ymin + m).floor().max(y0 as f32)) as usize;
                let py1 = ((ymax + m).floor().min((y0 + rows) as f32 - 1.0)) as i64;
                if px1 < px0 as i64 || py1 < py0 as i64 {
                    continue;
                }
                for py in py0..=py1 as usize {
                    let row = (py - y0) * w;
                    for px in px0..=px1 as usize {
                        let base = (row + px) * spp;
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

/// Filters `values` (`nch` floats per sample, in the layout of [`hide`]) into an image of
/// `xres × yres` pixels of `nch` floats.
pub fn reconstruct(layout: &SampleLayout, filter: &Filter, values: &[f32], nch: usize) -> Vec<f32> {
    let (w, spp, m) = (layout.width(), layout.spp(), layout.margin as i64);
    let (hx, hy) = (0.5 * filter.xwidth, 0.5 * filter.ywidth);
    let (rx, ry) = (hx.ceil() as i64, hy.ceil() as i64);
    let mut img = vec![0.0f32; layout.xres * layout.yres * nch];
    img.par_chunks_mut(layout.xres * nch)
        .enumerate()
        .for_each(|(y, row)| {
            let mut acc = vec![0.0f64; nch];
            for x in 0..layout.xres {
                acc.iter_mut().for_each(|a| *a = 0.0);
                let (cx, cy) = (x as f32 + 0.5, y as f32 + 0.5);
                let mut wsum = 0.0f64;
                for py in (y as i64 - ry)..=(y as i64 + ry) {
                    let sy = py + m;
                    if sy < 0 || sy >= layout.height() as i64 {
                        continue;
                    }
                    for px in (x as i64 - rx)..=(x as i64 + rx) {
                        let sx = px + m;
                        if sx < 0 || sx >= w as i64 {
                            continue;
                        }
                        for s in 0..spp {
                            let (fx, fy) = layout.position(sx as usize, sy as usize, s);
                            let wt = filter.weight(fx - cx, fy - cy);
                            if wt == 0.0 {
                                continue;
                            }
                            wsum += wt as f64;
                            let k = ((sy as usize * w + sx as usize) * spp + s) * nch;
                            for (a, v) in acc.iter_mut().zip(&values[k..k + nch]) {
                                *a += wt as f64 * *v as f64;
                            }
                        }
                    }
                }
                let px = &mut row[x * nch..(x + 1) * nch];
                if wsum.abs() > 1e-12 {
                    for (p, a) in px.iter_mut().zip(&acc) {
                        *p = (*a / wsum) as f32;
                    }
                }
            }
        });
    img
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gaussian_is_one_at_centre_and_zero_outside() {
        let f = Filter::new("gaussian", 2.0, 2.0).unwrap();
        assert_eq!(f.weight(0.0, 0.0), 1.0);
        assert_eq!(f.weight(1.01, 0.0), 0.0);
        assert!((f.weight(1.0, 0.0) - (-2.0f32).exp()).abs() < 1e-6);
        assert_eq!(f.margin(), 1);
    }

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

    #[test]
    fn a_covering_quad_hits_every_sample_and_alpha_is_one() {
        let l = SampleLayout {
            xres: 6,
            yres: 5,
            margin: 1,
            nx: 2,
            ny: 2,
        };
        let mut g = RasterGrid {
            nu: 1,
            nv: 1,
            verts: vec![
                Vec3::new(-2.0, -2.0, 1.0),
                Vec3::new(9.0, -2.0, 1.0),
                Vec3::new(-2.0, 8.0, 1.0),
                Vec3::new(9.0, 8.0, 1.0),
            ],
            culled: vec![],
            bound: [0.0; 4],
            translucent: false,
        };
        g.compute_bound();
        let hits = hide(&l, &[g], Clipping { near: 0.1, far: 10.0 }, &|_, _| {}).opaque;
        assert!(hits.iter().all(|h| h.is_hit() && (h.z - 1.0).abs() < 1e-6));
        let vals: Vec<f32> = hits.iter().map(|h| if h.is_hit() { 1.0 } else { 0.0 }).collect();
        let img = reconstruct(&l, &Filter::new("gaussian", 2.0, 2.0).unwrap(), &vals, 1);
        assert!(img.iter().all(|v| (v - 1.0).abs() < 1e-5));
    }
}
