//! The value of each sample (RI spec 3.2 §4.1.2, `Ci` and `Oi` premultiplied as the shaders
//! compute them): its value at each hit is interpolated from the shaded vertices of the
//! triangle it hit (`ShadingInterpolation "smooth"`: barycentric, Gouraud; `"constant"`: the
//! mean of the micropolygon's four vertices, flat), and the layers of the sample, front to back
//! and ending with its nearest opaque hit, are composited "over" per colour channel,
//! `C += T·Ciₖ`, `T ·= (1 − Oiₖ)` from `T = 1`, stopping once `T` is below 1/4096 in every
//! channel; the sample's alpha is `1 − mean(T)`. AOVs are composited the same way: `Ci` and
//! `Oi` as premultiplied values, the others weighted by `mean(T·Oiₖ)` (so one opaque surface
//! gives its value). Depth is the nearest layer's.
//!
//! [`fill_rows`] writes a batch of buckets' composited samples into the rows of the
//! [`crate::sample_window`], with each pixel's depth.

use glam::Vec3;
use rayon::prelude::*;

use crate::beauty::GridRef;
use crate::buckets::Buckets;
use crate::hider::{Hit, Hits, RasterGrid, SampleLayout};
use crate::sample_window::WindowRow;
use crate::scene::Scene;
use crate::shade;
use crate::shade_cache::ShadeCache;

/// What the value of a sample is interpolated from: the shaded vertices of each grid.
pub struct SampleValues<'a> {
    /// The frame's grids.
    pub grids: &'a [GridRef<'a>],
    /// The grids projected.
    pub raster: &'a [RasterGrid],
    /// The shaded vertices of the grids in flight.
    pub cache: &'a ShadeCache,
    /// The scene.
    pub scene: &'a Scene,
    /// Floats per shaded vertex.
    pub stride: usize,
    /// Per AOV float: whether it is composited as a premultiplied value (`Ci`, `Oi`).
    pub premultiplied: &'a [bool],
}

/// Transmittance below which a sample is opaque and the layers behind are not composited.
const OPAQUE_T: f32 = 1.0 / 4096.0;

/// Most floats per shaded vertex that samples interpolate.
const MAX_STRIDE: usize = 64;

impl SampleValues<'_> {
    /// The value of one sample: its translucent `layers` (front to back) and then its
    /// `opaque` hit composited front to back (the module notes).
    pub fn composite(&self, layers: &[(usize, Hit)], opaque: &Hit, out: &mut [f32]) {
        out.iter_mut().for_each(|v| *v = 0.0);
        let mut t = Vec3::ONE;
        let mut acc = [0.0f32; MAX_STRIDE];
        let extra = (out.len() - 4).min(self.stride.min(MAX_STRIDE).saturating_sub(shade::BASE));
        for h in layers.iter().map(|(_, h)| h).chain(std::iter::once(opaque)) {
            if !self.interpolate(h, &mut acc) {
                continue;
            }
            let (ci, oi) = (Vec3::from_slice(&acc[..3]), Vec3::from_slice(&acc[3..6]));
            let c = t * ci;
            out[0] += c.x;
            out[1] += c.y;
            out[2] += c.z;
            let (tm, wo) = (t.element_sum() / 3.0, (t * oi).element_sum() / 3.0);
            for (k, o) in out[4..4 + extra].iter_mut().enumerate() {
                let w = if self.premultiplied.get(k).copied().unwrap_or(false) {
                    tm
                } else {
                    wo
                };
                *o += w * acc[shade::BASE + k];
            }
            t *= (Vec3::ONE - oi).max(Vec3::ZERO);
            if t.max_element() < OPAQUE_T {
                break;
            }
        }
        out[3] = 1.0 - t.element_sum() / 3.0;
    }

    /// The shaded values at hit `h` (`BASE` + AOV floats in `acc`) interpolated from its
    /// grid's vertices; false for no hit or an unshaded grid.
    fn interpolate(&self, h: &Hit, acc: &mut [f32; MAX_STRIDE]) -> bool {
        acc.iter_mut().for_each(|v| *v = 0.0);
        if !h.is_hit() {
            return false;
        }
        let gi = h.grid as usize;
        let (Some(vals), Some(rg), Some(gr)) =
            (self.cache.values(gi), self.raster.get(gi), self.grids.get(gi))
        else {
            return false;
        };
        let stride = self.stride;
        let n = stride.min(MAX_STRIDE);
        let mut add = |v: usize, wt: f32| {
            if let Some(s) = vals.get(v * stride..v * stride + n) {
                for (a, x) in acc.iter_mut().zip(s) {
                    *a += wt * x;
                }
            }
        };
        if self.scene.prims[gr.prim].attrs.smooth {
            let tv = rg.tri_vertices(h.tri);
            let w = [1.0 - h.b[0] - h.b[1], h.b[0], h.b[1]];
            for (v, wt) in tv.iter().zip(w) {
                add(*v, wt);
            }
        } else {
            let mp = (h.tri / 2) as usize;
            let (i, j) = (mp % rg.nu.max(1), mp / rg.nu.max(1));
            let w = rg.nu + 1;
            for v in [j * w + i, j * w + i + 1, (j + 1) * w + i, (j + 1) * w + i + 1] {
                add(v, 0.25);
            }
        }
        true
    }
}

/// The hits of a batch of bucket rows: per bucket, row after row from bucket row `first_row`
/// (`None` for a bucket no grid meets).
pub struct BatchHits {
    /// The first bucket row.
    pub first_row: usize,
    /// Per bucket.
    pub hits: Vec<Option<Hits>>,
}

impl BatchHits {
    /// Samples held.
    pub fn samples(&self) -> usize {
        self.hits.iter().flatten().map(|h| h.opaque.len()).sum()
    }
}

/// Fills `rows` (sampled rows from `sy0`, all in the batch) with the composited values of
/// the batch's samples, `nch` floats each, the rows' `filled` flags and their pixels' depths,
/// the rows in parallel.
pub fn fill_rows(
    values: &SampleValues,
    layout: &SampleLayout,
    buckets: &Buckets,
    batch: &BatchHits,
    rows: &mut [WindowRow],
    sy0: usize,
    nch: usize,
) {
    rows.par_iter_mut().enumerate().for_each(|(k, row)| {
        let sy = sy0 + k;
        let j = buckets.row_of(sy);
        for i in 0..buckets.nx {
            let Some(Some(h)) = batch.hits.get((j - batch.first_row) * buckets.nx + i) else {
                continue;
            };
            let r = buckets.region(i, j);
            fill_bucket_row(values, layout, &r, h, sy, row, i, nch);
        }
    });
}

/// Fills the part of sampled row `sy` that bucket column `i` owns (`region`, hidden as `h`).
#[allow(clippy::too_many_arguments)]
fn fill_bucket_row(
    values: &SampleValues,
    layout: &SampleLayout,
    region: &crate::hider::Region,
    h: &Hits,
    sy: usize,
    row: &mut WindowRow,
    i: usize,
    nch: usize,
) {
    let (spp, m) = (layout.spp(), layout.margin);
    let w = region.x.len();
    let first = (sy - region.y.start) * w * spp;
    let n = w * spp;
    let mut layers = h.layers_of(first..first + n);
    let out = &mut row.values[region.x.start * spp * nch..region.x.end * spp * nch];
    let mut filled = false;
    for (k, (o, hit)) in out
        .chunks_exact_mut(nch)
        .zip(&h.opaque[first..first + n])
        .enumerate()
    {
        let c = layers.partition_point(|(s, _)| *s == first + k);
        values.composite(&layers[..c], hit, o);
        layers = &layers[c..];
        filled |= o.iter().any(|v| *v != 0.0);
    }
    row.filled[i] = filled;
    if row.depth.is_empty() {
        return;
    }
    // The nearest depth among each pixel's own samples, translucent layers included.
    for sx in region.x.start.max(m)..region.x.end.min(layout.xres + m) {
        let k = first + (sx - region.x.start) * spp;
        let front = h.layers_of(k..k + spp).iter().map(|(_, h)| h.z);
        let z = h.opaque[k..k + spp]
            .iter()
            .map(|h| h.z)
            .chain(front)
            .fold(f32::INFINITY, f32::min);
        row.depth[sx - m] = if z.is_finite() { z } else { 0.0 };
    }
}
