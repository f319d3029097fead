//! The resolves: the occlusion and environment direction of the coverage, the irradiance of
//! the colours, and the environment light through the uncovered pixels (see the module docs of
//! [`crate::raster`], **Resolve**).

use glam::Vec3;

use super::buffer::Raster;
use crate::envmap::EnvironmentMap;

/// A pixel whose coverage, and the coverage of each of its four neighbours on its face, is at
/// least this is fully covered (see the module docs, **Resolve**).
pub const FULL_COVERAGE: f32 = 0.8;

impl Raster {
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
    /// [full](Raster::full) (`full`, as tested), else the mass of its contributions.
    #[inline(always)]
    fn occluded(&self, full: bool, i: usize, w: f32) -> f32 {
        if full {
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
        let (occ, e, _) = self.resolve_pass::<false>(envdir);
        (occ, e)
    }

    /// [`Raster::resolve`] and the irradiance of the colour buffer, `Σ_pixels colour·∫ cos
    /// dω/π`, in one pass over the pixels. Each pixel's colour is divided by its coverage where
    /// that exceeds 1 (`sortbleeding 0`; with front-to-back compositing the coverage never
    /// does), and where the pixel counts as full (`Raster::full`): a covered pixel shows the
    /// mean colour of what covers it, as the occlusion counts it whole (inside a closed sphere
    /// of radiosity `c` the squares' gaps would otherwise take 1–3 % off `c` at maxsolidangle
    /// 0.03).
    #[inline]
    pub fn resolve_with_color(&mut self, envdir: bool) -> (f32, Vec3, Vec3) {
        self.resolve_pass::<true>(envdir)
    }

    /// The resolves' pass: the occlusion, the unoccluded direction and, with `COLOR`, the
    /// irradiance, each summed over the pixels in their order.
    #[inline(always)]
    fn resolve_pass<const COLOR: bool>(&mut self, envdir: bool) -> (f32, Vec3, Vec3) {
        self.fold_borders();
        self.merge_near();
        let t = &*self.tables;
        let mut occ = 0.0f32;
        let mut e = Vec3::ZERO;
        let mut irr = Vec3::ZERO;
        let [wx, wy, wz] = &t.wdir;
        for (i, &w) in t.weight.iter().enumerate() {
            if w <= 0.0 {
                continue;
            }
            let full = self.full(i);
            let o = self.occluded(full, i, w);
            occ += o;
            if envdir {
                let f = 1.0 - (o / w).min(1.0);
                e += f * Vec3::new(wx[i], wy[i], wz[i]);
            }
            if COLOR {
                let cov = self.cov[i];
                let share = if cov > 0.0 && full { cov } else { cov.max(1.0) };
                irr += self.color(i) * (w / share);
            }
        }
        (occ.min(1.0), e, irr)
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
        self.merge_near();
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
                let o = (self.occluded(self.full(i), i, w) / w).min(1.0);
                free += (1.0 - o) * self.env.e[i];
            }
        }
        let share = Vec3::select(total.cmpgt(Vec3::ZERO), free / total, Vec3::ZERO);
        env.irradiance(n) * share
    }
}
