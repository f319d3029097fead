//! The octree traversal of Christensen's point-based approximate ambient occlusion
//! ("Point-Based Approximate Color Bleeding", Pixar Technical Memo #08-01, 2008; SPEC §3):
//! `occ = (1/π) ∫ V(ω) max(0, n·ω) dω`, estimated from clusters.
//!
//! For one receiver (moved `bias` along `n`, jittered by `samplebase` in its tangent plane,
//! deterministically from its seed), from the root: a node is skipped when its AABB lies entirely below the
//! tangent plane (`max over the box of n·(x − p) ≤ 0`) or beyond `maxdist`; when the receiver
//! is outside the AABB, the node's bounding sphere is small enough ([`CLUSTER_EXTENT`]) and the
//! node's estimated solid angle `Ω = a(−ω)/d²` (its projected-area
//! lobe, [`crate::sh::ClusterLobe`], towards the receiver, negative values clamped to 0; `a(ω)`
//! for hitsides back, `a(ω) + a(−ω)` for both)
//! is below `maxsolidangle`, the node is used whole; else its children (or, in a leaf, its
//! disks) are visited. A disk contributes `Ω = A·|n_i·ω|/d²` when `hitsides` accepts it and it
//! reaches above the tangent plane; a near disk (`Ω > 0.05` sr, or closer than the sum of the
//! radii) is evaluated exactly. Contributions are weighted by the falloff.
//!
//! `clamp 0` sums `Ω·max(0, n·ω)/π` (near disks: the disk is split into 32 equal-area pieces,
//! each the on-axis-exact disk form factor `a·cos θ_d·cos θ_r/(π d² + a)`, Wallace et al. 1989)
//! and clamps to 1; its environment direction is `normalise((2/3)·n − Σ occ_k·ω_k)`. `clamp 1`
//! rasterises into the hemicube of [`crate::raster`]. Every receiver is computed on its own, so
//! results do not depend on the thread count.

use std::f32::consts::{FRAC_1_PI, PI};
use std::sync::atomic::{AtomicUsize, Ordering};

use glam::Vec3;
use rayon::prelude::*;

use crate::octree::{LeafDisk, Octree};
use crate::raster::{tangent_frame, Raster};
use crate::sampling::samplebase_offset;
use crate::settings::{HitSides, OcclusionSettings};
use crate::types::{OcclusionResult, Receiver};

/// Disks seen under a larger projected solid angle (sr) are evaluated exactly.
pub const NEAR_SOLID_ANGLE: f32 = 0.05;

/// A disk parallel to the receiver whose plane passes within `ε +` this fraction of the
/// receiver's radius is its own surface (as in the ray-traced reference).
const COPLANAR_RADIUS_FRACTION: f32 = 1e-2;
/// `|n_disk · n_receiver|` at or above this counts as parallel (2.6°).
const COPLANAR_COS: f32 = 0.999;

/// A cluster is used whole only if also `(R/d)² < CLUSTER_EXTENT · maxsolidangle` (`R` the radius
/// of its bounding sphere around the centroid, `d` the distance to the centroid): a large flat
/// cluster seen nearly edge-on has a small projected solid angle but is badly represented by one
/// square at its centroid.
pub const CLUSTER_EXTENT: f32 = 2.0;

/// Receivers per parallel work item in [`occlusion_batch`].
const CHUNK: usize = 256;

/// Per-thread working memory of a query: the traversal stack and the clamp-1 raster. Reused
/// across queries, so a query allocates nothing.
#[derive(Debug, Clone)]
pub struct Scratch {
    stack: Vec<u32>,
    raster: Raster,
    /// Nodes visited and contributions made by the queries so far (for profiling).
    pub counters: [u64; 2],
}

impl Scratch {
    /// Scratch for queries with `settings` (its raster resolution).
    pub fn new(settings: &OcclusionSettings) -> Scratch {
        Scratch {
            stack: Vec::with_capacity(256),
            raster: Raster::new(settings.rasterresolution),
            counters: [0; 2],
        }
    }
}

/// Receiver-dependent constants of one query.
struct Query {
    p: Vec3,
    n: Vec3,
    n_abs: Vec3,
    t: Vec3,
    b: Vec3,
    eps: f32,
    limited: bool,
    maxdist: f32,
    maxdist2: f32,
    maxsa: f32,
    max_size: f32,
    even: f32,
    odd: f32,
    lobe_pos: f32,
    lobe_neg: f32,
    hitsides: HitSides,
    skip: usize,
    radius: f32,
    /// Disks parallel to the receiver whose plane is within this of it are its own surface;
    /// facing ones are in contact (the ray tracer's rules).
    plane_eps: f32,
    /// Whether a facing disk in contact counts (its front faces the receiver).
    contact: bool,
}

impl Query {
    #[inline(always)]
    fn local(&self, v: Vec3) -> Vec3 {
        Vec3::new(self.t.dot(v), self.b.dot(v), self.n.dot(v))
    }
}

/// Where contributions go: a sum (clamp 0) or the raster (clamp 1).
trait Sink {
    /// An occluder of solid angle `omega` in the unit direction `w`, weighted by `weight`.
    fn add(&mut self, q: &Query, w: Vec3, omega: f32, weight: f32);
    /// A near disk with centre offset `v` from the receiver.
    fn near(&mut self, q: &Query, disk: &LeafDisk, v: Vec3, weight: f32);
    /// A facing disk in contact with the receiver: the whole hemisphere is blocked.
    fn contact(&mut self, q: &Query, weight: f32);
}

struct Sum {
    occ: f32,
    dir: Vec3,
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

impl Sink for Sum {
    #[inline(always)]
    fn add(&mut self, q: &Query, w: Vec3, omega: f32, weight: f32) {
        let c = q.n.dot(w);
        if c > 0.0 {
            let o = omega * c * weight * FRAC_1_PI;
            self.occ += o;
            self.dir += o * w;
        }
    }

    fn near(&mut self, q: &Query, disk: &LeafDisk, v: Vec3, weight: f32) {
        let (t1, b1) = tangent_frame(disk.normal);
        let a = disk.area / 32.0;
        // Summed solid angle: the disk of its area, not of its (overlapping) geometric radius.
        let radius = (disk.area * FRAC_1_PI).sqrt();
        for &(r, c, s) in sub_disks() {
            let x = v + radius * r * (c * t1 + s * b1);
            let d2 = x.length_squared();
            let d = d2.sqrt();
            let cr = q.n.dot(x) / d;
            if cr > 0.0 {
                let cd = disk.normal.dot(x).abs() / d;
                let f = weight * a * cd * cr / (PI * d2 + a);
                self.occ += f;
                self.dir += f * x / d;
            }
        }
    }

    fn contact(&mut self, q: &Query, weight: f32) {
        self.occ += weight;
        self.dir += (2.0 / 3.0) * weight * q.n;
    }
}

struct Rast<'a>(&'a mut Raster);

impl Sink for Rast<'_> {
    #[inline(always)]
    fn add(&mut self, q: &Query, w: Vec3, omega: f32, weight: f32) {
        self.0.splat(q.local(w), omega, weight);
    }

    fn near(&mut self, q: &Query, disk: &LeafDisk, v: Vec3, weight: f32) {
        self.0
            .disk_exact(q.local(v), q.local(disk.normal), disk.radius, weight);
    }

    fn contact(&mut self, _q: &Query, weight: f32) {
        self.0.fill(weight);
    }
}

impl Octree {
    /// The occlusion (and, with `envdirs`, the environment direction) at one receiver.
    pub fn occlusion(&self, r: &Receiver, s: &OcclusionSettings, scratch: &mut Scratch) -> OcclusionResult {
        let n = r.normal.normalize_or(Vec3::Z);
        let (t, b) = tangent_frame(n);
        // The same jitter as the ray-traced reference (a PCG stream seeded by `seed`).
        let p = r.position + s.bias * n + samplebase_offset(n, r.radius, s.samplebase, r.seed);
        // a(−ω) for front, a(ω) for back, a(ω) + a(−ω) for both (ω: receiver → node).
        let (even, odd, lobe_pos, lobe_neg) = match s.hitsides {
            HitSides::Front => (1.0, -1.0, 0.0, 1.0),
            HitSides::Back => (1.0, 1.0, 1.0, 0.0),
            HitSides::Both => (2.0, 0.0, 1.0, 1.0),
        };
        let limited = s.maxdist < 1e14;
        let eps = 1e-6 * p.abs().max_element().max(1e-3);
        let q = Query {
            p,
            n,
            n_abs: n.abs(),
            t,
            b,
            eps,
            limited,
            maxdist: s.maxdist,
            maxdist2: s.maxdist * s.maxdist,
            maxsa: s.maxsolidangle,
            max_size: s.maxsolidangle * CLUSTER_EXTENT,
            even,
            odd,
            lobe_pos,
            lobe_neg,
            hitsides: s.hitsides,
            skip: self.slot_of(r.skip).map_or(usize::MAX, |x| x as usize),
            radius: r.radius.max(0.0),
            plane_eps: eps + COPLANAR_RADIUS_FRACTION * r.radius.max(0.0),
            contact: s.hitsides.accepts(-1.0),
        };
        if s.clamp {
            if scratch.raster.tables().res != s.rasterresolution.max(2) {
                scratch.raster = Raster::new(s.rasterresolution);
            }
            scratch.raster.clear();
            self.traverse(
                &q,
                s,
                &mut scratch.stack,
                &mut scratch.counters,
                &mut Rast(&mut scratch.raster),
            );
            let (occ, e) = scratch.raster.resolve(s.envdirs);
            let envdir = if s.envdirs { world_dir(&q, e) } else { n };
            OcclusionResult {
                occlusion: occ,
                envdir,
            }
        } else {
            let mut sum = Sum {
                occ: 0.0,
                dir: Vec3::ZERO,
            };
            self.traverse(&q, s, &mut scratch.stack, &mut scratch.counters, &mut sum);
            let envdir = if s.envdirs {
                let e = (2.0 / 3.0) * n - sum.dir;
                if e.dot(n) > 1e-6 {
                    e.normalize()
                } else {
                    n
                }
            } else {
                n
            };
            OcclusionResult {
                occlusion: sum.occ.min(1.0),
                envdir,
            }
        }
    }

    #[inline(always)]
    fn traverse<S: Sink>(
        &self,
        q: &Query,
        s: &OcclusionSettings,
        stack: &mut Vec<u32>,
        counters: &mut [u64; 2],
        sink: &mut S,
    ) {
        let nodes = &self.nodes[..];
        let disks = &self.disks[..];
        stack.clear();
        stack.push(0);
        while let Some(i) = stack.pop() {
            let node = &nodes[i as usize];
            counters[0] += 1;
            let rel = node.center - q.p;
            // Entirely below the tangent plane: the box's highest point is not above it. A node
            // lying in the plane is kept if it may hold facing disks in contact with the
            // receiver (its vector area is not all along the receiver's normal).
            let top = q.n.dot(rel) + q.n_abs.dot(node.half);
            if top <= q.eps {
                let m = node.lobe.vec_area;
                let area = 4.0 * node.lobe.residual.0[0] + m.length();
                if !(q.contact && top >= -q.eps && m.dot(q.n) < 0.99 * area) {
                    continue;
                }
            }
            let gap = rel.abs() - node.half;
            if q.limited && gap.max(Vec3::ZERO).length_squared() > q.maxdist2 {
                continue;
            }
            if gap.max_element() > 0.0 {
                let v = node.centroid - q.p;
                let d2 = v.length_squared();
                let d = d2.sqrt();
                let w = v / d;
                let (e, o) = node.lobe.residual.even_odd(w);
                let mw = node.lobe.vec_area.dot(w);
                let a = q.even * e + q.odd * o + q.lobe_pos * mw.max(0.0) + q.lobe_neg * (-mw).max(0.0);
                let omega = a.max(0.0) / d2;
                let straddles = q.limited && (rel.abs() + node.half).length_squared() > q.maxdist2;
                if omega < q.maxsa && node.radius2 < q.max_size * d2 && !straddles {
                    if omega > 0.0 {
                        counters[1] += 1;
                        sink.add(q, w, omega, s.falloff_weight(d));
                    }
                    continue;
                }
            }
            if !node.is_leaf() {
                stack.extend(node.range().map(|c| c as u32));
                continue;
            }
            for slot in node.range() {
                if slot == q.skip {
                    continue;
                }
                let dk = &disks[slot];
                let v = dk.position - q.p;
                let h = q.n.dot(v);
                let nn = q.n.dot(dk.normal);
                if h.abs() <= q.plane_eps && nn.abs() >= COPLANAR_COS {
                    // Own surface (parallel) or contact (facing, not behind the receiver, and
                    // over it): as in the ray-traced reference.
                    if nn < 0.0 && h >= -q.eps && q.contact {
                        let lateral = v - h * q.n;
                        if lateral.length_squared() <= dk.radius * dk.radius {
                            sink.contact(q, s.falloff_weight(v.length()));
                        }
                    }
                    continue;
                }
                if h + dk.radius * (1.0 - nn * nn).max(0.0).sqrt() <= q.eps {
                    continue;
                }
                let nd = dk.normal.dot(v);
                if !q.hitsides.accepts(nd) {
                    continue;
                }
                let d2 = v.length_squared();
                let d = d2.sqrt();
                if q.limited && d - dk.radius > q.maxdist {
                    continue;
                }
                let weight = s.falloff_weight(d);
                let omega = dk.area * nd.abs() / (d2 * d);
                if omega > NEAR_SOLID_ANGLE || d < dk.radius + q.radius {
                    sink.near(q, dk, v, weight);
                } else if omega > 0.0 {
                    counters[1] += 1;
                    sink.add(q, v / d, omega, weight);
                }
            }
        }
    }
}

/// The receiver-frame vector `e` in world space, normalised (`n` when it vanishes).
fn world_dir(q: &Query, e: Vec3) -> Vec3 {
    let w = e.x * q.t + e.y * q.b + e.z * q.n;
    if w.length_squared() > 1e-12 {
        w.normalize()
    } else {
        q.n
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
    let order = octree.spatial_order(receivers.par_iter().map(|r| r.position));
    let done = AtomicUsize::new(0);
    let mut sorted = vec![
        OcclusionResult {
            occlusion: 0.0,
            envdir: Vec3::ZERO,
        };
        receivers.len()
    ];
    sorted
        .par_chunks_mut(CHUNK)
        .zip(order.par_chunks(CHUNK))
        .for_each_init(
            || Scratch::new(s),
            |scratch, (o, idx)| {
                for (oi, &i) in o.iter_mut().zip(idx) {
                    *oi = octree.occlusion(&receivers[i as usize], s, scratch);
                }
                progress(done.fetch_add(idx.len(), Ordering::Relaxed) + idx.len());
            },
        );
    let mut out = sorted.clone();
    for (k, &i) in order.iter().enumerate() {
        out[i as usize] = sorted[k];
    }
    out
}
