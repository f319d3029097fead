//! Christensen's point-based approximate ambient occlusion ("Point-Based Approximate Color
//! Bleeding", Pixar Technical Memo #08-01, 2008):
//! `occ = (1/π) ∫ V(ω) max(0, n·ω) dω`, estimated from the clusters and disks that the shared
//! traversal ([`crate::traversal`]) hands to a sink.
//!
//! `clamp 0` sums `Ω·max(0, n·ω)/π` (near disks: the disk is split into 32 equal-area pieces,
//! each the on-axis-exact disk form factor `a·cos θ_d·cos θ_r/(π d² + a)`, Wallace et al. 1989)
//! and clamps to 1; its environment direction is `normalise((2/3)·n − Σ occ_k·ω_k)`. `clamp 1`
//! rasterises into the hemicube of [`crate::raster`].

use std::f32::consts::{FRAC_1_PI, PI};

use glam::Vec3;
use rayon::prelude::*;

use crate::lanes::LANES;
use crate::octree::{LeafDisk, Octree};
use crate::raster::splat8::SplatQueue;
use crate::raster::{tangent_frame, Raster};
use crate::settings::{HitSides, OcclusionSettings};
use crate::traversal::{batch_packets, lane_rasters, prepare_raster, DiskAt, Query, Sink, Src};
pub use crate::traversal::{Counters, Scratch, MASK_NEAR_SOLID_ANGLE, NEAR_SOLID_ANGLE};
use crate::types::{OcclusionResult, Receiver};

/// The clamp-0 sum: occlusion and the occlusion-weighted direction.
pub(crate) struct Sum {
    pub occ: f32,
    pub dir: Vec3,
}

/// Unit offsets of the 32 sub-disk centres: 4 equal-area rings × 8 sectors (odd rings rotated
/// by half a sector), as `(radius, cos, sin)`.
fn sub_disks() -> &'static [(f32, f32, f32); 32] {
    static T: std::sync::OnceLock<[(f32, f32, f32); 32]> = std::sync::OnceLock::new();
    T.get_or_init(|| {
        let mut t = [(0.0, 0.0, 0.0); 32];
        for j in 0..4 {
            let r = ((j as f32 + 0.5) / 4.0).sqrt();
            for k in 0..8 {
                let phi = (k as f32 + 0.5 * (j % 2) as f32) * PI / 4.0;
                t[j * 8 + k] = (r, phi.cos(), phi.sin());
            }
        }
        t
    })
}

impl Sum {
    pub fn new() -> Sum {
        Sum {
            occ: 0.0,
            dir: Vec3::ZERO,
        }
    }

    /// Adds a source of solid angle `omega` in direction `w`; returns the occlusion added.
    #[inline(always)]
    pub fn add_source(&mut self, q: &Query, w: Vec3, omega: f32, weight: f32) -> f32 {
        let c = q.n.dot(w);
        if c > 0.0 {
            let o = omega * c * weight * FRAC_1_PI;
            self.occ += o;
            self.dir += o * w;
            o
        } else {
            0.0
        }
    }

    /// Adds a near disk as 32 exact sub-disk form factors; returns the occlusion added.
    pub fn add_near(&mut self, q: &Query, disk: &LeafDisk, v: Vec3, weight: f32) -> f32 {
        let (t1, b1) = tangent_frame(disk.normal);
        let a = disk.area / 32.0;
        // Summed solid angle: the disk of its area, not of its (overlapping) geometric radius.
        let radius = (disk.area * FRAC_1_PI).sqrt();
        let mut total = 0.0;
        for &(r, c, s) in sub_disks() {
            let x = v + radius * r * (c * t1 + s * b1);
            let d2 = x.length_squared();
            let d = d2.sqrt();
            let cr = q.n.dot(x) / d;
            if cr > 0.0 {
                let cd = disk.normal.dot(x).abs() / d;
                let f = weight * a * cd * cr / (PI * d2 + a);
                total += f;
                self.dir += f * x / d;
            }
        }
        self.occ += total;
        total
    }

    /// Adds a disk in contact (the whole hemisphere); returns the occlusion added.
    pub fn add_contact(&mut self, q: &Query, weight: f32) -> f32 {
        self.occ += weight;
        self.dir += (2.0 / 3.0) * weight * q.n;
        weight
    }

    /// The clamp-0 environment direction `normalise((2/3)·n − Σ occ_k·ω_k)` (`n` when the
    /// hemisphere is blocked).
    pub fn bent_normal(&self, n: Vec3) -> Vec3 {
        let e = (2.0 / 3.0) * n - self.dir;
        if e.dot(n) > 1e-6 {
            e.normalize()
        } else {
            n
        }
    }
}

impl Sink for Sum {
    #[inline(always)]
    fn add(&mut self, q: &Query, _src: Src, w: Vec3, _d: f32, omega: f32, weight: f32) {
        self.add_source(q, w, omega, weight);
    }

    fn near(&mut self, q: &Query, at: &DiskAt, weight: f32) {
        self.add_near(q, at.dk, at.v, weight);
    }

    fn contact(&mut self, q: &Query, _slot: usize, weight: f32) {
        self.add_contact(q, weight);
    }
}

/// The clamp-1 sink: squares queued for the eight-wide splat, near disks and contacts
/// rasterised at once. With `-sides both`, the squares of what shows the receiver its back go
/// to a raster of their own, merged pixel by pixel at the end ([`Rast::resolve`]).
struct Rast<'a> {
    raster: &'a mut Raster,
    queue: SplatQueue,
    back: Option<(&'a mut Raster, SplatQueue)>,
}

impl<'a> Rast<'a> {
    fn new(raster: &'a mut Raster, back: Option<&'a mut Raster>) -> Rast<'a> {
        Rast {
            raster,
            queue: SplatQueue::default(),
            back: back.map(|b| (b, SplatQueue::default())),
        }
    }

    /// Rasterises what is queued and resolves.
    fn resolve(&mut self, envdirs: bool) -> (f32, Vec3) {
        self.queue.flush(self.raster);
        if let Some((b, queue)) = &mut self.back {
            queue.flush(b);
            self.raster.merge_back(b);
        }
        self.raster.resolve(envdirs)
    }
}

impl Sink for Rast<'_> {
    const NEAR_SOLID_ANGLE: f32 = MASK_NEAR_SOLID_ANGLE;

    #[inline(always)]
    fn add(&mut self, q: &Query, src: Src, w: Vec3, _d: f32, omega: f32, weight: f32) {
        match &mut self.back {
            Some((b, queue)) if src.back() => queue.push(b, q.local(w), omega, weight),
            _ => self.queue.push(self.raster, q.local(w), omega, weight),
        }
    }

    fn near(&mut self, q: &Query, at: &DiskAt, weight: f32) {
        self.raster
            .disk_exact(q.local(at.v), q.local(at.dk.normal), at.near_radius(), weight);
    }

    fn contact(&mut self, _q: &Query, _slot: usize, weight: f32) {
        self.raster.fill(weight);
    }
}

impl Octree {
    /// The occlusion (and, with `envdirs`, the environment direction) at one receiver.
    pub fn occlusion(&self, r: &Receiver, s: &OcclusionSettings, scratch: &mut Scratch) -> OcclusionResult {
        let q = self.query(r, s);
        if s.clamp {
            let Scratch {
                stack,
                raster,
                back,
                counters,
                ..
            } = scratch;
            prepare_raster(raster, s.rasterresolution);
            let two_sided = s.hitsides == HitSides::Both;
            if two_sided {
                prepare_raster(back, s.rasterresolution);
            }
            let mut sink = Rast::new(raster, two_sided.then_some(back));
            self.traverse(&q, s, stack, counters, &mut sink);
            let (occ, e) = sink.resolve(s.envdirs);
            let envdir = if s.envdirs { q.world_dir(e) } else { q.n };
            OcclusionResult {
                occlusion: occ,
                envdir,
            }
        } else {
            let mut sum = Sum::new();
            self.traverse(&q, s, &mut scratch.stack, &mut scratch.counters, &mut sum);
            OcclusionResult {
                occlusion: sum.occ.min(1.0),
                envdir: if s.envdirs { sum.bent_normal(q.n) } else { q.n },
            }
        }
    }
}

impl Octree {
    /// The occlusion at up to [`LANES`] neighbouring receivers at once, through the packet
    /// traversal ([`crate::packet`]): each result is [`Octree::occlusion`]'s at that receiver.
    pub(crate) fn occlusion_packet(
        &self,
        rs: &[Receiver],
        s: &OcclusionSettings,
        scratch: &mut Scratch,
        out: &mut [OcclusionResult],
    ) {
        let (n, qs) = self.packet_queries(rs, s);
        let Scratch {
            packet_stack,
            lanes,
            back_lanes,
            counters,
            ..
        } = scratch;
        if s.clamp {
            let rasters = lane_rasters(lanes, s.rasterresolution);
            let mut sinks = if s.hitsides == HitSides::Both {
                let mut backs = lane_rasters(back_lanes, s.rasterresolution).iter_mut();
                rasters.each_mut().map(|raster| Rast::new(raster, backs.next()))
            } else {
                rasters.each_mut().map(|raster| Rast::new(raster, None))
            };
            self.traverse_packet(&qs[..n], s, packet_stack, counters, &mut sinks[..n]);
            for ((sink, q), o) in sinks.iter_mut().zip(&qs).zip(out.iter_mut()) {
                let (occ, e) = sink.resolve(s.envdirs);
                *o = OcclusionResult {
                    occlusion: occ,
                    envdir: if s.envdirs { q.world_dir(e) } else { q.n },
                };
            }
        } else {
            let mut sums: [Sum; LANES] = std::array::from_fn(|_| Sum::new());
            self.traverse_packet(&qs[..n], s, packet_stack, counters, &mut sums[..n]);
            for ((sum, q), o) in sums.iter().zip(&qs).zip(out.iter_mut()) {
                *o = OcclusionResult {
                    occlusion: sum.occ.min(1.0),
                    envdir: if s.envdirs { sum.bent_normal(q.n) } else { q.n },
                };
            }
        }
    }
}

/// Occlusion at many receivers in parallel (rayon). The receivers are processed in Morton
/// order of their positions (for cache reuse between neighbours), in chunks of 256 with one
/// [`Scratch`] a work item; the results come back in the receivers' order. `progress` is called
/// after each chunk, from any thread, with the number of receivers done so far. Every receiver
/// is computed on its own, so the results do not depend on the number of threads.
pub fn occlusion_batch(
    octree: &Octree,
    receivers: &[Receiver],
    s: &OcclusionSettings,
    progress: &(dyn Fn(usize) + Sync),
) -> Vec<OcclusionResult> {
    let init = OcclusionResult {
        occlusion: 0.0,
        envdir: Vec3::ZERO,
    };
    batch_packets(octree, receivers, s, progress, init, |rs, scratch, out| {
        octree.occlusion_packet(rs, s, scratch, out)
    })
}

/// What [`occlusion_batch`]'s packets do at `receivers` (one thread, for profiling).
pub fn packet_counters(octree: &Octree, receivers: &[Receiver], s: &OcclusionSettings) -> Counters {
    let order = octree.spatial_order(receivers.par_iter().map(|r| r.position));
    let mut scratch = Scratch::new(s);
    let mut out = [OcclusionResult {
        occlusion: 0.0,
        envdir: Vec3::ZERO,
    }; LANES];
    for idx in order.chunks(crate::traversal::CHUNK) {
        for idx in idx.chunks(LANES) {
            let rs: Vec<Receiver> = idx.iter().map(|&i| receivers[i as usize]).collect();
            octree.occlusion_packet(&rs, s, &mut scratch, &mut out);
        }
    }
    scratch.counters
}
