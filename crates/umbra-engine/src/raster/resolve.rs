//! The resolves: the occlusion and environment direction of the coverage, the irradiance of
//! the colours, and the environment light through the uncovered pixels (see the module docs of
//! [`crate::raster`], **Resolve**).

use glam::Vec3;

use wide::f32x8;

use super::buffer::Raster;
use crate::envmap::EnvironmentMap;
use crate::lanes::{load8, load8_within, sum8, Lane, LANES};

/// A pixel whose coverage, and the coverage of each of its four neighbours on its face, is at
/// least this is fully covered (see the module docs, **Resolve**).
pub const FULL_COVERAGE: f32 = 0.8;

/// The share of a pixel's squares' mass that the tent filter (one pixel's half-width) gives to
/// each neighbour sharing an edge with it, and to each sharing a corner, for squares spread
/// evenly over the pixel: per axis ⅙ goes each way and ⅔ stays, so `⅙·⅔` and `⅙·⅙`.
const EDGE_SHARE: f32 = 1.0 / 9.0;
const CORNER_SHARE: f32 = 1.0 / 36.0;

/// Whether a real pixel of coverage `c` counts as fully covered: its coverage is at least 1,
/// or it and its four neighbours on its face (coverages `nc`, weights `nw`) are at least
/// [`FULL_COVERAGE`] (border pixels, of weight 0, do not count against it).
#[inline(always)]
fn full<L: Lane>(c: L, nc: [L; 4], nw: [L; 4]) -> L::Mask {
    let (f, zero) = (L::splat(FULL_COVERAGE), L::splat(0.0));
    let mut all = c.ge(f);
    for k in 0..4 {
        all = all & (nw[k].le(zero) | nc[k].ge(f));
    }
    c.ge(L::splat(1.0)) | all
}

/// The mass of the squares in a pixel that the pixel cannot show. Where it is covered
/// (coverage `c > 1`) by `layers` layers, its squares (coverage `cs`, mass `m`) show at most
/// their share of the `1 − v` that its near disks (coverage `v`) leave of one layer's worth,
/// `min(1, max(0, 1 − v)·c/(cs·layers))`: with `layers = c`, all the pixel's coverage stacked,
/// `max(0, 1 − v)/cs`. The rest lies behind what covers the pixel: the inner surfaces of a closed
/// body, a stack of sheets. The pixel counts its weight whatever its mass, but the tent filter
/// spilled the same share of that rest into its neighbours as of the rest, which the resolve
/// takes back from those that are partial ([`spill_back`]).
#[inline(always)]
fn surplus<L: Lane>(w: L, c: L, cs: L, v: L, m: L, layers: L) -> L {
    let (zero, one) = (L::splat(0.0), L::splat(1.0));
    let shown = ((one - v).max(zero) * c / (cs * layers)).min(one);
    let covered = w.gt(zero) & cs.gt(zero) & c.gt(one);
    L::select(covered, m * (one - shown), zero)
}

/// The surplus the tent filter spilled into pixel `i` from its neighbours on its face (rows
/// `st` apart), `x(j)` the surplus of pixel `j`: the four sharing an edge with it at
/// [`EDGE_SHARE`], the four sharing a corner at [`CORNER_SHARE`].
#[inline(always)]
fn spill_back<L: Lane>(x: impl Fn(isize) -> L, i: isize, st: isize) -> L {
    let sum = |a: [isize; 4]| (x(a[0]) + x(a[1])) + (x(a[2]) + x(a[3]));
    let edge = sum([i - 1, i + 1, i - st, i + st]);
    let corner = sum([i - st - 1, i - st + 1, i + st - 1, i + st + 1]);
    L::splat(EDGE_SHARE) * edge + L::splat(CORNER_SHARE) * corner
}

/// A real pixel's occluded cosine-weighted solid angle: its weight `w` where it is full, else its
/// mass `m` less the surplus its neighbours spilled into it (`back`, [`spill_back`]).
#[inline(always)]
fn occluded_of<L: Lane>(full: L::Mask, w: L, m: L, back: L) -> L {
    L::select(full, w, (m - back).max(L::splat(0.0)))
}

impl Raster {
    /// Whether real pixel `i` counts as fully covered ([`full`]).
    #[inline(always)]
    fn full(&self, i: usize) -> bool {
        let st = self.tables.stride();
        let (c, w) = (&self.cov, &self.tables.weight);
        let near = [i - 1, i + 1, i - st, i + st];
        full(c[i], near.map(|j| c[j]), near.map(|j| w[j]))
    }

    /// The occluded cosine-weighted solid angle of real pixel `i` (weight `w`; `full`, as
    /// tested): [`occluded_of`].
    #[inline(always)]
    fn occluded(&self, full: bool, i: usize, w: f32) -> f32 {
        let st = self.tables.stride() as isize;
        let back = spill_back(|j| self.surplus[j as usize], i as isize, st);
        occluded_of(full, w, self.mass[i], back)
    }

    /// The resolve's first steps, once after a clear: folds the borders, merges the near disks
    /// and sets each pixel's [`surplus`].
    fn settle(&mut self) {
        self.fold_borders();
        if !self.settled {
            self.settled = true;
            let near = self.merge_near();
            self.set_surplus(near);
        }
    }

    /// Sets each pixel's [`surplus`] from its coverage, its squares' coverage (`near`: kept in
    /// `surplus` by the near disks' merge; else the coverage itself) and the number of layers
    /// over it: the mean coverage of the covered pixels (at least [`FULL_COVERAGE`]) of the 3×3
    /// block around it, at least 1. A single surface's squares ripple about 1 from pixel to
    /// pixel, and a pixel above 1 beside troughs is one layer; a stack of layers covers its
    /// neighbours as many times over. Eight pixels at a time.
    fn set_surplus(&mut self, near: bool) {
        let (n, st) = (self.tables.pixels() as isize, self.tables.stride() as isize);
        let mut i = 0;
        while i < n {
            // Only a pixel covered more than once has a surplus.
            let at = i as usize;
            let over = load8_within(&self.cov, at).simd_gt(f32x8::ONE);
            if over.none() {
                self.surplus[at..at + LANES].fill(0.0);
                i += LANES as isize;
                continue;
            }
            let x = if i > st && i + st + 1 + LANES as isize <= n {
                self.surplus8(i, near, |a, j| load8_within(a, j as usize))
            } else {
                self.surplus8(i, near, load8)
            };
            self.surplus[at..at + LANES].copy_from_slice(&x.to_array());
            i += LANES as isize;
        }
    }

    /// [`surplus`] of pixels `i..i + 8` (`ld` loads eight lanes of an array from an index).
    #[inline(always)]
    fn surplus8(&self, i: isize, near: bool, ld: impl Fn(&[f32], isize) -> f32x8) -> f32x8 {
        let t = &*self.tables;
        let st = t.stride() as isize;
        let (zero, one) = (f32x8::ZERO, f32x8::ONE);
        let f = f32x8::splat(FULL_COVERAGE);
        let (mut sum, mut count) = (zero, zero);
        for row in [i - st, i, i + st] {
            for j in [row - 1, row, row + 1] {
                let c = ld(&self.cov, j);
                let covered = ld(&t.weight, j).simd_gt(zero) & c.simd_ge(f);
                sum += covered.select(c, zero);
                count += covered.select(one, zero);
            }
        }
        let layers = (sum / count.max(one)).max(one);
        let (c, w, m) = (ld(&self.cov, i), ld(&t.weight, i), ld(&self.mass, i));
        let cs = if near { ld(&self.surplus, i) } else { c };
        let v = c - cs;
        surplus(w, c, cs, v, m - v * w, layers)
    }

    /// For real pixel `i` (weight above 0) of a resolved raster: whether it counts as fully
    /// covered, and the occluded cosine-weighted solid angle the resolve counts for it (its
    /// weight, or its mass less what its covered neighbours spilled into it beyond their
    /// visible share). `None` for border pixels and those below the horizon.
    pub fn pixel_occlusion(&self, i: usize) -> Option<(bool, f32)> {
        let w = *self.tables.weight.get(i)?;
        (w > 0.0).then(|| {
            let full = self.full(i);
            (full, self.occluded(full, i, w))
        })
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
        self.settle();
        let t = &*self.tables;
        let mut acc = Sums::default();
        // Eight pixels at a time. The first and last rows are borders: the chunks between them
        // load their neighbours without the test for the arrays' ends.
        let (n, st) = (t.pixels() as isize, t.stride() as isize);
        // The first chunk's corner neighbours start before the arrays.
        acc.chunk::<COLOR>(self, st, envdir, load8);
        let mut i = st + LANES as isize;
        while i + st + 1 + LANES as isize <= n {
            acc.chunk::<COLOR>(self, i, envdir, |a, j| load8_within(a, j as usize));
            i += LANES as isize;
        }
        while i < n {
            acc.chunk::<COLOR>(self, i, envdir, load8);
            i += LANES as isize;
        }
        let v3 = |a: [f32x8; 3]| Vec3::new(sum8(a[0]), sum8(a[1]), sum8(a[2]));
        (sum8(acc.occ).min(1.0), v3(acc.e), v3(acc.irr))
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
        self.settle();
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

/// The resolve's sums in lanes: occlusion, unoccluded direction, irradiance.
#[derive(Default)]
struct Sums {
    occ: f32x8,
    e: [f32x8; 3],
    irr: [f32x8; 3],
}

impl Sums {
    /// Adds pixels `i..i + 8` of `r` (`ld` loads eight lanes of an array from an index); the
    /// borders and the pixels below the horizon (weight 0) add nothing.
    #[inline(always)]
    fn chunk<const COLOR: bool>(
        &mut self,
        r: &Raster,
        i: isize,
        envdir: bool,
        ld: impl Fn(&[f32], isize) -> f32x8,
    ) {
        let t = &*r.tables;
        let (zero, one) = (f32x8::ZERO, f32x8::ONE);
        let w = ld(&t.weight, i);
        let real = w.simd_gt(zero);
        if real.none() {
            return;
        }
        let st = t.stride() as isize;
        let c = ld(&r.cov, i);
        let (l, rt, u, d) = (i - 1, i + 1, i - st, i + st);
        let nc = [ld(&r.cov, l), ld(&r.cov, rt), ld(&r.cov, u), ld(&r.cov, d)];
        let nw = [
            ld(&t.weight, l),
            ld(&t.weight, rt),
            ld(&t.weight, u),
            ld(&t.weight, d),
        ];
        let full = full(c, nc, nw);
        let back = spill_back(|j| ld(&r.surplus, j), i, st);
        let o = real.select(occluded_of(full, w, ld(&r.mass, i), back), zero);
        self.occ += o;
        if envdir {
            let f = real.select(one - (o / w).min(one), zero);
            for (k, e) in self.e.iter_mut().enumerate() {
                *e += f * ld(&t.wdir[k], i);
            }
        }
        if COLOR {
            let share = (c.simd_gt(zero) & full).select(c, c.max(one));
            let k = real.select(w / share, zero);
            for (ch, irr) in self.irr.iter_mut().enumerate() {
                *irr += ld(&r.col[ch], i) * k;
            }
        }
    }
}
