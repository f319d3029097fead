//! Point-based approximate colour bleeding and environment illumination (Christensen, "Point-Based
//! Approximate Color Bleeding", Pixar Technical Memo #08-01, 2008):
//! `irr = (1/π) ∫ L(ω) max(0, n·ω) dω` with `L` the `_radiosity` of the nearest visible disk, and
//! `envcolor = (1/π) ∫ (1 − V(ω)) E(ω) max(0, n·ω) dω`, in the same traversal
//! ([`crate::traversal`]) and the same pass as the occlusion.
//!
//! A node used whole has the colour `P(−ω)/a(−ω)` ([`RadiosityTree`]); a disk its radiosity `B_i`.
//!
//! - `clamp 0`: the contributions are summed, `irr = Σ B·Ω·max(0, n·ω)/π` (near disks: the 32
//!   sub-disk form factors of [`crate::occlusion`] times `B`; a disk in contact: `B`), the
//!   occlusion as for [`Octree::occlusion`]. The environment is approximated as
//!   `envcolor = (1 − occ)·E_cos(bent normal)`, the unoccluded fraction times the map's cosine
//!   convolution ([`EnvironmentMap::irradiance`]) towards the bent normal `normalise((2/3)·n − Σ
//!   occ_k ω_k)`.
//! - `clamp 1`, `sortbleeding 0`: the contributions are rasterised as for occlusion; each
//!   pixel's colour accumulates `c·coverage`, and is divided by the coverage where that exceeds 1
//!   (mixing regardless of distance): `irr = Σ_pixels colour·∫ cos dω/π`.
//! - `clamp 1`, `sortbleeding 1`: the contributions are collected in a per-thread list
//!   (what to splat, colour) with a compact sort key each (the distance's bits, then the
//!   emission order), the keys radix-sorted (ties by emission order, so deterministic) and the
//!   contributions rasterised front to back, each taking what is left of a pixel's
//!   coverage ([`crate::raster`]'s `Front`): a nearer disk hides what is behind it.
//! - With `clamp 1` the squares are rasterised eight at a time (the raster's `batch`: their
//!   geometry in SIMD lanes, the writes in order), with the results of one at a time bit for
//!   bit.
//! - `clamp 1` environment: `envcolor = Σ_pixels (1 − min(1, cov))·E(ω_pixel, dω_pixel)·∫ cos
//!   dω/π`, the map pre-filtered to each pixel's solid angle, looked up in the pixel's
//!   world-space direction (recomputed per receiver: the raster is in the receiver's frame).
//!
//! Every receiver is computed on its own, so batches do not depend on the thread count; batches
//! run eight neighbouring receivers at once through the packet traversal (`packet.rs`),
//! with the single-receiver results bit for bit.

use glam::Vec3;

use crate::envmap::EnvironmentMap;
use crate::lanes::{Lane, LANES, V3};
use crate::occlusion::Sum;
use crate::octree::Octree;
use crate::query::LobeSides;
use crate::radiosity::RadiosityTree;
use crate::raster::{Front, Mix, Raster, SquareBatch};
use crate::raytrace_bleeding::BleedingResult;
use crate::settings::OcclusionSettings;
use crate::traversal::{
    batch_packets, lane_rasters, prepare_raster, DiskAt, Item, ItemKind, Items, Query, Scratch, Sink, Src,
};
use crate::types::Receiver;

/// The colour of a contribution towards the receiver (a node's, computed by the traversal
/// through [`Sink::node_colors`]).
#[inline(always)]
fn color(rad: &RadiosityTree, src: Src) -> Vec3 {
    match src {
        Src::Node { color, .. } => color,
        Src::Disk { slot, .. } => rad.disk(slot as usize),
    }
}

/// The colour sinks' [`Sink::NODE_COLOR`] and [`Sink::node_colors`], from their radiosity.
macro_rules! node_colors {
    () => {
        const NODE_COLOR: bool = true;

        #[inline(always)]
        fn node_colors<L: Lane>(&self, i: usize, w: V3<L>, a: L, sides: &LobeSides<L>) -> V3<L> {
            self.rad.node_colors(i, w, a, sides)
        }
    };
}

/// clamp 0: sums.
struct BleedSum<'a> {
    sum: Sum,
    irr: Vec3,
    rad: &'a RadiosityTree,
}

impl Sink for BleedSum<'_> {
    node_colors!();

    #[inline(always)]
    fn add(&mut self, q: &Query, src: Src, w: Vec3, _d: f32, omega: f32, weight: f32) {
        let o = self.sum.add_source(q, w, omega, weight);
        if o > 0.0 {
            self.irr += o * color(self.rad, src);
        }
    }

    fn near(&mut self, q: &Query, at: &DiskAt, weight: f32) {
        let o = self.sum.add_near(q, at.dk, at.v, weight);
        self.irr += o * self.rad.disk(at.slot);
    }

    fn contact(&mut self, q: &Query, slot: usize, weight: f32) {
        let o = self.sum.add_contact(q, weight);
        self.irr += o * self.rad.disk(slot);
    }
}

/// clamp 1, sortbleeding 0: colours mixed in proportion to coverage (squares eight at a time,
/// in emission order).
struct BleedRast<'a> {
    raster: &'a mut Raster,
    rad: &'a RadiosityTree,
    batch: SquareBatch,
}

impl<'a> BleedRast<'a> {
    fn new(raster: &'a mut Raster, rad: &'a RadiosityTree) -> BleedRast<'a> {
        BleedRast {
            raster,
            rad,
            batch: SquareBatch::default(),
        }
    }

    /// Writes the squares still queued.
    fn finish(&mut self) {
        self.batch.flush::<Mix>(self.raster);
    }
}

impl Sink for BleedRast<'_> {
    node_colors!();

    #[inline(always)]
    fn add(&mut self, q: &Query, src: Src, w: Vec3, _d: f32, omega: f32, weight: f32) {
        let c = color(self.rad, src);
        self.batch.push::<Mix>(self.raster, q.local(w), omega, weight, c);
    }

    fn near(&mut self, q: &Query, at: &DiskAt, weight: f32) {
        self.finish();
        let c = Mix(self.rad.disk(at.slot));
        self.raster
            .disk_exact_op(c, q.local(at.v), q.local(at.dk.normal), at.dk.radius, weight);
    }

    fn contact(&mut self, _q: &Query, slot: usize, weight: f32) {
        self.finish();
        self.raster.fill_op(Mix(self.rad.disk(slot)), weight);
    }
}

/// clamp 1, sortbleeding 1: the contributions, to be sorted by distance.
struct Collect<'a> {
    items: &'a mut Items,
    rad: &'a RadiosityTree,
}

/// The sort key of the `seq`-th contribution, at distance `dist`: the distance's bits in the
/// order of [`f32::total_cmp`] (an unsigned order of the bits), then `seq`. Sorting the keys
/// orders by distance, ties by emission order, as sorting the contributions did.
#[inline(always)]
fn sort_key(dist: f32, seq: u32) -> u64 {
    let b = dist.to_bits() as i32;
    let ordered = (b ^ ((((b >> 31) as u32) >> 1) as i32)) as u32 ^ 0x8000_0000;
    (u64::from(ordered) << 32) | u64::from(seq)
}

impl Collect<'_> {
    #[inline(always)]
    fn push(&mut self, dist: f32, color: Vec3, weight: f32, what: ItemKind) {
        let seq = self.items.items.len() as u32;
        self.items.keys.push(sort_key(dist, seq));
        self.items.items.push(Item { color, weight, what });
    }
}

impl Sink for Collect<'_> {
    node_colors!();

    #[inline(always)]
    fn add(&mut self, q: &Query, src: Src, w: Vec3, d: f32, omega: f32, weight: f32) {
        let c = color(self.rad, src);
        self.push(d, c, weight, ItemKind::Square { d: q.local(w), omega });
    }

    fn near(&mut self, q: &Query, at: &DiskAt, weight: f32) {
        let what = ItemKind::Near {
            c: q.local(at.v),
            m: q.local(at.dk.normal),
            r: at.dk.radius,
        };
        self.push(at.v.length(), self.rad.disk(at.slot), weight, what);
    }

    fn contact(&mut self, _q: &Query, slot: usize, weight: f32) {
        self.push(0.0, self.rad.disk(slot), weight, ItemKind::Contact);
    }
}

/// Sorts `keys` ([`sort_key`]s in emission order, `seq` their index) as `sort_unstable` would:
/// a least-significant-digit radix sort of the distance bits, a byte a pass (stable, so ties stay
/// in emission order; a pass whose byte is the same in every key is skipped), through `spare`.
fn sort_keys(keys: &mut Vec<u64>, spare: &mut Vec<u64>) {
    let n = keys.len();
    if n < 64 {
        keys.sort_unstable();
        return;
    }
    let digit = |k: u64, b: usize| ((k >> (32 + 8 * b)) & 0xff) as usize;
    let mut counts = [[0u32; 256]; 4];
    for &k in keys.iter() {
        for (b, c) in counts.iter_mut().enumerate() {
            c[digit(k, b)] += 1;
        }
    }
    spare.resize(n, 0);
    for (b, c) in counts.iter().enumerate() {
        if c[digit(keys[0], b)] as usize == n {
            continue;
        }
        let mut start = [0u32; 256];
        let mut sum = 0;
        for (s, &c) in start.iter_mut().zip(c) {
            *s = sum;
            sum += c;
        }
        for &k in keys.iter() {
            let d = digit(k, b);
            spare[start[d] as usize] = k;
            start[d] += 1;
        }
        std::mem::swap(keys, spare);
    }
}

/// Sorts the contributions by distance (ties by emission order) and rasterises them front to
/// back, squares eight at a time.
fn composite(items: &mut Items, raster: &mut Raster) {
    sort_keys(&mut items.keys, &mut items.spare);
    let mut batch = SquareBatch::default();
    for &key in &items.keys {
        let it = &items.items[key as u32 as usize];
        match it.what {
            ItemKind::Square { d, omega } => batch.push::<Front>(raster, d, omega, it.weight, it.color),
            ItemKind::Near { c, m, r } => {
                batch.flush::<Front>(raster);
                raster.disk_exact_op(Front(it.color), c, m, r, it.weight);
            }
            ItemKind::Contact => {
                batch.flush::<Front>(raster);
                raster.fill_op(Front(it.color), it.weight);
            }
        }
    }
    batch.flush::<Front>(raster);
}

impl Items {
    fn clear(&mut self) {
        self.keys.clear();
        self.items.clear();
    }
}

impl Octree {
    /// Colour bleeding at one receiver: irradiance from `rad` (the disks' radiosity projected
    /// on this octree), occlusion, environment direction (with `envdirs`, else the normal) and,
    /// with `env`, environment illumination. See the [module docs](crate::bleeding).
    pub fn bleeding(
        &self,
        r: &Receiver,
        s: &OcclusionSettings,
        rad: &RadiosityTree,
        env: Option<&EnvironmentMap>,
        scratch: &mut Scratch,
    ) -> BleedingResult {
        rad.assert_projected_on(self);
        let q = self.query(r, s);
        if s.clamp {
            let Scratch {
                stack,
                raster,
                items,
                counters,
                ..
            } = scratch;
            prepare_raster(raster, s.rasterresolution);
            raster.clear_color();
            if s.sortbleeding {
                items.clear();
                self.traverse(&q, s, stack, counters, &mut Collect { items, rad });
                composite(items, raster);
            } else {
                let mut sink = BleedRast::new(raster, rad);
                self.traverse(&q, s, stack, counters, &mut sink);
                sink.finish();
            }
            resolve_raster(raster, &q, s, env)
        } else {
            let mut sink = BleedSum {
                sum: Sum::new(),
                irr: Vec3::ZERO,
                rad,
            };
            self.traverse(&q, s, &mut scratch.stack, &mut scratch.counters, &mut sink);
            resolve_sum(&sink, &q, s, env)
        }
    }

    /// [`Octree::bleeding`] at up to [`LANES`] neighbouring receivers at once, through the
    /// packet traversal (`packet.rs`): each result is `bleeding`'s at that receiver.
    pub(crate) fn bleeding_packet(
        &self,
        rs: &[Receiver],
        s: &OcclusionSettings,
        rad: &RadiosityTree,
        env: Option<&EnvironmentMap>,
        scratch: &mut Scratch,
        out: &mut [BleedingResult],
    ) {
        let (n, qs) = self.packet_queries(rs, s);
        let Scratch {
            packet_stack,
            lanes,
            lane_items,
            counters,
            ..
        } = scratch;
        if !s.clamp {
            let mut sinks: [BleedSum; LANES] = std::array::from_fn(|_| BleedSum {
                sum: Sum::new(),
                irr: Vec3::ZERO,
                rad,
            });
            self.traverse_packet(&qs[..n], s, packet_stack, counters, &mut sinks[..n]);
            for ((sink, q), o) in sinks.iter().zip(&qs).zip(out.iter_mut()) {
                *o = resolve_sum(sink, q, s, env);
            }
            return;
        }
        let rasters = lane_rasters(lanes, s.rasterresolution);
        rasters.iter_mut().for_each(Raster::clear_color);
        if s.sortbleeding {
            lane_items.resize_with(LANES, Items::default);
            let items: &mut [Items; LANES] = (&mut lane_items[..LANES]).try_into().unwrap();
            items.iter_mut().for_each(Items::clear);
            let mut sinks = items.each_mut().map(|items| Collect { items, rad });
            self.traverse_packet(&qs[..n], s, packet_stack, counters, &mut sinks[..n]);
            for (it, r) in items.iter_mut().zip(rasters.iter_mut()).take(n) {
                composite(it, r);
            }
        } else {
            let mut sinks = rasters.each_mut().map(|raster| BleedRast::new(raster, rad));
            self.traverse_packet(&qs[..n], s, packet_stack, counters, &mut sinks[..n]);
            sinks.iter_mut().for_each(BleedRast::finish);
        }
        for ((r, q), o) in rasters.iter_mut().zip(&qs).zip(out.iter_mut()) {
            *o = resolve_raster(r, q, s, env);
        }
    }
}

/// The results of a clamp-1 query from its raster.
fn resolve_raster(
    raster: &mut Raster,
    q: &Query,
    s: &OcclusionSettings,
    env: Option<&EnvironmentMap>,
) -> BleedingResult {
    let (occlusion, e, irradiance) = raster.resolve_with_color(s.envdirs);
    BleedingResult {
        irradiance,
        occlusion,
        envdir: if s.envdirs { q.world_dir(e) } else { q.n },
        envcolor: env.map_or(Vec3::ZERO, |m| raster.resolve_env(q.t, q.b, q.n, m)),
    }
}

/// The results of a clamp-0 query from its sums.
fn resolve_sum(
    sink: &BleedSum,
    q: &Query,
    s: &OcclusionSettings,
    env: Option<&EnvironmentMap>,
) -> BleedingResult {
    let occlusion = sink.sum.occ.min(1.0);
    let bent = sink.sum.bent_normal(q.n);
    BleedingResult {
        irradiance: sink.irr,
        occlusion,
        envdir: if s.envdirs { bent } else { q.n },
        envcolor: env.map_or(Vec3::ZERO, |m| (1.0 - occlusion) * m.irradiance(bent)),
    }
}

/// [`Octree::bleeding`] at many receivers in parallel (rayon), as [`crate::occlusion_batch`]:
/// Morton-ordered chunks of 256, results in the receivers' order, `progress` called with the
/// number done; identical results for any number of threads.
pub fn bleeding_batch(
    octree: &Octree,
    rad: &RadiosityTree,
    env: Option<&EnvironmentMap>,
    receivers: &[Receiver],
    s: &OcclusionSettings,
    progress: &(dyn Fn(usize) + Sync),
) -> Vec<BleedingResult> {
    let init = BleedingResult {
        irradiance: Vec3::ZERO,
        occlusion: 0.0,
        envdir: Vec3::ZERO,
        envcolor: Vec3::ZERO,
    };
    rad.assert_projected_on(octree);
    batch_packets(octree, receivers, s, progress, init, |rs, scratch, out| {
        octree.bleeding_packet(rs, s, rad, env, scratch, out)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn radix_sort_orders_by_distance_then_emission() {
        // Distances with ties, zeros and a wide spread of exponents.
        for n in [0, 5, 63, 64, 700, 5000] {
            let keys: Vec<u64> = (0..n as u32)
                .map(|i| {
                    let d = [0.0, 1.0, 0.25, 1e-6, 3.5e4][i as usize % 5] * (1 + i % 3) as f32;
                    sort_key(d + (i % 11) as f32 * 1e-3, i)
                })
                .collect();
            let mut want = keys.clone();
            want.sort_unstable();
            let (mut got, mut spare) = (keys, Vec::new());
            sort_keys(&mut got, &mut spare);
            assert_eq!(got, want, "{n} keys");
        }
        // The keys order as the distances' total order.
        assert!(sort_key(0.0, 9) < sort_key(1e-30, 0));
        assert!(sort_key(1.0, 1) < sort_key(1.0, 2));
        assert!(sort_key(2.0, 0) > sort_key(1.5, 7));
    }
}
